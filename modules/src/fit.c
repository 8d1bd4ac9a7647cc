/* The radius-exact fit (beyond the paper): after Catmull–Clark, move every
 * vertex along its normal onto the ideal surface (the union of round cones,
 * mesher's tt_ideal), fully on tube parts and with a smooth weight that falls
 * to zero near joints, where the subdivided surface is left to blend the
 * branches (the ideal union has a crease there that a smooth mesh should
 * not copy).
 *
 *   weight w(t) with t = distance to the nearest joint centre / its radius:
 *     joint_weight for t <= blend_start, 1 for t >= blend_end, smoothstep in
 *     between; 1 when the tree has no joint.  The step limit blends the same
 *     way from max_step_joint to max_step (tube parts need a few per cent of
 *     r; a larger limit there only lets vertices buried in a neighbouring
 *     branch jump out and through it).
 *   move: find the root t* of d(p + t·n) = 0 along the vertex normal n by
 *     a few Newton-like steps (t -= d, exact for a normal that is the
 *     surface gradient, as on tube parts), then move by w·t*, clamped to
 *     max_step × local radius.  Moving along the normal (never sideways)
 *     with a bounded, smoothly weighted step keeps the faces' order and
 *     orientation; the tests check no new self-intersections appear.
 * Vertices are independent: no vertex depends on a moved neighbour. */
#include "fit.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* 0 at (or closer than) blend start, 1 from blend end on, smoothstep between;
 * 1 without joints. */
static double tube_factor(const tt_ideal_info *info, double a, double b)
{
    if (!isfinite(info->joint_distance) || !(info->joint_radius > 0))
        return 1.0;
    double t = info->joint_distance / info->joint_radius;
    if (t <= a)
        return 0.0;
    if (t >= b)
        return 1.0;
    double x = (t - a) / (b - a);
    return x * x * (3.0 - 2.0 * x);
}

static int is_joint(const tt_ideal_info *info, double zone)
{
    return isfinite(info->joint_distance) && info->joint_distance < zone * info->joint_radius;
}

/* k-th smallest of v[0..n) (reorders v); iterative quickselect. */
static float select_kth(float *v, size_t n, size_t k)
{
    size_t lo = 0, hi = n - 1;
    while (lo < hi) {
        float pivot = v[lo + (hi - lo) / 2];
        size_t i = lo, j = hi;
        while (i <= j) {
            while (v[i] < pivot)
                i++;
            while (v[j] > pivot)
                j--;
            if (i <= j) {
                float t = v[i];
                v[i] = v[j], v[j] = t;
                i++;
                if (j == 0)
                    break;
                j--;
            }
        }
        if (k <= j)
            hi = j;
        else if (k >= i)
            lo = i;
        else
            return v[k];
    }
    return v[k];
}

static double p95(float *v, size_t n)
{
    if (n == 0)
        return 0.0;
    size_t k = (size_t)ceil(0.95 * (double)n) - 1;
    return select_kth(v, n, k < n ? k : n - 1);
}

/* Accumulates relative distances of vertices into tube/joint bins. */
typedef struct {
    float *tube, *joint;
    size_t nt, nj;
    double tube_signed, tube_max, joint_max;
} bins;

static void bins_add(bins *b, double d, const tt_ideal_info *info, double zone)
{
    double r = info->radius > 0 ? info->radius : 1.0, e = fabs(d) / r;
    if (is_joint(info, zone)) {
        b->joint[b->nj++] = (float)e;
        if (e > b->joint_max)
            b->joint_max = e;
    } else {
        b->tube[b->nt++] = (float)e;
        b->tube_signed += d / r;
        if (e > b->tube_max)
            b->tube_max = e;
    }
}

static void bins_finish(bins *b, tt_fidelity *f)
{
    memset(f, 0, sizeof *f);
    f->tube_vertices = b->nt;
    f->joint_vertices = b->nj;
    f->tube_mean_signed = b->nt ? b->tube_signed / (double)b->nt : 0.0;
    f->tube_max = b->tube_max;
    f->joint_max = b->joint_max;
    f->tube_p95 = p95(b->tube, b->nt);
    f->joint_p95 = p95(b->joint, b->nj);
    b->nt = b->nj = 0;
    b->tube_signed = b->tube_max = b->joint_max = 0;
}

static tt_status bins_init(tt_context *ctx, bins *b, size_t n)
{
    memset(b, 0, sizeof *b);
    b->tube = tt_calloc(ctx, n ? n : 1, sizeof(float));
    b->joint = tt_calloc(ctx, n ? n : 1, sizeof(float));
    if (!b->tube || !b->joint) {
        tt_free(ctx, b->tube);
        tt_free(ctx, b->joint);
        return tt_error(ctx, TT_ERR_NOMEM, "fit.c: out of memory for %zu distances", n);
    }
    return TT_OK;
}

static void bins_free(tt_context *ctx, bins *b)
{
    tt_free(ctx, b->tube);
    tt_free(ctx, b->joint);
}

tt_status tt_measure_fidelity(tt_context *ctx, const tt_mesh *mesh, const tt_tree *tree,
                              double joint_zone, tt_fidelity *out)
{
    if (!mesh || !tree || !out)
        return tt_error(ctx, TT_ERR_USAGE, "tt_measure_fidelity: mesh, tree and out are required");
    tt_ideal *ideal = NULL;
    tt_status st = tt_ideal_create(ctx, tree, &ideal);
    if (st)
        return st;
    bins b;
    st = bins_init(ctx, &b, mesh->point_count);
    if (!st) {
        for (size_t i = 0; i < mesh->point_count; i++) {
            tt_ideal_info info;
            double d = tt_ideal_distance(ideal, &mesh->points[3 * i], &info);
            bins_add(&b, d, &info, joint_zone);
        }
        bins_finish(&b, out);
        bins_free(ctx, &b);
    }
    tt_ideal_destroy(ideal);
    return st;
}

/* Root of f(t) = d(p + t n) on |t| <= limit, f(0) = d0: the first step is
 * t = -d0 (exact when n is the surface gradient); a sign change brackets the
 * root, which a few secant/bisection steps refine.  Without a sign change
 * within the limit: 0 (the vertex is left where it is). */
static double root_along_normal(const tt_ideal *ideal, const double p[3], const double n[3],
                                double d0, double limit, int iterations)
{
    double t0 = 0.0, f0 = d0;
    double t1 = -d0;
    if (t1 > limit)
        t1 = limit;
    if (t1 < -limit)
        t1 = -limit;
    double q[3] = {p[0] + t1 * n[0], p[1] + t1 * n[1], p[2] + t1 * n[2]};
    double f1 = tt_ideal_distance(ideal, q, NULL);
    if ((f1 > 0) == (f0 > 0) && f1 != 0.0) {
        /* not bracketed: try the far end of the allowed range */
        double t2 = d0 > 0 ? -limit : limit;
        if (t2 == t1)
            return fabs(f1) < fabs(f0) ? t1 : 0.0;
        q[0] = p[0] + t2 * n[0], q[1] = p[1] + t2 * n[1], q[2] = p[2] + t2 * n[2];
        double f2 = tt_ideal_distance(ideal, q, NULL);
        if ((f2 > 0) == (f0 > 0) && f2 != 0.0)
            return 0.0;
        t0 = t1, f0 = f1, t1 = t2, f1 = f2;
    }
    for (int it = 0; it < iterations + 2 && f1 != 0.0; it++) {
        /* secant inside the bracket, bisection when it would leave it */
        double t = t1 - f1 * (t1 - t0) / (f1 - f0);
        double lo = t0 < t1 ? t0 : t1, hi = t0 < t1 ? t1 : t0;
        if (!(t > lo && t < hi))
            t = 0.5 * (t0 + t1);
        q[0] = p[0] + t * n[0], q[1] = p[1] + t * n[1], q[2] = p[2] + t * n[2];
        double f = tt_ideal_distance(ideal, q, NULL);
        if ((f > 0) == (f0 > 0))
            t0 = t, f0 = f;
        else
            t1 = t, f1 = f;
    }
    return fabs(f0) < fabs(f1) ? t0 : t1;
}

tt_status tt_fit_ideal(tt_context *ctx, tt_mesh *mesh, const tt_tree *tree,
                       const tt_subdivide_options *opt, tt_subdivide_stats *s)
{
    if (!mesh->normals)
        return tt_error(ctx, TT_ERR_INTERNAL, "fit.c: the mesh has no normals to move along");
    tt_ideal *ideal = NULL;
    tt_status st = tt_ideal_create(ctx, tree, &ideal);
    if (st)
        return st;
    bins before, after;
    st = bins_init(ctx, &before, mesh->point_count);
    if (st) {
        tt_ideal_destroy(ideal);
        return st;
    }
    st = bins_init(ctx, &after, mesh->point_count);
    if (st) {
        bins_free(ctx, &before);
        tt_ideal_destroy(ideal);
        return st;
    }
    double zone = TT_JOINT_ZONE;
    size_t moved = 0;
    double max_step = 0.0;
    for (size_t i = 0; i < mesh->point_count; i++) {
        double *p = &mesh->points[3 * i];
        const float *nf = &mesh->normals[3 * i];
        double n[3] = {nf[0], nf[1], nf[2]};
        tt_ideal_info info;
        double d = tt_ideal_distance(ideal, p, &info);
        bins_add(&before, d, &info, zone);
        /* weight and step limit: fit_joint_weight / fit_max_step_joint at
         * joints, 1 / fit_max_step on tube parts, smoothly in between */
        double x = tube_factor(&info, opt->fit_blend_start, opt->fit_blend_end);
        double w = opt->fit_joint_weight + (1.0 - opt->fit_joint_weight) * x;
        double r = info.radius > 0 ? info.radius : 1.0;
        double limit = r * (opt->fit_max_step_joint + (opt->fit_max_step - opt->fit_max_step_joint) * x);
        if (w > 0.0 && (n[0] != 0.0 || n[1] != 0.0 || n[2] != 0.0) && d != 0.0) {
            double t = root_along_normal(ideal, p, n, d, limit, opt->fit_iterations) * w;
            if (t != 0.0) {
                double q[3] = {p[0] + t * n[0], p[1] + t * n[1], p[2] + t * n[2]};
                tt_ideal_info qi;
                double dq = tt_ideal_distance(ideal, q, &qi);
                if (fabs(dq) < fabs(d)) { /* only moves that bring the vertex closer */
                    memcpy(p, q, sizeof q);
                    d = dq, info = qi;
                    moved++;
                    if (fabs(t) / r > max_step)
                        max_step = fabs(t) / r;
                }
            }
        }
        bins_add(&after, d, &info, zone);
    }
    s->moved_vertices = moved;
    s->max_step = max_step;
    bins_finish(&before, &s->before_fit);
    bins_finish(&after, &s->after_fit);
    bins_free(ctx, &before);
    bins_free(ctx, &after);
    tt_ideal_destroy(ideal);
    return TT_OK;
}
