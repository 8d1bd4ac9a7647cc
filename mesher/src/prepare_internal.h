/* Private to mesher/: the working representation of tt_prepare.
 * A tree is a list of polylines ("working segments"): p[0] is the start node
 * (the parent's end joint, or a root end), p[n-1] the end node.  Segments
 * refer to their parent by index; a parent always has a smaller index than
 * its children (as in tt_tree), so one pass in index order sees parents
 * first.  Nothing recurses. */
#ifndef TT_PREPARE_INTERNAL_H
#define TT_PREPARE_INTERNAL_H

#include "tubetree/mesher.h"

typedef struct pp_memo pp_memo;

typedef struct pp_seg {
    tt_section *p; /* dense polyline */
    size_t n, cap;
    int32_t parent;
    int alive;
    int pinned;     /* ends at a joint made by pp_reattach_parallel: never merged back */
    int64_t source_id;
    double clear_mul; /* clearance multiplier at its end joint (widened by pp_verify) */
    int widened;      /* times pp_verify widened its end joint */
    int force_merge;  /* pp_verify: merge it into its start joint even if pinned */
    int no_reattach;  /* a child of a force-merged joint: pp_reattach_parallel leaves it */
    double shrink;    /* pp_verify: its first sections thinned by this share (kept branch) */
    int keep_tries;   /* pp_verify: repairs spent on its joint beyond MAX_WIDEN (kept branch) */
    double t0, t1;  /* clear arc length after the start joint / before the end joint */
    tt_section *q;  /* resampled sections */
    size_t nq, capq;
} pp_seg;

typedef struct pp_work {
    tt_context *ctx;
    const tt_prepare_options *opt;
    tt_prepare_stats *st;
    pp_seg *s;
    size_t n;
    int32_t *first_child, *next_sib; /* of alive segments, rebuilt by pp_children */
    int32_t *wmap; /* segment of the built tree -> working segment (set by build) */
    size_t nwmap;
    char *keep; /* pp_mark_keep: 1 = never removed (a main vessel, see tt_prepare_options) */
    char *kept_bad; /* pp_verify: main vessels taking part in pairs between main vessels */
    size_t nkeep;   /* size of keep and kept_bad (w->n grows when branches are re-attached) */
    struct tt_selfint_cache *si_cache; /* pp_verify: the last round's surface and its pairs */
    pp_memo *memo;                     /* pp_joint_offsets: offsets of unchanged joints */
} pp_work;

/* prepare_memo.c: a joint's clear offsets tb[0..nb) (branch order: the
 * parent segs[0], then the children) remembered with their inputs.
 * pp_memo_get: 1 and tb when joint s had exactly these inputs last time;
 * pp_memo_put (right after a get that returned 0): remember tb for them. */
int pp_memo_get(pp_work *w, size_t s, const int32_t *segs, size_t nb, double clr, double *tb);
void pp_memo_put(pp_work *w, size_t s, size_t nb, const double *tb);
void pp_memo_free(pp_work *w);

/* prepare_poly.c: one polyline at a time */
tt_status pp_reserve(tt_context *ctx, pp_seg *g, size_t n);
tt_status pp_reserve_q(tt_context *ctx, pp_seg *g, size_t n);
void pp_clean(pp_work *w, pp_seg *g);       /* duplicates, zero-length slabs, spikes */
void pp_smooth(pp_work *w, pp_seg *g);      /* light smoothing of dense parts */
size_t pp_clamp_radius(tt_section *p, size_t n, double slope, int keep_first);
double pp_length(const tt_section *p, size_t n);
/* Point at arc length t (clamped) along p, optionally reversed. */
void pp_at(const tt_section *p, size_t n, int reversed, double t, tt_section *out);
tt_status pp_resample(pp_work *w, pp_seg *g);

/* prepare_joint.c */
void pp_children(pp_work *w);
size_t pp_child_count(const pp_work *w, int32_t s);
/* Clear offsets t0/t1 at every joint; returns 0 or a status. */
tt_status pp_joint_offsets(pp_work *w);
/* Re-attach children that start inside a sibling to where they leave it. */
tt_status pp_reattach_parallel(pp_work *w, int *changed);
/* Thin sections so consecutive cross-sections do not cross. */
tt_status pp_uncross(pp_work *w);

/* prepare_verify.c: tile (or make the caller's surface), find intersecting
 * face pairs and widen the joints they sit at.  *pairs = pairs found,
 * *marked = joints widened (0: nothing more to repair), *foreign = pairs of
 * branches that meet at no joint there (not repaired: a precondition).
 * drop_only: no widening or merging; of every pair the branch that is not
 * the root (the smaller subtree when neither is) is removed — the finish
 * once the verification rounds are spent, which ends clean because every
 * round removes at least one branch or stops (*marked = 0).  Main vessels
 * (pp_mark_keep) are never removed: their joints are widened further and
 * their first sections thinned (keep_repair); *kept = pairs between two
 * main vessels, whose branches are flagged in w->kept_bad. */
/* prepare_verify.c: w->keep[s] = 1 for the main vessels (roots, the segment
 * nearest opt->keep_point, branches at least keep_radius_mm or keep_ratio x
 * their parent wide) and their ancestors. */
tt_status pp_mark_keep(pp_work *w);
/* A branch's radius: the mean of its own sections (p[1..n-1]). */
double pp_branch_radius(const pp_seg *g);

tt_status pp_verify(pp_work *w, const tt_tree *built, int drop_only, size_t *pairs,
                    size_t *marked, size_t *foreign, size_t *kept);

#endif
