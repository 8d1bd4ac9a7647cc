/* preview.png: the maximum-intensity projection and its window.
 *
 * Projection (shear-warp, exact in physical space for any direction cosines):
 * for a view with picture axis h (LPS x or y) and depth axis d (y or x), pick
 * the index axis c most aligned with d; the other two (a, b) span the slices.
 * Write p_hz = o_hz + A [ia ib]^T + e ic (A: the h,z rows of
 * direction*spacing for a,b; e: the same for c).  In base coordinates
 * (u v)^T = A^-1 (p_hz - o_hz) every slice ic is the base grid shifted by
 * -ic * s, s = A^-1 e, so the maximum along d is the maximum over slices of
 * the shifted slices: a constant bilinear shift per slice, then one 2-D
 * affine warp (bilinear) to the picture.  A is invertible because
 * |det A| = |d component of axis c| >= 1/sqrt(3) for orthonormal axes.
 *
 * Window: from the vessel the surface models (preview_vessel_levels: the
 * volume sampled inside the surface), so a CTA, a bright MR angiogram and a
 * dim study all show their vessels bright and unsaturated; on CT, voxels far
 * brighter than the vessel (cortical bone, metal) are left out of the
 * projection so they do not flood it. */
#include "preview_internal.h"

#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

void preview_view_frontal(preview_view *v, const tt_preview_layout *L)
{
    static const double light[3] = {-0.3713907, -0.8356290, 0.4045199};
    memset(v, 0, sizeof *v);
    v->h = 0;
    v->d = 1;
    v->near_sign = 1.0;
    memcpy(v->light, light, sizeof light);
    v->h0 = L->x0;
    v->z0 = L->z0;
    v->mm = L->mm_per_pixel;
    v->w = L->width;
    v->hgt = L->height;
}

void preview_view_lateral(preview_view *v, const tt_preview_layout *L)
{
    /* the frontal light turned with the view: from the viewer (+x), a little
     * from above and from the picture's left (anterior, -y) */
    static const double light[3] = {0.8356290, -0.3713907, 0.4045199};
    memset(v, 0, sizeof *v);
    v->h = 1;
    v->d = 0;
    v->near_sign = -1.0;
    memcpy(v->light, light, sizeof light);
    v->h0 = L->y0;
    v->z0 = L->z0;
    v->mm = L->mm_per_pixel;
    v->w = L->lateral_width;
    v->hgt = L->height;
}

static double mat(const tt_volume *v, int r, int k) { return v->direction[3 * r + k] * v->spacing[k]; }

int preview_axes_for(const tt_volume *v, int h, int d, preview_axes *p)
{
    int c = 0;
    for (int k = 1; k < 3; k++)
        if (fabs(v->direction[3 * d + k]) > fabs(v->direction[3 * d + c]))
            c = k;
    int a = c == 0 ? 1 : 0, b = c == 2 ? 1 : 2;
    double A00 = mat(v, h, a), A01 = mat(v, h, b), A10 = mat(v, 2, a), A11 = mat(v, 2, b);
    double det = A00 * A11 - A01 * A10;
    if (!(fabs(det) > 1e-12 * fabs(v->spacing[a] * v->spacing[b])) || !isfinite(det))
        return -1;
    p->a = a;
    p->b = b;
    p->c = c;
    p->ainv[0] = A11 / det;
    p->ainv[1] = -A01 / det;
    p->ainv[2] = -A10 / det;
    p->ainv[3] = A00 / det;
    double e0 = mat(v, h, c), e1 = mat(v, 2, c);
    p->s[0] = p->ainv[0] * e0 + p->ainv[1] * e1;
    p->s[1] = p->ainv[2] * e0 + p->ainv[3] * e1;
    /* direction cosines read from DICOM carry float noise: a shift of less
     * than a thousandth of a voxel over the whole volume is no shift */
    double nc = (double)v->dim[c];
    for (int i = 0; i < 2; i++)
        if (fabs(p->s[i]) * nc < 1e-3)
            p->s[i] = 0.0;
    p->o[0] = v->origin[h];
    p->o[1] = v->origin[2];
    return 0;
}

tt_status preview_check_volume(tt_context *ctx, const tt_volume *v)
{
    for (int k = 0; k < 3; k++)
        if (v->dim[k] == 0 || !(v->spacing[k] > 0) || !isfinite(v->spacing[k]) ||
            !isfinite(v->origin[k]))
            return tt_error(ctx, TT_ERR_INVALID,
                            "preview: volume has invalid size, spacing or origin on axis %d", k);
    if (!v->data)
        return tt_error(ctx, TT_ERR_INVALID, "preview: volume has no voxel data");
    for (int k = 0; k < 9; k++)
        if (!isfinite(v->direction[k]))
            return tt_error(ctx, TT_ERR_INVALID, "preview: volume direction is not finite");
    return TT_OK;
}

static void split_shift(double base, long *i0, double *f)
{
    double fl = floor(base);
    double fr = base - fl;
    if (fr < 1e-6)
        fr = 0.0;
    else if (fr > 1.0 - 1e-6) {
        fl += 1.0;
        fr = 0.0;
    }
    *i0 = (long)fl;
    *f = fr;
}

/* Range of grid indices n (0 <= n < len) with n + off and, when two taps are
 * used, n + off + 1 inside [0, count). */
static void tap_range(long off, int two, size_t count, size_t len, long *lo, long *hi)
{
    long last = (long)count - 1 - (two ? 1 : 0);
    *lo = off < 0 ? -off : 0;
    *hi = last - off;
    if (*hi > (long)len - 1)
        *hi = (long)len - 1;
}

/* Bone dilated by BONE_DILATE_MM (at least one voxel, at most three, per
 * axis): the partial-volume rim of a bone is no brighter than the vessel, yet
 * it is bone. */
#define BONE_DILATE_MM 1.0

static void dilate_axis(unsigned char *m, const size_t dim[3], int axis, size_t reach,
                        unsigned char *line)
{
    size_t stride[3] = {1, dim[0], dim[0] * dim[1]};
    size_t n = dim[axis], st = stride[axis];
    int o1 = axis == 0 ? 1 : 0, o2 = axis == 2 ? 1 : 2;
    for (size_t j = 0; j < dim[o2]; j++)
        for (size_t i = 0; i < dim[o1]; i++) {
            unsigned char *base = m + i * stride[o1] + j * stride[o2];
            for (size_t k = 0; k < n; k++)
                line[k] = base[k * st];
            for (size_t k = 0; k < n; k++) {
                size_t lo = k > reach ? k - reach : 0, hi = k + reach < n ? k + reach : n - 1;
                unsigned char any = 0;
                for (size_t q = lo; q <= hi && !any; q++)
                    any = line[q];
                base[k * st] = any;
            }
        }
}

unsigned char *preview_bone_mask(tt_context *ctx, const tt_volume *vol, float cut)
{
    size_t n = tt_volume_voxel_count(vol);
    size_t longest = vol->dim[0] > vol->dim[1] ? vol->dim[0] : vol->dim[1];
    longest = longest > vol->dim[2] ? longest : vol->dim[2];
    unsigned char *m = tt_alloc(ctx, n), *line = tt_alloc(ctx, longest);
    if (!m || !line) {
        tt_free(ctx, m);
        tt_free(ctx, line);
        tt_error(ctx, TT_ERR_NOMEM, "preview: out of memory for the bone mask");
        return NULL;
    }
    for (size_t i = 0; i < n; i++)
        m[i] = vol->data[i] > cut;
    for (int a = 0; a < 3; a++) {
        double r = ceil(BONE_DILATE_MM / vol->spacing[a]);
        dilate_axis(m, vol->dim, a, (size_t)fmin(3.0, fmax(1.0, r)), line);
    }
    tt_free(ctx, line);
    return m;
}

static void keep_max(float *out, float x)
{
    if (x > *out)
        *out = x;
}

tt_status preview_project(tt_context *ctx, const tt_volume *vol, const preview_axes *p,
                          const unsigned char *bone, preview_grid *g)
{
    size_t na = vol->dim[p->a], nb = vol->dim[p->b], nc = vol->dim[p->c];
    size_t stride[3] = {1, vol->dim[0], vol->dim[0] * vol->dim[1]};
    size_t sa = stride[p->a], sb = stride[p->b], sc = stride[p->c];
    double last = (double)(nc - 1);
    double su = p->s[0] * last, sv = p->s[1] * last;
    g->umin = (long)floor(fmin(0.0, su));
    g->vmin = (long)floor(fmin(0.0, sv));
    long umax = (long)ceil((double)(na - 1) + fmax(0.0, su));
    long vmax = (long)ceil((double)(nb - 1) + fmax(0.0, sv));
    g->nu = (size_t)(umax - g->umin + 1);
    g->nv = (size_t)(vmax - g->vmin + 1);
    g->v = tt_calloc(ctx, g->nu * g->nv, sizeof(float));
    if (!g->v)
        return tt_error(ctx, TT_ERR_NOMEM, "preview: out of memory for a %zux%zu projection",
                        g->nu, g->nv);
    for (size_t i = 0; i < g->nu * g->nv; i++)
        g->v[i] = PREVIEW_BACKGROUND;
    const float *data = vol->data;
    for (size_t ic = 0; ic < nc; ic++) {
        /* grid index n = source index - off - frac, i.e. source = n + umin - s*ic */
        long ia0, ib0;
        double fa, fb;
        split_shift((double)g->umin - p->s[0] * (double)ic, &ia0, &fa);
        split_shift((double)g->vmin - p->s[1] * (double)ic, &ib0, &fb);
        long ulo, uhi, vlo, vhi;
        tap_range(ia0, fa > 0, na, g->nu, &ulo, &uhi);
        tap_range(ib0, fb > 0, nb, g->nv, &vlo, &vhi);
        const float *slice = data + ic * sc;
        float w00 = (float)((1 - fa) * (1 - fb)), w10 = (float)(fa * (1 - fb));
        float w01 = (float)((1 - fa) * fb), w11 = (float)(fa * fb);
        const unsigned char *bs = bone ? bone + ic * sc : NULL;
        for (long iv = vlo; iv <= vhi; iv++) {
            size_t row = (size_t)(iv + ib0) * sb;
            const float *r0 = slice + row;
            const unsigned char *b0 = bs ? bs + row : NULL;
            float *out = g->v + (size_t)iv * g->nu;
            if (fa == 0 && fb == 0) {
                for (long iu = ulo; iu <= uhi; iu++) {
                    size_t k = (size_t)(iu + ia0) * sa;
                    if (!b0 || !b0[k])
                        keep_max(&out[iu], r0[k]);
                }
            } else {
                size_t db = fb > 0 ? sb : 0;
                size_t da = fa > 0 ? sa : 0;
                const float *r1 = r0 + db;
                for (long iu = ulo; iu <= uhi; iu++) {
                    size_t k = (size_t)(iu + ia0) * sa;
                    if (b0 && (b0[k] | b0[k + da] | b0[k + db] | b0[k + da + db]))
                        continue;
                    keep_max(&out[iu], w00 * r0[k] + w10 * r0[k + da] + w01 * r1[k] +
                                           w11 * r1[k + da]);
                }
            }
        }
    }
    return TT_OK;
}

static int cmp_float(const void *a, const void *b)
{
    float x = *(const float *)a, y = *(const float *)b;
    return (x > y) - (x < y);
}

/* Quantile of a sample by a histogram over its range (4096 bins). */
static double quantile_of(const float *v, size_t n, double q)
{
    float mn = FLT_MAX, mx = -FLT_MAX;
    size_t valid = 0;
    for (size_t i = 0; i < n; i++)
        if (v[i] > PREVIEW_BACKGROUND) {
            mn = v[i] < mn ? v[i] : mn;
            mx = v[i] > mx ? v[i] : mx;
            valid++;
        }
    if (!valid)
        return NAN;
    if (!(mx > mn))
        return mn;
    enum { BINS = 4096 };
    size_t hist[BINS] = {0};
    double scale = (BINS - 1) / ((double)mx - mn);
    for (size_t i = 0; i < n; i++)
        if (v[i] > PREVIEW_BACKGROUND)
            hist[(size_t)((v[i] - mn) * scale)]++;
    size_t want = (size_t)(q * (double)valid), acc = 0;
    for (int b = 0; b < BINS; b++) {
        acc += hist[b];
        if (acc > want)
            return mn + (b + 0.5) / scale;
    }
    return mx;
}

double preview_grid_quantile(const preview_grid *g, double q)
{
    return quantile_of(g->v, g->nu * g->nv, q);
}

static float grid_at(const preview_grid *g, long u, long v, float lo)
{
    if (u < 0 || v < 0 || u >= (long)g->nu || v >= (long)g->nv)
        return lo;
    float x = g->v[(size_t)v * g->nu + (size_t)u];
    return x < lo ? lo : x;
}

void preview_warp(const preview_grid *g, const preview_axes *p, const preview_view *V,
                  double wlo, double whi, unsigned char *gray)
{
    float lo = (float)wlo;
    double scale = 255.0 / (whi - wlo);
    for (unsigned row = 0; row < V->hgt; row++) {
        double Z = V->z0 - (row + 0.5) * V->mm - p->o[1];
        for (unsigned col = 0; col < V->w; col++) {
            double X = V->h0 + (col + 0.5) * V->mm - p->o[0];
            double u = p->ainv[0] * X + p->ainv[1] * Z - (double)g->umin;
            double v = p->ainv[2] * X + p->ainv[3] * Z - (double)g->vmin;
            double fu = floor(u), fv = floor(v);
            long iu = (long)fu, iv = (long)fv;
            double tu = u - fu, tv = v - fv;
            double x = (1 - tu) * (1 - tv) * grid_at(g, iu, iv, lo) +
                       tu * (1 - tv) * grid_at(g, iu + 1, iv, lo) +
                       (1 - tu) * tv * grid_at(g, iu, iv + 1, lo) + tu * tv * grid_at(g, iu + 1, iv + 1, lo);
            double y = (x - wlo) * scale;
            gray[(size_t)row * V->w + col] =
                (unsigned char)(y <= 0 ? 0 : y >= 255 ? 255 : (int)(y + 0.5));
        }
    }
}

/* Rays of RAY_STEPS samples, RAY_STEP of the finest spacing apart, from at
 * most MAX_RAYS vertices (evenly strided). */
#define RAY_STEPS 8
#define RAY_STEP 0.5
#define MAX_RAYS 20000

int preview_vessel_levels(const tt_volume *vol, const tt_mesh *m, const float *normals,
                          double *q10, double *q50, double *q90)
{
    size_t np = m ? m->point_count : 0;
    if (!np || !normals)
        return -1;
    size_t stride = np > MAX_RAYS ? (np + MAX_RAYS - 1) / MAX_RAYS : 1;
    float *best = malloc((np / stride + 1) * sizeof(float));
    if (!best)
        return -1;
    double h = RAY_STEP * fmin(vol->spacing[0], fmin(vol->spacing[1], vol->spacing[2]));
    size_t n = 0;
    for (size_t i = 0; i < np; i += stride) {
        const double *q = m->points + 3 * i;
        const float *nv = normals + 3 * i;
        float top = PREVIEW_BACKGROUND;
        for (int s = 1; s <= RAY_STEPS; s++) {
            double p[3] = {q[0] - s * h * nv[0], q[1] - s * h * nv[1], q[2] - s * h * nv[2]};
            float x = tt_volume_sample_lps(vol, p, PREVIEW_BACKGROUND);
            if (isfinite(x) && x > top)
                top = x;
        }
        if (top > PREVIEW_BACKGROUND)
            best[n++] = top;
    }
    int ok = n >= 16;
    if (ok) {
        qsort(best, n, sizeof *best, cmp_float);
        *q10 = best[(size_t)(0.1 * (double)(n - 1))];
        *q50 = best[(n - 1) / 2];
        *q90 = best[(size_t)(0.9 * (double)(n - 1))];
    }
    free(best);
    return ok ? 0 : -1;
}

int preview_looks_ct(const tt_volume *vol)
{
    if (vol->meta && vol->meta->modality[0])
        return strcmp(vol->meta->modality, "CT") == 0;
    /* air: a share of the voxels (sampled) near -1000 */
    size_t n = tt_volume_voxel_count(vol), step = n > 100000 ? n / 100000 : 1, air = 0, seen = 0;
    for (size_t i = 0; i < n; i += step, seen++)
        air += vol->data[i] < -800.0f && vol->data[i] > -1200.0f;
    return seen && air * 100 >= seen; /* at least 1 % */
}
