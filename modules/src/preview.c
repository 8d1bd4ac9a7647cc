/* preview.png: the surface over a maximum-intensity projection of the CT,
 * drawn by our own small rasterizer, written with libspng.  No display.
 *
 * View: coronal, seen from the front (the viewer stands anterior, looks
 * posterior along +y of LPS).  Picture columns run along +x (patient's left,
 * so the patient's right is on the left of the picture, as radiologists
 * expect), rows along -z (head at the top).  Square pixels in millimetres.
 *
 * Projection (shear-warp, exact in physical space for any direction cosines):
 *   pick the index axis c most aligned with y; the other two (a, b) span
 *   the slices.  Write p_xz = o_xz + A [ia ib]^T + d ic (A: the x,z rows of
 *   direction*spacing for a,b; d: the same for c).  In base coordinates
 *   (u v)^T = A^-1 (p_xz - o_xz) every slice ic is the base grid shifted by
 *   -ic * s, s = A^-1 d, so the maximum along y is the maximum over slices of
 *   the shifted slices: a constant bilinear shift per slice, then one 2-D
 *   affine warp (bilinear) to the picture.  A is invertible because
 *   |det A| = |y component of axis c| >= 1/sqrt(3) for orthonormal axes.
 *
 * Surface: orthographic onto the same picture, z-buffered (nearest = smallest
 * y), flat Lambert shading per triangle (two-sided), blended over the
 * projection with the silhouette outlined opaque. */
#include "tubetree/modules.h"

#include <float.h>
#include <math.h>
#include <spng.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define BACKGROUND (-1e30f)
#define MIN_SIDE 512.0
#define PANEL_GAP 4u /* dark columns between the two panels */

void tt_preview_options_default(tt_preview_options *opt)
{
    memset(opt, 0, sizeof *opt);
    opt->max_size = 1024;
    opt->window_center = 350.0;
    opt->window_width = 1000.0;
    opt->color[0] = 235;
    opt->color[1] = 90;
    opt->color[2] = 60;
    opt->opacity = 0.55;
    opt->outline = 1;
    opt->margin_mm = 10.0;
    opt->annotate = 1;
    opt->side_by_side = 1;
}

/* ---- geometry of the volume ------------------------------------------- */

typedef struct proj_axes {
    int a, b, c;         /* index axes: a,b span the base grid, c is projected */
    double ainv[4];      /* A^-1, row-major */
    double s[2];         /* A^-1 d: base shift per slice of c */
    double o[2];         /* origin x, z */
} proj_axes;

static double mat(const tt_volume *v, int r, int k) { return v->direction[3 * r + k] * v->spacing[k]; }

static int axes_for(const tt_volume *v, proj_axes *p)
{
    int c = 0;
    for (int k = 1; k < 3; k++)
        if (fabs(v->direction[3 + k]) > fabs(v->direction[3 + c]))
            c = k;
    int a = c == 0 ? 1 : 0, b = c == 2 ? 1 : 2;
    double A00 = mat(v, 0, a), A01 = mat(v, 0, b), A10 = mat(v, 2, a), A11 = mat(v, 2, b);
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
    double d0 = mat(v, 0, c), d1 = mat(v, 2, c);
    p->s[0] = p->ainv[0] * d0 + p->ainv[1] * d1;
    p->s[1] = p->ainv[2] * d0 + p->ainv[3] * d1;
    /* direction cosines read from DICOM carry float noise: a shift of less
     * than a thousandth of a voxel over the whole volume is no shift */
    double nc = (double)v->dim[c];
    for (int i = 0; i < 2; i++)
        if (fabs(p->s[i]) * nc < 1e-3)
            p->s[i] = 0.0;
    p->o[0] = v->origin[0];
    p->o[1] = v->origin[2];
    return 0;
}

static tt_status check_volume(tt_context *ctx, const tt_volume *v)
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

/* ---- layout ------------------------------------------------------------- */

static void grow_box(double box[4], double x, double z)
{
    if (x < box[0]) box[0] = x;
    if (x > box[1]) box[1] = x;
    if (z < box[2]) box[2] = z;
    if (z > box[3]) box[3] = z;
}

tt_status tt_preview_layout_for(tt_context *ctx, const tt_volume *vol, const tt_mesh *surface,
                                const tt_preview_options *opt, tt_preview_layout *layout)
{
    tt_preview_options def;
    if (!opt) {
        tt_preview_options_default(&def);
        opt = &def;
    }
    memset(layout, 0, sizeof *layout);
    if (opt->max_size < 16 || opt->max_size > 16384)
        return tt_error(ctx, TT_ERR_USAGE, "preview: max_size %u outside 16..16384", opt->max_size);
    double box[4] = {INFINITY, -INFINITY, INFINITY, -INFINITY}; /* xmin xmax zmin zmax */
    double finest = INFINITY;
    if (vol) {
        tt_status st = check_volume(ctx, vol);
        if (st)
            return st;
        proj_axes p;
        if (axes_for(vol, &p) != 0)
            return tt_error(ctx, TT_ERR_INVALID, "preview: volume direction matrix is singular");
        for (int corner = 0; corner < 8; corner++) {
            double idx[3], x = vol->origin[0], z = vol->origin[2];
            for (int k = 0; k < 3; k++)
                idx[k] = (corner >> k & 1) ? (double)vol->dim[k] - 0.5 : -0.5;
            for (int k = 0; k < 3; k++) {
                x += mat(vol, 0, k) * idx[k];
                z += mat(vol, 2, k) * idx[k];
            }
            grow_box(box, x, z);
        }
        finest = fmin(vol->spacing[p.a], vol->spacing[p.b]);
    } else {
        if (!surface || surface->point_count == 0)
            return tt_error(ctx, TT_ERR_USAGE, "preview: neither a volume nor a surface to draw");
        for (size_t i = 0; i < surface->point_count; i++) {
            const double *q = surface->points + 3 * i;
            if (isfinite(q[0]) && isfinite(q[1]) && isfinite(q[2]))
                grow_box(box, q[0], q[2]);
        }
        if (!(box[0] <= box[1]))
            return tt_error(ctx, TT_ERR_INVALID, "preview: the surface has no finite point");
        double m = opt->margin_mm > 0 && isfinite(opt->margin_mm) ? opt->margin_mm : 0.0;
        if (box[1] - box[0] + 2 * m <= 0 && box[3] - box[2] + 2 * m <= 0)
            m = 1.0;
        box[0] -= m;
        box[1] += m;
        box[2] -= m;
        box[3] += m;
        finest = 0.0;
    }
    /* voxel-sized pixels, but never a picture smaller than MIN_SIDE (a person
     * must see it at a glance) nor larger than max_size */
    double ex = box[1] - box[0], ez = box[3] - box[2], longest = fmax(ex, ez);
    double mm = fmin(finest, longest / MIN_SIDE);
    mm = fmax(mm, longest / (double)opt->max_size);
    if (!(mm > 0) || !isfinite(mm))
        return tt_error(ctx, TT_ERR_INVALID, "preview: empty or infinite extent");
    double w = ceil(ex / mm - 1e-9), h = ceil(ez / mm - 1e-9);
    layout->width = (unsigned)fmax(1.0, fmin(w, (double)opt->max_size));
    layout->height = (unsigned)fmax(1.0, fmin(h, (double)opt->max_size));
    layout->mm_per_pixel = mm;
    /* centre the picture on the box */
    layout->x0 = 0.5 * (box[0] + box[1]) - 0.5 * layout->width * mm;
    layout->z0 = 0.5 * (box[2] + box[3]) + 0.5 * layout->height * mm;
    layout->picture_width = layout->width;
    if (vol && surface && surface->face_count && opt->side_by_side) {
        layout->overlay_x = layout->width + PANEL_GAP;
        layout->picture_width = 2 * layout->width + PANEL_GAP;
    }
    return TT_OK;
}

/* ---- maximum-intensity projection ------------------------------------- */

typedef struct base_grid {
    float *v;           /* [nu * nv], BACKGROUND where no voxel projects */
    long umin, vmin;
    size_t nu, nv;
} base_grid;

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

static tt_status project_mip(tt_context *ctx, const tt_volume *vol, const proj_axes *p,
                             base_grid *g)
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
        g->v[i] = BACKGROUND;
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
        for (long iv = vlo; iv <= vhi; iv++) {
            const float *r0 = slice + (size_t)(iv + ib0) * sb;
            float *out = g->v + (size_t)iv * g->nu;
            if (fa == 0 && fb == 0) {
                for (long iu = ulo; iu <= uhi; iu++) {
                    float x = r0[(size_t)(iu + ia0) * sa];
                    if (x > out[iu])
                        out[iu] = x;
                }
            } else {
                const float *r1 = fb > 0 ? r0 + sb : r0;
                size_t da = fa > 0 ? sa : 0;
                for (long iu = ulo; iu <= uhi; iu++) {
                    size_t k = (size_t)(iu + ia0) * sa;
                    float x = w00 * r0[k] + w10 * r0[k + da] + w01 * r1[k] + w11 * r1[k + da];
                    if (x > out[iu])
                        out[iu] = x;
                }
            }
        }
    }
    return TT_OK;
}

/* 0.5 / 99.5 percentiles of the projected values (auto window). */
static void auto_window(const base_grid *g, double *lo, double *hi)
{
    float mn = FLT_MAX, mx = -FLT_MAX;
    size_t n = g->nu * g->nv, valid = 0;
    for (size_t i = 0; i < n; i++)
        if (g->v[i] > BACKGROUND) {
            if (g->v[i] < mn) mn = g->v[i];
            if (g->v[i] > mx) mx = g->v[i];
            valid++;
        }
    if (valid == 0 || !(mx > mn)) {
        *lo = valid ? mn - 1.0 : 0.0;
        *hi = valid ? mx + 1.0 : 1.0;
        return;
    }
    enum { BINS = 4096 };
    static const double qlo = 0.005, qhi = 0.995;
    size_t hist[BINS] = {0};
    double scale = (BINS - 1) / ((double)mx - mn);
    for (size_t i = 0; i < n; i++)
        if (g->v[i] > BACKGROUND)
            hist[(size_t)((g->v[i] - mn) * scale)]++;
    size_t acc = 0, want_lo = (size_t)(qlo * valid), want_hi = (size_t)(qhi * valid);
    int blo = 0, bhi = BINS - 1, have_lo = 0;
    for (int b = 0; b < BINS; b++) {
        acc += hist[b];
        if (!have_lo && acc > want_lo) {
            blo = b;
            have_lo = 1;
        }
        if (acc >= want_hi) {
            bhi = b;
            break;
        }
    }
    *lo = mn + blo / scale;
    *hi = mn + (bhi + 1) / scale;
}

static float grid_at(const base_grid *g, long u, long v, float lo)
{
    if (u < 0 || v < 0 || u >= (long)g->nu || v >= (long)g->nv)
        return lo;
    float x = g->v[(size_t)v * g->nu + (size_t)u];
    return x < lo ? lo : x;
}

/* Warp the base grid into the picture as 8-bit gray. */
static void warp_to_picture(const base_grid *g, const proj_axes *p, const tt_preview_layout *L,
                            double wlo, double whi, unsigned char *gray)
{
    double mm = L->mm_per_pixel;
    float lo = (float)wlo;
    double scale = 255.0 / (whi - wlo);
    for (unsigned row = 0; row < L->height; row++) {
        double Z = L->z0 - (row + 0.5) * mm - p->o[1];
        for (unsigned col = 0; col < L->width; col++) {
            double X = L->x0 + (col + 0.5) * mm - p->o[0];
            double u = p->ainv[0] * X + p->ainv[1] * Z - (double)g->umin;
            double v = p->ainv[2] * X + p->ainv[3] * Z - (double)g->vmin;
            double fu = floor(u), fv = floor(v);
            long iu = (long)fu, iv = (long)fv;
            double tu = u - fu, tv = v - fv;
            double x = (1 - tu) * (1 - tv) * grid_at(g, iu, iv, lo) +
                       tu * (1 - tv) * grid_at(g, iu + 1, iv, lo) +
                       (1 - tu) * tv * grid_at(g, iu, iv + 1, lo) + tu * tv * grid_at(g, iu + 1, iv + 1, lo);
            double y = (x - wlo) * scale;
            gray[(size_t)row * L->width + col] =
                (unsigned char)(y <= 0 ? 0 : y >= 255 ? 255 : (int)(y + 0.5));
        }
    }
}

/* ---- surface ------------------------------------------------------------ */

typedef struct raster {
    unsigned w, h;
    float *depth; /* INFINITY = empty */
    float *shade; /* 0..1 Lambert factor of the nearest triangle */
} raster;

static void draw_triangle(raster *R, const float *P, const double *Q, uint32_t i0, uint32_t i1,
                          uint32_t i2)
{
    const float *a = P + 3 * (size_t)i0, *b = P + 3 * (size_t)i1, *c = P + 3 * (size_t)i2;
    if (!(isfinite(a[0]) && isfinite(b[0]) && isfinite(c[0])))
        return;
    /* edge functions in picture space; area sign gives the winding */
    double area = (double)(b[0] - a[0]) * (c[1] - a[1]) - (double)(b[1] - a[1]) * (c[0] - a[0]);
    if (area == 0.0 || !isfinite(area))
        return;
    double fxmin = fmin(a[0], fmin(b[0], c[0])), fxmax = fmax(a[0], fmax(b[0], c[0]));
    double fymin = fmin(a[1], fmin(b[1], c[1])), fymax = fmax(a[1], fmax(b[1], c[1]));
    if (fxmax < 0 || fymax < 0 || fxmin > R->w - 1.0 || fymin > R->h - 1.0)
        return;
    long x0 = (long)ceil(fmax(fxmin, 0.0)), x1 = (long)floor(fmin(fxmax, R->w - 1.0));
    long y0 = (long)ceil(fmax(fymin, 0.0)), y1 = (long)floor(fmin(fymax, R->h - 1.0));
    if (x0 > x1 || y0 > y1)
        return;
    /* flat two-sided Lambert shade from the 3-D face normal; light from the
     * viewer's side (anterior), a little from above and from the picture's left */
    const double *A = Q + 3 * (size_t)i0, *B = Q + 3 * (size_t)i1, *C = Q + 3 * (size_t)i2;
    double e1[3] = {B[0] - A[0], B[1] - A[1], B[2] - A[2]};
    double e2[3] = {C[0] - A[0], C[1] - A[1], C[2] - A[2]};
    double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                   e1[0] * e2[1] - e1[1] * e2[0]};
    double nl = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    static const double light[3] = {-0.3713907, -0.8356290, 0.4045199}; /* unit */
    double lam = nl > 0 ? fabs(n[0] * light[0] + n[1] * light[1] + n[2] * light[2]) / nl : 0.0;
    float shade = (float)(0.22 + 0.78 * lam);
    double inv = 1.0 / area;
    for (long y = y0; y <= y1; y++) {
        double py = (double)y;
        for (long x = x0; x <= x1; x++) {
            double px = (double)x;
            double w0 = ((double)(c[0] - b[0]) * (py - b[1]) - (double)(c[1] - b[1]) * (px - b[0])) * inv;
            double w1 = ((double)(a[0] - c[0]) * (py - c[1]) - (double)(a[1] - c[1]) * (px - c[0])) * inv;
            double w2 = 1.0 - w0 - w1;
            if (w0 < 0 || w1 < 0 || w2 < 0)
                continue;
            float z = (float)(w0 * a[2] + w1 * b[2] + w2 * c[2]);
            size_t k = (size_t)y * R->w + (size_t)x;
            if (z < R->depth[k]) {
                R->depth[k] = z;
                R->shade[k] = shade;
            }
        }
    }
}

static tt_status rasterize(tt_context *ctx, const tt_mesh *m, const tt_preview_layout *L,
                           raster *R)
{
    size_t np = m->point_count;
    if (m->face_count && m->face_size != 3 && m->face_size != 4)
        return tt_error(ctx, TT_ERR_INVALID, "preview: faces of %u vertices (want 3 or 4)",
                        m->face_size);
    float *P = tt_calloc(ctx, np ? 3 * np : 1, sizeof(float));
    if (!P)
        return tt_error(ctx, TT_ERR_NOMEM, "preview: out of memory for %zu points", np);
    double inv = 1.0 / L->mm_per_pixel;
    for (size_t i = 0; i < np; i++) {
        const double *q = m->points + 3 * i;
        P[3 * i] = (float)((q[0] - L->x0) * inv - 0.5);
        P[3 * i + 1] = (float)((L->z0 - q[2]) * inv - 0.5);
        P[3 * i + 2] = (float)q[1];
        if (!(isfinite(q[0]) && isfinite(q[1]) && isfinite(q[2])))
            P[3 * i] = NAN;
    }
    unsigned fs = m->face_size;
    for (size_t f = 0; f < m->face_count; f++) {
        const uint32_t *v = m->faces + (size_t)fs * f;
        for (unsigned k = 0; k < fs; k++)
            if (v[k] >= np) {
                tt_free(ctx, P);
                return tt_error(ctx, TT_ERR_INVALID,
                                "preview: face %zu refers to point %u of %zu", f, v[k], np);
            }
        draw_triangle(R, P, m->points, v[0], v[1], v[2]);
        if (fs == 4)
            draw_triangle(R, P, m->points, v[0], v[2], v[3]);
    }
    tt_free(ctx, P);
    return TT_OK;
}

static int covered(const raster *R, long x, long y)
{
    if (x < 0 || y < 0 || x >= (long)R->w || y >= (long)R->h)
        return 0;
    return isfinite(R->depth[(size_t)y * R->w + (size_t)x]);
}

/* ---- putting it together ------------------------------------------------ */

static void compose(const unsigned char *gray, const raster *R, const tt_preview_options *opt,
                    int have_volume, unsigned char *rgb)
{
    double alpha = have_volume ? fmin(fmax(opt->opacity, 0.0), 1.0) : 1.0;
    for (unsigned y = 0; y < R->h; y++)
        for (unsigned x = 0; x < R->w; x++) {
            size_t k = (size_t)y * R->w + x;
            double base[3];
            if (gray)
                base[0] = base[1] = base[2] = gray[k];
            else { /* surface only: a dark, slightly blue background */
                base[0] = 18;
                base[1] = 20;
                base[2] = 28;
            }
            double out[3] = {base[0], base[1], base[2]};
            if (isfinite(R->depth[k])) {
                int edge = opt->outline && have_volume &&
                           !(covered(R, (long)x - 1, y) && covered(R, (long)x + 1, y) &&
                             covered(R, x, (long)y - 1) && covered(R, x, (long)y + 1));
                for (int c = 0; c < 3; c++) {
                    double s = opt->color[c] * (double)R->shade[k];
                    out[c] = edge ? opt->color[c] : (1 - alpha) * base[c] + alpha * s;
                }
            }
            for (int c = 0; c < 3; c++)
                rgb[3 * k + c] = (unsigned char)(out[c] < 0 ? 0 : out[c] > 255 ? 255 : out[c] + 0.5);
        }
}

/* ---- orientation letters and a scale bar -------------------------------- */

/* 5 x 7 glyphs, rows top to bottom, bit 4 = leftmost column. */
static const unsigned char *glyph(char c)
{
    static const unsigned char digits[10][7] = {
        {0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E}, {0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E},
        {0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F}, {0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E},
        {0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02}, {0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E},
        {0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E}, {0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08},
        {0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E}, {0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C}};
    static const unsigned char R[7] = {0x1E, 0x11, 0x11, 0x1E, 0x14, 0x12, 0x11};
    static const unsigned char L[7] = {0x10, 0x10, 0x10, 0x10, 0x10, 0x10, 0x1F};
    static const unsigned char m[7] = {0x00, 0x00, 0x1A, 0x15, 0x15, 0x11, 0x11};
    static const unsigned char blank[7] = {0};
    if (c >= '0' && c <= '9')
        return digits[c - '0'];
    return c == 'R' ? R : c == 'L' ? L : c == 'm' ? m : blank;
}

/* A panel of a picture: its pixels are rgb[3 * (y * stride + x0 + x)], x < w. */
typedef struct panel {
    unsigned char *rgb;
    unsigned stride, x0, w, h;
} panel;

static void put_px(const panel *P, long x, long y, unsigned char v)
{
    if (x < 0 || y < 0 || x >= (long)P->w || y >= (long)P->h)
        return;
    unsigned char *p = P->rgb + 3 * ((size_t)y * P->stride + P->x0 + (size_t)x);
    p[0] = p[1] = p[2] = v;
}

/* Light text with a dark shadow, `scale` pixels per font pixel; returns its width. */
static long draw_text(const panel *P, long x, long y, int scale, const char *text, int pass)
{
    long cx = x;
    for (const char *t = text; *t; t++, cx += 6 * scale) {
        const unsigned char *g = glyph(*t);
        for (int r = 0; r < 7; r++)
            for (int c = 0; c < 5; c++)
                if (g[r] >> (4 - c) & 1)
                    for (int dy = 0; dy < scale; dy++)
                        for (int dx = 0; dx < scale; dx++) {
                            long px = cx + c * scale + dx, py = y + r * scale + dy;
                            if (pass == 0) /* shadow first, one font pixel down-right */
                                put_px(P, px + 1, py + 1, 0);
                            else
                                put_px(P, px, py, 235);
                        }
    }
    return cx - x;
}

/* "R" top left and "L" top right (the patient's sides); with `bar`, a scale
 * bar of a round length (about a fifth of the width) bottom left. */
static void annotate(const panel *P, const tt_preview_layout *L, int bar_too)
{
    unsigned w = P->w, h = P->h;
    int s = w >= 700 ? 3 : w >= 300 ? 2 : 1;
    long pad = 4 * s;
    static const double lengths[] = {1, 2, 5, 10, 20, 50, 100, 200, 500};
    double want = 0.2 * w * L->mm_per_pixel, bar = lengths[0];
    for (size_t i = 0; i < sizeof lengths / sizeof lengths[0]; i++)
        if (lengths[i] <= want)
            bar = lengths[i];
    long bar_px = (long)(bar / L->mm_per_pixel + 0.5);
    char label[16];
    snprintf(label, sizeof label, "%d mm", (int)bar);
    long text_h = 7 * s;
    for (int pass = 0; pass < 2; pass++) {
        draw_text(P, pad, pad, s, "R", pass);
        draw_text(P, (long)w - pad - 5 * s, pad, s, "L", pass);
        if (!bar_too)
            continue;
        long y0 = (long)h - pad - 2 * s;
        for (long y = y0; y < y0 + 2 * s; y++)
            for (long x = pad; x < pad + bar_px; x++)
                put_px(P, x + (pass == 0), y + (pass == 0), pass ? 235 : 0);
        draw_text(P, pad, y0 - 2 * s - text_h, s, label, pass);
    }
}

tt_status tt_render_preview_rgb(tt_context *ctx, const tt_volume *vol, const tt_mesh *surface,
                                const tt_preview_options *opt, unsigned char **rgb_out,
                                tt_preview_layout *layout)
{
    *rgb_out = NULL;
    tt_preview_options def;
    if (!opt) {
        tt_preview_options_default(&def);
        opt = &def;
    }
    if (surface && surface->point_count && !surface->points)
        return tt_error(ctx, TT_ERR_INVALID, "preview: surface has points but no coordinates");
    tt_preview_layout L;
    tt_status st = tt_preview_layout_for(ctx, vol, surface, opt, &L);
    if (st)
        return st;
    size_t npix = (size_t)L.width * L.height;
    unsigned char *gray = NULL, *rgb = NULL;
    raster R = {L.width, L.height, NULL, NULL};
    base_grid g = {0};
    if (vol) {
        proj_axes p;
        axes_for(vol, &p); /* checked by the layout */
        st = project_mip(ctx, vol, &p, &g);
        if (st)
            goto done;
        double lo, hi;
        if (opt->window_width > 0 && isfinite(opt->window_width) && isfinite(opt->window_center)) {
            lo = opt->window_center - 0.5 * opt->window_width;
            hi = opt->window_center + 0.5 * opt->window_width;
        } else
            auto_window(&g, &lo, &hi);
        gray = tt_alloc(ctx, npix);
        if (!gray) {
            st = tt_error(ctx, TT_ERR_NOMEM, "preview: out of memory");
            goto done;
        }
        warp_to_picture(&g, &p, &L, lo, hi, gray);
    }
    R.depth = tt_alloc(ctx, npix * sizeof(float));
    R.shade = tt_calloc(ctx, npix, sizeof(float));
    rgb = tt_alloc(ctx, 3 * npix);
    if (!R.depth || !R.shade || !rgb) {
        st = tt_error(ctx, TT_ERR_NOMEM, "preview: out of memory for a %ux%u picture", L.width,
                      L.height);
        goto done;
    }
    for (size_t i = 0; i < npix; i++)
        R.depth[i] = INFINITY;
    if (surface && surface->face_count) {
        st = rasterize(ctx, surface, &L, &R);
        if (st)
            goto done;
    }
    compose(gray, &R, opt, vol != NULL, rgb);
    if (L.overlay_x) { /* side by side: [projection | gap | projection + surface] */
        unsigned char *pic = tt_alloc(ctx, (size_t)3 * L.picture_width * L.height);
        if (!pic) {
            st = tt_error(ctx, TT_ERR_NOMEM, "preview: out of memory for a %ux%u picture",
                          L.picture_width, L.height);
            goto done;
        }
        for (unsigned y = 0; y < L.height; y++) {
            unsigned char *row = pic + (size_t)3 * L.picture_width * y;
            for (unsigned x = 0; x < L.width; x++)
                row[3 * x] = row[3 * x + 1] = row[3 * x + 2] = gray[(size_t)y * L.width + x];
            memset(row + 3 * L.width, 12, (size_t)3 * PANEL_GAP);
            memcpy(row + 3 * L.overlay_x, rgb + (size_t)3 * L.width * y, (size_t)3 * L.width);
        }
        tt_free(ctx, rgb);
        rgb = pic;
    }
    if (opt->annotate) {
        panel left = {rgb, L.picture_width, 0, L.width, L.height};
        annotate(&left, &L, 1);
        if (L.overlay_x) {
            panel right = {rgb, L.picture_width, L.overlay_x, L.width, L.height};
            annotate(&right, &L, 0);
        }
    }
done:
    tt_free(ctx, g.v);
    tt_free(ctx, gray);
    tt_free(ctx, R.depth);
    tt_free(ctx, R.shade);
    if (st) {
        tt_free(ctx, rgb);
        return st;
    }
    *rgb_out = rgb;
    if (layout)
        *layout = L;
    return TT_OK;
}

tt_status tt_render_preview(tt_context *ctx, const tt_volume *vol, const tt_mesh *surface,
                            const tt_preview_options *opt, const char *path)
{
    unsigned char *rgb = NULL;
    tt_preview_layout L;
    tt_status st = tt_render_preview_rgb(ctx, vol, surface, opt, &rgb, &L);
    if (st)
        return st;
    tt_output out;
    st = tt_output_open(ctx, path, &out);
    if (st) {
        tt_free(ctx, rgb);
        return st;
    }
    spng_ctx *enc = spng_ctx_new(SPNG_CTX_ENCODER);
    int e = enc ? 0 : SPNG_EMEM;
    struct spng_ihdr ihdr = {L.picture_width, L.height, 8, SPNG_COLOR_TYPE_TRUECOLOR, 0, 0, 0};
    char desc[256];
    snprintf(desc, sizeof desc,
             "coronal view from anterior; %s %u; panel pixel (col,row) centre at LPS"
             " x = %.6g + (col+0.5)*%.6g, z = %.6g - (row+0.5)*%.6g mm",
             L.overlay_x ? "projection left, with the surface from column"
                         : "one panel from column",
             L.overlay_x, L.x0, L.mm_per_pixel, L.z0, L.mm_per_pixel);
    struct spng_text text[2];
    memset(text, 0, sizeof text);
    snprintf(text[0].keyword, sizeof text[0].keyword, "Software");
    text[0].type = SPNG_TEXT;
    text[0].text = (char *)"tubetree " TT_VERSION_STRING;
    text[0].length = strlen(text[0].text);
    snprintf(text[1].keyword, sizeof text[1].keyword, "Description");
    text[1].type = SPNG_TEXT;
    text[1].text = desc;
    text[1].length = strlen(desc);
    if (!e) e = spng_set_png_file(enc, (FILE *)out.file);
    if (!e) e = spng_set_ihdr(enc, &ihdr);
    if (!e) e = spng_set_text(enc, text, 2);
    if (!e) e = spng_set_option(enc, SPNG_IMG_COMPRESSION_LEVEL, 4);
    if (!e)
        e = spng_encode_image(enc, rgb, (size_t)3 * L.picture_width * L.height, SPNG_FMT_PNG,
                              SPNG_ENCODE_FINALIZE);
    spng_ctx_free(enc);
    tt_free(ctx, rgb);
    if (e) {
        tt_output_abort(&out);
        return tt_error(ctx, TT_ERR_IO, "%s: PNG encoding failed: %s", path, spng_strerror(e));
    }
    return tt_output_commit(&out);
}
