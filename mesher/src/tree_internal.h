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

#endif
