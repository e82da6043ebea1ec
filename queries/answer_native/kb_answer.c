/*  kb_answer.c -- a page of query answers written as JSON in C.

    A page is a blob (kb_answer_page) holding a growing byte buffer. Each
    answer (a list of Name=Value) is appended as one JSON object by
    kb_answer_row/2; the page text is taken once by kb_answer_text/4. This
    replaces writing the JSON value by value in Prolog (about 1 us a value)
    and one engine switch per answer: the page costs a few hundred ns an
    answer.

    kb_answer_row/2 fails, appending nothing, for an answer it does not
    write the way answer_json.pl does (a value longer than the page's
    MaxBytes, big integers, rationals, dicts, blobs, partial lists, terms
    nested deeper than MAX_DEPTH, text with lone surrogates); answer_json.pl
    writes that answer and kb_answer_raw/2 appends its text. The values
    written here decode (JSON) to exactly what answer_json.pl writes:
    numbers as numbers (a float always with a '.' or an exponent; infinities
    and NaN as the strings "inf", "-inf", "nan"), atoms and strings as
    strings, proper lists as arrays, compounds as {"functor": F, "args": [...]},
    unbound as null.

    The distinct atoms written are kept (registered while the page lives),
    so the page also lists its IRIs once (for the labels), and each atom's
    JSON text is made once a page. Floats are written in the fewest of
    15, 16 or 17 significant digits that read back as the same double, as
    printf's %.15g, %.16g or %.17g writes them (kb_answer_float.c).

    A page opened with Format `cbor` holds the same rows as CBOR (RFC 8949)
    instead: floats as float64 (no decimal text: a float's text costs ~0.05 us
    with {fmt}'s digits, 0.7-2.5 us without, much of a JSON page's writing), text repeated in the page as
    string references (tags 256 and 25 of the stringref extension, whose
    rule of which strings are numbered the encoder and the decoder share),
    and an answer written by answer_json.pl as its JSON text under tag 262
    (embedded JSON). A finished page is either a Prolog string
    (kb_answer_text/4) or kept in C under a number (kb_answer_keep/4) until
    the host program takes its bytes (kb_answer_take(), from Python's
    ctypes). Since the JSON length of a CBOR value is not known, a row whose
    upper bound of it passes MaxBytes is left to answer_json.pl.
*/
#include <SWI-Stream.h>
#include <SWI-Prolog.h>
#include <float.h>
#include <math.h>
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MAX_DEPTH 100
#define PAGE_MAGIC 0x6b62706147ULL

typedef struct { char *s; size_t len, cap; } buf;

typedef struct { atom_t a; size_t off, len, raw_off, raw_len; int64_t ref; } atom_slot;
/* off/len: its JSON text in page->texts (CBOR pages: len only, the text is not made), raw_off/raw_len its UTF-8
   text; ref: its CBOR string reference or -1 */
typedef struct { uint64_t bits; char text[26]; unsigned char len; } float_slot;

typedef struct page {
  uint64_t magic;
  buf out;                      /* the rows, comma separated */
  buf texts;                    /* JSON texts of the atoms seen */
  char **keys; size_t *key_len; size_t nkeys;
  atom_t *key_atoms;
  int64_t *key_ref;              /* marshal: a name's reference once a row wrote it, else -1 */
  size_t max_bytes, rows;
  int cbor;                     /* rows in CBOR, not JSON */
  int marshal;                  /* binary rows as Python's marshal data, not CBOR (kb_answer_marshal.c) */
  int64_t nrefs;                /* CBOR: strings numbered so far (stringref); marshal: references so far */
  size_t est;                   /* binary rows: upper bound of the JSON length of the value being written */
  int mixed;                    /* a row came from answer_json.pl: the IRI list is incomplete */
  atom_slot *atoms; size_t atoms_cap, atoms_used;
  float_slot floats[512];
  int closed;
} page;

/* Room for extra more bytes (the slow path of buf_put(), buf_putc()). */
static int buf_grow_to(buf *b, size_t extra) {
  size_t cap = b->cap ? b->cap : 4096;
  while (cap < b->len + extra) cap *= 2;
  char *s = realloc(b->s, cap);
  if (!s) return 0;
  b->s = s; b->cap = cap;
  return 1;
}

static inline int buf_grow(buf *b, size_t extra) {
  return b->len + extra <= b->cap || buf_grow_to(b, extra);
}

/* Inlined: a copy of a constant size (a float's 9 bytes, a reference's 5) is then a move, not a call. */
static inline int buf_put(buf *b, const char *s, size_t n) {
  if (!buf_grow(b, n)) return 0;
  memcpy(b->s + b->len, s, n);
  b->len += n;
  return 1;
}

static inline int buf_putc(buf *b, char c) {
  if (b->len == b->cap && !buf_grow_to(b, 1)) return 0;
  b->s[b->len++] = c;
  return 1;
}

/* JSON string of UTF-8 text s; 0 on lone surrogates (ED A0..BF) or no memory. */
static int put_json_string(buf *b, const char *s, size_t n) {
  static const char hex[] = "0123456789abcdef";
  if (!buf_grow(b, n + 2)) return 0;
  b->s[b->len++] = '"';
  size_t start = 0;
  for (size_t i = 0; i < n; i++) {
    unsigned char c = (unsigned char)s[i];
    if (c >= 0x20 && c != '"' && c != '\\' && c != 0xED) continue;
    if (c == 0xED && i + 1 < n && (unsigned char)s[i + 1] >= 0xA0) return 0;
    if (c == 0xED) continue;
    if (!buf_put(b, s + start, i - start)) return 0;
    char esc[6] = { '\\', 'u', '0', '0', hex[c >> 4], hex[c & 15] };
    if (c == '"' || c == '\\') { esc[1] = (char)c; if (!buf_put(b, esc, 2)) return 0; }
    else if (c == '\n') { if (!buf_put(b, "\\n", 2)) return 0; }
    else if (c == '\t') { if (!buf_put(b, "\\t", 2)) return 0; }
    else if (c == '\r') { if (!buf_put(b, "\\r", 2)) return 0; }
    else if (!buf_put(b, esc, 6)) return 0;
    start = i + 1;
  }
  if (!buf_put(b, s + start, n - start)) return 0;
  return buf_putc(b, '"');
}

static size_t atom_hash(atom_t a, size_t cap) {
  uint64_t h = (uint64_t)a * 0x9E3779B97F4A7C15ULL;
  return (size_t)((h ^ (h >> 29)) & (cap - 1));
}

static int atoms_grow(page *p) {
  size_t cap = p->atoms_cap ? p->atoms_cap * 2 : 256;
  atom_slot *t = calloc(cap, sizeof(atom_slot));
  if (!t) return 0;
  for (size_t i = 0; i < p->atoms_cap; i++)
    if (p->atoms[i].a) {
      size_t j = atom_hash(p->atoms[i].a, cap);
      while (t[j].a) j = (j + 1) & (cap - 1);
      t[j] = p->atoms[i];
    }
  free(p->atoms);
  p->atoms = t; p->atoms_cap = cap;
  return 1;
}

/* The length of the JSON string of UTF-8 text s (what put_json_string() writes); 0 on lone surrogates. */
static size_t json_string_len(const char *s, size_t n) {
  size_t len = n + 2;
  for (size_t i = 0; i < n; i++) {
    unsigned char c = (unsigned char)s[i];
    if (c >= 0x20 && c != '"' && c != '\\' && c != 0xED) continue;
    if (c == 0xED) { if (i + 1 < n && (unsigned char)s[i + 1] >= 0xA0) return 0; continue; }
    len += (c == '"' || c == '\\' || c == '\n' || c == '\t' || c == '\r') ? 1 : 5;
  }
  return len;
}

/* The slot of atom a, its texts made once a page (a CBOR page keeps only the UTF-8 text and the
   JSON length); NULL on failure. */
static atom_slot *atom_of(page *p, atom_t a) {
  if ((p->atoms_used + 1) * 2 > p->atoms_cap && !atoms_grow(p)) return NULL;
  size_t j = atom_hash(a, p->atoms_cap);
  while (p->atoms[j].a && p->atoms[j].a != a) j = (j + 1) & (p->atoms_cap - 1);
  atom_slot *e = &p->atoms[j];
  if (!e->a) {
    size_t len; char *s;
    term_t t = PL_new_term_ref();
    if (!PL_put_atom(t, a) || !PL_get_nchars(t, &len, &s, CVT_ATOM | REP_UTF8 | BUF_STACK)) return NULL;
    size_t off = p->texts.len, jlen;
    if (p->cbor) {
      if (!(jlen = json_string_len(s, len))) return NULL;
    } else {
      if (!put_json_string(&p->texts, s, len)) { p->texts.len = off; return NULL; }
      jlen = p->texts.len - off;
    }
    size_t raw = p->texts.len;
    if (!buf_put(&p->texts, s, len)) { p->texts.len = off; return NULL; }
    PL_register_atom(a);
    e->a = a; e->off = off; e->len = jlen; e->raw_off = raw; e->raw_len = len; e->ref = -1;
    p->atoms_used++;
  }
  return e;
}

/* The JSON text of atom a. */
static int put_atom(page *p, buf *b, atom_t a) {
  atom_slot *e = atom_of(p, a);
  return e && buf_put(b, p->texts.s + e->off, e->len);
}

#include "kb_answer_cbor.c"   /* the rows as CBOR or marshal data: cbor_row() */

#include "kb_answer_float.c"   /* a float's JSON text: float_text() */

static int put_float(page *p, buf *b, double d) {
  if (isnan(d)) return buf_put(b, "\"nan\"", 5);
  if (isinf(d)) return d > 0 ? buf_put(b, "\"inf\"", 5) : buf_put(b, "\"-inf\"", 6);
  uint64_t bits; memcpy(&bits, &d, 8);
  float_slot *f = &p->floats[(bits * 0x9E3779B97F4A7C15ULL) >> 55];
  if (f->len && f->bits == bits) return buf_put(b, f->text, f->len);
  char text[32];
  int n = float_text(d, text);
  if (n < (int)sizeof f->text) { f->bits = bits; memcpy(f->text, text, (size_t)n); f->len = (unsigned char)n; }
  return buf_put(b, text, (size_t)n);
}

static int put_value(page *p, buf *b, term_t v, int depth);

static int put_items(page *p, buf *b, term_t list, int depth) {
  size_t n;
  if (PL_skip_list(list, 0, &n) != PL_LIST) return 0;      /* partial or cyclic: answer_json.pl */
  term_t head = PL_new_term_ref(), tail = PL_copy_term_ref(list);
  int first = 1;
  if (!buf_putc(b, '[')) return 0;
  while (PL_get_list(tail, head, tail)) {
    if (!first && !buf_putc(b, ',')) return 0;
    if (!put_value(p, b, head, depth + 1)) return 0;
    first = 0;
  }
  return PL_get_nil(tail) && buf_putc(b, ']');
}

static int put_value(page *p, buf *b, term_t v, int depth) {
  if (depth > MAX_DEPTH) return 0;
  switch (PL_term_type(v)) {
    case PL_VARIABLE: return buf_put(b, "null", 4);
    case PL_NIL: return buf_put(b, "[]", 2);
    case PL_ATOM: {
      atom_t a;
      return PL_get_atom(v, &a) && put_atom(p, b, a);
    }
    case PL_INTEGER: {
      int64_t i;
      if (!PL_get_int64(v, &i)) return 0;     /* a big integer: answer_json.pl writes it */
      char text[24];
      int n = snprintf(text, sizeof text, "%lld", (long long)i);
      return buf_put(b, text, (size_t)n);
    }
    case PL_FLOAT: {
      double d;
      return PL_get_float(v, &d) && put_float(p, b, d);
    }
    case PL_STRING: {
      size_t len; char *s;
      if (!PL_get_nchars(v, &len, &s, CVT_STRING | REP_UTF8 | BUF_STACK)) return 0;
      if ((len >= 7 && strncmp(s, "http://", 7) == 0) || (len >= 8 && strncmp(s, "https://", 8) == 0))
        p->mixed = 1;                         /* labels of strings: the caller looks at the values */
      return put_json_string(b, s, len);
    }
    case PL_LIST_PAIR: return put_items(p, b, v, depth);
    case PL_TERM: {
      atom_t name; size_t arity;
      if (PL_is_dict(v) || !PL_get_name_arity(v, &name, &arity)) return 0;
      if (!buf_put(b, "{\"functor\":", 11) || !put_atom(p, b, name) || !buf_put(b, ",\"args\":[", 9)) return 0;
      term_t arg = PL_new_term_ref();
      for (size_t k = 1; k <= arity; k++) {
        if (k > 1 && !buf_putc(b, ',')) return 0;
        if (!PL_get_arg(k, v, arg) || !put_value(p, b, arg, depth + 1)) return 0;
      }
      return buf_put(b, "]}", 2);
    }
    default: return 0;                        /* rationals, blobs, ... */
  }
}

static void page_free(page *p) {
  free(p->out.s); free(p->texts.s);
  for (size_t i = 0; i < p->nkeys; i++) free(p->keys[i]);
  free(p->keys); free(p->key_len); free(p->atoms); free(p->key_atoms); free(p->key_ref);
  p->out.s = p->texts.s = NULL; p->keys = NULL; p->key_len = NULL; p->atoms = NULL; p->key_atoms = NULL; p->key_ref = NULL;
}

static void page_close(page *p) {
  if (p->closed) return;
  for (size_t i = 0; i < p->atoms_cap; i++)
    if (p->atoms[i].a) PL_unregister_atom(p->atoms[i].a);
  for (size_t i = 0; i < p->nkeys; i++) PL_unregister_atom(p->key_atoms[i]);
  page_free(p);
  p->closed = 1;
}

/* Atom GC of a page never closed (its query raised): free the memory; the atoms it
   registered stay registered (no Prolog calls while the collector runs). */
static int release_page(atom_t a) {
  size_t len; PL_blob_t *type;
  page *p = PL_blob_data(a, &len, &type);
  if (p && !p->closed) page_free(p);
  free(p);
  return TRUE;
}

static int write_page_blob(IOSTREAM *s, atom_t a, int flags) {
  (void)a; (void)flags;
  Sfprintf(s, "<kb_answer_page>");
  return TRUE;
}

static PL_blob_t page_blob = {
  .magic = PL_BLOB_MAGIC, .flags = PL_BLOB_NOCOPY | PL_BLOB_UNIQUE, .name = "kb_answer_page",
  .release = release_page, .write = write_page_blob
};

static int get_page(term_t t, page **pp) {
  void *data; size_t len; PL_blob_t *type;
  if (!PL_get_blob(t, &data, &len, &type) || type != &page_blob)
    return PL_type_error("kb_answer_page", t);
  page *p = data;
  if (p->magic != PAGE_MAGIC || p->closed) return PL_existence_error("kb_answer_page", t);
  *pp = p;
  return TRUE;
}

/* kb_answer_open(+Names, +MaxBytes, +Format, -Page): a page of rows with the keys Names (atoms),
   Format `json`, `cbor` or `marshal` (Python's marshal data of the solutions). */
static foreign_t pl_open(term_t names, term_t max_bytes, term_t format, term_t out) {
  int64_t mb;
  size_t n = 0;
  char *fmt;
  if (!PL_get_int64_ex(max_bytes, &mb) || !PL_get_atom_chars(format, &fmt)) return FALSE;
  if (strcmp(fmt, "json") && strcmp(fmt, "cbor") && strcmp(fmt, "marshal")) return PL_domain_error("kb_answer_format", format);
  if (PL_skip_list(names, 0, &n) != PL_LIST) return PL_type_error("list", names);
  page *p = calloc(1, sizeof(page));
  if (!p) return PL_resource_error("memory");
  p->magic = PAGE_MAGIC; p->max_bytes = mb < 0 ? 0 : (size_t)mb; p->cbor = fmt[0] != 'j'; p->marshal = fmt[0] == 'm';
  p->nrefs = p->marshal;                      /* marshal: reference 0 is the page's list */
  p->keys = calloc(n ? n : 1, sizeof(char *)); p->key_len = calloc(n ? n : 1, sizeof(size_t));
  p->key_atoms = calloc(n ? n : 1, sizeof(atom_t));
  p->key_ref = malloc((n ? n : 1) * sizeof(int64_t));
  for (size_t i = 0; p->key_ref && i < n; i++) p->key_ref[i] = -1;
  term_t head = PL_new_term_ref(), tail = PL_copy_term_ref(names);
  buf k = {0};
  for (size_t i = 0; p->keys && p->key_len && p->key_atoms && p->key_ref && PL_get_list(tail, head, tail); i++) {
    size_t len; char *s; atom_t ka;
    if (!PL_get_atom_ex(head, &ka) || !PL_get_nchars(head, &len, &s, CVT_ATOM | REP_UTF8 | BUF_STACK | CVT_EXCEPTION)) {
      for (size_t j = 0; j < p->nkeys; j++) PL_unregister_atom(p->key_atoms[j]);
      free(k.s); page_free(p); free(p); return FALSE;
    }
    PL_register_atom(ka);
    p->key_atoms[i] = ka;
    k.len = 0;
    if (!buf_putc(&k, i ? ',' : '{') || !put_json_string(&k, s, len) || !buf_putc(&k, ':')) break;
    p->keys[i] = malloc(k.len); p->key_len[i] = k.len;
    if (p->keys[i]) memcpy(p->keys[i], k.s, k.len);
    p->nkeys = i + 1;
  }
  free(k.s);
  if (p->nkeys != n) {
    for (size_t j = 0; j < p->nkeys; j++) PL_unregister_atom(p->key_atoms[j]);
    page_free(p); free(p); return PL_resource_error("memory");
  }
  return PL_unify_blob(out, p, sizeof(page), &page_blob);
}

/* kb_answer_row(+Page, +Bindings): append one answer (Name=Value, in the keys' order); fails, appending
   nothing, when answer_json.pl must write it. */
static foreign_t pl_row(term_t pt, term_t bindings) {
  page *p;
  if (!get_page(pt, &p)) return FALSE;
  if (p->cbor) return cbor_row(p, bindings);
  size_t mark = p->out.len, i = 0;
  term_t head = PL_new_term_ref(), tail = PL_copy_term_ref(bindings), val = PL_new_term_ref();
  if (p->rows && !buf_putc(&p->out, ',')) goto fail;
  if (p->nkeys == 0 && !buf_putc(&p->out, '{')) goto fail;
  for (; PL_get_list(tail, head, tail); i++) {
    if (i >= p->nkeys || !PL_get_arg(2, head, val)) goto fail;
    if (!buf_put(&p->out, p->keys[i], p->key_len[i])) goto fail;
    size_t start = p->out.len;
    if (!put_value(p, &p->out, val, 0) || p->out.len - start > p->max_bytes) goto fail;
  }
  if (i != p->nkeys || !PL_get_nil(tail) || !buf_putc(&p->out, '}')) goto fail;
  p->rows++;
  return TRUE;
fail:
  p->out.len = mark;
  return FALSE;
}

/* kb_answer_put(+Page, +Bindings, +N, +Budget, -Result): as the page loop asks: Result is `full` (N rows, or
   at least one and more than Budget bytes: nothing appended), `added`, or `prolog` (answer_json.pl must write it). */
static atom_t a_full, a_added, a_prolog;

static foreign_t pl_put(term_t pt, term_t bindings, term_t n, term_t budget, term_t result) {
  page *p; int64_t max_rows, max_bytes;
  if (!get_page(pt, &p) || !PL_get_int64_ex(n, &max_rows) || !PL_get_int64_ex(budget, &max_bytes)) return FALSE;
  if ((int64_t)p->rows >= max_rows || (p->rows > 0 && (int64_t)p->out.len > max_bytes))
    return PL_unify_atom(result, a_full);
  return PL_unify_atom(result, pl_row(pt, bindings) ? a_added : a_prolog);
}

/* kb_answer_raw(+Page, +Text): append one answer written in Prolog (a JSON object). */
static foreign_t pl_raw(term_t pt, term_t text) {
  page *p; size_t len; char *s;
  if (!get_page(pt, &p)) return FALSE;
  if (!PL_get_nchars(text, &len, &s, CVT_ATOM | CVT_STRING | REP_UTF8 | BUF_STACK | CVT_EXCEPTION)) return FALSE;
  if (p->marshal) {
    if (!m_raw_row(&p->out, s, len)) return PL_resource_error("memory");
  } else if (p->cbor) {                       /* tag 262: embedded JSON, in a byte string */
    int ok;
    if (!cbor_head(&p->out, 6, 262)) return PL_resource_error("memory");
    cbor_string(p, &p->out, 2, s, len, &ok);
    if (!ok) return PL_resource_error("memory");
  } else if ((p->rows && !buf_putc(&p->out, ',')) || !buf_put(&p->out, s, len)) return PL_resource_error("memory");
  p->rows++;
  p->mixed = 1;
  return TRUE;
}

/* kb_answer_size(+Page, -Rows, -Bytes) */
static foreign_t pl_size(term_t pt, term_t rows, term_t bytes) {
  page *p;
  if (!get_page(pt, &p)) return FALSE;
  return PL_unify_int64(rows, (int64_t)p->rows) && PL_unify_int64(bytes, (int64_t)p->out.len);
}

/* The page's bytes into h, and the page closed:
   {"more":B,"cut":K,"n":Rows,"iris":[...] or null} then a newline, then the rows as a JSON array (or CBOR,
   or marshal data); iris is null when a row came from answer_json.pl, and on a marshal page (not listed). */
static int page_bytes(page *p, int more, int64_t cut, buf *h) {
  char head[96];
  int n = snprintf(head, sizeof head, "{\"more\":%s,\"cut\":%lld,\"n\":%zu,\"iris\":", more ? "true" : "false",
                   (long long)cut, p->rows);
  int ok = buf_grow(h, p->out.len + 256) && buf_put(h, head, (size_t)n);
  if (p->mixed || p->marshal) ok = ok && buf_put(h, "null", 4);   /* marshal: Python, which wants no labels */
  else {
    int first = 1;
    ok = ok && buf_putc(h, '[');
    for (size_t i = 0; ok && i < p->atoms_cap; i++) {
      atom_slot *a = &p->atoms[i];
      const char *s = a->a ? p->texts.s + a->raw_off : NULL;
      if (s && ((a->raw_len >= 7 && strncmp(s, "http://", 7) == 0) || (a->raw_len >= 8 && strncmp(s, "https://", 8) == 0))) {
        ok = (first || buf_putc(h, ',')) &&
             (p->cbor ? put_json_string(h, s, a->raw_len) : buf_put(h, p->texts.s + a->off, a->len));
        first = 0;
      }
    }
    ok = ok && buf_putc(h, ']');
  }
  if (p->marshal)                             /* marshal's list, flagged (reference 0) */
    ok = ok && buf_put(h, "}\n", 2) && buf_putc(h, (char)('[' | M_FLAG)) && p->rows <= 0x7fffffff &&
         m_int32(h, (int32_t)p->rows) && buf_put(h, p->out.s ? p->out.s : "", p->out.len);
  else if (p->cbor)                           /* tag 256 (a stringref namespace) around the rows' array */
    ok = ok && buf_put(h, "}\n", 2) && cbor_head(h, 6, 256) && cbor_head(h, 4, p->rows) &&
         buf_put(h, p->out.s ? p->out.s : "", p->out.len);
  else
    ok = ok && buf_put(h, "}\n[", 3) && buf_put(h, p->out.s ? p->out.s : "", p->out.len) && buf_putc(h, ']');
  page_close(p);
  return ok;
}

/* kb_answer_text(+Page, +More, +Cut, -Text): the page's bytes (page_bytes()) as a string, the page closed. */
static foreign_t pl_text(term_t pt, term_t more, term_t cut, term_t text) {
  page *p; int m; int64_t k;
  if (!get_page(pt, &p) || !PL_get_bool_ex(more, &m) || !PL_get_int64_ex(cut, &k)) return FALSE;
  buf h = {0};
  int cbor = p->cbor;
  if (!page_bytes(p, m, k, &h)) { free(h.s); return PL_resource_error("memory"); }
  /* CBOR is binary: one character a byte (ISO Latin-1) */
  int rc = PL_unify_chars(text, PL_STRING | (cbor ? REP_ISO_LATIN_1 : REP_UTF8), h.len, h.s);
  free(h.s);
  return rc;
}

#include "kb_answer_keep.c"   /* finished pages kept for the host program: kb_answer_keep/4, kb_answer_take() */

/* kb_answer_close(+Page): free a page whose text is not wanted (a no-op once closed). */
static foreign_t pl_close(term_t pt) {
  void *data; size_t len; PL_blob_t *type;
  if (PL_get_blob(pt, &data, &len, &type) && type == &page_blob) page_close((page *)data);
  return TRUE;
}

install_t install_kb_answer(void) {
  a_functor = PL_new_atom("functor");
  a_full = PL_new_atom("full"); a_added = PL_new_atom("added"); a_prolog = PL_new_atom("prolog");
  PL_register_foreign_in_module("answer_json", "kb_answer_put", 5, pl_put, 0);
  a_args = PL_new_atom("args");
  PL_register_foreign_in_module("answer_json", "kb_answer_open", 4, pl_open, 0);
  PL_register_foreign_in_module("answer_json", "kb_answer_row", 2, pl_row, 0);
  PL_register_foreign_in_module("answer_json", "kb_answer_raw", 2, pl_raw, 0);
  PL_register_foreign_in_module("answer_json", "kb_answer_size", 3, pl_size, 0);
  PL_register_foreign_in_module("answer_json", "kb_answer_text", 4, pl_text, 0);
  PL_register_foreign_in_module("answer_json", "kb_answer_keep", 4, pl_keep, 0);
  PL_register_foreign_in_module("answer_json", "kb_answer_taken", 2, pl_taken, 0);
  PL_register_foreign_in_module("answer_json", "kb_answer_close", 1, pl_close, 0);
}
