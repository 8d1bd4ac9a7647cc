/* Private to mesher/: the layout behind the opaque tt_tree. */
#ifndef TT_TREE_INTERNAL_H
#define TT_TREE_INTERNAL_H

#include "tubetree/mesher.h"

struct tt_tree {
    tt_context *ctx; /* allocator owner; the tree must die before its context */
    tt_section *sec;
    size_t nsec, capsec;
    tt_segment *seg;
    int32_t *last_child; /* per segment: last child, for O(1) append */
    size_t nseg, capseg;
    size_t ncomp;
};

tt_status tt_tree_reserve_(tt_tree *t, size_t sections, size_t segments);
int tt_section_valid_(const tt_section *s);
/* tt_tree_from_points that also says which point an error is about:
 * *bad = its index, or SIZE_MAX when the error concerns no single point. */
tt_status tt_tree_from_points_at_(tt_context *ctx, size_t n, const double *xyz,
                                  const double *radius, const int64_t *parent_in,
                                  const int64_t *ids, tt_tree **out, size_t *bad);

#endif
