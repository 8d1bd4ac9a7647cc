/* Private to mesher/: the one amortised-doubling growth helper. */
#ifndef TT_GROW_INTERNAL_H
#define TT_GROW_INTERNAL_H

#include "tubetree/mesher.h"

/* Make *p hold at least `need` elements of `elem` bytes (capacity *cap,
 * doubled as needed; contents kept).  Returns 0 on overflow or when out of
 * memory, leaving *p and *cap unchanged. */
int tt_grow_(tt_context *ctx, void **p, size_t *cap, size_t need, size_t elem);

#endif
