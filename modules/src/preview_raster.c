/* preview.png: the surface, drawn by a small rasterizer of our own.
 * Orthographic onto a view's picture, z-buffered (nearest by the view's
 * depth), shaded smoothly: the vertex normals (area weighted) are
 * interpolated across each triangle and lit two-sided (Lambert) from the
 * viewer's side, so a subdivided vessel looks round, not faceted. */
#include "preview_internal.h"

#include <math.h>

float *preview_vertex_normals(tt_context *ctx, const tt_mesh *m)
{
    size_t np = m->point_count;
    double *acc = tt_calloc(ctx, np ? 3 * np : 1, sizeof(double));
    float *out = tt_calloc(ctx, np ? 3 * np : 1, sizeof(float));
    if (!acc || !out) {
        tt_free(ctx, acc);
        tt_free(ctx, out);
        tt_error(ctx, TT_ERR_NOMEM, "preview: out of memory for %zu normals", np);
        return NULL;
    }
    unsigned fs = m->face_size;
    for (size_t f = 0; f < m->face_count; f++) {
        const uint32_t *v = m->faces + (size_t)fs * f;
        for (unsigned t = 0; t + 2 < fs; t++) { /* fan: (0,1,2), (0,2,3) */
            uint32_t i0 = v[0], i1 = v[t + 1], i2 = v[t + 2];
            if (i0 >= np || i1 >= np || i2 >= np)
                continue;
            const double *A = m->points + 3 * (size_t)i0, *B = m->points + 3 * (size_t)i1,
                         *C = m->points + 3 * (size_t)i2;
            double e1[3] = {B[0] - A[0], B[1] - A[1], B[2] - A[2]};
            double e2[3] = {C[0] - A[0], C[1] - A[1], C[2] - A[2]};
            double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                           e1[0] * e2[1] - e1[1] * e2[0]};
            if (!(isfinite(n[0]) && isfinite(n[1]) && isfinite(n[2])))
                continue;
            const uint32_t ids[3] = {i0, i1, i2};
            for (int k = 0; k < 3; k++)
                for (int c = 0; c < 3; c++)
                    acc[3 * (size_t)ids[k] + c] += n[c];
        }
    }
    for (size_t i = 0; i < np; i++) {
        const double *a = acc + 3 * i;
        double l = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
        for (int c = 0; c < 3; c++)
            out[3 * i + c] = l > 0 ? (float)(a[c] / l) : 0.0f;
    }
    tt_free(ctx, acc);
    return out;
}

static double lambert(const preview_view *V, const double n[3])
{
    double l = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (!(l > 0))
        return 0.22;
    double c = fabs(n[0] * V->light[0] + n[1] * V->light[1] + n[2] * V->light[2]) / l;
    return 0.22 + 0.78 * c;
}

/* P: picture coordinates (col, row, depth) per point; N: vertex normals. */
static void draw_triangle(preview_raster *R, const preview_view *V, const float *P,
                          const float *N, uint32_t i0, uint32_t i1, uint32_t i2)
{
    const float *a = P + 3 * (size_t)i0, *b = P + 3 * (size_t)i1, *c = P + 3 * (size_t)i2;
    if (!(isfinite(a[0]) && isfinite(b[0]) && isfinite(c[0])))
        return;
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
    const float *na = N + 3 * (size_t)i0, *nb = N + 3 * (size_t)i1, *nc = N + 3 * (size_t)i2;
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
                double n[3];
                for (int q = 0; q < 3; q++)
                    n[q] = w0 * na[q] + w1 * nb[q] + w2 * nc[q];
                R->depth[k] = z;
                R->shade[k] = (float)lambert(V, n);
            }
        }
    }
}

tt_status preview_rasterize(tt_context *ctx, const tt_mesh *m, const float *normals,
                            const preview_view *V, preview_raster *R)
{
    size_t np = m->point_count;
    if (m->face_count && m->face_size != 3 && m->face_size != 4)
        return tt_error(ctx, TT_ERR_INVALID, "preview: faces of %u vertices (want 3 or 4)",
                        m->face_size);
    float *P = tt_calloc(ctx, np ? 3 * np : 1, sizeof(float));
    if (!P)
        return tt_error(ctx, TT_ERR_NOMEM, "preview: out of memory for %zu points", np);
    double inv = 1.0 / V->mm;
    for (size_t i = 0; i < np; i++) {
        const double *q = m->points + 3 * i;
        P[3 * i] = (float)((q[V->h] - V->h0) * inv - 0.5);
        P[3 * i + 1] = (float)((V->z0 - q[2]) * inv - 0.5);
        P[3 * i + 2] = (float)(V->near_sign * q[V->d]);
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
        draw_triangle(R, V, P, normals, v[0], v[1], v[2]);
        if (fs == 4)
            draw_triangle(R, V, P, normals, v[0], v[2], v[3]);
    }
    tt_free(ctx, P);
    return TT_OK;
}

int preview_covered(const preview_raster *R, long x, long y)
{
    if (x < 0 || y < 0 || x >= (long)R->w || y >= (long)R->h)
        return 0;
    return isfinite(R->depth[(size_t)y * R->w + (size_t)x]);
}
