/* Private to mesher/: the one amortised-doubling growth helper. */
#ifndef TT_GROW_INTERNAL_H
#define TT_GROW_INTERNAL_H

#include "tubetree/mesher.h"

/* Make *p hold at least `need` elements of `elem` bytes (capacity *cap,
 * doubled as needed; contents kept).  Returns 0 on overflow or when out of
 * memory, leaving *p and *cap unchanged. */
int tt_grow_(tt_context *ctx, void **p, size_t *cap, size_t need, size_t elem);

/* The context's one scratch buffer of at least `bytes` (contents undefined,
 * NULL when out of memory), owned by ctx and kept until the next call that
 * needs more, tt_scratch_release_ or tt_context_destroy: a caller that runs
 * again on the same context (the tiler on 10^7 slabs) reuses pages that are
 * already mapped instead of page-faulting fresh ones in every call.  Valid
 * until the next tt_scratch_ call: one user at a time, never kept across a
 * public function's return as a result. */
void *tt_scratch_(tt_context *ctx, size_t bytes);
void tt_scratch_release_(tt_context *ctx);

#endif
