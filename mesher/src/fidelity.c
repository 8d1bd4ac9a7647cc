/* The fidelity measure: the distance of a mesh's vertices to the ideal surface
 * relative to the local radius, tube and joint vertices apart (tubetree/fit.h). */
#include "fit_internal.h"

#include <math.h>
#include <string.h>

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

void fit_bins_add(fit_bins *b, double d, const tt_ideal_info *info, double zone)
{
    double r = info->radius > 0 ? info->radius : 1.0, e = fabs(d) / r;
    if (fit_is_joint(info, zone)) {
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

void fit_bins_finish(fit_bins *b, tt_fidelity *f)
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

void fit_bins_free(tt_context *ctx, fit_bins *b)
{
    tt_free(ctx, b->tube);
    tt_free(ctx, b->joint);
    b->tube = b->joint = NULL;
}

tt_status fit_bins_init(tt_context *ctx, fit_bins *b, size_t n)
{
    memset(b, 0, sizeof *b);
    b->tube = tt_calloc(ctx, n ? n : 1, sizeof(float));
    b->joint = tt_calloc(ctx, n ? n : 1, sizeof(float));
    if (!b->tube || !b->joint) {
        fit_bins_free(ctx, b); /* leaves b empty: the caller frees it again */
        return tt_error(ctx, TT_ERR_NOMEM, "the fit: out of memory for %zu distances", n);
    }
    return TT_OK;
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
    fit_bins b;
    st = fit_bins_init(ctx, &b, mesh->point_count);
    if (!st) {
        for (size_t i = 0; i < mesh->point_count; i++) {
            tt_ideal_info info;
            double d = tt_ideal_distance(ideal, &mesh->points[3 * i], &info);
            fit_bins_add(&b, d, &info, joint_zone);
        }
        fit_bins_finish(&b, out);
        fit_bins_free(ctx, &b);
    }
    tt_ideal_destroy(ideal);
    return st;
}
