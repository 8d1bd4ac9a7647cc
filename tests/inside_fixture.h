/* Which voxels of a grid a vessel model holds: a tree's union of round
 * cones, or a closed surface (ray parity), for Dice and coverage against a
 * mask (bench_chest, bench_masks, the segmentation tests). */
#ifndef TT_INSIDE_FIXTURE_H
#define TT_INSIDE_FIXTURE_H

#include "tubetree/modules.h"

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

/* in[] = inside the closed surface (the library's ray parity,
 * tt_surface_labelmap, on the surface's own triangles: quads split as
 * tt_mesh_triangulate splits them). */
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
    uint8_t *mask = NULL;
    int rc = tt_surface_labelmap(ctx, m, grid, &mask, NULL) != TT_OK;
    if (!rc)
        memcpy(in, mask, tt_volume_voxel_count(grid));
    tt_free(ctx, mask);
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
