/*  kb_answer_keep.c -- finished pages kept in C for the host program (included by kb_answer.c).

    kb_answer_keep/4 closes a page into a buffer kept under a number; the host program (Python's
    ctypes: queries/_pages.py) takes the bytes with kb_answer_take() and frees them with
    kb_answer_free(). A page so handed over never becomes a Prolog string (a copy onto the
    Prolog stack, and one more out of it by the reply).
*/

typedef struct kept { int64_t id; buf b; struct kept *next; } kept;
static kept *kept_pages;                      /* the newest first */
static size_t kept_bytes;
static pthread_mutex_t kept_lock = PTHREAD_MUTEX_INITIALIZER;
#define KEPT_MAX_BYTES ((size_t)256 << 20)

/* kb_answer_keep(+Page, +More, +Cut, +Id): the page's bytes (page_bytes()) kept under Id, the page closed;
   a page kept earlier under Id and not taken is dropped, and so are the oldest pages while more than
   KEPT_MAX_BYTES are kept (pages whose caller went away before taking them). */
static foreign_t pl_keep(term_t pt, term_t more, term_t cut, term_t id) {
  page *p; int m; int64_t k, key;
  if (!get_page(pt, &p) || !PL_get_bool_ex(more, &m) || !PL_get_int64_ex(cut, &k) || !PL_get_int64_ex(id, &key))
    return FALSE;
  kept *e = calloc(1, sizeof(kept));
  if (!e) return PL_resource_error("memory");
  if (!page_bytes(p, m, k, &e->b)) { free(e->b.s); free(e); return PL_resource_error("memory"); }
  e->id = key;
  pthread_mutex_lock(&kept_lock);
  for (kept **q = &kept_pages; *q; q = &(*q)->next)
    if ((*q)->id == key) { kept *old = *q; *q = old->next; kept_bytes -= old->b.len; free(old->b.s); free(old); break; }
  e->next = kept_pages; kept_pages = e; kept_bytes += e->b.len;
  while (kept_bytes > KEPT_MAX_BYTES && kept_pages->next) {   /* drop the oldest, never this one */
    kept **q = &kept_pages->next;
    while ((*q)->next) q = &(*q)->next;
    kept_bytes -= (*q)->b.len; free((*q)->b.s); free(*q); *q = NULL;
  }
  pthread_mutex_unlock(&kept_lock);
  return TRUE;
}

/* The page kept under id: 1 and its bytes (free them with kb_answer_free()), or 0 if none is kept.
   Called from the host program (Python's ctypes), not from Prolog. */
int kb_answer_take(int64_t id, char **bytes, size_t *len) {
  kept *e = NULL;
  pthread_mutex_lock(&kept_lock);
  for (kept **q = &kept_pages; *q; q = &(*q)->next)
    if ((*q)->id == id) { e = *q; *q = e->next; kept_bytes -= e->b.len; break; }
  pthread_mutex_unlock(&kept_lock);
  if (!e) return 0;
  *bytes = e->b.s; *len = e->b.len;
  free(e);
  return 1;
}

void kb_answer_free(char *bytes) { free(bytes); }

/* kb_answer_taken(+Id, -Text): the page kept under Id, taken, as a string (as kb_answer_text/4 makes it);
   fails if none is kept. */
static foreign_t pl_taken(term_t id, term_t text) {
  int64_t key; char *s; size_t len;
  if (!PL_get_int64_ex(id, &key) || !kb_answer_take(key, &s, &len)) return FALSE;
  char *nl = len > 0 ? memchr(s, '\n', len) : NULL;
  int cbor = nl && nl + 1 < s + len && nl[1] != '[';
  int rc = PL_unify_chars(text, PL_STRING | (cbor ? REP_ISO_LATIN_1 : REP_UTF8), len, s);
  free(s);
  return rc;
}
