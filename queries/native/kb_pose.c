/*  kb_pose.c -- pose lookups for actor_pose/4 in C.

    The pose columns of each (episode tag, track) are registered from Python
    (pointers into the memory-mapped or in-memory numpy arrays, which Python
    keeps alive) into an open-addressing hash table keyed by the two atom
    handles. user:kb_pose_at/4 and user:kb_pose_range/5 then answer without
    leaving C: a binary search and one PL_unify_term().

    Each track also keeps every SPARSE-th sample time in RAM (malloc'd at
    registration). A lookup searches that copy first and then only one block
    of SPARSE times in the mapped column: one or two pages of the file
    instead of the ~log2(n) pages a plain binary search touches, which is
    what made lookups slow (page faults) once the columns of a large memory
    no longer fit the process's mapped pages.

    Times are float64 seconds, ascending per track; poses float32 x,y,z,qx,qy,qz,qw.
*/
#include <SWI-Prolog.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define SPARSE 64

typedef struct {
  atom_t tag, track;            /* 0 = empty slot */
  const double *t;
  const float *p;               /* 7 floats per sample */
  size_t n;
  double *sparse;               /* t[0], t[SPARSE], t[2*SPARSE], ...: m values, owned */
  size_t m;
} entry;

static entry *table = NULL;
static size_t capacity = 0, used = 0;

static size_t slot_of(atom_t a, atom_t b, size_t cap) {
  uint64_t h = (uint64_t)a * 0x9E3779B97F4A7C15ULL ^ ((uint64_t)b + 0x7F4A7C159E3779B9ULL + ((uint64_t)a << 6));
  h ^= h >> 31;
  return (size_t)(h & (cap - 1));
}

static void insert(entry e) {
  size_t i = slot_of(e.tag, e.track, capacity);
  while (table[i].tag && !(table[i].tag == e.tag && table[i].track == e.track))
    i = (i + 1) & (capacity - 1);
  if (!table[i].tag) used++;
  else { PL_unregister_atom(table[i].tag); PL_unregister_atom(table[i].track); free(table[i].sparse); }
  table[i] = e;
}

static int grow(void) {
  size_t old_cap = capacity;
  entry *old = table;
  capacity = capacity ? capacity * 2 : 1024;
  table = calloc(capacity, sizeof(entry));
  if (!table) { table = old; capacity = old_cap; return 0; }
  used = 0;
  for (size_t i = 0; i < old_cap; i++)
    if (old[i].tag) insert(old[i]);
  free(old);
  return 1;
}

/* Called from Python (ctypes) on the Prolog thread. Returns 1 on success. */
int kb_pose_register(const char *tag, const char *track, const double *t, const float *p, size_t n) {
  if ((used + 1) * 2 > capacity && !grow()) return 0;
  size_t m = (n + SPARSE - 1) / SPARSE;
  double *sparse = malloc((m ? m : 1) * sizeof(double));
  if (!sparse) return 0;
  for (size_t j = 0; j < m; j++) sparse[j] = t[j * SPARSE];
  entry e = { PL_new_atom(tag), PL_new_atom(track), t, p, n, sparse, m };
  insert(e);
  return 1;
}

/* Forget every registration (before Python drops the arrays). */
void kb_pose_clear(void) {
  for (size_t i = 0; i < capacity; i++)
    if (table[i].tag) { PL_unregister_atom(table[i].tag); PL_unregister_atom(table[i].track); free(table[i].sparse); }
  free(table);
  table = NULL; capacity = used = 0;
}

size_t kb_pose_count(void) { return used; }

static const entry *lookup(term_t tag_t, term_t track_t) {
  atom_t a, b;
  if (!capacity || !PL_get_atom(tag_t, &a) || !PL_get_atom(track_t, &b)) return NULL;
  size_t i = slot_of(a, b, capacity);
  while (table[i].tag) {
    if (table[i].tag == a && table[i].track == b) return &table[i];
    i = (i + 1) & (capacity - 1);
  }
  return NULL;
}

/* index of the first sample with time > x (upper bound) */
static size_t upper(const double *t, size_t n, double x) {
  size_t lo = 0, hi = n;
  while (lo < hi) { size_t mid = lo + (hi - lo) / 2; if (t[mid] <= x) lo = mid + 1; else hi = mid; }
  return lo;
}

static size_t lower(const double *t, size_t n, double x) {
  size_t lo = 0, hi = n;
  while (lo < hi) { size_t mid = lo + (hi - lo) / 2; if (t[mid] < x) lo = mid + 1; else hi = mid; }
  return lo;
}

/* upper() / lower() over a track: the sparse copy in RAM picks the block, the column is searched
   only inside it. sparse[j-1] (= t[(j-1)*SPARSE]) is on the wrong side of x, sparse[j] (if any) on
   the right side, so the answer lies in ((j-1)*SPARSE, j*SPARSE]. */
static size_t track_upper(const entry *e, double x) {
  size_t j = upper(e->sparse, e->m, x);
  if (j == 0) return 0;
  size_t lo = (j - 1) * SPARSE + 1, hi = j * SPARSE < e->n ? j * SPARSE : e->n;
  return lo + upper(e->t + lo, hi - lo, x);
}

static size_t track_lower(const entry *e, double x) {
  size_t j = lower(e->sparse, e->m, x);
  if (j == 0) return 0;
  size_t lo = (j - 1) * SPARSE + 1, hi = j * SPARSE < e->n ? j * SPARSE : e->n;
  return lo + lower(e->t + lo, hi - lo, x);
}

static foreign_t pose_at(term_t tag, term_t track, term_t time, term_t pose) {
  double x;
  const entry *e = lookup(tag, track);
  if (!e || !PL_get_float(time, &x)) return FALSE;
  size_t i = track_upper(e, x);
  if (i == 0) return FALSE;
  const float *p = e->p + 7 * (i - 1);
  return PL_unify_term(pose, PL_LIST, 7,
                       PL_FLOAT, (double)p[0], PL_FLOAT, (double)p[1], PL_FLOAT, (double)p[2],
                       PL_FLOAT, (double)p[3], PL_FLOAT, (double)p[4], PL_FLOAT, (double)p[5],
                       PL_FLOAT, (double)p[6]);
}

static foreign_t pose_range(term_t tag, term_t track, term_t t0, term_t t1, term_t flat) {
  double a, b;
  const entry *e = lookup(tag, track);
  if (!e) return PL_unify_nil(flat);
  if (!PL_get_float(t0, &a) || !PL_get_float(t1, &b)) return FALSE;
  size_t lo = track_lower(e, a), hi = track_upper(e, b);
  term_t tail = PL_copy_term_ref(flat), head = PL_new_term_ref();
  for (size_t i = lo; i < hi; i++) {
    if (!PL_unify_list(tail, head, tail) || !PL_unify_float(head, e->t[i])) return FALSE;
    for (int k = 0; k < 7; k++)
      if (!PL_unify_list(tail, head, tail) || !PL_unify_float(head, (double)e->p[7 * i + k])) return FALSE;
  }
  return PL_unify_nil(tail);
}

/* Called from Python (ctypes) on the Prolog thread. */
int kb_pose_install(void) {
  return PL_register_foreign_in_module("user", "kb_pose_at", 4, pose_at, 0) &&
         PL_register_foreign_in_module("user", "kb_pose_range", 5, pose_range, 0);
}
