/*  kb_answer_float.c -- a finite float's JSON text (included by kb_answer.c).

    The text is what `%.15g` writes when that reads back as the same double, else what `%.16g` writes
    when that does, else what `%.17g` writes, with ".0" appended when it has neither a point nor an
    exponent: the shortest digits that read back, in printf's layout. Built with KB_SHORTEST_DIGITS
    (`make native` where {fmt}'s header is installed), the shortest digits come from {fmt}'s
    Dragonbox (kb_answer_dtoa.cc) and are laid out here as printf lays them out
    (when there are at most 15 of them they are the digits of %.15g; not so for subnormal values,
    left to snprintf()); so is a power of two with 16 shortest digits (which need not be %.16g's).
    A value halfway between two decimals of its digit count is rounded to even by both. Checked
    against snprintf() over 7.6 M doubles (random bit patterns, float32 values, every power of two,
    m * 10^k, 1.9 M values halfway at 15, 16 or 17 digits): the same text. Without the library:
    snprintf() and strtod() round trips.
*/

/* snprintf() and strtod(): what the text is by definition (and the writer without {fmt}). */
static int float_text_printf(double d, char *text) {
  int n = snprintf(text, 32, "%.15g", d);
  if (strtod(text, NULL) != d) n = snprintf(text, 32, "%.16g", d);
  if (strtod(text, NULL) != d) n = snprintf(text, 32, "%.17g", d);
  if (!strpbrk(text, ".e")) { text[n++] = '.'; text[n++] = '0'; text[n] = 0; }
  return n;
}

#ifdef KB_SHORTEST_DIGITS
void kb_dtoa_shortest(double d, char *digits, int *len, int *point);

/* Whether |d| is a power of two: the doubles next to it lie closer below than above, so its shortest 16 digits
   can lie above it where its correctly rounded ones (%.16g's) lie below and do not read back. */
static int power_of_two(double d) {
  uint64_t bits;
  memcpy(&bits, &d, 8);
  return (bits & ((1ULL << 52) - 1)) == 0;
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
  if (len == 16 && power_of_two(d)) return float_text_printf(d, text);
  return lay_out(signbit(d) != 0, ds, len, point, len, text);   /* %.16g's or %.17g's */
}
#else
static int float_text(double d, char *text) { return float_text_printf(d, text); }
#endif
