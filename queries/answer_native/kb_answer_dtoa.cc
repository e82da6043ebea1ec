/*  kb_answer_dtoa.cc -- the shortest digits of a double from {fmt}'s Dragonbox (libfmt).

    Linked into kb_answer.so when {fmt}'s header is installed (Debian libfmt-dev, `make native`);
    kb_answer_float.c then lays a float's JSON text out from these digits instead of snprintf() and
    strtod() round trips (~0.04 us a float instead of 0.7-2.5 us). Dragonbox gives the shortest
    decimal that reads back as the double, the closest one to it when several are as short, ties to
    even. {fmt} 9 exports it as fmt::detail::dragonbox::to_decimal() (used by its own formatting of
    floats): the decimal as an integer significand and a power of ten.
*/
#include <fmt/format.h>

#include <cstdint>
#include <cstring>

/* The shortest digits that read back as d (finite, not 0; |d|, no sign), NUL-terminated in digits (at least
   18 bytes); their count in *len, the decimal point's place in *point (the value is 0.digits * 10^point). */
extern "C" void kb_dtoa_shortest(double d, char *digits, int *len, int *point) {
  auto dec = fmt::detail::dragonbox::to_decimal(d < 0 ? -d : d);
  uint64_t m = dec.significand;
  int e = dec.exponent;
  while (m >= 10 && m % 10 == 0) { m /= 10; e++; }   /* to_decimal() leaves none; kept for the contract */
  static const char pairs[] =
      "00010203040506070809101112131415161718192021222324252627282930313233343536373839404142434445464748495051"
      "525354555657585960616263646566676869707172737475767778798081828384858687888990919293949596979899";
  int n = 1;
  for (uint64_t t = m; t >= 10; t /= 10) n++;
  for (int i = n; m >= 100; m /= 100, i -= 2) memcpy(digits + i - 2, pairs + 2 * (m % 100), 2);
  if (m >= 10) memcpy(digits, pairs + 2 * m, 2); else digits[0] = (char)('0' + m);
  digits[n] = 0;
  *len = n;
  *point = n + e;
}
