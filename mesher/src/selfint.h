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

/* Self-intersections that moving the points creates (the fit guards
 * itself with it), with the same exact test as tt_mesh_check.  The
 * index holds the faces' boxes swept from `from` (the points before, kept by
 * pointer: it must outlive the index) to mesh->points at creation; every
 * later state with each point between its two positions is covered. */
typedef struct tt_selfint_delta tt_selfint_delta;
tt_status tt_selfint_delta_create(tt_context *ctx, const tt_mesh *mesh, const double *from,
                                  tt_selfint_delta **out);
/* Face pairs with at least one face marked in dirty[face_count] (NULL: all)
 * that meet with the current mesh->points but did not with `from`: *count
 * of them, the first max_pairs in pairs[2 * max_pairs] (smaller face first;
 * pairs may be NULL).  Cost: the dirty faces' neighbourhoods only. */
tt_status tt_selfint_delta_new_pairs(tt_context *ctx, const tt_selfint_delta *index,
                                     const tt_mesh *mesh, const uint8_t *dirty, size_t *count,
                                     uint32_t *pairs, size_t max_pairs);
void tt_selfint_delta_destroy(tt_selfint_delta *index);

/* The core of the first three above, for selfint_cache.c: every pair is tested
 * except those of two faces with known[f] != 0 (known may be NULL: none;
 * a known face's fold with itself is not tested either).  *count pairs;
 * with found_out, all of them as (f << 32 | g), f <= g, sorted, in a new
 * array (*found_out, tt_free; NULL when none) of *nfound_out entries.
 * own_split < 0: the pipeline's definition (tt_mesh_self_intersection_pairs_'s). */
tt_status tt_selfint_pairs_known_(tt_context *ctx, const tt_mesh *mesh, int own_split,
                                  const uint8_t *known, size_t *count, uint64_t **found_out,
                                  size_t *nfound_out);

#endif
