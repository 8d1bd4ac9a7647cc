/* Self-intersections of a mesh that is made again and again with small
 * changes (preparation's verification rounds): only the face pairs that
 * involve a face not seen in the previous mesh are tested.
 *
 * Exactness.  The result of testing a pair of faces depends only on their
 * points' coordinates (the predicates, the boxes of the broad phase, the
 * shorter-diagonal split) and on which vertex indices the two faces share
 * (shared vertices are contacts).  A vertex of the new mesh is "mapped" when
 * its coordinates (their bits) occur exactly once in the new mesh and exactly
 * once in the previous one; the map is then one-to-one, so two mapped faces
 * share an index now exactly when their images shared one before.  A face is
 * "known" when all its vertices are mapped and the previous mesh had exactly
 * one face with the images in the same order, claimed by no other new face.
 * Two known faces meet now exactly when their images met before; every pair
 * with a face not known is tested (tt_selfint_pairs_known_).  So the pairs
 * are the whole-mesh test's, in its order, whatever the previous mesh was. */
#include "selfint_cache.h"

#include <stdlib.h>
#include <string.h>

struct tt_selfint_cache {
    size_t np, nf;
    unsigned face_size;
    int own_split;
    double *points;   /* [3 np] */
    uint32_t *faces;  /* [face_size nf] */
    uint64_t *found;  /* every pair of that mesh, sorted */
    size_t nfound;
    size_t faces_known, faces_tested; /* of the last call, for benchmarks */
};

static uint64_t mix(uint64_t h, uint64_t x)
{
    h ^= x + UINT64_C(0x9E3779B97F4A7C15) + (h << 6) + (h >> 2);
    return h * UINT64_C(0xBF58476D1CE4E5B9);
}

static uint64_t point_key(const double *p)
{
    uint64_t h = 0, b;
    for (int k = 0; k < 3; k++) {
        memcpy(&b, &p[k], sizeof b);
        h = mix(h, b);
    }
    return h;
}

/* An open-addressing table of indices (UINT32_MAX = empty) with a size
 * that is a power of two at least twice the entries. */
typedef struct {
    uint32_t *slot;
    size_t mask;
} table;

static tt_status table_init(tt_context *ctx, table *t, size_t n)
{
    size_t cap = 16;
    while (cap < 2 * n + 2)
        cap *= 2;
    t->slot = tt_alloc(ctx, cap * sizeof *t->slot);
    if (!t->slot)
        return tt_error(ctx, TT_ERR_NOMEM, "self-intersections: out of memory for %zu entries", n);
    memset(t->slot, 0xff, cap * sizeof *t->slot);
    t->mask = cap - 1;
    return TT_OK;
}

static int same_point(const double *a, const double *b) { return !memcmp(a, b, 3 * sizeof *a); }

/* Points of p[0..n): dup[i] = 1 when another point has the same bits; the
 * table finds the first of each. */
static tt_status point_table(tt_context *ctx, const double *p, size_t n, table *t, uint8_t *dup)
{
    tt_status st = table_init(ctx, t, n);
    if (st)
        return st;
    for (size_t i = 0; i < n; i++) {
        size_t s = (size_t)point_key(p + 3 * i) & t->mask;
        while (t->slot[s] != UINT32_MAX && !same_point(p + 3 * (size_t)t->slot[s], p + 3 * i))
            s = (s + 1) & t->mask;
        if (t->slot[s] == UINT32_MAX)
            t->slot[s] = (uint32_t)i;
        else
            dup[i] = dup[t->slot[s]] = 1;
    }
    return TT_OK;
}

static uint32_t point_find(const table *t, const double *pts, const double *p)
{
    size_t s = (size_t)point_key(p) & t->mask;
    while (t->slot[s] != UINT32_MAX && !same_point(pts + 3 * (size_t)t->slot[s], p))
        s = (s + 1) & t->mask;
    return t->slot[s];
}

static uint64_t face_key(const uint32_t *v, unsigned fs)
{
    uint64_t h = fs;
    for (unsigned k = 0; k < fs; k++)
        h = mix(h, v[k]);
    return h;
}

void tt_selfint_cache_destroy(tt_context *ctx, tt_selfint_cache *c)
{
    if (!c)
        return;
    tt_free(ctx, c->points);
    tt_free(ctx, c->faces);
    tt_free(ctx, c->found);
    tt_free(ctx, c);
}

/* known[f] and img[f] (the previous mesh's face) for the faces of m. */
static tt_status match_faces(tt_context *ctx, const tt_selfint_cache *c, const tt_mesh *m,
                             uint8_t *known, uint32_t *img)
{
    const size_t np = m->point_count, nf = m->face_count;
    const unsigned fs = m->face_size;
    uint8_t *dnew = tt_calloc(ctx, np + 1, 1), *dold = tt_calloc(ctx, c->np + 1, 1);
    uint32_t *vmap = tt_alloc(ctx, (np + 1) * sizeof *vmap), *claims = NULL;
    table tn = {NULL, 0}, to = {NULL, 0}, tf = {NULL, 0};
    tt_status st = TT_OK;
    if (!dnew || !dold || !vmap ||
        !(claims = tt_calloc(ctx, c->nf + 1, sizeof *claims))) {
        st = tt_error(ctx, TT_ERR_NOMEM, "self-intersections: out of memory for %zu points", np);
        goto done;
    }
    if ((st = point_table(ctx, m->points, np, &tn, dnew)) ||
        (st = point_table(ctx, c->points, c->np, &to, dold)) || (st = table_init(ctx, &tf, c->nf)))
        goto done;
    for (size_t i = 0; i < np; i++) {
        uint32_t o = dnew[i] ? UINT32_MAX : point_find(&to, c->points, m->points + 3 * i);
        vmap[i] = o != UINT32_MAX && !dold[o] ? o : UINT32_MAX;
    }
    for (size_t F = 0; F < c->nf; F++) { /* the previous faces by their index tuples */
        const uint32_t *v = c->faces + (size_t)fs * F;
        size_t s = (size_t)face_key(v, fs) & tf.mask;
        while (tf.slot[s] != UINT32_MAX &&
               memcmp(c->faces + (size_t)fs * tf.slot[s], v, fs * sizeof *v))
            s = (s + 1) & tf.mask;
        if (tf.slot[s] == UINT32_MAX)
            tf.slot[s] = (uint32_t)F;
        else
            claims[tf.slot[s]] = 2; /* a duplicate tuple: never matched */
    }
    for (size_t f = 0; f < nf; f++) {
        uint32_t w[4];
        const uint32_t *v = m->faces + (size_t)fs * f;
        img[f] = UINT32_MAX;
        int ok = 1;
        for (unsigned k = 0; k < fs && ok; k++)
            ok = (w[k] = vmap[v[k]]) != UINT32_MAX;
        if (!ok)
            continue;
        size_t s = (size_t)face_key(w, fs) & tf.mask;
        while (tf.slot[s] != UINT32_MAX && memcmp(c->faces + (size_t)fs * tf.slot[s], w, fs * sizeof *w))
            s = (s + 1) & tf.mask;
        if (tf.slot[s] != UINT32_MAX) {
            img[f] = tf.slot[s];
            claims[img[f]]++;
        }
    }
    for (size_t f = 0; f < nf; f++)
        known[f] = img[f] != UINT32_MAX && claims[img[f]] == 1;
done:
    tt_free(ctx, dnew);
    tt_free(ctx, dold);
    tt_free(ctx, vmap);
    tt_free(ctx, claims);
    tt_free(ctx, tn.slot);
    tt_free(ctx, to.slot);
    tt_free(ctx, tf.slot);
    return st;
}

static int cmp_u64(const void *a, const void *b)
{
    uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return x < y ? -1 : x > y;
}

/* The previous pairs of two known faces, in the new faces' indices, then the
 * tested ones: all of them sorted into *all. */
static tt_status merge_pairs(tt_context *ctx, const tt_selfint_cache *c, const uint8_t *known,
                             const uint32_t *img, size_t nf, const uint64_t *tested, size_t ntested,
                             uint64_t **all, size_t *nall)
{
    uint32_t *back = tt_alloc(ctx, (c->nf + 1) * sizeof *back);
    uint64_t *out = tt_alloc(ctx, (c->nfound + ntested + 1) * sizeof *out);
    if (!back || !out) {
        tt_free(ctx, back);
        tt_free(ctx, out);
        return tt_error(ctx, TT_ERR_NOMEM, "self-intersections: out of memory for %zu pairs",
                        c->nfound + ntested);
    }
    for (size_t F = 0; F < c->nf; F++)
        back[F] = UINT32_MAX;
    for (size_t f = 0; f < nf; f++)
        if (known[f])
            back[img[f]] = (uint32_t)f;
    size_t n = 0;
    for (size_t i = 0; i < c->nfound; i++) {
        uint32_t a = back[c->found[i] >> 32], b = back[(uint32_t)c->found[i]];
        if (a == UINT32_MAX || b == UINT32_MAX)
            continue;
        out[n++] = a <= b ? (uint64_t)a << 32 | b : (uint64_t)b << 32 | a;
    }
    if (ntested)
        memcpy(out + n, tested, ntested * sizeof *out);
    n += ntested;
    qsort(out, n, sizeof *out, cmp_u64);
    tt_free(ctx, back);
    *all = out;
    *nall = n;
    return TT_OK;
}

/* The cache now describes m and its pairs (found is taken over). */
static tt_status remember(tt_context *ctx, tt_selfint_cache *c, const tt_mesh *m, uint64_t *found,
                          size_t nfound)
{
    double *p = tt_alloc(ctx, (3 * m->point_count + 1) * sizeof *p);
    uint32_t *f = tt_alloc(ctx, ((size_t)m->face_size * m->face_count + 1) * sizeof *f);
    if (!p || !f) {
        tt_free(ctx, p);
        tt_free(ctx, f);
        tt_free(ctx, found);
        return tt_error(ctx, TT_ERR_NOMEM, "self-intersections: out of memory for %zu points",
                        m->point_count);
    }
    if (m->point_count)
        memcpy(p, m->points, 3 * m->point_count * sizeof *p);
    if (m->face_count)
        memcpy(f, m->faces, (size_t)m->face_size * m->face_count * sizeof *f);
    tt_free(ctx, c->points);
    tt_free(ctx, c->faces);
    tt_free(ctx, c->found);
    c->points = p;
    c->faces = f;
    c->found = found;
    c->nfound = nfound;
    c->np = m->point_count;
    c->nf = m->face_count;
    c->face_size = m->face_size;
    return TT_OK;
}

tt_status tt_selfint_cache_pairs(tt_context *ctx, tt_selfint_cache **cache, const tt_mesh *m,
                                 int own_split, size_t *count, uint32_t *pairs, size_t max_pairs)
{
    *count = 0;
    if (!*cache && !(*cache = tt_calloc(ctx, 1, sizeof **cache)))
        return tt_error(ctx, TT_ERR_NOMEM, "self-intersections: out of memory");
    tt_selfint_cache *c = *cache;
    const size_t nf = m->face_count;
    const int usable = c->points && c->face_size == m->face_size && c->own_split == own_split &&
                       (m->face_size == 3 || m->face_size == 4) && nf < UINT32_MAX &&
                       m->point_count < UINT32_MAX;
    uint8_t *known = NULL;
    uint32_t *img = NULL;
    uint64_t *tested = NULL, *all = NULL;
    size_t ntested = 0, nall = 0, tcount = 0;
    tt_status st = TT_OK;
    if (usable) {
        known = tt_calloc(ctx, nf + 1, 1);
        img = tt_alloc(ctx, (nf + 1) * sizeof *img);
        if (!known || !img)
            st = tt_error(ctx, TT_ERR_NOMEM, "self-intersections: out of memory for %zu faces", nf);
        if (!st)
            st = match_faces(ctx, c, m, known, img);
    }
    if (!st)
        st = tt_selfint_pairs_known_(ctx, m, own_split, known, &tcount, &tested, &ntested);
    if (!st && usable) {
        st = merge_pairs(ctx, c, known, img, nf, tested, ntested, &all, &nall);
        tt_free(ctx, tested);
        tested = NULL;
    } else if (!st) {
        all = tested, nall = ntested;
        tested = NULL;
    }
    if (!st) {
        c->faces_known = 0;
        for (size_t f = 0; known && f < nf; f++)
            c->faces_known += known[f];
        c->faces_tested = nf - c->faces_known;
        c->own_split = own_split;
        *count = nall;
        for (size_t i = 0; pairs && i < nall && i < max_pairs; i++) {
            pairs[2 * i] = (uint32_t)(all[i] >> 32);
            pairs[2 * i + 1] = (uint32_t)all[i];
        }
        st = remember(ctx, c, m, all, nall);
        all = NULL;
    }
    if (st) { /* start again from nothing next time */
        tt_free(ctx, c->points);
        c->points = NULL;
    }
    tt_free(ctx, known);
    tt_free(ctx, img);
    tt_free(ctx, tested);
    tt_free(ctx, all);
    return st;
}

size_t tt_selfint_cache_known(const tt_selfint_cache *c) { return c ? c->faces_known : 0; }
