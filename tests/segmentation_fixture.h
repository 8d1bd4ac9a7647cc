/* Segmentations in: how well the tree and the surface tubetree builds from a
 * mask describe that mask (bench_masks, tests/modules/test_segmentation_in.c).
 *  - Dice of the final surface (ray parity on the mask grid) with the mask;
 *  - coverage of the mask's medial axis: the share of its thinned voxels
 *    (tt_thin, 26-connected) inside the extracted tree's round cones;
 *  - radius error: at each section of the extracted tree, |r - R| / R with R
 *    the mask's inscribed radius there (the distance from the centre to the
 *    nearest voxel centre outside, less half a voxel: where the boundary
 *    between the two voxels lies); the median over the sections. */
#ifndef TT_SEGMENTATION_FIXTURE_H
#define TT_SEGMENTATION_FIXTURE_H

#include "inside_fixture.h"
#include "tubetree/pipeline.h"

#include <stdio.h>

typedef struct segmentation_score_ {
    double dice, axis_covered, radius_error;
    double dice_raw, dice_target, dice_prepared; /* of the trees' round cones */
    size_t segments, trees, axis_voxels;
} segmentation_score_;

/* Inscribed radius of mask (1 = inside) at LPS p, searched to `reach` mm:
 * the distance from p to the nearest voxel outside, that voxel taken as its
 * whole box (spacing wide, centred on its centre); 0 when p lies in one. */
static inline double inscribed_radius_(const tt_volume *grid, const uint8_t *mask,
                                       const double p[3], double reach)
{
    double ijk[3];
    if (!tt_volume_lps_to_index(grid, p, ijk))
        return NAN;
    long lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
        long w = (long)ceil(reach / grid->spacing[a]) + 1;
        lo[a] = (long)floor(ijk[a]) - w;
        hi[a] = (long)ceil(ijk[a]) + w;
    }
    double best = INFINITY;
    for (long z = lo[2]; z <= hi[2]; ++z)
        for (long y = lo[1]; y <= hi[1]; ++y)
            for (long x = lo[0]; x <= hi[0]; ++x) {
                int out = x < 0 || y < 0 || z < 0 || x >= (long)grid->dim[0] ||
                          y >= (long)grid->dim[1] || z >= (long)grid->dim[2] ||
                          !mask[(size_t)x + grid->dim[0] * ((size_t)y + grid->dim[1] * (size_t)z)];
                if (!out)
                    continue;
                /* in index space the voxel is the box v +- 0.5; distance in mm */
                const double v[3] = {(double)x, (double)y, (double)z};
                double d2 = 0.0;
                for (int a = 0; a < 3; ++a) {
                    double e = fmax(fabs(ijk[a] - v[a]) - 0.5, 0.0) * grid->spacing[a];
                    d2 += e * e;
                }
                best = d2 < best ? d2 : best;
            }
    return isfinite(best) ? sqrt(best) : NAN;
}

/* Score a finished run (raw tree and final surface of `job`) against `mask`
 * on `grid`'s geometry.  0 on success. */
static inline int segmentation_score(tt_context *ctx, const tt_volume *grid, const uint8_t *mask,
                                     const tt_job *job, segmentation_score_ *s)
{
    memset(s, 0, sizeof *s);
    const tt_tree *raw = tt_job_raw_tree(job);
    const tt_mesh *surf = tt_job_final_mesh(job);
    size_t n = tt_volume_voxel_count(grid);
    uint8_t *in = malloc(n), *axis = malloc(n);
    double *err = NULL;
    int rc = 1;
    if (!raw || !surf || !in || !axis)
        goto done;
    if (surface_inside(ctx, grid, surf, in))
        goto done;
    s->dice = inside_dice(in, mask, n);
    const tt_tree *trees[3] = {raw, tt_job_fit_tree(job), tt_job_tree(job)};
    double *dices[3] = {&s->dice_raw, &s->dice_target, &s->dice_prepared};
    for (int k = 0; k < 3; ++k)
        if (trees[k] && cones_inside(ctx, grid, trees[k], in) == 0)
            *dices[k] = inside_dice(in, mask, n);
    memcpy(axis, mask, n);
    if (tt_thin(ctx, grid->dim, axis, NULL) != TT_OK || cones_inside(ctx, grid, raw, in))
        goto done;
    size_t covered = 0;
    for (size_t i = 0; i < n; ++i) {
        s->axis_voxels += axis[i] != 0;
        covered += axis[i] && in[i];
    }
    s->axis_covered = s->axis_voxels ? (double)covered / (double)s->axis_voxels : 0.0;
    const tt_section *sc = tt_tree_sections(raw);
    size_t ns = tt_tree_section_count(raw), ne = 0;
    err = malloc((ns + 1) * sizeof *err);
    if (!err)
        goto done;
    for (size_t k = 0; k < ns; ++k) {
        double R = inscribed_radius_(grid, mask, sc[k].c, 2.0 * sc[k].r + 4.0);
        if (R > 0 && isfinite(R))
            err[ne++] = fabs(sc[k].r - R) / R;
    }
    qsort(err, ne, sizeof *err, inside_cmp_double_);
    s->radius_error = ne ? err[ne / 2] : NAN;
    s->segments = tt_tree_segment_count(raw);
    const tt_segment *sg = tt_tree_segments(raw);
    for (size_t k = 0; k < s->segments; ++k)
        s->trees += sg[k].parent < 0;
    rc = 0;
done:
    free(in);
    free(axis);
    free(err);
    return rc;
}

/* The maximal inscribed radius near p: the largest inscribed radius over
 * centres within one voxel of p (a lattice of half-voxel steps), so that a
 * centre off the medial axis counts against the radius given there. */
static inline double maximal_inscribed_radius_(const tt_volume *grid, const uint8_t *mask,
                                               const double p[3], double reach)
{
    double best = 0.0;
    for (int k = -2; k <= 2; ++k)
        for (int j = -2; j <= 2; ++j)
            for (int i = -2; i <= 2; ++i) {
                if (i * i + j * j + k * k > 4)
                    continue;
                const double q[3] = {p[0] + 0.5 * i * grid->spacing[0],
                                     p[1] + 0.5 * j * grid->spacing[1],
                                     p[2] + 0.5 * k * grid->spacing[2]};
                double r = inscribed_radius_(grid, mask, q, reach);
                best = r > best ? r : best;
            }
    return best;
}

/* The radii a user gets: centerlines.vtp (MaximumInscribedSphereRadius)
 * against the mask's maximal inscribed radius at each point; *median and
 * *p90 of |r - R| / R over the points inside the mask.  0 on success. */
static inline int written_radius_error(tt_context *ctx, const tt_volume *grid, const uint8_t *mask,
                                       const char *vtp, double *median, double *p90)
{
    tt_tree *t = NULL;
    *median = *p90 = NAN;
    if (tt_vmtk_read(ctx, vtp, NULL, 0.5, &t) != TT_OK)
        return 1;
    const tt_section *sc = tt_tree_sections(t);
    size_t ns = tt_tree_section_count(t), ne = 0;
    double *err = malloc((ns + 1) * sizeof *err);
    for (size_t k = 0; err && k < ns; ++k) {
        double R = maximal_inscribed_radius_(grid, mask, sc[k].c, 2.0 * sc[k].r + 6.0);
        if (R > 0 && isfinite(R))
            err[ne++] = fabs(sc[k].r - R) / R;
    }
    if (err && ne) {
        qsort(err, ne, sizeof *err, inside_cmp_double_);
        *median = err[ne / 2];
        *p90 = err[(size_t)(0.9 * (double)(ne - 1))];
    }
    free(err);
    tt_tree_destroy(t);
    return err ? 0 : 1;
}

#endif
