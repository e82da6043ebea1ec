/*  kb_answer_dtoa.cc -- the digits of a double from Google's double-conversion (libdouble-conversion).

    Linked into kb_answer.so when the library's header is installed (Debian libdouble-conversion-dev,
    `make native`); kb_answer.c then makes a float's JSON text from these digits instead of
    snprintf() and strtod() round trips (~0.1 us a float instead of 0.7-2.5 us).
*/
#include <double-conversion/double-conversion.h>

using double_conversion::DoubleToStringConverter;

/* The shortest digits that read back as d (|d|, no sign), NUL-terminated in digits (at least 18 bytes); their
   count in *len, the decimal point's place in *point (the value is 0.digits * 10^point). */
extern "C" void kb_dtoa_shortest(double d, char *digits, int *len, int *point) {
  bool sign;
  DoubleToStringConverter::DoubleToAscii(d, DoubleToStringConverter::SHORTEST, 0, digits, 18, &sign, len, point);
}
