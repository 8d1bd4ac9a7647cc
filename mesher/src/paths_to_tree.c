/* VMTK-style centerlines (one polyline per inlet -> outlet path, the paths
 * sharing their common part) -> a tree split where the paths part (what VMTK
 * calls branch extraction).  Pure C: the .vtp reading is in modules/.
 *
 * Path 0 is taken as it is.  Each later path joins the tree at the tree
 * point nearest to its first point (any point, found through a spatial hash;
 * a path that only touches the tree with its last point is read backwards,
 * so files of branch pieces or single edges in any order work too) and is
 * walked from there:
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
    /* spatial hash of the points: cells of size h, chained */
    double h;
    int32_t *head, *chain;
    size_t nhead;
} pts;

static size_t cell_hash(const pts *t, long x, long y, long z)
{
    uint64_t k = (uint64_t)x * 73856093u ^ (uint64_t)y * 19349663u ^ (uint64_t)z * 83492791u;
    return (size_t)(k % t->nhead);
}

static long cell_of(const pts *t, double v) { return (long)floor(v / t->h); }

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
    size_t hc = cell_hash(t, cell_of(t, x[0]), cell_of(t, x[1]), cell_of(t, x[2]));
    t->chain[i] = t->head[hc];
    t->head[hc] = (int32_t)i;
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

/* Nearest point of the whole tree within tol x its radius (exact matches
 * first), or -1: the 27 hash cells around x (h >= tol x max radius). */
static long match_any(const pts *t, const double *x, double tol)
{
    long cx = cell_of(t, x[0]), cy = cell_of(t, x[1]), cz = cell_of(t, x[2]);
    long best = -1;
    double bd = INFINITY;
    for (long dz = -1; dz <= 1; dz++)
        for (long dy = -1; dy <= 1; dy++)
            for (long dx = -1; dx <= 1; dx++)
                for (int32_t v = t->head[cell_hash(t, cx + dx, cy + dy, cz + dz)]; v >= 0; v = t->chain[v]) {
                    double d = d2(&t->xyz[3 * v], x), lim = tol * t->r[v];
                    if (d <= lim * lim && d < bd) {
                        bd = d;
                        best = v;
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
            if (!isfinite(xyz[3 * i + (size_t)c]) || fabs(xyz[3 * i + (size_t)c]) > TT_COORD_MAX_MM)
                return tt_error(ctx, TT_ERR_INVALID, "%s: point %zu has a coordinate %g that is not finite or beyond %g",
                                name, i, xyz[3 * i + (size_t)c], TT_COORD_MAX_MM);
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
    double rmax = 0;
    for (size_t i = 0; i < total; i++)
        if (radius[i] > rmax) rmax = radius[i];
    t.h = tol * rmax > 0 ? tol * rmax : 1;
    t.nhead = total * 2 + 1;
    t.head = tt_alloc(ctx, t.nhead * sizeof(int32_t));
    t.chain = tt_calloc(ctx, total, sizeof(int32_t));
    if (t.head)
        memset(t.head, 0xff, t.nhead * sizeof(int32_t)); /* -1 */
    tt_status st = TT_OK;
    char *rev = tt_calloc(ctx, npaths, 1);
    if (!t.xyz || !t.r || !t.parent || !t.first_child || !t.next_sib || !t.head || !t.chain || !rev) {
        st = tt_error(ctx, TT_ERR_NOMEM, "%s: out of memory for %zu points", name, total);
        goto done;
    }
    size_t zero_r = 0, left = npaths, k = 0;
    int progress = 0, force = 0;
    /* paths in file order, but one that does not touch the tree yet waits
     * until others have connected it (edge lists in any order); when none
     * connects, the first waiting one starts a new tree */
    for (;;) {
        if (k == npaths) {
            if (!left)
                break;
            force = !progress;
            progress = 0;
            k = 0;
        }
        if (rev[k] & 2) {
            k++;
            continue;
        }
        size_t b = off[k], e = off[k + 1];
        /* where the path joins the tree: its first point anywhere in it; a
         * path given outlet -> inlet (only its last point on the tree) is
         * read backwards; neither: a new tree */
        long cur = t.n ? match_any(&t, &xyz[3 * b], tol) : -1;
        int backwards = 0;
        if (cur < 0 && t.n && match_any(&t, &xyz[3 * (e - 1)], tol) >= 0) {
            backwards = 1;
            cur = match_any(&t, &xyz[3 * (e - 1)], tol);
        }
        if (cur < 0 && t.n && !force) {
            k++;
            continue; /* wait */
        }
        force = 0;
        progress = 1;
        left--;
        rev[k] = (char)(2 | backwards);
        int following = cur >= 0;
        for (size_t q = 0; q < e - b; q++) {
            size_t i = backwards ? e - 1 - q : b + q;
            double r = radius[i];
            if (!(r > 0)) {
                /* VMTK writes 0 at some caps: borrow the nearest positive radius on the path */
                size_t j = i;
                while (j + 1 < e && !(radius[j] > 0)) j++;
                if (!(radius[j] > 0))
                    for (j = i; j > b && !(radius[j] > 0);) j--;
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
        }
        k++;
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
    tt_free(ctx, t.head);
    tt_free(ctx, t.chain);
    tt_free(ctx, rev);
    return st;
}
