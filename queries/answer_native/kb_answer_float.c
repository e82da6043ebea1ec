/*  kb_answer_float.c -- a finite float's JSON text (included by kb_answer.c).

    The text is what `%.15g` writes when that reads back as the same double, else what `%.17g`
    writes, with ".0" appended when it has neither a point nor an exponent. Built with
    KB_DOUBLE_CONVERSION (`make native` where libdouble-conversion's header is installed), the
    digits come from Google's double-conversion (kb_answer_dtoa.cc) and the text is laid out
    here as printf lays it out: the shortest digits when there are at most 15 of them (they are
    then the digits of %.15g; not so for subnormal values, left to snprintf()), else the 17 digits of %.17g (the shortest ones when there are 17, else 17 asked
    for); a value halfway between two 17-digit decimals (printf rounds it to even,
    double-conversion away from 0) is left to snprintf(). Without the library: snprintf() and a strtod() round trip.
*/

/* snprintf() and strtod(): what the text is by definition (and the writer without double-conversion). */
static int float_text_printf(double d, char *text) {
  int n = snprintf(text, 32, "%.15g", d);
  if (strtod(text, NULL) != d) n = snprintf(text, 32, "%.17g", d);
  if (!strpbrk(text, ".e")) { text[n++] = '.'; text[n++] = '0'; text[n] = 0; }
  return n;
}

#ifdef KB_DOUBLE_CONVERSION
void kb_dtoa_shortest(double d, char *digits, int *len, int *point);
void kb_dtoa_precision(double d, int n, char *digits, int *len, int *point);

/* Whether d lies halfway between two 17-digit decimals (printf rounds those to even, double-conversion
   away from 0): |d| = m * 2^-k with m odd is exactly m * 5^k * 10^-k, halfway iff m * 5^k has 18 digits
   (k >= 1: its last is 5); integers are never halfway at 17 digits, and k > 25 makes 19 digits or more. */
static int halfway17(double d) {
  int e;
  double f = frexp(fabs(d), &e);
  uint64_t m = (uint64_t)ldexp(f, 53);
  int k = 53 - e;
  if (k <= 0) return 0;
  int tz = __builtin_ctzll(m);
  m >>= tz; k -= tz;
  if (k <= 0 || k > 25) return 0;
  unsigned __int128 x = m;
  for (int i = 0; i < k; i++) x *= 5;
  return x >= (unsigned __int128)100000000000000000ULL && x < (unsigned __int128)1000000000000000000ULL;
}

/* The 17 digits of %.17g of d (no trailing zeros) in ds, their count returned, given its shortest digits
   (16 or 17 of them, len): 17 shortest digits are the closest to d, so the correctly rounded ones. */
static int digits17(double d, char *ds, int len, int *point) {
  if (len == 16) {
    kb_dtoa_precision(d, 17, ds, &len, point);
    while (len > 1 && ds[len - 1] == '0') len--;
  }
  return len;
}

/* The text of sign, digits ds (len of them, no trailing zeros) and point, as %.<prec>g lays it out, ".0"
   appended to an integral fixed text. */
static int lay_out(int neg, const char *ds, int len, int point, int prec, char *text) {
  int n = 0, x = point - 1;                 /* the exponent of the first digit */
  if (neg) text[n++] = '-';
  if (x < -4 || x >= prec) {
    text[n++] = ds[0];
    if (len > 1) { text[n++] = '.'; memcpy(text + n, ds + 1, (size_t)(len - 1)); n += len - 1; }
    return n + sprintf(text + n, "e%c%02d", x < 0 ? '-' : '+', x < 0 ? -x : x);
  }
  if (x < 0) {
    text[n++] = '0'; text[n++] = '.';
    for (int i = -1; i > x; i--) text[n++] = '0';
    memcpy(text + n, ds, (size_t)len);
    return n + len;
  }
  for (int i = 0; i <= x; i++) text[n++] = i < len ? ds[i] : '0';
  text[n++] = '.';
  if (len <= x + 1) text[n++] = '0';
  else { memcpy(text + n, ds + x + 1, (size_t)(len - x - 1)); n += len - x - 1; }
  return n;
}

static int float_text(double d, char *text) {
  char ds[24]; int len, point;
  if (fabs(d) < DBL_MIN) return float_text_printf(d, text);  /* 0, -0, subnormals (fewer digits of precision) */
  kb_dtoa_shortest(d, ds, &len, &point);
  if (len <= 15) return lay_out(signbit(d) != 0, ds, len, point, 15, text);
  if (halfway17(d)) return float_text_printf(d, text);
  len = digits17(d, ds, len, &point);
  return lay_out(signbit(d) != 0, ds, len, point, 17, text);
}
#else
static int float_text(double d, char *text) { return float_text_printf(d, text); }
#endif
