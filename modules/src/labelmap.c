/* The surface voxelised on a volume's grid (tt_surface_labelmap): a voxel
 * is inside when a line through its centre along the grid's third index
 * axis crosses the surface an odd number of times below it.  Pure C. */
#include "tubetree/modules.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Crossings of the column lines (x + OX, y + OY, t) with triangle (a,b,c),
 * all in continuous index coordinates: pass 0 counts them per column into
 * cnt[col + 1], pass 1 stores their t at hits[cursor[col]++]. */
#define OX 1.234567e-4 /* a tiny irrational-looking offset: the lines miss */
#define OY 2.718281e-4 /* the mesh's vertices and edges                    */
static void cross(const double *a, const double *b, const double *c, size_t nx, size_t ny,
                  int pass, size_t *cnt, double *hits)
{
    double det = (b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1]);
    if (det == 0)
        return; /* parallel to the lines */
    double x0 = fmin(a[0], fmin(b[0], c[0])), x1 = fmax(a[0], fmax(b[0], c[0]));
    double y0 = fmin(a[1], fmin(b[1], c[1])), y1 = fmax(a[1], fmax(b[1], c[1]));
    if (x1 < 0 || y1 < 0 || x0 > (double)nx || y0 > (double)ny)
        return;
    long xa = (long)ceil(x0 - OX), xb = (long)floor(x1 - OX);
    long ya = (long)ceil(y0 - OY), yb = (long)floor(y1 - OY);
    for (long y = ya < 0 ? 0 : ya; y <= yb && y < (long)ny; ++y)
        for (long x = xa < 0 ? 0 : xa; x <= xb && x < (long)nx; ++x) {
            double px = (double)x + OX, py = (double)y + OY;
            double l1 = ((px - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (py - a[1])) / det;
            double l2 = ((b[0] - a[0]) * (py - a[1]) - (px - a[0]) * (b[1] - a[1])) / det;
            if (l1 < 0 || l2 < 0 || l1 + l2 > 1)
                continue;
            size_t col = (size_t)x + nx * (size_t)y;
            if (pass == 0)
                cnt[col + 1]++;
            else
                hits[cnt[col]++] = a[2] + l1 * (b[2] - a[2]) + l2 * (c[2] - a[2]);
        }
}

/* Both passes over every triangle of the surface (quads split a,b,c + a,c,d). */
static void cross_all(const tt_mesh *m, const double *v, size_t nx, size_t ny, int pass,
                      size_t *cnt, double *hits)
{
    for (size_t f = 0; f < m->face_count; ++f) {
        const uint32_t *q = m->faces + (size_t)m->face_size * f;
        cross(v + 3 * (size_t)q[0], v + 3 * (size_t)q[1], v + 3 * (size_t)q[2], nx, ny, pass, cnt,
              hits);
        if (m->face_size == 4)
            cross(v + 3 * (size_t)q[0], v + 3 * (size_t)q[2], v + 3 * (size_t)q[3], nx, ny, pass,
                  cnt, hits);
    }
}

tt_status tt_surface_labelmap(tt_context *ctx, const tt_mesh *surface, const tt_volume *grid,
                              uint8_t **mask, size_t *inside)
{
    *mask = NULL;
    if (inside)
        *inside = 0;
    if (!surface || !grid || tt_volume_voxel_count(grid) == 0)
        return tt_error(ctx, TT_ERR_USAGE, "labelmap: no surface or an empty grid");
    if (surface->face_size != 3 && surface->face_size != 4)
        return tt_error(ctx, TT_ERR_INVALID, "labelmap: faces of %u vertices (want 3 or 4)",
                        surface->face_size);
    for (size_t i = 0; i < (size_t)surface->face_size * surface->face_count; i++)
        if (surface->faces[i] >= surface->point_count)
            return tt_error(ctx, TT_ERR_INVALID, "labelmap: face %zu refers to point %u of %zu",
                            i / surface->face_size, surface->faces[i], surface->point_count);
    const size_t nx = grid->dim[0], ny = grid->dim[1], nz = grid->dim[2], ncol = nx * ny;
    uint8_t *in = tt_calloc(ctx, ncol * nz, 1);
    double *v = tt_calloc(ctx, 3 * surface->point_count + 1, sizeof *v);
    size_t *cnt = tt_calloc(ctx, ncol + 1, sizeof *cnt);
    double *hits = NULL;
    tt_status st = TT_OK;
    if (!in || !v || !cnt) {
        st = tt_error(ctx, TT_ERR_NOMEM, "labelmap: out of memory for %zu voxels", ncol * nz);
        goto done;
    }
    for (size_t i = 0; i < surface->point_count; ++i)
        if (!tt_volume_lps_to_index(grid, surface->points + 3 * i, v + 3 * i)) {
            st = tt_error(ctx, TT_ERR_INVALID, "labelmap: the grid's direction matrix is singular");
            goto done;
        }
    cross_all(surface, v, nx, ny, 0, cnt, NULL);
    for (size_t c = 0; c < ncol; ++c)
        cnt[c + 1] += cnt[c]; /* cnt[c] = first hit of column c */
    hits = tt_alloc(ctx, (cnt[ncol] + 1) * sizeof *hits);
    if (!hits) {
        st = tt_error(ctx, TT_ERR_NOMEM, "labelmap: out of memory for %zu crossings", cnt[ncol]);
        goto done;
    }
    cross_all(surface, v, nx, ny, 1, cnt, hits); /* cnt[c] advances to the next column's first */
    size_t count = 0;
    for (size_t col = 0, h0 = 0; col < ncol; h0 = cnt[col++]) {
        size_t h1 = cnt[col];
        if (h1 - h0 < 2)
            continue;
        qsort(hits + h0, h1 - h0, sizeof *hits, cmp_double);
        for (size_t h = h0; h + 1 < h1; h += 2) {
            double z0 = ceil(hits[h]), z1 = floor(hits[h + 1]);
            for (double z = z0 < 0 ? 0 : z0; z <= z1 && z < (double)nz; z += 1) {
                in[col + ncol * (size_t)z] = 1;
                count++;
            }
        }
    }
    *mask = in;
    in = NULL;
    if (inside)
        *inside = count;
done:
    tt_free(ctx, in);
    tt_free(ctx, v);
    tt_free(ctx, cnt);
    tt_free(ctx, hits);
    return st;
}
