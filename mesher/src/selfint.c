/* Self-intersections of a mesh: exact-in-sign triangle-triangle tests over
 * the triangulated faces (a quad: the triangles of both of its splits, see
 * face_tris), with a uniform grid on the face bounding boxes.
 *
 * Predicates: orient3d / orient2d in double with a forward error bound
 * (Shewchuk's static filter); an uncertain sign is recomputed exactly with
 * expansion arithmetic, so every sign is the true one for the given doubles
 * and 0 means exactly on the plane / line (touching).
 * Two triangles meet iff an edge of one meets the other (closed sets); this
 * covers the coplanar case through 2-D tests in the plane's dominant
 * projection.  Shared vertices (by index) are handled as contacts:
 *   1 shared vertex v: they meet elsewhere iff the edge opposite v of either
 *     triangle meets the other (the intersection of two triangles through v
 *     is a segment from v whose far end lies on one of those edges);
 *   2 shared (an edge): they meet elsewhere only when coplanar and folded
 *     onto the same side of the edge;
 *   3 shared: a duplicate face, counted. */
#include "selfint.h"

#include <float.h>
#include <stddef.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define EPS3 (8.0 * DBL_EPSILON)

/* The pipeline's definition (the whole-mesh check's default and the fit's
 * guard): 1 = each quad's shorter-diagonal split only.  Testing both splits
 * (0) makes preparation's current repairs drop branches at crowded joints
 * (stars lose children), so the strict test is opt-in until preparation
 * repairs those joints without removing them (notes/strict.md). */
#define SELFINT_OWN_SPLIT 1


/* ---- exact sign of a sum of products of doubles (expansion arithmetic) --
 * Shewchuk's Grow-Expansion with fma-based Two-Product: a product of two or
 * three doubles is exactly a sum of 2 or 4 doubles, and an expansion of
 * non-overlapping components sorted by magnitude has the sign of its largest
 * component.  Used only when the floating-point filter cannot decide. */
typedef struct {
    double e[200];
    int n;
} expansion;

static void grow(expansion *x, double b)
{
    double q = b;
    int k = 0;
    for (int i = 0; i < x->n; i++) {
        double e = x->e[i], s = q + e, bv = s - q, av = s - bv;
        double h = (q - av) + (e - bv); /* Two-Sum */
        q = s;
        if (h != 0)
            x->e[k++] = h;
    }
    if (q != 0)
        x->e[k++] = q;
    x->n = k;
}

static void add_prod2(expansion *x, double a, double b, double sign)
{
    double p = a * b, e = fma(a, b, -p);
    grow(x, sign * e);
    grow(x, sign * p);
}

static void add_prod3(expansion *x, double a, double b, double c, double sign)
{
    double p = a * b, e = fma(a, b, -p);
    add_prod2(x, e, c, sign);
    add_prod2(x, p, c, sign);
}

static int exp_sign(const expansion *x)
{
    return x->n == 0 ? 0 : (x->e[x->n - 1] > 0 ? 1 : -1);
}

/* 3x3 determinant of rows p, q, r, times sign, added to x. */
static void add_det3(expansion *x, const double *p, const double *q, const double *r, double sign)
{
    add_prod3(x, p[0], q[1], r[2], sign);
    add_prod3(x, p[1], q[2], r[0], sign);
    add_prod3(x, p[2], q[0], r[1], sign);
    add_prod3(x, p[2], q[1], r[0], -sign);
    add_prod3(x, p[0], q[2], r[1], -sign);
    add_prod3(x, p[1], q[0], r[2], -sign);
}

/* a - b, exactly representable? (Two-Diff: the rounding error is 0) */
static int diff_exact(double a, double b, double *r)
{
    double x = a - b, bv = a - x, av = x + bv;
    *r = x;
    return (a - av) + (bv - b) == 0;
}

static int orient3_exact(const double *a, const double *b, const double *c, const double *d)
{
    /* nearby points: their differences are usually exact doubles, and then
     * the 3x3 determinant of the differences (6 triple products, 24 terms)
     * is the answer, a much shorter expansion than the 4x4 one below */
    double u[3], v[3], w[3];
    int exact = 1;
    for (int k = 0; k < 3; k++)
        exact &= diff_exact(a[k], d[k], &u[k]) & diff_exact(b[k], d[k], &v[k]) &
                 diff_exact(c[k], d[k], &w[k]);
    if (exact) {
        expansion y;
        y.n = 0;
        add_det3(&y, u, v, w, 1);
        return exp_sign(&y);
    }
    /* det[a-d; b-d; c-d] = det4[[a 1][b 1][c 1][d 1]] = -M_a + M_b - M_c + M_d */
    expansion x;
    x.n = 0;
    add_det3(&x, b, c, d, -1);
    add_det3(&x, a, c, d, 1);
    add_det3(&x, a, b, d, -1);
    add_det3(&x, a, b, c, 1);
    return exp_sign(&x);
}

static int orient3(const double *a, const double *b, const double *c, const double *d)
{
    double adx = a[0] - d[0], ady = a[1] - d[1], adz = a[2] - d[2];
    double bdx = b[0] - d[0], bdy = b[1] - d[1], bdz = b[2] - d[2];
    double cdx = c[0] - d[0], cdy = c[1] - d[1], cdz = c[2] - d[2];
    double t1 = bdx * cdy - bdy * cdx, t2 = cdx * ady - cdy * adx, t3 = adx * bdy - ady * bdx;
    double det = adz * t1 + bdz * t2 + cdz * t3;
    double perm = (fabs(bdx * cdy) + fabs(bdy * cdx)) * fabs(adz) +
                  (fabs(cdx * ady) + fabs(cdy * adx)) * fabs(bdz) +
                  (fabs(adx * bdy) + fabs(ady * bdx)) * fabs(cdz);
    if (det > EPS3 * perm)
        return 1;
    if (-det > EPS3 * perm)
        return -1;
    return orient3_exact(a, b, c, d);
}

/* 2-D orientation in the plane of axes (i, j). */
static int orient2(const double *a, const double *b, const double *c, int i, int j)
{
    double l = (a[i] - c[i]) * (b[j] - c[j]), r = (a[j] - c[j]) * (b[i] - c[i]);
    double det = l - r, perm = fabs(l) + fabs(r);
    if (det > EPS3 * perm)
        return 1;
    if (-det > EPS3 * perm)
        return -1;
    /* det[[a 1][b 1][c 1]] in (i, j) */
    expansion x;
    x.n = 0;
    add_prod2(&x, a[i], b[j], 1);
    add_prod2(&x, a[i], c[j], -1);
    add_prod2(&x, a[j], b[i], -1);
    add_prod2(&x, a[j], c[i], 1);
    add_prod2(&x, b[i], c[j], 1);
    add_prod2(&x, b[j], c[i], -1);
    return exp_sign(&x);
}

static int between(const double *p, const double *q, const double *x, int i, int j)
{
    return fmin(p[i], q[i]) <= x[i] && x[i] <= fmax(p[i], q[i]) && fmin(p[j], q[j]) <= x[j] &&
           x[j] <= fmax(p[j], q[j]);
}

static int seg_seg_2d(const double *p, const double *q, const double *a, const double *b, int i, int j)
{
    int d1 = orient2(p, q, a, i, j), d2 = orient2(p, q, b, i, j);
    int d3 = orient2(a, b, p, i, j), d4 = orient2(a, b, q, i, j);
    if (d1 * d2 < 0 && d3 * d4 < 0)
        return 1;
    if (d1 == 0 && between(p, q, a, i, j)) return 1;
    if (d2 == 0 && between(p, q, b, i, j)) return 1;
    if (d3 == 0 && between(a, b, p, i, j)) return 1;
    if (d4 == 0 && between(a, b, q, i, j)) return 1;
    return 0;
}

static int point_in_tri_2d(const double *p, const double *a, const double *b, const double *c, int i, int j)
{
    int o1 = orient2(a, b, p, i, j), o2 = orient2(b, c, p, i, j), o3 = orient2(c, a, p, i, j);
    int pos = o1 > 0 || o2 > 0 || o3 > 0, neg = o1 < 0 || o2 < 0 || o3 < 0;
    return !(pos && neg);
}

static void drop_axes(const double *a, const double *b, const double *c, int *i, int *j)
{
    double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    double n[3] = {fabs(u[1] * v[2] - u[2] * v[1]), fabs(u[2] * v[0] - u[0] * v[2]), fabs(u[0] * v[1] - u[1] * v[0])};
    int k = n[0] >= n[1] ? (n[0] >= n[2] ? 0 : 2) : (n[1] >= n[2] ? 1 : 2);
    *i = (k + 1) % 3;
    *j = (k + 2) % 3;
}

/* Does the closed segment pq meet the closed triangle abc? */
static int seg_tri(const double *p, const double *q, const double *a, const double *b, const double *c)
{
    int op = orient3(a, b, c, p), oq = orient3(a, b, c, q);
    if (op == oq && op != 0)
        return 0;
    if (op == 0 && oq == 0) {
        int i, j;
        drop_axes(a, b, c, &i, &j);
        return point_in_tri_2d(p, a, b, c, i, j) || point_in_tri_2d(q, a, b, c, i, j) ||
               seg_seg_2d(p, q, a, b, i, j) || seg_seg_2d(p, q, b, c, i, j) ||
               seg_seg_2d(p, q, c, a, i, j);
    }
    int s1 = orient3(p, q, a, b), s2 = orient3(p, q, b, c), s3 = orient3(p, q, c, a);
    int pos = s1 > 0 || s2 > 0 || s3 > 0, neg = s1 < 0 || s2 < 0 || s3 < 0;
    return !(pos && neg);
}

/* Triangles given by vertex indices ta, tb into pts. */
static int tri_tri(const double *pts, const uint32_t *ta, const uint32_t *tb)
{
    int ia = -1, ib = -1, shared = 0;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            if (ta[i] == tb[j]) {
                shared++;
                ia = i;
                ib = j;
            }
#define P(t, k) (pts + 3 * (size_t)(t)[(k) % 3])
    if (shared >= 3)
        return 1;
    if (shared == 2) {
        int oa = -1, ob = -1; /* the unshared vertices */
        for (int i = 0; i < 3; i++) {
            if (ta[i] != tb[0] && ta[i] != tb[1] && ta[i] != tb[2]) oa = i;
            if (tb[i] != ta[0] && tb[i] != ta[1] && tb[i] != ta[2]) ob = i;
        }
        const double *u = P(ta, oa + 1), *v = P(ta, oa + 2), *a = P(ta, oa), *b = P(tb, ob);
        if (orient3(u, v, a, b) != 0)
            return 0;
        int i, j;
        drop_axes(u, v, a, &i, &j);
        int sa = orient2(u, v, a, i, j), sb = orient2(u, v, b, i, j);
        return sa != 0 && sa == sb;
    }
    if (shared == 1)
        return seg_tri(P(ta, ia + 1), P(ta, ia + 2), P(tb, 0), P(tb, 1), P(tb, 2)) ||
               seg_tri(P(tb, ib + 1), P(tb, ib + 2), P(ta, 0), P(ta, 1), P(ta, 2));
    /* no shared vertex: box rejection, plane rejection, then the six edge tests */
    for (int k = 0; k < 3; k++) {
        double alo = P(ta, 0)[k], ahi = alo, blo = P(tb, 0)[k], bhi = blo;
        for (int i = 1; i < 3; i++) {
            double x = P(ta, i)[k], y = P(tb, i)[k];
            alo = x < alo ? x : alo;
            ahi = x > ahi ? x : ahi;
            blo = y < blo ? y : blo;
            bhi = y > bhi ? y : bhi;
        }
        if (alo > bhi || blo > ahi)
            return 0;
    }
    int o0 = orient3(P(ta, 0), P(ta, 1), P(ta, 2), P(tb, 0));
    int o1 = orient3(P(ta, 0), P(ta, 1), P(ta, 2), P(tb, 1));
    int o2 = orient3(P(ta, 0), P(ta, 1), P(ta, 2), P(tb, 2));
    if (o0 == o1 && o1 == o2 && o0 != 0)
        return 0;
    o0 = orient3(P(tb, 0), P(tb, 1), P(tb, 2), P(ta, 0));
    o1 = orient3(P(tb, 0), P(tb, 1), P(tb, 2), P(ta, 1));
    o2 = orient3(P(tb, 0), P(tb, 1), P(tb, 2), P(ta, 2));
    if (o0 == o1 && o1 == o2 && o0 != 0)
        return 0;
    for (int k = 0; k < 3; k++)
        if (seg_tri(P(ta, k), P(ta, k + 1), P(tb, 0), P(tb, 1), P(tb, 2)) ||
            seg_tri(P(tb, k), P(tb, k + 1), P(ta, 0), P(ta, 1), P(ta, 2)))
            return 1;
    return 0;
#undef P
}

/* The triangles of face f into t[4][3]: a triangle, or both splits of a
 * quad (0-1-2 + 0-2-3 along the 0-2 diagonal, then 0-1-3 + 1-2-3 along
 * 1-3), so that a quad is clean only when either split of it is: readers
 * split quads along a diagonal of their own choosing.  Degenerate (zero
 * area) triangles dropped (the checker counts those faces as degenerate);
 * *split02 (may be NULL) receives how many of the returned ones come from
 * the 0-2 split. */
static int face_tris_split(const tt_mesh *m, size_t f, uint32_t t[4][3], int *split02, int own)
{
    const uint32_t *v = m->faces + (size_t)m->face_size * f;
    uint32_t raw[4][3];
    int n;
    if (m->face_size == 3) {
        memcpy(raw[0], v, sizeof raw[0]);
        n = 1;
    } else if (own) { /* the shorter diagonal only, like tt_mesh_triangulate */
        const double *p = m->points;
        double d02 = 0, d13 = 0;
        for (int k = 0; k < 3; k++) {
            double a = p[3 * (size_t)v[0] + (size_t)k] - p[3 * (size_t)v[2] + (size_t)k], b = p[3 * (size_t)v[1] + (size_t)k] - p[3 * (size_t)v[3] + (size_t)k];
            d02 += a * a, d13 += b * b;
        }
        int o = d02 <= d13 ? 0 : 2;
        raw[0][0] = v[0]; raw[0][1] = v[1]; raw[0][2] = v[2];
        raw[1][0] = v[0]; raw[1][1] = v[2]; raw[1][2] = v[3];
        raw[2][0] = v[0]; raw[2][1] = v[1]; raw[2][2] = v[3];
        raw[3][0] = v[1]; raw[3][1] = v[2]; raw[3][2] = v[3];
        memmove(raw[0], raw[o], 2 * sizeof raw[0]);
        n = 2;
    } else {
        raw[0][0] = v[0]; raw[0][1] = v[1]; raw[0][2] = v[2];
        raw[1][0] = v[0]; raw[1][1] = v[2]; raw[1][2] = v[3];
        raw[2][0] = v[0]; raw[2][1] = v[1]; raw[2][2] = v[3];
        raw[3][0] = v[1]; raw[3][1] = v[2]; raw[3][2] = v[3];
        n = 4;
    }
    int k = 0;
    for (int i = 0; i < n; i++) {
        if (i == 2 && split02)
            *split02 = k;
        uint32_t *r = raw[i];
        if (r[0] == r[1] || r[1] == r[2] || r[0] == r[2])
            continue;
        const double *a = m->points + 3 * (size_t)r[0], *b = m->points + 3 * (size_t)r[1],
                     *c = m->points + 3 * (size_t)r[2];
        double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, w[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
        double n2 = (u[1] * w[2] - u[2] * w[1]) * (u[1] * w[2] - u[2] * w[1]) +
                    (u[2] * w[0] - u[0] * w[2]) * (u[2] * w[0] - u[0] * w[2]) +
                    (u[0] * w[1] - u[1] * w[0]) * (u[0] * w[1] - u[1] * w[0]);
        if (!(n2 > 0))
            continue; /* zero area: the checker counts it as degenerate */
        memcpy(t[k++], r, sizeof t[0]);
    }
    if (n < 4 && split02)
        *split02 = k;
    return k;
}

static int face_tris(const tt_mesh *m, size_t f, uint32_t t[4][3], int *split02)
{
    return face_tris_split(m, f, t, split02, 0);
}

/* A quad whose two triangles of one split fold onto each other (coplanar,
 * on the same side of the diagonal: a dart split along its outer
 * diagonal): the face meets itself, counted as the pair (f, f). */
static int face_self_folds(const tt_mesh *m, size_t f)
{
    if (m->face_size != 4)
        return 0;
    uint32_t t[4][3];
    int s02 = 0, n = face_tris(m, f, t, &s02);
    return (s02 == 2 && tri_tri(m->points, t[0], t[1])) ||
           (n - s02 == 2 && tri_tri(m->points, t[s02], t[s02 + 1]));
}

static int faces_meet(const tt_mesh *m, size_t f, size_t g)
{
    uint32_t tf[4][3], tg[4][3];
    if (f == g)
        return face_self_folds(m, f);
    int nf = face_tris_split(m, f, tf, NULL, SELFINT_OWN_SPLIT),
        ng = face_tris_split(m, g, tg, NULL, SELFINT_OWN_SPLIT);
    for (int i = 0; i < nf; i++)
        for (int j = 0; j < ng; j++)
            if (tri_tri(m->points, tf[i], tg[j]))
                return 1;
    return 0;
}

/* ---- the whole mesh: a sparse uniform grid --------------------------------
 * Cells of about the median face extent (a mean or a volume bound lets a
 * few big faces or a sparse tree make the cells far too large), only the
 * occupied ones kept: a hash from a cell's packed coordinates to its index,
 * then CSR lists (count, prefix sum, fill).  A pair is tested once, in the
 * cell of its boxes' overlap's low corner (integer cell coordinates), and
 * the pairs come out sorted, whatever the grid. */
#define GRID_BITS 21 /* cell coordinates per axis, packed into one 64-bit key */
#define GRID_MAX (((size_t)1 << GRID_BITS) - 1)

/* The k-th smallest of a[0..n) (a is reordered), iteratively. */
static double kth_smallest(double *a, size_t n, size_t k)
{
    ptrdiff_t lo = 0, hi = (ptrdiff_t)n - 1, kk = (ptrdiff_t)k;
    while (lo < hi) {
        double pv = a[lo + (hi - lo) / 2];
        ptrdiff_t i = lo, j = hi;
        while (i <= j) {
            while (a[i] < pv) i++;
            while (a[j] > pv) j--;
            if (i <= j) {
                double t = a[i];
                a[i++] = a[j];
                a[j--] = t;
            }
        }
        if (kk <= j)
            hi = j;
        else if (kk >= i)
            lo = i;
        else
            break;
    }
    return a[k];
}

static uint64_t cell_hash(uint64_t key, int bits)
{
    return (key * UINT64_C(0x9E3779B97F4A7C15)) >> (64 - bits);
}

static int cmp_pair(const void *a, const void *b)
{
    uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return x < y ? -1 : x > y;
}

/* Faces of 3 or 4 vertices whose indices name existing points. */
static tt_status check_faces(tt_context *ctx, const tt_mesh *m)
{
    if (m->face_size != 3 && m->face_size != 4)
        return tt_error(ctx, TT_ERR_USAGE, "self-intersections: faces of %u vertices are not supported",
                        m->face_size);
    for (size_t i = 0; i < m->face_count * m->face_size; i++)
        if (m->faces[i] >= m->point_count)
            return tt_error(ctx, TT_ERR_INVALID, "self-intersections: face %zu refers to point %u of %zu",
                            i / m->face_size, m->faces[i], m->point_count);
    return TT_OK;
}

/* Each face's bounding box box[6 f .. 6 f + 5] (min xyz, max xyz) over
 * m->points and, when `from` is not NULL, over from[] too (the box swept
 * between the two states); its largest side into ext[f] (ext may be NULL)
 * and summed into *ext_sum (may be NULL); the boxes' union into glo/ghi.
 * TT_ERR_INVALID naming the face when one of its points is not finite. */
static tt_status face_boxes(tt_context *ctx, const tt_mesh *m, const double *from, double *box,
                            double *ext, double *ext_sum, double glo[3], double ghi[3])
{
    for (int k = 0; k < 3; k++)
        glo[k] = INFINITY, ghi[k] = -INFINITY;
    double sum = 0;
    for (size_t f = 0; f < m->face_count; f++) {
        double *b = box + 6 * f;
        for (int k = 0; k < 3; k++)
            b[k] = INFINITY, b[3 + k] = -INFINITY;
        for (unsigned v = 0; v < m->face_size; v++) {
            size_t pi = 3 * (size_t)m->faces[m->face_size * f + v];
            for (int s = 0; s < (from ? 2 : 1); s++) {
                const double *p = (s ? from : m->points) + pi;
                for (int k = 0; k < 3; k++) {
                    if (p[k] < b[k]) b[k] = p[k];
                    if (p[k] > b[3 + k]) b[3 + k] = p[k];
                }
            }
        }
        double e = 0;
        for (int k = 0; k < 3; k++) {
            if (b[k] < glo[k]) glo[k] = b[k];
            if (b[3 + k] > ghi[k]) ghi[k] = b[3 + k];
            if (b[3 + k] - b[k] > e) e = b[3 + k] - b[k];
        }
        if (!isfinite(e))
            return tt_error(ctx, TT_ERR_INVALID, "self-intersections: face %zu has a point that is not finite", f);
        if (ext)
            ext[f] = e;
        sum += e;
    }
    if (ext_sum)
        *ext_sum = sum;
    return TT_OK;
}

/* One more pair (f, g): counted, and kept in *found (when not NULL). */
static tt_status add_pair(tt_context *ctx, uint64_t **found, size_t *nfound, size_t *capfound,
                          uint32_t f, uint32_t g, size_t *count)
{
    (*count)++;
    if (!found)
        return TT_OK;
    if (*nfound == *capfound) {
        size_t nc = *capfound ? 2 * *capfound : 64;
        uint64_t *t = tt_realloc(ctx, *found, nc * sizeof *t);
        if (!t)
            return tt_error(ctx, TT_ERR_NOMEM, "self-intersections: out of memory for %zu pairs", nc);
        *found = t;
        *capfound = nc;
    }
    (*found)[(*nfound)++] = (uint64_t)f << 32 | g;
    return TT_OK;
}

tt_status tt_mesh_self_intersection_pairs_(tt_context *ctx, const tt_mesh *m, size_t *count,
                                           uint32_t *pairs, size_t max_pairs)
{
    return tt_mesh_self_intersection_pairs_split_(ctx, m, count, pairs, max_pairs, SELFINT_OWN_SPLIT);
}

tt_status tt_mesh_self_intersection_pairs_split_(tt_context *ctx, const tt_mesh *m, size_t *count,
                                                 uint32_t *pairs, size_t max_pairs, int own_split)
{
    uint64_t *found = NULL;
    size_t nfound = 0;
    tt_status st = tt_selfint_pairs_known_(ctx, m, own_split, NULL, count, pairs ? &found : NULL,
                                           &nfound);
    if (!st && pairs)
        for (size_t i = 0; i < nfound && i < max_pairs; i++) {
            pairs[2 * i] = (uint32_t)(found[i] >> 32);
            pairs[2 * i + 1] = (uint32_t)found[i];
        }
    tt_free(ctx, found);
    return st;
}

tt_status tt_selfint_pairs_known_(tt_context *ctx, const tt_mesh *m, int own_split,
                                  const uint8_t *known, size_t *count, uint64_t **found_out,
                                  size_t *nfound_out)
{
    *count = 0;
    if (found_out)
        *found_out = NULL, *nfound_out = 0;
    if (own_split < 0)
        own_split = SELFINT_OWN_SPLIT;
    size_t nf = m->face_count;
    if (nf == 0)
        return TT_OK;
    tt_status st = check_faces(ctx, m);
    if (st)
        return st;
    uint64_t *found = NULL;
    size_t nfound = 0, capfound = 0;
    if (nf == 1) { /* no pair of faces: the face against itself */
        if (!own_split && !(known && known[0]) && face_self_folds(m, 0))
            st = add_pair(ctx, found_out ? &found : NULL, &nfound, &capfound, 0, 0, count);
        if (found_out)
            *found_out = found, *nfound_out = nfound;
        return st;
    }
    double *box = tt_calloc(ctx, 6 * nf, sizeof(double)), *ext = tt_calloc(ctx, nf, sizeof(double));
    uint32_t *cl = NULL, *slot = NULL, *ent = NULL, *cellf = NULL, *tri = NULL;
    uint8_t *ntri = NULL;
    uint64_t *ckey = NULL;
    size_t *start = NULL;
    if (!box || !ext) {
        st = tt_error(ctx, TT_ERR_NOMEM, "self-intersections: out of memory for %zu faces", nf);
        goto done;
    }
    double glo[3], ghi[3];
    if ((st = face_boxes(ctx, m, NULL, box, ext, NULL, glo, ghi)))
        goto done;
    /* cell size: 2 median face extents; larger when the coordinates would
     * not fit the key or the faces would fill more than ~12 cells each */
    double h = 2.0 * kth_smallest(ext, nf, nf / 2), span = 0;
    for (int k = 0; k < 3; k++)
        span = fmax(span, ghi[k] - glo[k]);
    if (!(h > span / (double)(GRID_MAX - 1)))
        h = span / (double)(GRID_MAX - 1);
    if (!(h > 0))
        h = 1;
    size_t dim[3], total;
    for (;;) {
        for (int k = 0; k < 3; k++) {
            double d = floor((ghi[k] - glo[k]) / h) + 1;
            dim[k] = d > (double)GRID_MAX ? GRID_MAX : (size_t)d;
        }
        double sum = 0;
        for (size_t f = 0; f < nf; f++) {
            const double *b = box + 6 * f;
            double c = 1;
            for (int k = 0; k < 3; k++)
                c *= floor((b[3 + k] - glo[k]) / h) - floor((b[k] - glo[k]) / h) + 1;
            sum += c;
        }
        if (sum <= 12.0 * (double)nf + 1024) {
            total = (size_t)sum;
            break;
        }
        h *= 1.5;
    }
#define CELL(k, x) ((uint32_t)fmin((double)(dim[k] - 1), fmax(0.0, floor(((x) - glo[k]) / h))))
    cl = tt_calloc(ctx, 6 * nf, sizeof *cl);
    tri = tt_alloc(ctx, 12 * nf * sizeof *tri); /* each face's triangles, once */
    ntri = tt_alloc(ctx, nf);
    ent = tt_calloc(ctx, total + 1, sizeof *ent);
    int bits = 4;
    while (((size_t)1 << bits) <= total + total / 4 + 1)
        bits++;
    size_t cap = (size_t)1 << bits;
    slot = tt_alloc(ctx, cap * sizeof *slot);
    ckey = tt_alloc(ctx, (total + 1) * sizeof *ckey);
    if (!cl || !ent || !slot || !ckey || !tri || !ntri) {
        st = tt_error(ctx, TT_ERR_NOMEM, "self-intersections: out of memory for a grid of %zu entries", total);
        goto done;
    }
    memset(slot, 0xff, cap * sizeof *slot);
    for (size_t f = 0; f < nf; f++)
        ntri[f] = (uint8_t)face_tris_split(m, f, (uint32_t(*)[3])(tri + 12 * f), NULL, own_split);
    size_t ncell = 0, ne = 0;
    for (size_t f = 0; f < nf; f++) {
        uint32_t *c = cl + 6 * f;
        for (int k = 0; k < 3; k++) {
            c[k] = CELL(k, box[6 * f + (size_t)k]);
            c[3 + (size_t)k] = CELL(k, box[6 * f + 3 + (size_t)k]);
        }
        for (uint64_t z = c[2]; z <= c[5]; z++)
            for (uint64_t y = c[1]; y <= c[4]; y++)
                for (uint64_t x = c[0]; x <= c[3]; x++) {
                    uint64_t key = x | y << GRID_BITS | z << (2 * GRID_BITS);
                    size_t s = (size_t)cell_hash(key, bits);
                    while (slot[s] != UINT32_MAX && ckey[slot[s]] != key)
                        s = (s + 1) & (cap - 1);
                    if (slot[s] == UINT32_MAX) {
                        ckey[ncell] = key;
                        slot[s] = (uint32_t)ncell++;
                    }
                    ent[ne++] = slot[s];
                }
    }
    tt_free(ctx, slot);
    slot = NULL;
    start = tt_calloc(ctx, ncell + 1, sizeof *start);
    cellf = tt_alloc(ctx, (ne ? ne : 1) * sizeof *cellf);
    if (!start || !cellf) {
        st = tt_error(ctx, TT_ERR_NOMEM, "self-intersections: out of memory for %zu grid cells", ncell);
        goto done;
    }
    for (size_t i = 0; i < ne; i++)
        start[ent[i] + 1]++;
    for (size_t c = 0; c < ncell; c++)
        start[c + 1] += start[c];
    for (size_t f = 0, i = 0; f < nf; f++) {
        const uint32_t *c = cl + 6 * f;
        size_t n = (size_t)(c[3] - c[0] + 1) * (c[4] - c[1] + 1) * (c[5] - c[2] + 1);
        for (size_t r = 0; r < n; r++, i++)
            cellf[start[ent[i]]++] = (uint32_t)f;
    }
    for (size_t c = ncell; c > 0; c--)
        start[c] = start[c - 1];
    start[0] = 0;
    for (size_t c = 0; c < ncell; c++) {
        uint32_t cx = (uint32_t)(ckey[c] & GRID_MAX), cy = (uint32_t)(ckey[c] >> GRID_BITS & GRID_MAX),
                 cz = (uint32_t)(ckey[c] >> (2 * GRID_BITS));
        if (known) { /* a cell of known faces only: every pair in it is known */
            size_t i = start[c];
            while (i < start[c + 1] && known[cellf[i]])
                i++;
            if (i == start[c + 1])
                continue;
        }
        for (size_t i = start[c]; i < start[c + 1]; i++) {
            uint32_t f = cellf[i];
            const double *bf = box + 6 * (size_t)f;
            const uint32_t *lf = cl + 6 * (size_t)f;
            const int fk = known && known[f];
            for (size_t j = i + 1; j < start[c + 1]; j++) {
                uint32_t g = cellf[j];
                if (fk && known[g])
                    continue; /* both known: the caller has their result */
                const double *bg = box + 6 * (size_t)g;
                if (bf[0] > bg[3] || bg[0] > bf[3] || bf[1] > bg[4] || bg[1] > bf[4] || bf[2] > bg[5] ||
                    bg[2] > bf[5])
                    continue;
                /* once: in the cell of the overlap's low corner */
                const uint32_t *lg = cl + 6 * (size_t)g;
                if ((lf[0] > lg[0] ? lf[0] : lg[0]) != cx || (lf[1] > lg[1] ? lf[1] : lg[1]) != cy ||
                    (lf[2] > lg[2] ? lf[2] : lg[2]) != cz)
                    continue;
                int meet = 0;
                for (int a = 0; a < ntri[f] && !meet; a++)
                    for (int b = 0; b < ntri[g] && !meet; b++)
                        meet = tri_tri(m->points, tri + 12 * (size_t)f + 3 * a, tri + 12 * (size_t)g + 3 * b);
                /* f < g: cells list faces in order */
                if (meet && (st = add_pair(ctx, found_out ? &found : NULL, &nfound, &capfound, f, g, count)))
                    goto done;
            }
        }
    }
#undef CELL
    for (size_t f = 0; f < nf && !own_split; f++)
        if (!(known && known[f]) && face_self_folds(m, f) &&
            (st = add_pair(ctx, found_out ? &found : NULL, &nfound, &capfound, (uint32_t)f, (uint32_t)f, count)))
            goto done;
    if (found_out && nfound)
        qsort(found, nfound, sizeof *found, cmp_pair);
done:
    if (found_out && !st) {
        *found_out = found;
        *nfound_out = nfound;
        found = NULL;
    }
    tt_free(ctx, box);
    tt_free(ctx, ext);
    tt_free(ctx, cl);
    tt_free(ctx, ent);
    tt_free(ctx, slot);
    tt_free(ctx, ckey);
    tt_free(ctx, start);
    tt_free(ctx, cellf);
    tt_free(ctx, found);
    tt_free(ctx, tri);
    tt_free(ctx, ntri);
    return st;
}

tt_status tt_mesh_self_intersections_(tt_context *ctx, const tt_mesh *m, size_t *count)
{
    return tt_mesh_self_intersection_pairs_(ctx, m, count, NULL, 0);
}

/* ---- incremental: the pairs a move of the points creates ---------------
 * A uniform grid over the faces' boxes swept from `from` to the points at
 * creation (every later state between the two stays inside them), cell
 * lists in one array.  A query walks the cells of each dirty face only, so
 * re-checking a few faces after a local repair costs little. */
struct tt_selfint_delta {
    tt_context *ctx;
    const double *from;
    double *box; /* [6 * nf] swept boxes */
    size_t nf, dim[3], *start;
    double glo[3], hk[3];
    uint32_t *cellf;
};

static size_t delta_cell(const tt_selfint_delta *d, int k, double x)
{
    double c = (x - d->glo[k]) / d->hk[k], top = (double)(d->dim[k] - 1);
    return c <= 0 ? 0 : c >= top ? (size_t)top : (size_t)c; /* floor for c > 0 */
}

void tt_selfint_delta_destroy(tt_selfint_delta *d)
{
    if (!d)
        return;
    tt_free(d->ctx, d->box);
    tt_free(d->ctx, d->start);
    tt_free(d->ctx, d->cellf);
    tt_free(d->ctx, d);
}

tt_status tt_selfint_delta_create(tt_context *ctx, const tt_mesh *m, const double *from,
                                  tt_selfint_delta **out)
{
    *out = NULL;
    tt_status st = check_faces(ctx, m);
    if (st)
        return st;
    tt_selfint_delta *d = tt_calloc(ctx, 1, sizeof *d);
    size_t nf = m->face_count;
    if (!d || !(d->box = tt_calloc(ctx, 6 * (nf ? nf : 1), sizeof(double)))) {
        tt_free(ctx, d);
        return tt_error(ctx, TT_ERR_NOMEM, "self-intersections: out of memory for %zu faces", nf);
    }
    d->ctx = ctx;
    d->from = from;
    d->nf = nf;
    double glo[3], ghi[3], ext = 0;
    if ((st = face_boxes(ctx, m, from, d->box, NULL, &ext, glo, ghi))) {
        tt_selfint_delta_destroy(d);
        return st;
    }
    /* a dense grid of cells of the mean face extent, at most ~2 cells per
     * face (the moved faces are few; the whole-mesh check uses a sparse grid) */
    double h = nf ? ext / (double)nf : 1, vol = 1;
    for (int k = 0; k < 3; k++)
        vol *= nf ? fmax(ghi[k] - glo[k], 1e-300) : 1;
    double hmin = cbrt(vol / (2.0 * (double)(nf ? nf : 1)));
    if (!(h > hmin)) h = hmin;
    if (!(h > 0)) h = 1;
    for (int k = 0; k < 3; k++) {
        double span = nf ? ghi[k] - glo[k] : 0;
        double n = floor(span / h) + 1;
        d->dim[k] = n > 4096 ? 4096 : (size_t)n;
        d->glo[k] = nf ? glo[k] : 0;
        d->hk[k] = fmax(span / (double)d->dim[k], 1e-300);
    }
    size_t ncell = d->dim[0] * d->dim[1] * d->dim[2];
    d->start = tt_calloc(ctx, ncell + 1, sizeof *d->start);
    if (!d->start) {
        tt_selfint_delta_destroy(d);
        return tt_error(ctx, TT_ERR_NOMEM, "self-intersections: out of memory for %zu grid cells", ncell);
    }
    for (int pass = 0; pass < 2; pass++) {
        for (size_t f = 0; f < nf; f++) {
            const double *b = d->box + 6 * f;
            size_t l[3], u[3];
            for (int k = 0; k < 3; k++)
                l[k] = delta_cell(d, k, b[k]), u[k] = delta_cell(d, k, b[3 + k]);
            for (size_t z = l[2]; z <= u[2]; z++)
                for (size_t y = l[1]; y <= u[1]; y++)
                    for (size_t x = l[0]; x <= u[0]; x++) {
                        size_t c = (z * d->dim[1] + y) * d->dim[0] + x;
                        if (pass == 0) d->start[c + 1]++;
                        else d->cellf[d->start[c]++] = (uint32_t)f;
                    }
        }
        if (pass == 0) {
            for (size_t c = 0; c < ncell; c++)
                d->start[c + 1] += d->start[c];
            d->cellf = tt_calloc(ctx, d->start[ncell] ? d->start[ncell] : 1, sizeof *d->cellf);
            if (!d->cellf) {
                tt_selfint_delta_destroy(d);
                return tt_error(ctx, TT_ERR_NOMEM, "self-intersections: out of memory for the grid");
            }
        } else {
            for (size_t c = ncell; c > 0; c--)
                d->start[c] = d->start[c - 1];
            d->start[0] = 0;
        }
    }
    *out = d;
    return TT_OK;
}

tt_status tt_selfint_delta_new_pairs(tt_context *ctx, const tt_selfint_delta *d, const tt_mesh *m,
                                     const uint8_t *dirty, size_t *count, uint32_t *pairs,
                                     size_t max_pairs)
{
    *count = 0;
    if (m->face_count != d->nf)
        return tt_error(ctx, TT_ERR_USAGE, "self-intersections: the mesh has %zu faces, the index %zu",
                        m->face_count, d->nf);
    tt_mesh before = *m;
    before.points = (double *)d->from;
    for (size_t f = 0; f < d->nf; f++) {
        if (dirty && !dirty[f])
            continue;
        if (!SELFINT_OWN_SPLIT && face_self_folds(m, f) && !face_self_folds(&before, f)) {
            if (pairs && *count < max_pairs)
                pairs[2 * *count] = pairs[2 * *count + 1] = (uint32_t)f;
            (*count)++;
        }
        uint32_t tf[4][3]; /* f's triangles now, once for all its candidates */
        int ntf = face_tris_split(m, f, tf, NULL, SELFINT_OWN_SPLIT);
        const double *bf = d->box + 6 * f;
        size_t l[3], u[3];
        for (int k = 0; k < 3; k++)
            l[k] = delta_cell(d, k, bf[k]), u[k] = delta_cell(d, k, bf[3 + k]);
        for (size_t z = l[2]; z <= u[2]; z++)
            for (size_t y = l[1]; y <= u[1]; y++)
                for (size_t x = l[0]; x <= u[0]; x++) {
                    size_t c = (z * d->dim[1] + y) * d->dim[0] + x;
                    for (size_t i = d->start[c]; i < d->start[c + 1]; i++) {
                        uint32_t g = d->cellf[i];
                        if (g == f || (g < f && (!dirty || dirty[g])))
                            continue; /* the pair is met from its smaller dirty face */
                        const double *bg = d->box + 6 * (size_t)g;
                        if (bf[0] > bg[3] || bg[0] > bf[3] || bf[1] > bg[4] || bg[1] > bf[4] ||
                            bf[2] > bg[5] || bg[2] > bf[5])
                            continue;
                        /* once: in the cell of the overlap's low corner */
                        if (delta_cell(d, 0, bf[0] > bg[0] ? bf[0] : bg[0]) != x ||
                            delta_cell(d, 1, bf[1] > bg[1] ? bf[1] : bg[1]) != y ||
                            delta_cell(d, 2, bf[2] > bg[2] ? bf[2] : bg[2]) != z)
                            continue;
                        uint32_t tg[4][3];
                        int ntg = face_tris_split(m, g, tg, NULL, SELFINT_OWN_SPLIT), meet = 0;
                        for (int a = 0; a < ntf && !meet; a++)
                            for (int b = 0; b < ntg && !meet; b++)
                                meet = tri_tri(m->points, tf[a], tg[b]);
                        if (meet && !faces_meet(&before, f, g)) {
                            if (pairs && *count < max_pairs) {
                                pairs[2 * *count] = (uint32_t)(f < g ? f : g);
                                pairs[2 * *count + 1] = (uint32_t)(f < g ? g : f);
                            }
                            (*count)++;
                        }
                    }
                }
    }
    return TT_OK;
}
