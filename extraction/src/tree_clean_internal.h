/* The working tree of tt_tree_clean_ (tree_clean.c), shared with its
 * branch-root step (tree_roots.c).  Internal to extraction. */
#ifndef TT_TREE_CLEAN_INTERNAL_H
#define TT_TREE_CLEAN_INTERNAL_H

#include "extract_internal.h"

#include <math.h>

typedef struct pt_ {
    double c[3];
    double raw, r; /* tracked and smoothed radius */
} pt_;

typedef struct seg_ {
    int32_t parent;
    int alive;
    pt_ *p; /* own sections: a child's joint (its parent's last) not included */
    size_t n, cap;
    double lo[3], hi[3]; /* box of its balls, its joint slab included */
} seg_;

typedef struct work_ {
    tt_context *ctx;
    seg_ *s;
    size_t ns, cap; /* segments (dead ones included) and room */
    int32_t *nchild, *cont;
    uint8_t *mark; /* the segment under test and its subtree */
    double hmin;
    pt_ *chain;
    double *arc, *buf;
    size_t chain_cap;
    struct leaf_ *leaves;
} work_;

/* nchild[i]: alive children of segment i. */
void tt_clean_count_children_(work_ *w);
/* The median of the tracked radii of a segment's sections k0 .. k0 + 2 (those
 * it has; of two, the larger), 0 for none. */
double tt_clean_radius_from_(const seg_ *s, size_t k0);
/* The alive segments, roots first, then breadth-first (parents before
 * children) into order[]; returns how many. */
size_t tt_clean_tree_order_(work_ *w, size_t *order);
/* A side branch's root sections inside its parent's tubes take the
 * branch's own radius (tree_roots.c); *changed counts the sections. */
tt_status tt_clean_own_roots_(work_ *w, size_t *changed);

#endif
