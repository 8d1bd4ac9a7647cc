/* Private to mesher/: the self-intersection test behind tt_mesh_check. */
#ifndef TT_SELFINT_H
#define TT_SELFINT_H

#include "tubetree/mesher.h"

/* Number of intersecting face pairs of the mesh: two faces meeting
 * anywhere other than at the vertices and edges they share (faces sharing a
 * vertex or an edge included: a fold of neighbours counts).  A quad is
 * tested with both of its splits into triangles (0-2 and 1-3), so the count
 * is 0 only when every choice of diagonals is clean; a quad whose two
 * triangles of one split fold onto each other is the pair (f, f). */
tt_status tt_mesh_self_intersections_(tt_context *ctx, const tt_mesh *mesh, size_t *count);

/* The same, also returning up to max_pairs pairs (2 face indices each, the
 * smaller first) in pairs[2 * max_pairs] (pairs may be NULL). */
tt_status tt_mesh_self_intersection_pairs_(tt_context *ctx, const tt_mesh *mesh, size_t *count,
                                           uint32_t *pairs, size_t max_pairs);

/* The same with own_split != 0: each quad split along its shorter diagonal
 * only (tt_mesh_triangulate's split; the two triangles of a face are not
 * tested against each other) — the definition before both splits were
 * tested, for preparation's verification until its repairs keep every
 * branch under the strict one (notes/strict.md). */
tt_status tt_mesh_self_intersection_pairs_split_(tt_context *ctx, const tt_mesh *mesh, size_t *count,
                                                 uint32_t *pairs, size_t max_pairs, int own_split);

#endif
