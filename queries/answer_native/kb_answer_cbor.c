/*  kb_answer_cbor.c -- the binary forms of a page's rows: CBOR, or Python's marshal data (included by
    kb_answer.c).

    CBOR: each row is an array of its values in the order of the binding names; floats are float64,
    text is numbered as the stringref extension (tags 256 and 25) says, so that repeated IRIs cost
    a reference of 2-3 bytes. A marshal page writes each row as the dict of the solution instead
    (kb_answer_marshal.c). One walker (bin_value()) reads a value's term for both; p->est keeps an
    upper bound of the JSON length of the value being written, for the page's MaxBytes (a row past
    it goes to answer_json.pl).
*/

/* -- CBOR ------------------------------------------------------------------------------ */

static int cbor_head(buf *b, int major, uint64_t v) {
  unsigned char h[9];
  size_t n;
  if (v < 24) { h[0] = (unsigned char)(major << 5 | v); n = 1; }
  else if (v < 0x100) { h[0] = (unsigned char)(major << 5 | 24); h[1] = (unsigned char)v; n = 2; }
  else if (v < 0x10000) { h[0] = (unsigned char)(major << 5 | 25); h[1] = (unsigned char)(v >> 8); h[2] = (unsigned char)v; n = 3; }
  else if (v < 0x100000000ULL) {
    h[0] = (unsigned char)(major << 5 | 26);
    for (int i = 0; i < 4; i++) h[1 + i] = (unsigned char)(v >> (24 - 8 * i));
    n = 5;
  } else {
    h[0] = (unsigned char)(major << 5 | 27);
    for (int i = 0; i < 8; i++) h[1 + i] = (unsigned char)(v >> (56 - 8 * i));
    n = 9;
  }
  return buf_put(b, (const char *)h, n);
}

/* Whether the decoder numbers a string of len bytes when nrefs strings are numbered (stringref). */
static int numbered(int64_t nrefs, size_t len) {
  if (nrefs < 24) return len >= 3;
  if (nrefs < 256) return len >= 4;
  if (nrefs < 65536) return len >= 5;
  if (nrefs < 4294967296LL) return len >= 7;
  return len >= 11;
}

/* A text (major 3) or byte (major 2) string written out; its number (or -1 when the decoder does not number it). */
static int64_t cbor_string(page *p, buf *b, int major, const char *s, size_t len, int *ok) {
  *ok = cbor_head(b, major, len) && buf_put(b, s, len);
  if (!numbered(p->nrefs, len)) return -1;
  return p->nrefs++;
}

static int64_t cbor_literal(page *p, buf *b, const char *s, size_t len, int *ok) {
  return cbor_string(p, b, 3, s, len, ok);
}

static int cbor_atom(page *p, buf *b, atom_t a) {
  atom_slot *e = atom_of(p, a);
  if (!e) return 0;
  p->est += e->len;
  if (e->ref >= 0) return cbor_head(b, 6, 25) && cbor_head(b, 0, (uint64_t)e->ref);
  int ok;
  e->ref = cbor_literal(p, b, p->texts.s + e->raw_off, e->raw_len, &ok);
  return ok;
}

static int cbor_float(page *p, buf *b, double d) {
  int ok;
  p->est += 24;
  if (isnan(d)) { cbor_literal(p, b, "nan", 3, &ok); return ok; }
  if (isinf(d)) { d > 0 ? cbor_literal(p, b, "inf", 3, &ok) : cbor_literal(p, b, "-inf", 4, &ok); return ok; }
  uint64_t bits; memcpy(&bits, &d, 8);
  unsigned char h[9] = { 0xfb };
  for (int i = 0; i < 8; i++) h[1 + i] = (unsigned char)(bits >> (56 - 8 * i));
  return buf_put(b, (const char *)h, 9);
}

static atom_t a_functor, a_args;

#include "kb_answer_marshal.c"   /* the leaves of a marshal page: m_*() */

/* A value of a row, written as CBOR or (p->marshal) as marshal data; 0 when answer_json.pl must write it. */
static int bin_value(page *p, buf *b, term_t v, int depth) {
  int m = p->marshal;
  if (depth > MAX_DEPTH) return 0;
  switch (PL_term_type(v)) {
    case PL_VARIABLE: p->est += 4; return m ? buf_putc(b, 'N') : buf_putc(b, (char)0xf6);
    case PL_NIL: p->est += 2; return m ? m_list(b, 0) : cbor_head(b, 4, 0);
    case PL_ATOM: { atom_t a; return PL_get_atom(v, &a) && (m ? m_atom(p, b, a) : cbor_atom(p, b, a)); }
    case PL_INTEGER: {
      int64_t i;
      if (!PL_get_int64(v, &i)) return 0;
      p->est += 20;
      if (m) return m_integer(b, i);
      return i >= 0 ? cbor_head(b, 0, (uint64_t)i) : cbor_head(b, 1, (uint64_t)(-(i + 1)));
    }
    case PL_FLOAT: { double d; return PL_get_float(v, &d) && (m ? m_float(p, b, d) : cbor_float(p, b, d)); }
    case PL_STRING: {
      size_t len; char *s; int ok;
      if (!PL_get_nchars(v, &len, &s, CVT_STRING | REP_UTF8 | BUF_STACK)) return 0;
      for (size_t i = 0; i + 1 < len; i++)     /* lone surrogates: answer_json.pl writes them */
        if ((unsigned char)s[i] == 0xED && (unsigned char)s[i + 1] >= 0xA0) return 0;
      if ((len >= 7 && strncmp(s, "http://", 7) == 0) || (len >= 8 && strncmp(s, "https://", 8) == 0)) p->mixed = 1;
      p->est += 6 * len + 2;
      if (m) return m_text(b, s, len, 0);
      cbor_literal(p, b, s, len, &ok);
      return ok;
    }
    case PL_LIST_PAIR: {
      size_t n;
      if (PL_skip_list(v, 0, &n) != PL_LIST) return 0;
      p->est += 2 + n;
      if (!(m ? m_list(b, n) : cbor_head(b, 4, n))) return 0;
      term_t head = PL_new_term_ref(), tail = PL_copy_term_ref(v);
      while (PL_get_list(tail, head, tail))
        if (!bin_value(p, b, head, depth + 1)) return 0;
      return 1;
    }
    case PL_TERM: {                             /* {"functor": Name, "args": [...]} */
      atom_t name; size_t arity;
      if (PL_is_dict(v) || !PL_get_name_arity(v, &name, &arity)) return 0;
      p->est += 22 + arity;
      if (m ? !(buf_putc(b, '{') && m_atom(p, b, a_functor) && m_atom(p, b, name) && m_atom(p, b, a_args) &&
                m_list(b, arity))
            : !(cbor_head(b, 5, 2) && cbor_atom(p, b, a_functor) && cbor_atom(p, b, name) &&
                cbor_atom(p, b, a_args) && cbor_head(b, 4, arity))) return 0;
      term_t arg = PL_new_term_ref();
      for (size_t k = 1; k <= arity; k++)
        if (!PL_get_arg(k, v, arg) || !bin_value(p, b, arg, depth + 1)) return 0;
      return !m || buf_putc(b, '0');            /* marshal: the dict's end */
    }
    default: return 0;
  }
}

/* Undo the string numbers (or marshal references) a failed row gave. */
static void cbor_rollback(page *p, int64_t nrefs) {
  if (p->nrefs == nrefs) return;
  for (size_t i = 0; i < p->atoms_cap; i++)
    if (p->atoms[i].a && p->atoms[i].ref >= nrefs) p->atoms[i].ref = -1;
  for (size_t i = 0; i < p->nkeys; i++)
    if (p->key_ref[i] >= nrefs) p->key_ref[i] = -1;
  p->nrefs = nrefs;
}

/* One row: a CBOR array of its values (a reader pairs them with the names, as dict(zip()) does: that
   decodes ~3x faster than a map whose keys are string references), or the marshal dict of the solution
   (marshal builds it); 0 (nothing kept) when answer_json.pl must write it. */
static int cbor_row(page *p, term_t bindings) {
  size_t mark = p->out.len, i = 0;
  int64_t nrefs = p->nrefs;
  term_t head = PL_new_term_ref(), tail = PL_copy_term_ref(bindings), val = PL_new_term_ref();
  if (!(p->marshal ? buf_putc(&p->out, '{') : cbor_head(&p->out, 4, p->nkeys))) goto fail;
  for (; PL_get_list(tail, head, tail); i++) {
    if (i >= p->nkeys || !PL_get_arg(2, head, val)) goto fail;
    if (p->marshal && !m_key(p, &p->out, i)) goto fail;
    p->est = 0;
    if (!bin_value(p, &p->out, val, 0) || p->est > p->max_bytes) goto fail;
  }
  if (i != p->nkeys || !PL_get_nil(tail) || (p->marshal && !buf_putc(&p->out, '0'))) goto fail;
  p->rows++;
  return 1;
fail:
  p->out.len = mark;
  cbor_rollback(p, nrefs);
  return 0;
}
