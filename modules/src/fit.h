/* The radius-exact fit of a subdivided mesh to the ideal surface (fit.c). */
#ifndef TT_FIT_H
#define TT_FIT_H

#include "tubetree/modules.h"

/* Moves mesh vertices along their normals (mesh->normals must be set) onto
 * the ideal surface of `tree`, weighted by the distance to the nearest joint
 * (opt->fit_blend_*), at most opt->fit_max_step local radii per iteration.
 * Fills s->moved_vertices, max_step, before_fit, after_fit. */
tt_status tt_fit_ideal(tt_context *ctx, tt_mesh *mesh, const tt_tree *tree,
                       const tt_subdivide_options *opt, tt_subdivide_stats *s);

#endif
