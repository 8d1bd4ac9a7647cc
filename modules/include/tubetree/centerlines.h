/*
 * tubetree centerlines — centerline files: VMTK .vtp, 3D Slicer markups, any centerline file
 * by extension.
 * Part of modules.h (the third floor); same conventions as mesher.h.
 */
#ifndef TUBETREE_CENTERLINES_H
#define TUBETREE_CENTERLINES_H

#include "tubetree/stages.h"

#ifdef __cplusplus
extern "C" {
#endif

/* VMTK centerlines.  Read: every line of the .vtp is an
 * inlet -> outlet path; radius from the point array radius_array (NULL =
 * "MaximumInscribedSphereRadius"); paths are split where they part (points
 * within tolerance x radius follow the tree, tolerance <= 0 = 0.5), see
 * tt_tree_from_paths.  Write: one polyline per leaf from its root, radius as
 * MaximumInscribedSphereRadius, through a temporary name.  Units as given. */
tt_status tt_vmtk_read(tt_context *ctx, const char *path, const char *radius_array,
                       double tolerance, tt_tree **out);
tt_status tt_vmtk_write(tt_context *ctx, const tt_tree *tree, const char *path);
/* The same in a space: "LPS" (as the tree is) or "RAS" (x and y negated,
 * 3D Slicer's world); the SPACE field names it.  The file is VMTK's layout
 * after vmtkbranchextractor + vmtkcenterlineattributes: one line cell per
 * tract (a tree segment on a root -> leaf centerline), point arrays
 * MaximumInscribedSphereRadius and Abscissas, cell arrays CenterlineIds,
 * TractIds, Blanking (0) and GroupIds (the segment index: the surface's
 * SegmentId when the surface was tiled from this tree; tt_vmtk_write_groups
 * for another).  tt_vmtk_read joins
 * the tracts again and converts RAS back. */
tt_status tt_vmtk_write_space(tt_context *ctx, const tt_tree *tree, const char *path,
                              const char *space);
/* The same with GroupIds from groups[segment of tree] (NULL: the segment
 * index), e.g. tt_tree_group_ids of the tree the surface was tiled from. */
tt_status tt_vmtk_write_groups(tt_context *ctx, const tt_tree *tree, const int32_t *groups,
                               const char *path, const char *space);
/* Which segment of `tiled` (the prepared tree a surface was tiled from: the
 * surface's SegmentId) each segment of `fit` (the tree written as
 * centerlines, e.g. the fit target) runs along: *groups [segment count of
 * fit], tt_alloc'ed.  Rule: every cross-section of a fit segment but its
 * joint copy votes for the tiled segment whose round cone is nearest to its
 * centre (tt_ideal_distance's segment); the most votes win (ties: the lower
 * index).  Sections whose centre is more than 0.25 radius outside the tiled
 * tubes do not vote; a segment with no vote (a branch preparation removed:
 * no faces on the surface) gets -1. */
tt_status tt_tree_group_ids(tt_context *ctx, const tt_tree *fit, const tt_tree *tiled,
                            int32_t **groups);

/* 3D Slicer markups (.mrk.json, schema v1.0.3).  Write: one "Curve" per tree
 * segment (its cross-sections as control points, in `space` "LPS" or "RAS"),
 * its radii as the measurement "Radius" (mm; value = mean, one value per
 * control point).  Read: every control point of every markup of the file,
 * converted to LPS from the coordinateSystem the file declares (LPS when it
 * declares none); *xyz [3 * *n] tt_alloc'ed. */
tt_status tt_markups_write_curves(tt_context *ctx, const tt_tree *tree, const char *path,
                                  const char *space);
tt_status tt_markups_read_points(tt_context *ctx, const char *path, double **xyz, size_t *n);

/* One 1-component point or cell array of a .vtp file ("GroupIds"), as
 * doubles (*values [*n] tt_alloc'ed), and its SPACE field (space[8], "" when
 * it has none; space may be NULL).  name NULL: the points as stored
 * (*values [3 * *n], no space conversion). */
tt_status tt_vtp_read_array(tt_context *ctx, const char *path, const char *name,
                            double **values, size_t *n, char space[8]);

/* 1 when path names a centerline file by its extension (.swc .vtp .tre). */
int tt_is_tree_path(const char *path);
/* Read a centerline file into a tree by extension (SWC, VMTK .vtp, TubeTK
 * .tre), scaled by the "units" parameter to mm. */
tt_status tt_tree_read_any(tt_context *ctx, const tt_params *params, const char *path,
                           tt_tree **out);

#ifdef __cplusplus
}
#endif
#endif /* TUBETREE_CENTERLINES_H */
