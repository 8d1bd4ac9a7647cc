/* The radius-exact fit of a subdivided mesh to the ideal surface (fit.c). */
#ifndef TT_FIT_H
#define TT_FIT_H

#include "tubetree/modules.h"

/* Moves mesh vertices onto the ideal surface of `tree` along their normals
 * (mesh->normals must be set; they are recomputed during the relaxation
 * and left stale at the end: the caller recomputes them), weighted and
 * limited by the distance to the nearest joint (opt->fit_*), with folds and
 * (opt->fit_check) new self-intersections held back locally.  Fills
 * s->moved_vertices, max_step, fit_*, before_fit, after_fit.  On error the
 * points are as they came. */
tt_status tt_fit_ideal(tt_context *ctx, tt_mesh *mesh, const tt_tree *tree,
                       const tt_subdivide_options *opt, tt_subdivide_stats *s);

#endif
