/* Which voxels of a grid a vessel model holds: a tree's union of round
 * cones, or a closed surface (ray parity), for Dice and coverage against a
 * mask (bench_chest, bench_masks, the segmentation tests). */
#ifndef TT_INSIDE_FIXTURE_H
#define TT_INSIDE_FIXTURE_H

#include "tubetree/extraction.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static inline int inside_cmp_double_(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* in[] = the tree's union of round cones on the mask grid. */
static inline int cones_inside(tt_context *ctx, const tt_volume *grid, const tt_tree *t, uint8_t *in)
{
    tt_ideal *ideal = NULL;
    if (tt_ideal_create(ctx, t, &ideal) != TT_OK)
        return 1;
    const tt_section *sc = tt_tree_sections(t);
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (size_t k = 0; k < tt_tree_section_count(t); ++k)
        for (int a = 0; a < 3; ++a) {
            lo[a] = fmin(lo[a], sc[k].c[a] - sc[k].r);
            hi[a] = fmax(hi[a], sc[k].c[a] + sc[k].r);
        }
    size_t idx = 0;
    for (size_t z = 0; z < grid->dim[2]; ++z)
        for (size_t y = 0; y < grid->dim[1]; ++y)
            for (size_t x = 0; x < grid->dim[0]; ++x, ++idx) {
                double ijk[3] = {(double)x, (double)y, (double)z}, p[3];
                tt_volume_index_to_lps(grid, ijk, p);
                in[idx] = 0;
                if (p[0] < lo[0] || p[1] < lo[1] || p[2] < lo[2] || p[0] > hi[0] ||
                    p[1] > hi[1] || p[2] > hi[2])
                    continue;
                in[idx] = tt_ideal_distance(ideal, p, NULL) < 0;
            }
    tt_ideal_destroy(ideal);
    return 0;
}

/* in[] = inside the closed surface: crossings of lines along the grid's
 * third index axis through each voxel column (x, y), odd count below the
 * voxel = inside.  The lines are offset by a tiny irrational amount so
 * that they miss edges and vertices. */
static inline int surface_inside(tt_context *ctx, const tt_volume *grid, const tt_mesh *mesh_in,
                          uint8_t *in)
{
    tt_mesh tri;
    tt_mesh_init(&tri);
    const tt_mesh *m = mesh_in;
    if (mesh_in->face_size == 4) {
        if (tt_mesh_triangulate(ctx, mesh_in, &tri) != TT_OK)
            return 1;
        m = &tri;
    }
    const size_t nx = grid->dim[0], ny = grid->dim[1], nz = grid->dim[2];
    double *v = malloc(3 * m->point_count * sizeof *v);
    size_t *cnt = calloc(nx * ny + 1, sizeof *cnt), total = 0;
    double *hits = NULL;
    int rc = 1;
    if (!v || !cnt)
        goto done;
    for (size_t i = 0; i < m->point_count; ++i)
        tt_volume_lps_to_index(grid, m->points + 3 * i, v + 3 * i);
    const double ox = 1.234567e-4, oy = 2.718281e-4;
    for (int pass = 0; pass < 2; ++pass) {
        if (pass == 1) {
            for (size_t c = 0; c < nx * ny; ++c)
                cnt[c + 1] += cnt[c];
            total = cnt[nx * ny];
            hits = malloc((total + 1) * sizeof *hits);
            if (!hits)
                goto done;
            for (size_t c = nx * ny; c > 0; --c) /* start offsets as fill cursors */
                cnt[c] = cnt[c - 1];
            cnt[0] = 0;
        }
        for (size_t f = 0; f < m->face_count; ++f) {
            const double *a = v + 3 * m->faces[3 * f], *b = v + 3 * m->faces[3 * f + 1],
                         *c = v + 3 * m->faces[3 * f + 2];
            double x0 = fmin(a[0], fmin(b[0], c[0])), x1 = fmax(a[0], fmax(b[0], c[0]));
            double y0 = fmin(a[1], fmin(b[1], c[1])), y1 = fmax(a[1], fmax(b[1], c[1]));
            long xa = (long)ceil(x0 - ox), xb = (long)floor(x1 - ox);
            long ya = (long)ceil(y0 - oy), yb = (long)floor(y1 - oy);
            double det = (b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1]);
            if (det == 0)
                continue;
            for (long y = ya < 0 ? 0 : ya; y <= yb && y < (long)ny; ++y)
                for (long x = xa < 0 ? 0 : xa; x <= xb && x < (long)nx; ++x) {
                    double px = (double)x + ox, py = (double)y + oy;
                    double l1 = ((px - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (py - a[1])) / det;
                    double l2 = ((b[0] - a[0]) * (py - a[1]) - (px - a[0]) * (b[1] - a[1])) / det;
                    if (l1 < 0 || l2 < 0 || l1 + l2 > 1)
                        continue;
                    size_t col = (size_t)x + nx * (size_t)y;
                    if (pass == 0)
                        cnt[col + 1]++;
                    else
                        hits[cnt[col + 1]++] = a[2] + l1 * (b[2] - a[2]) + l2 * (c[2] - a[2]);
                }
        }
    }
    memset(in, 0, nx * ny * nz);
    for (size_t col = 0; col < nx * ny; ++col) {
        size_t h0 = cnt[col], h1 = cnt[col + 1];
        if (h1 - h0 < 2)
            continue;
        qsort(hits + h0, h1 - h0, sizeof *hits, inside_cmp_double_);
        for (size_t h = h0; h + 1 < h1; h += 2) {
            long z0 = (long)ceil(hits[h]), z1 = (long)floor(hits[h + 1]);
            for (long z = z0 < 0 ? 0 : z0; z <= z1 && z < (long)nz; ++z)
                in[col + nx * ny * (size_t)z] = 1;
        }
    }
    rc = 0;
done:
    free(v);
    free(cnt);
    free(hits);
    tt_mesh_free(&tri);
    return rc;
}

/* Dice of two labellings of n voxels. */
static inline double inside_dice(const uint8_t *a, const uint8_t *b, size_t n)
{
    size_t both = 0, na = 0, nb = 0;
    for (size_t i = 0; i < n; ++i) {
        na += a[i] != 0;
        nb += b[i] != 0;
        both += a[i] && b[i];
    }
    return na + nb ? 2.0 * (double)both / (double)(na + nb) : 1.0;
}

#endif
