/* Private to mesher/: self-intersections of a mesh made again with small
 * changes (selfint_cache.c).  The pairs are those of
 * tt_mesh_self_intersection_pairs_split_(mesh, own_split), in its order;
 * only pairs involving a face that the previous call's mesh did not have
 * are tested. */
#ifndef TT_SELFINT_CACHE_H
#define TT_SELFINT_CACHE_H

#include "selfint.h"

typedef struct tt_selfint_cache tt_selfint_cache;

/* *cache NULL on the first call (created; tt_selfint_cache_destroy it).
 * *count pairs, up to max_pairs of them into pairs[2 * max_pairs] (may be
 * NULL).  own_split < 0: the pipeline's definition, as
 * tt_mesh_self_intersection_pairs_ uses it.  After an error the next call
 * tests the whole mesh. */
tt_status tt_selfint_cache_pairs(tt_context *ctx, tt_selfint_cache **cache, const tt_mesh *mesh,
                                 int own_split, size_t *count, uint32_t *pairs, size_t max_pairs);
/* Faces of the last call's mesh whose pairs were taken from the previous one. */
size_t tt_selfint_cache_known(const tt_selfint_cache *cache);
void tt_selfint_cache_destroy(tt_context *ctx, tt_selfint_cache *cache);

#endif
