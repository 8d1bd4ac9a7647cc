/* Private to mesher/: the self-intersection test behind tt_mesh_check. */
#ifndef TT_SELFINT_H
#define TT_SELFINT_H

#include "tubetree/mesher.h"

/* Number of intersecting face pairs of the mesh (quads split in two along
 * the shorter diagonal, like tt_mesh_triangulate; the two triangles of one
 * face are never tested against each other).  Faces that share a vertex or
 * an edge and meet only there are not counted; if they also cross elsewhere
 * they are. */
tt_status tt_mesh_self_intersections_(tt_context *ctx, const tt_mesh *mesh, size_t *count);

/* The same, also returning up to max_pairs pairs (2 face indices each, the
 * smaller first) in pairs[2 * max_pairs] (pairs may be NULL). */
tt_status tt_mesh_self_intersection_pairs_(tt_context *ctx, const tt_mesh *mesh, size_t *count,
                                           uint32_t *pairs, size_t max_pairs);

#endif
