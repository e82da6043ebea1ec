/*  kb_answer_marshal.c -- the leaves of a page written as Python's marshal data (included by
    kb_answer_cbor.c).

    A page opened with Format `marshal` holds its rows as the data Python's marshal.loads() reads
    as the list of solutions itself: each row the dict of its bindings, a compound {"functor": F,
    "args": [...]}, a row answer_json.pl wrote a 1-tuple of its JSON text. marshal.loads() builds
    the dicts, so the caller decodes nothing into lists and pairs nothing with the names (about
    half the time of cbor2 and dict(zip()) over the same rows).

    Marshal's codes (CPython's Python/marshal.c, version 4, little-endian): a code with the 0x80 flag
    puts the object it reads into a list of references, numbered in reading order, which code 'r'
    and a 4-byte index refer to. The page's list (written first, by page_bytes()) is reference 0;
    each atom is written once a page, flagged, and referred to after that (p->nrefs counts them,
    atom_slot.ref holds an atom's). The page's list is flagged so that its data starts with 0xdb,
    never with '[' (a JSON page) or 0xd9 (tag 256, a CBOR page). Strings (not atoms) are written
    each time, unflagged.
*/

#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "the marshal writer stores integers and floats in the host's byte order, little-endian as marshal's"
#endif

#define M_FLAG 0x80

static int m_int32(buf *b, int32_t v) { return buf_put(b, (const char *)&v, 4); }

static int m_list(buf *b, size_t n) { return n <= 0x7fffffff && buf_putc(b, '[') && m_int32(b, (int32_t)n); }

/* An integer: 'i' within int32, else 'l' (15-bit digits, the least significant first, their count
   signed as the number). */
static int m_integer(buf *b, int64_t i) {
  if (i >= INT32_MIN && i <= INT32_MAX) return buf_putc(b, 'i') && m_int32(b, (int32_t)i);
  uint64_t mag = i < 0 ? (uint64_t)(-(i + 1)) + 1 : (uint64_t)i;
  unsigned char d[10];
  int n = 0;
  for (; mag; mag >>= 15, n++) { d[2 * n] = (unsigned char)(mag & 0xff); d[2 * n + 1] = (unsigned char)((mag >> 8) & 0x7f); }
  return buf_putc(b, 'l') && m_int32(b, i < 0 ? -n : n) && buf_put(b, (const char *)d, (size_t)(2 * n));
}

/* UTF-8 text as a str ('z' or 'a': ASCII, 'u': UTF-8), flagged when flag is M_FLAG. */
static int m_text(buf *b, const char *s, size_t len, int flag) {
  unsigned char any = 0;
  for (size_t i = 0; i < len; i++) any |= (unsigned char)s[i];
  int ascii = any < 0x80;
  if (len > 0x7fffffff) return 0;
  if (ascii && len < 256) {
    char h[2] = { (char)('z' | flag), (char)len };
    return buf_put(b, h, 2) && buf_put(b, s, len);
  }
  return buf_putc(b, (char)((ascii ? 'a' : 'u') | flag)) && m_int32(b, (int32_t)len) && buf_put(b, s, len);
}

/* An atom: its text, flagged, the first time on the page; a reference to it after that. */
static int m_atom(page *p, buf *b, atom_t a) {
  atom_slot *e = atom_of(p, a);
  if (!e) return 0;
  p->est += e->len;
  if (e->ref >= 0) return buf_putc(b, 'r') && m_int32(b, (int32_t)e->ref);
  if (p->nrefs >= INT32_MAX || !m_text(b, p->texts.s + e->raw_off, e->raw_len, M_FLAG)) return 0;
  e->ref = p->nrefs++;
  return 1;
}

/* The i-th binding name (a dict's key): as m_atom() writes it, the reference remembered (one atom lookup a
   page, not one a row). */
static int m_key(page *p, buf *b, size_t i) {
  int64_t r = p->key_ref[i];
  if (r >= 0) return buf_putc(b, 'r') && m_int32(b, (int32_t)r);
  atom_slot *e;
  if (!m_atom(p, b, p->key_atoms[i]) || !(e = atom_of(p, p->key_atoms[i]))) return 0;
  p->key_ref[i] = e->ref;
  return 1;
}

/* A float as 'g' and its 8 bytes; infinities and NaN as the strings "inf", "-inf", "nan" (as JSON pages). */
static int m_float(page *p, buf *b, double d) {
  p->est += 24;
  if (isnan(d)) return m_text(b, "nan", 3, 0);
  if (isinf(d)) return d > 0 ? m_text(b, "inf", 3, 0) : m_text(b, "-inf", 4, 0);
  char x[9] = { 'g' };
  memcpy(x + 1, &d, 8);
  return buf_put(b, x, 9);
}

/* A row answer_json.pl wrote (its JSON text): a 1-tuple of the text. */
static int m_raw_row(buf *b, const char *s, size_t len) {
  return buf_putc(b, ')') && buf_putc(b, 1) && m_text(b, s, len, 0);
}
