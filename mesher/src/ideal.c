/* The ideal surface of a tree: the boundary of the union of round cones, one
 * per slab (a sphere swept linearly from section i, radius r_i, to section
 * i+1, radius r_i+1).  Signed distance = min over cones of the exact signed
 * distance to one round cone.  That min is exact outside the union; inside it
 * is the depth below the deepest cone, a lower bound of the true distance to
 * the union's boundary (exact where only one cone contains p, i.e. everywhere
 * except near joints and inside overlapping slabs).
 *
 * Index: a bounding-volume hierarchy over the cones' boxes, built and walked
 * with explicit stacks (no recursion).  Branch and bound: a cone's signed
 * distance is >= the distance to its box when p is outside the box and
 * >= -max(r) inside it, so subtrees whose bound exceeds the best so far are
 * skipped.  A second hierarchy over the joint centres (nodes with >= 2
 * children) answers joint_distance. */
#include "ideal_internal.h"
#include "tubetree/mesher.h"

#include <math.h>
#include <string.h>

typedef struct {
    double lo[3], hi[3];
    double alo[3], ahi[3]; /* box of the primitives' axes (cone: segment a-b) */
    double rmax;   /* largest radius below this node */
    uint32_t left; /* inner: child index (right = left + 1); leaf: first item */
    uint32_t count; /* 0 for inner nodes, item count for leaves */
} bnode;

typedef struct {
    bnode *node;
    uint32_t *item; /* permutation of primitive indices */
    size_t nnode;
} bvh;

typedef struct {
    double a[3], b[3], ra, rb;
    int32_t segment;
    uint32_t slab;
} cone;

struct tt_ideal {
    tt_context *ctx;
    cone *cones;
    size_t ncone;
    bvh cb;
    double *joints; /* [4 * njoint]: x y z r */
    size_t njoint;
    bvh jb;
};

#define LEAF_SIZE 4
#define STACK_MAX 128

static double sq(double x) { return x * x; }
static double dot3(const double *a, const double *b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

/* Build over n boxes lo/hi (stride 3) with radii rad and axis boxes alo/ahi
 * (the primitives' centre lines; the same as lo/hi for points).  Median split
 * on the longest axis of the centroids; depth <= log2(n) + 2. */
static tt_status bvh_build(tt_context *ctx, bvh *h, size_t n, const double *lo, const double *hi,
                           const double *alo, const double *ahi, const double *rad)
{
    memset(h, 0, sizeof *h);
    if (n == 0)
        return TT_OK;
    if (n > UINT32_MAX / 2)
        return tt_error(ctx, TT_ERR_LIMIT, "ideal surface: %zu primitives is too many", n);
    h->node = tt_calloc(ctx, 2 * n, sizeof *h->node);
    h->item = tt_calloc(ctx, n, sizeof *h->item);
    double *cen = tt_calloc(ctx, n, sizeof(double));
    if (!h->node || !h->item || !cen) {
        tt_free(ctx, cen);
        return tt_error(ctx, TT_ERR_NOMEM, "ideal surface: out of memory for the index");
    }
    for (size_t i = 0; i < n; i++)
        h->item[i] = (uint32_t)i;
    /* work list of (node, begin, end) */
    typedef struct { uint32_t node, b, e; } job;
    job *stack = tt_calloc(ctx, 2 * n + 2, sizeof *stack);
    if (!stack) {
        tt_free(ctx, cen);
        return tt_error(ctx, TT_ERR_NOMEM, "ideal surface: out of memory for the index");
    }
    size_t sp = 0;
    h->nnode = 1;
    stack[sp++] = (job){0, 0, (uint32_t)n};
    while (sp) {
        job j = stack[--sp];
        bnode *nd = &h->node[j.node];
        double clo[3] = {INFINITY, INFINITY, INFINITY}, chi[3] = {-INFINITY, -INFINITY, -INFINITY};
        for (int k = 0; k < 3; k++) {
            nd->lo[k] = nd->alo[k] = INFINITY;
            nd->hi[k] = nd->ahi[k] = -INFINITY;
        }
        nd->rmax = 0;
        for (uint32_t i = j.b; i < j.e; i++) {
            uint32_t it = h->item[i];
            for (int k = 0; k < 3; k++) {
                double c = 0.5 * (lo[3 * it + (size_t)k] + hi[3 * it + (size_t)k]);
                if (lo[3 * it + (size_t)k] < nd->lo[k]) nd->lo[k] = lo[3 * it + (size_t)k];
                if (hi[3 * it + (size_t)k] > nd->hi[k]) nd->hi[k] = hi[3 * it + (size_t)k];
                if (alo[3 * it + (size_t)k] < nd->alo[k]) nd->alo[k] = alo[3 * it + (size_t)k];
                if (ahi[3 * it + (size_t)k] > nd->ahi[k]) nd->ahi[k] = ahi[3 * it + (size_t)k];
                if (c < clo[k]) clo[k] = c;
                if (c > chi[k]) chi[k] = c;
            }
            if (rad[it] > nd->rmax)
                nd->rmax = rad[it];
        }
        uint32_t cnt = j.e - j.b;
        if (cnt <= LEAF_SIZE) {
            nd->left = j.b;
            nd->count = cnt;
            continue;
        }
        int ax = 0;
        for (int k = 1; k < 3; k++)
            if (chi[k] - clo[k] > chi[ax] - clo[ax])
                ax = k;
        /* nth_element by quickselect on the centroid along ax */
        for (uint32_t i = j.b; i < j.e; i++) {
            uint32_t it = h->item[i];
            cen[it] = lo[3 * it + (size_t)ax] + hi[3 * it + (size_t)ax];
        }
        uint32_t mid = j.b + cnt / 2, l = j.b, r = j.e - 1;
        while (l < r) {
            double piv = cen[h->item[(l + r) / 2]];
            uint32_t i = l, k = r;
            while (i <= k) {
                while (cen[h->item[i]] < piv) i++;
                while (cen[h->item[k]] > piv) k--;
                if (i <= k) {
                    uint32_t t = h->item[i];
                    h->item[i] = h->item[k];
                    h->item[k] = t;
                    i++;
                    if (k == 0) break;
                    k--;
                }
            }
            if (mid <= k) r = k;
            else if (mid >= i) l = i;
            else break;
        }
        uint32_t c0 = (uint32_t)h->nnode;
        h->nnode += 2;
        nd->left = c0;
        nd->count = 0;
        stack[sp++] = (job){c0, j.b, mid};
        stack[sp++] = (job){c0 + 1, mid, j.e};
    }
    tt_free(ctx, stack);
    tt_free(ctx, cen);
    return TT_OK;
}

static void bvh_free(tt_context *ctx, bvh *h)
{
    tt_free(ctx, h->node);
    tt_free(ctx, h->item);
}

static double box_dist2(const double lo[3], const double hi[3], const double p[3])
{
    double s = 0;
    for (int k = 0; k < 3; k++) {
        double d = 0;
        if (p[k] < lo[k]) d = lo[k] - p[k];
        else if (p[k] > hi[k]) d = p[k] - hi[k];
        s += d * d;
    }
    return s;
}

static double box_dist(const bnode *nd, const double p[3])
{
    return sqrt(box_dist2(nd->lo, nd->hi, p));
}

/* A lower bound of the signed distance to every cone below nd: the distance
 * to the box of their spheres when p is outside it, and always (distance to
 * the box of their axes) - rmax, since a round cone lies within rmax of its
 * axis (also inside: its depth at p is at most rmax - distance to the axis).
 * The second bound is what prunes near the surface, where p is inside many
 * sphere boxes. */
static double lower_bound(const bnode *nd, const double p[3])
{
    double d = box_dist(nd, p);
    double a = sqrt(box_dist2(nd->alo, nd->ahi, p)) - nd->rmax;
    return d > 0 ? (d > a ? d : a) : (a > -nd->rmax ? a : -nd->rmax);
}

/* Exact signed distance to the round cone (a, ra)-(b, rb); optionally the
 * closest surface point and the radius of the sphere touching there.
 * Closed form after I. Quilez ("round cone" SDF), with the degenerate case
 * of one sphere containing the other handled as that sphere. */
static double cone_dist(const cone *c, const double p[3], double q[3], double *rad)
{
    double ba[3] = {c->b[0] - c->a[0], c->b[1] - c->a[1], c->b[2] - c->a[2]};
    double pa[3] = {p[0] - c->a[0], p[1] - c->a[1], p[2] - c->a[2]};
    double l2 = dot3(ba, ba), rr = c->ra - c->rb;
    const double *sc = NULL;
    double sr = 0;
    if (l2 <= rr * rr) { /* one sphere inside the other (or a point) */
        if (c->ra >= c->rb) { sc = c->a; sr = c->ra; }
        else { sc = c->b; sr = c->rb; }
    } else {
        double L = sqrt(l2);
        double ax[3] = {ba[0] / L, ba[1] / L, ba[2] / L};
        double y = dot3(pa, ax); /* axial coordinate */
        double rv[3] = {pa[0] - y * ax[0], pa[1] - y * ax[1], pa[2] - y * ax[2]};
        double x = sqrt(dot3(rv, rv)); /* radial coordinate */
        /* In the (axial, radial) half-plane the side is the outer common
         * tangent of the circles (0, ra) and (L, rb): unit normal n = (sn, cs),
         * tangent points A' = ra n and B' = (L, 0) + rb n, direction
         * e = (cs, -sn), |B' - A'| = L cs.  Feet before A' or after B' belong
         * to the end spheres. */
        double sn = rr / L, cs = sqrt(1 - sn * sn);
        double Ay = c->ra * sn, Ax = c->ra * cs;
        double s = (y - Ay) * cs + (x - Ax) * (-sn); /* along e from A' */
        double slen = L * cs;
        if (s <= 0) { sc = c->a; sr = c->ra; }
        else if (s >= slen) { sc = c->b; sr = c->rb; }
        else {
            /* signed distance to the side line: normal (sn, cs) in (axial, radial) */
            double d = (y - Ay) * sn + (x - Ax) * cs;
            if (q || rad) {
                double ex[3];
                if (x > 1e-300) {
                    ex[0] = rv[0] / x; ex[1] = rv[1] / x; ex[2] = rv[2] / x;
                } else { /* on the axis: any radial direction */
                    double w[3] = {0, 0, 0};
                    int k = fabs(ax[0]) < fabs(ax[1]) ? (fabs(ax[0]) < fabs(ax[2]) ? 0 : 2)
                                                      : (fabs(ax[1]) < fabs(ax[2]) ? 1 : 2);
                    w[k] = 1;
                    double dd = dot3(w, ax);
                    for (int i = 0; i < 3; i++) ex[i] = w[i] - dd * ax[i];
                    double n = sqrt(dot3(ex, ex));
                    for (int i = 0; i < 3; i++) ex[i] /= n;
                }
                double qy = y - d * sn, qx = x - d * cs; /* foot on the side */
                if (q)
                    for (int i = 0; i < 3; i++) q[i] = c->a[i] + qy * ax[i] + qx * ex[i];
                if (rad) {
                    double f = s / slen;
                    *rad = c->ra + f * (c->rb - c->ra);
                }
            }
            return d;
        }
    }
    double v[3] = {p[0] - sc[0], p[1] - sc[1], p[2] - sc[2]};
    double n = sqrt(dot3(v, v));
    if (q) {
        if (n > 1e-300)
            for (int i = 0; i < 3; i++) q[i] = sc[i] + sr * v[i] / n;
        else {
            q[0] = sc[0] + sr; q[1] = sc[1]; q[2] = sc[2];
        }
    }
    if (rad) *rad = sr;
    return n - sr;
}

tt_status tt_ideal_create(tt_context *ctx, const tt_tree *tree, tt_ideal **out)
{
    *out = NULL;
    tt_ideal *id = tt_calloc(ctx, 1, sizeof *id);
    if (!id)
        return tt_error(ctx, TT_ERR_NOMEM, "ideal surface: out of memory");
    id->ctx = ctx;
    size_t nseg = tt_tree_segment_count(tree);
    const tt_segment *seg = tt_tree_segments(tree);
    const tt_section *sec = tt_tree_sections(tree);
    size_t ns = tt_tree_slab_count(tree);
    tt_status st = TT_OK;
    double *lo = NULL, *hi = NULL, *alo = NULL, *ahi = NULL, *rad = NULL;
    id->cones = tt_calloc(ctx, ns ? ns : 1, sizeof *id->cones);
    id->joints = tt_calloc(ctx, 4 * (nseg ? nseg : 1), sizeof(double));
    lo = tt_calloc(ctx, 3 * (ns > nseg ? ns : nseg) + 3, sizeof(double));
    hi = tt_calloc(ctx, 3 * (ns > nseg ? ns : nseg) + 3, sizeof(double));
    alo = tt_calloc(ctx, 3 * (ns > nseg ? ns : nseg) + 3, sizeof(double));
    ahi = tt_calloc(ctx, 3 * (ns > nseg ? ns : nseg) + 3, sizeof(double));
    rad = tt_calloc(ctx, (ns > nseg ? ns : nseg) + 1, sizeof(double));
    if (!id->cones || !id->joints || !lo || !hi || !alo || !ahi || !rad) {
        st = tt_error(ctx, TT_ERR_NOMEM, "ideal surface: out of memory for %zu slabs", ns);
        goto done;
    }
    for (size_t g = 0; g < nseg; g++) {
        for (uint32_t i = 0; i + 1 < seg[g].count; i++) {
            const tt_section *A = &sec[seg[g].first + i], *B = A + 1;
            cone *c = &id->cones[id->ncone];
            memcpy(c->a, A->c, sizeof c->a);
            memcpy(c->b, B->c, sizeof c->b);
            c->ra = A->r;
            c->rb = B->r;
            c->segment = (int32_t)g;
            c->slab = i;
            for (int k = 0; k < 3; k++) {
                double l0 = A->c[k] - A->r, l1 = B->c[k] - B->r;
                double h0 = A->c[k] + A->r, h1 = B->c[k] + B->r;
                lo[3 * id->ncone + (size_t)k] = l0 < l1 ? l0 : l1;
                hi[3 * id->ncone + (size_t)k] = h0 > h1 ? h0 : h1;
                alo[3 * id->ncone + (size_t)k] = fmin(A->c[k], B->c[k]);
                ahi[3 * id->ncone + (size_t)k] = fmax(A->c[k], B->c[k]);
            }
            rad[id->ncone] = A->r > B->r ? A->r : B->r;
            id->ncone++;
        }
    }
    if ((st = bvh_build(ctx, &id->cb, id->ncone, lo, hi, alo, ahi, rad)))
        goto done;
    /* joints: end nodes of segments with >= 2 children */
    for (size_t g = 0; g < nseg; g++) {
        int nc = 0;
        for (int32_t c = seg[g].first_child; c >= 0 && nc < 2; c = seg[c].next_sibling)
            nc++;
        if (nc < 2)
            continue;
        const tt_section *J = &sec[seg[g].first + seg[g].count - 1];
        double *jp = &id->joints[4 * id->njoint];
        memcpy(jp, J->c, 3 * sizeof(double));
        jp[3] = J->r;
        memcpy(&lo[3 * id->njoint], J->c, 3 * sizeof(double));
        memcpy(&hi[3 * id->njoint], J->c, 3 * sizeof(double));
        rad[id->njoint] = 0;
        id->njoint++;
    }
    st = bvh_build(ctx, &id->jb, id->njoint, lo, hi, lo, hi, rad);
done:
    tt_free(ctx, lo);
    tt_free(ctx, hi);
    tt_free(ctx, alo);
    tt_free(ctx, ahi);
    tt_free(ctx, rad);
    if (st) {
        tt_ideal_destroy(id);
        return st;
    }
    *out = id;
    return TT_OK;
}

void tt_ideal_destroy(tt_ideal *id)
{
    if (!id)
        return;
    bvh_free(id->ctx, &id->cb);
    bvh_free(id->ctx, &id->jb);
    tt_free(id->ctx, id->cones);
    tt_free(id->ctx, id->joints);
    tt_free(id->ctx, id);
}

/* Nearest primitive by branch and bound; returns its index or -1. */
static long bvh_nearest(const tt_ideal *id, const bvh *h, int joints, const double p[3], double *best)
{
    long bi = -1;
    *best = INFINITY;
    if (!h->nnode)
        return -1;
    uint32_t stack[STACK_MAX];
    int sp = 0;
    stack[sp++] = 0;
    while (sp) {
        const bnode *nd = &h->node[stack[--sp]];
        if ((joints ? box_dist(nd, p) : lower_bound(nd, p)) >= *best)
            continue;
        if (nd->count) {
            for (uint32_t i = nd->left; i < nd->left + nd->count; i++) {
                uint32_t it = h->item[i];
                double d;
                if (joints) {
                    const double *j = &id->joints[4 * it];
                    d = sqrt(sq(p[0] - j[0]) + sq(p[1] - j[1]) + sq(p[2] - j[2]));
                } else
                    d = cone_dist(&id->cones[it], p, NULL, NULL);
                if (d < *best) {
                    *best = d;
                    bi = (long)it;
                }
            }
            continue;
        }
        const bnode *l = &h->node[nd->left], *r = &h->node[nd->left + 1];
        double dl = joints ? box_dist(l, p) : lower_bound(l, p);
        double dr = joints ? box_dist(r, p) : lower_bound(r, p);
        /* push the farther first so the nearer is explored first */
        if (sp + 2 > STACK_MAX)
            continue; /* cannot happen: depth <= log2(n) + 2 */
        if (dl < dr) {
            stack[sp++] = nd->left + 1;
            stack[sp++] = nd->left;
        } else {
            stack[sp++] = nd->left;
            stack[sp++] = nd->left + 1;
        }
    }
    return bi;
}

/* The joint fields of info for p (the joint hierarchy). */
static void joint_info(const tt_ideal *id, const double p[3], tt_ideal_info *info)
{
    double jd;
    long ji = bvh_nearest(id, &id->jb, 1, p, &jd);
    info->joint_distance = INFINITY;
    info->joint_radius = 0;
    if (ji >= 0) {
        info->joint_distance = jd;
        info->joint_radius = id->joints[4 * ji + 3];
    }
}

static void cone_info(const tt_ideal *id, long ci, const double p[3], tt_ideal_info *info)
{
    memset(info, 0, sizeof *info);
    info->segment = -1;
    if (ci >= 0) {
        const cone *c = &id->cones[ci];
        cone_dist(c, p, info->closest, &info->radius);
        info->segment = c->segment;
        info->slab = c->slab;
    }
}

double tt_ideal_distance(const tt_ideal *id, const double p[3], tt_ideal_info *info)
{
    double best;
    long ci = bvh_nearest(id, &id->cb, 0, p, &best);
    if (info) {
        cone_info(id, ci, p, info);
        joint_info(id, p, info);
    }
    return ci >= 0 ? best : INFINITY;
}

double tt_round_cone_distance_(const double a[3], double ra, const double b[3], double rb,
                               const double p[3])
{
    cone c;
    memcpy(c.a, a, sizeof c.a);
    memcpy(c.b, b, sizeof c.b);
    c.ra = ra;
    c.rb = rb;
    c.segment = -1;
    c.slab = 0;
    return cone_dist(&c, p, NULL, NULL);
}

size_t tt_ideal_gather(const tt_ideal *id, const double p[3], double slack, uint32_t *ids,
                       size_t max, double *distance, tt_ideal_info *info)
{
    /* one walk: keep every cone within slack of the best so far (a superset,
     * since the best only falls), then drop those beyond the final best */
    enum { KEEP = 512 };
    uint32_t kept[KEEP];
    double kd[KEEP];
    size_t nk = 0, over = 0;
    double best = INFINITY;
    long bi = -1;
    const bvh *h = &id->cb;
    uint32_t stack[STACK_MAX];
    int sp = 0;
    if (h->nnode)
        stack[sp++] = 0;
    while (sp) {
        const bnode *nd = &h->node[stack[--sp]];
        if (lower_bound(nd, p) > best + slack)
            continue;
        if (nd->count) {
            for (uint32_t i = nd->left; i < nd->left + nd->count; i++) {
                uint32_t it = h->item[i];
                double d = cone_dist(&id->cones[it], p, NULL, NULL);
                if (d < best)
                    best = d, bi = (long)it;
                if (d <= best + slack) {
                    if (nk < KEEP)
                        kept[nk] = it, kd[nk] = d, nk++;
                    else
                        over++;
                }
            }
            continue;
        }
        const bnode *l = &h->node[nd->left], *r = &h->node[nd->left + 1];
        if (sp + 2 > STACK_MAX)
            continue; /* cannot happen: depth <= log2(n) + 2 */
        if (lower_bound(l, p) < lower_bound(r, p)) { /* nearer first */
            stack[sp++] = nd->left + 1;
            stack[sp++] = nd->left;
        } else {
            stack[sp++] = nd->left;
            stack[sp++] = nd->left + 1;
        }
    }
    size_t n = 0;
    for (size_t k = 0; k < nk; k++)
        if (kd[k] <= best + slack) {
            if (n < max)
                ids[n] = kept[k];
            n++;
        }
    if (over) /* more than this walk could keep: report too many */
        n = n + over > max ? n + over : max + 1;
    if (distance)
        *distance = bi >= 0 ? best : INFINITY;
    if (info) {
        cone_info(id, bi, p, info);
        joint_info(id, p, info);
    }
    return n;
}

double tt_ideal_distance_among(const tt_ideal *id, const uint32_t *ids, size_t n, const double p[3],
                               tt_ideal_info *info)
{
    double best = INFINITY;
    long bi = -1;
    for (size_t k = 0; k < n; k++) {
        double d = cone_dist(&id->cones[ids[k]], p, NULL, NULL);
        if (d < best) {
            best = d;
            bi = (long)ids[k];
        }
    }
    if (info) {
        cone_info(id, bi, p, info);
        joint_info(id, p, info);
    }
    return best;
}
