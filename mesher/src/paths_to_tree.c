/* VMTK-style centerlines (one polyline per inlet -> outlet path, the paths
 * sharing their common part) -> a tree split where the paths part (what VMTK
 * calls branch extraction).  Pure C: the .vtp reading is in modules/.
 *
 * Path 0 is taken as it is.  Each later path is walked from its first point:
 * while a point lies within tolerance x radius of a point of the tree built
 * so far — searched at the last matched point and a few steps down the tree
 * from it, so that matching is linear in the number of points — it follows
 * the tree; at its first point farther away it leaves, and its remaining
 * points become a new branch hung at the last matched point.  A path whose
 * first point matches nothing starts a new tree (another inlet).  Paths never
 * re-join (as in VMTK), so a path that comes back is a new branch. */
#include "tubetree/mesher.h"

#include <math.h>
#include <string.h>

#define SEARCH_DEPTH 6
#define SEARCH_MAX 256

typedef struct {
    double *xyz, *r;
    int64_t *parent;
    int32_t *first_child, *next_sib;
    size_t n;
} pts;

static double d2(const double *a, const double *b)
{
    return (a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]);
}

static size_t add_point(pts *t, const double *x, double r, int64_t parent)
{
    size_t i = t->n++;
    memcpy(&t->xyz[3 * i], x, 3 * sizeof(double));
    t->r[i] = r;
    t->parent[i] = parent;
    t->first_child[i] = t->next_sib[i] = -1;
    if (parent >= 0) {
        t->next_sib[i] = t->first_child[parent];
        t->first_child[parent] = (int32_t)i;
    }
    return i;
}

/* Nearest tree point to x among `from` and its descendants up to
 * SEARCH_DEPTH levels (breadth-first, bounded): returns it or -1 if none is
 * within tol x its radius. */
static long match(const pts *t, long from, const double *x, double tol)
{
    long q[SEARCH_MAX];
    int depth[SEARCH_MAX];
    int head = 0, tail = 0;
    q[tail] = from;
    depth[tail++] = 0;
    long best = -1;
    double bd = INFINITY;
    while (head < tail) {
        long v = q[head];
        int dv = depth[head++];
        double d = d2(&t->xyz[3 * v], x);
        double lim = tol * t->r[v];
        if (d <= lim * lim && d < bd) {
            bd = d;
            best = v;
        }
        if (dv >= SEARCH_DEPTH)
            continue;
        for (int32_t c = t->first_child[v]; c >= 0 && tail < SEARCH_MAX; c = t->next_sib[c]) {
            q[tail] = c;
            depth[tail++] = dv + 1;
        }
    }
    return best;
}

tt_status tt_tree_from_paths(tt_context *ctx, const char *name, size_t npaths, const size_t *off,
                             const double *xyz, const double *radius, double tol, tt_tree **out)
{
    *out = NULL;
    if (!name)
        name = "centerlines";
    if (tol <= 0)
        tol = 0.5;
    if (npaths == 0)
        return tt_error(ctx, TT_ERR_NOT_FOUND, "%s: no centerline paths", name);
    size_t total = off[npaths];
    for (size_t k = 0; k < npaths; k++) {
        if (off[k + 1] < off[k] || off[k + 1] > total)
            return tt_error(ctx, TT_ERR_INVALID, "%s: path %zu has inconsistent offsets", name, k);
        if (off[k + 1] - off[k] < 2)
            return tt_error(ctx, TT_ERR_INVALID, "%s: path %zu has %zu point(s), needs 2", name, k,
                            off[k + 1] - off[k]);
    }
    for (size_t i = 0; i < total; i++) {
        for (int c = 0; c < 3; c++)
            if (!isfinite(xyz[3 * i + c]) || fabs(xyz[3 * i + c]) > TT_COORD_MAX_MM)
                return tt_error(ctx, TT_ERR_INVALID, "%s: point %zu has a coordinate %g that is not finite or beyond %g",
                                name, i, xyz[3 * i + c], TT_COORD_MAX_MM);
        if (!isfinite(radius[i]) || radius[i] < 0 || radius[i] > TT_COORD_MAX_MM)
            return tt_error(ctx, TT_ERR_INVALID, "%s: point %zu has radius %g", name, i, radius[i]);
    }
    if (total > tt_context_limit(ctx, TT_LIMIT_TREE_NODES))
        return tt_error(ctx, TT_ERR_LIMIT, "%s: %zu points exceed the limit of %llu", name, total,
                        (unsigned long long)tt_context_limit(ctx, TT_LIMIT_TREE_NODES));
    pts t;
    memset(&t, 0, sizeof t);
    t.xyz = tt_calloc(ctx, 3 * total, sizeof(double));
    t.r = tt_calloc(ctx, total, sizeof(double));
    t.parent = tt_calloc(ctx, total, sizeof(int64_t));
    t.first_child = tt_calloc(ctx, total, sizeof(int32_t));
    t.next_sib = tt_calloc(ctx, total, sizeof(int32_t));
    long *roots = tt_calloc(ctx, npaths, sizeof(long));
    tt_status st = TT_OK;
    if (!t.xyz || !t.r || !t.parent || !t.first_child || !t.next_sib || !roots) {
        st = tt_error(ctx, TT_ERR_NOMEM, "%s: out of memory for %zu points", name, total);
        goto done;
    }
    size_t nroots = 0, zero_r = 0;
    for (size_t k = 0; k < npaths; k++) {
        long cur = -1;
        size_t i = off[k];
        /* the inlet: one of the roots so far */
        for (size_t q = 0; q < nroots && cur < 0; q++)
            cur = match(&t, roots[q], &xyz[3 * i], tol);
        int following = cur >= 0;
        for (; i < off[k + 1]; i++) {
            double r = radius[i];
            if (!(r > 0)) {
                /* VMTK writes 0 at some caps: borrow the nearest positive radius on the path */
                size_t j = i;
                while (j + 1 < off[k + 1] && !(radius[j] > 0)) j++;
                if (!(radius[j] > 0))
                    for (j = i; j > off[k] && !(radius[j] > 0);) j--;
                if (!(radius[j] > 0)) {
                    st = tt_error(ctx, TT_ERR_INVALID, "%s: path %zu has no positive radius", name, k);
                    goto done;
                }
                r = radius[j];
                zero_r++;
            }
            if (following) {
                long m = match(&t, cur, &xyz[3 * i], tol);
                if (m >= 0) {
                    cur = m;
                    continue;
                }
                following = 0; /* the path leaves the tree here */
            }
            cur = (long)add_point(&t, &xyz[3 * i], r, cur);
            if (t.parent[cur] < 0)
                roots[nroots++] = cur;
        }
    }
    if (zero_r)
        tt_warn(ctx, "%s: %zu point(s) with radius 0 took their neighbour's radius", name, zero_r);
    st = tt_tree_from_points(ctx, t.n, t.xyz, t.r, t.parent, NULL, out);
done:
    tt_free(ctx, t.xyz);
    tt_free(ctx, t.r);
    tt_free(ctx, t.parent);
    tt_free(ctx, t.first_child);
    tt_free(ctx, t.next_sib);
    tt_free(ctx, roots);
    return st;
}
