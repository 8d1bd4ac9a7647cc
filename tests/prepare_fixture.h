/* Test fixture: the random-tree family of the clean-surface guarantee of
 * tt_prepare (mesher.h), shared by the level-0 test (tests/mesher) and the
 * level-2 test (tests/modules). */
#ifndef TT_PREPARE_FIXTURE_H
#define TT_PREPARE_FIXTURE_H

#include "tubetree/mesher.h"

/* A copy of t with a radius jump (x 1.8) at every 7th section: the "sudden
 * radius jumps" of the issue, on top of the random tree's slow variation. */
static inline tt_tree *with_radius_jumps(tt_context *ctx, const tt_tree *t)
{
    tt_tree *o;
    if (tt_tree_create(ctx, &o))
        return NULL;
    const tt_segment *g = tt_tree_segments(t);
    const tt_section *q = tt_tree_sections(t);
    tt_section buf[64];
    size_t k = 0;
    for (size_t i = 0; i < tt_tree_segment_count(t); i++) {
        uint32_t skip = g[i].parent >= 0, m = g[i].count - skip;
        if (m > 64) {
            tt_tree_destroy(o);
            return NULL;
        }
        for (uint32_t j = 0; j < m; j++, k++) {
            buf[j] = q[g[i].first + skip + j];
            if (k % 7 == 3)
                buf[j].r *= 1.8;
        }
        if (tt_tree_add_segment(ctx, o, g[i].parent, m, buf, NULL)) {
            tt_tree_destroy(o);
            return NULL;
        }
    }
    return o;
}

/* The family of the guarantee: seeded random trees of 60 slabs, up to 6
 * children per joint, branch angles up to 150 degrees, 25 degrees of bend
 * per slab; every other one with radius jumps.  Only trees that meet the
 * preconditions (tt_prepare_precondition_violations == 0) are used. */
/* The clean-by-removal policy of the guarantee tests: no branch is a main
 * vessel by its radius (only roots are never removed), so the verification
 * may remove any other branch to end the pairs.  The default keeps every
 * branch of >= 2 mm or >= 0.5 x its parent and reports the pairs left
 * (test_prepare_keep.c). */
static inline void removal_policy(tt_prepare_options *o)
{
    o->keep_radius_mm = 0;
    o->keep_ratio = 0;
}

static inline tt_tree *guarantee_tree(tt_context *ctx, uint64_t seed)
{
    tt_random_tree_options ro;
    tt_random_tree_options_default(&ro);
    ro.seed = seed;
    ro.target_slabs = 60;
    ro.max_children = 6;
    ro.max_branch_angle_deg = 150;
    ro.curvature_deg = 25;
    tt_tree *t = NULL;
    if (tt_tree_random(ctx, &ro, &t))
        return NULL;
    if (seed % 2) {
        tt_tree *j = with_radius_jumps(ctx, t);
        tt_tree_destroy(t);
        t = j;
    }
    if (t && tt_prepare_precondition_violations(ctx, t, 1.25, 4.0) != 0) {
        tt_tree_destroy(t);
        return NULL;
    }
    return t;
}

#endif
