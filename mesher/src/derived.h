/* Private to mesher/: derived data of the tiling (paper §2.2) — slab
 * directions and cross-section normals (eq. 1-2), the average joint normal
 * (§2.2.2), forward/backward classification (§2.2.3) and the straightest
 * forward child (§2.2.4).  Computed per segment / per joint on demand: nothing
 * is stored for the whole tree (the tiler keeps per-segment scratch only). */
#ifndef TT_DERIVED_H
#define TT_DERIVED_H

#include "tubetree/mesher.h"
#include "vec3.h"

/* Direction of the slab a -> b (eq. 1).  A slab shorter than 1e-12 of the
 * larger radius (or not finite) is degenerate: returns 0, out untouched. */
static inline int tt_slab_dir_(const tt_section *a, const tt_section *b, double out[3])
{
    double d[3];
    v3_sub(b->c, a->c, d);
    double r = a->r > b->r ? a->r : b->r;
    double l2 = v3_norm2(d);
    if (!(l2 > 1e-24 * r * r) || !(l2 < 1e300))
        return 0;
    v3_scale(d, 1.0 / sqrt(l2));
    v3_copy(d, out);
    return 1;
}

/* dir_0 of a segment: its first non-degenerate slab direction; when every
 * slab is degenerate, `fallback` (the incoming direction; (0,0,1) at a root). */
void tt_segment_first_dir_(const tt_section *sec, const tt_segment *g, const double fallback[3],
                           double out[3]);
/* n_i = norm(dir_{i-1} + dir_i) (eq. 2); a 180-degree turn (sum ~ 0) falls
 * back to dir_i. */
static inline void tt_normal_between_(const double dprev[3], const double dnext[3], double out[3])
{
    double n[3];
    v3_add(dprev, dnext, n);
    if (!v3_normalize_if(n, 1e-20))
        v3_copy(dnext, n);
    v3_copy(n, out);
}

/* Straightest-child ties: a forward child is straighter than the best so far
 * only when its dot with n_avg is larger by more than this.  Symmetric
 * n-furcations (children at one angle around n_avg) tie exactly up to
 * rounding; without a margin the rounding of each caller's arithmetic picks
 * its own child, and preparation (prepare_joint.c) shaped the joint for
 * another straightest child than the tiler tiled it with. */
#define TT_STRAIGHTEST_TIE 1e-9

/* One child at a joint. */
typedef struct tt_child_ {
    int32_t seg;
    int positive; /* dot(n0, n_in) > 0            (§2.2.2) */
    int forward;  /* dot(dir0, n_avg) > 0         (§2.2.3) */
    double dir0[3];
} tt_child_;

typedef struct tt_joint_ {
    double n_in[3], n_avg[3];
    size_t count, forward, backward;
    long straightest; /* index into the children array, -1 if every child is backward */
} tt_joint_;

/* Number of children of segment s (walks the sibling list). */
size_t tt_child_count_(const tt_tree *t, int32_t s);
/* n_avg = norm(n_in + sum of positive child normals n0^j = dir0^j) (§2.2.2),
 * without scratch. */
void tt_joint_navg_(const tt_tree *t, int32_t s, const double n_in[3], double n_avg[3]);
/* Full classification of the joint at the end of segment s into kids[], in
 * sibling order.  Returns 0 (out incomplete) when s has more than cap
 * children (tt_child_count_ says how many).  subtree: sections per subtree
 * (needed only for TT_STRAIGHTEST_SUBTREE, else may be NULL). */
int tt_joint_classify_(const tt_tree *t, int32_t s, const double n_in[3], tt_straightest crit,
                       const uint64_t *subtree, tt_child_ *kids, size_t cap, tt_joint_ *out);
/* subtree[s] = sections in segment s and all segments below it (one reverse
 * pass: a child's index is always greater than its parent's). */
void tt_subtree_sections_(const tt_tree *t, uint64_t *subtree);

#endif
