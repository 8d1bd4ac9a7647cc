/* tt_prepare, step 7: verification.  The geometric rules of prepare_joint.c
 * (clear offsets, crossing rule) are sufficient conditions for a clean joint
 * only for joints whose branches are spread out; crowded joints (several
 * children in one quadrant, children re-attached close to their old joint,
 * short segments between two joints) can still fold.  So the prepared tree
 * is tiled (or the caller's surface is made), the intersecting face pairs
 * are found (selfint.c), and each pair is charged to the joint nearest to
 * its faces: that joint is widened (its clearance x 1.5: the children's
 * first kept sections move out, Fig. 9's "step too small" side), or, when
 * the segment ending there is shorter than 2 (r0 + r1) and widening did not
 * help, merged into its start joint as one n-furcation (its children are
 * then never re-attached by pp_reattach_parallel, which would split the
 * joint again).  A child that never clears a widened joint is dropped as a
 * short leaf (counted).  A joint widened MAX_WIDEN times that still folds
 * loses the smallest child subtree taking part in its pairs (counted in
 * branches_removed): the last resort that makes the loop end clean.  Pairs
 * with no joint within JOINT_REACH joint radii (branches that cross away
 * from any joint: a precondition) are left and reported. */
#include "prepare_internal.h"
#include "selfint.h"
#include "vec3.h"

#include <math.h>
#include <stdint.h>
#include <string.h>

/* Faces further than this many joint radii from every joint are not
 * charged to a joint. */
#define JOINT_REACH 8.0
#define MAX_WIDEN 3

static void face_centroid(const tt_mesh *m, size_t f, double c[3])
{
    c[0] = c[1] = c[2] = 0;
    for (unsigned k = 0; k < m->face_size; k++) {
        const double *p = &m->points[3 * (size_t)m->faces[m->face_size * f + k]];
        v3_add(c, p, c);
    }
    v3_scale(c, 1.0 / m->face_size);
}

/* The built tree's segment whose end is the joint nearest to face f (its
 * segment's start or end joint), or -1. */
static int32_t face_joint(const tt_tree *t, const tt_mesh *m, size_t f)
{
    const tt_segment *sg = tt_tree_segments(t);
    const tt_section *q = tt_tree_sections(t);
    int32_t a = m->face_segment[f];
    if (a < 0 || (size_t)a >= tt_tree_segment_count(t))
        return -1;
    double c[3], best = JOINT_REACH;
    face_centroid(m, f, c);
    int32_t j = -1;
    int32_t cand[2] = {sg[a].parent, sg[a].first_child >= 0 ? a : -1};
    for (int k = 0; k < 2; k++) {
        int32_t s = cand[k];
        if (s < 0 || sg[s].first_child < 0)
            continue;
        const tt_section *J = &q[sg[s].first + sg[s].count - 1];
        double d[3];
        v3_sub(c, J->c, d);
        double rel = sqrt(v3_norm2(d)) / J->r;
        if (rel < best) {
            best = rel;
            j = s;
        }
    }
    return j;
}

/* The faces' joints are one joint, or two closer than 2 (r + r') (which
 * widening or merging can separate); -1 (no joint near) never is. */
static int same_joint(const tt_tree *t, int32_t a, int32_t b)
{
    if (a < 0 || b < 0)
        return 0;
    if (a == b)
        return 1;
    const tt_segment *sg = tt_tree_segments(t);
    const tt_section *q = tt_tree_sections(t);
    const tt_section *A = &q[sg[a].first + sg[a].count - 1], *B = &q[sg[b].first + sg[b].count - 1];
    double d[3];
    v3_sub(A->c, B->c, d);
    return sqrt(v3_norm2(d)) <= 2.0 * (A->r + B->r);
}

/* One segment, parent and child, or siblings: they meet at a joint. */
static int related(const tt_tree *t, int32_t a, int32_t b)
{
    const tt_segment *sg = tt_tree_segments(t);
    return a == b || sg[a].parent == b || sg[b].parent == a ||
           (sg[a].parent >= 0 && sg[a].parent == sg[b].parent);
}

static tt_status make_surface(pp_work *w, const tt_tree *t, tt_mesh *m)
{
    if (w->opt->surface) {
        tt_status st = w->opt->surface(w->ctx, t, w->opt->surface_user, m);
        if (!st && !m->face_segment)
            st = tt_error(w->ctx, TT_ERR_INVALID,
                          "prepare: the verification surface has no face segments");
        return st;
    }
    tt_tile_options to;
    tt_tile_options_default(&to);
    to.ring_scale = w->opt->ring_scale;
    return tt_tile(w->ctx, t, &to, m, NULL);
}

/* Sections in the subtree of c (explicit stack). */
static size_t subtree_size(const pp_work *w, int32_t c, int32_t *stack)
{
    size_t n = 0, top = 0;
    stack[top++] = c;
    while (top) {
        int32_t s = stack[--top];
        n += w->s[s].n;
        for (int32_t k = w->first_child[s]; k >= 0; k = w->next_sib[k])
            stack[top++] = k;
    }
    return n;
}

/* The child of joint s to drop: the smallest subtree among the children
 * taking part in its pairs (bad & 2), else among all. */
static int32_t drop_choice(pp_work *w, int32_t s, const char *bad)
{
    int32_t *stack = tt_alloc(w->ctx, (w->n ? w->n : 1) * sizeof *stack);
    if (!stack)
        return -1;
    int32_t best = -1;
    size_t bsize = SIZE_MAX;
    for (int pass = 0; pass < 2 && best < 0; pass++)
        for (int32_t c = w->first_child[s]; c >= 0; c = w->next_sib[c]) {
            if (pass == 0 && !(bad[c] & 2))
                continue;
            size_t z = subtree_size(w, c, stack);
            if (z < bsize) {
                bsize = z;
                best = c;
            }
        }
    tt_free(w->ctx, stack);
    return best;
}

static tt_status drop_subtree(pp_work *w, int32_t c)
{
    int32_t *stack = tt_alloc(w->ctx, (w->n ? w->n : 1) * sizeof *stack);
    if (!stack)
        return tt_error(w->ctx, TT_ERR_NOMEM, "prepare: out of memory");
    size_t top = 0, segments = 0;
    stack[top++] = c;
    while (top) {
        int32_t s = stack[--top];
        w->s[s].alive = 0;
        segments++;
        for (int32_t k = w->first_child[s]; k >= 0; k = w->next_sib[k])
            stack[top++] = k;
    }
    tt_free(w->ctx, stack);
    w->st->branches_removed++;
    /* p[0] is the joint (a child's copy of its parent's end), p[1] its own */
    const pp_seg *g = &w->s[c];
    const tt_section *a = &g->p[0], *b = &g->p[g->n > 1 ? 1 : 0];
    tt_warn(w->ctx,
            "prepare: removed the branch leaving (%.1f, %.1f, %.1f) mm, radius %.2f mm (%zu "
            "segment%s) to end self-intersections",
            a->c[0], a->c[1], a->c[2], b->r, segments, segments == 1 ? "" : "s");
    pp_children(w);
    return TT_OK;
}

/* Of working segments wa and wb, the one whose subtree is smaller, never a
 * root (-1: both are roots). */
static int32_t smaller_branch(pp_work *w, int32_t wa, int32_t wb, int32_t *stack)
{
    size_t za = w->s[wa].parent >= 0 ? subtree_size(w, wa, stack) : SIZE_MAX;
    size_t zb = w->s[wb].parent >= 0 ? subtree_size(w, wb, stack) : SIZE_MAX;
    if (za == SIZE_MAX && zb == SIZE_MAX)
        return -1;
    return za <= zb ? wa : wb;
}

/* drop_only: of each pair, the working segment to remove (-1: none, both
 * are one root segment or a removed one) — the child of a parent-child
 * pair, else the smaller subtree of two, never a root. */
static int32_t pair_victim(pp_work *w, const tt_tree *built, int32_t a, int32_t b, int32_t *stack)
{
    if ((size_t)a >= w->nwmap || (size_t)b >= w->nwmap)
        return -1;
    int32_t wa = w->wmap[a], wb = w->wmap[b];
    if (!w->s[wa].alive || !w->s[wb].alive)
        return -1;
    const tt_segment *sg = tt_tree_segments(built);
    if (wa == wb)
        return w->s[wa].parent >= 0 ? wa : -1;
    if (sg[a].parent == b)
        return wa;
    if (sg[b].parent == a)
        return wb;
    return smaller_branch(w, wa, wb, stack);
}

tt_status pp_verify(pp_work *w, const tt_tree *built, int drop_only, size_t *pairs,
                    size_t *marked, size_t *foreign)
{
    *pairs = *marked = *foreign = 0;
    tt_mesh m;
    tt_mesh_init(&m);
    tt_status st = make_surface(w, built, &m);
    /* one check lists the pairs into a buffer of a usual round's size; only
     * a round with more pairs than that runs the check a second time */
    size_t n = 0, maxp = 4096;
    uint32_t *pr = NULL;
    char *bad = NULL;
    int32_t *stack = NULL; /* for subtree sizes */
    if (!st && !(pr = tt_alloc(w->ctx, 2 * maxp * sizeof *pr)))
        st = tt_error(w->ctx, TT_ERR_NOMEM, "prepare: out of memory");
    if (!st)
        st = tt_mesh_self_intersection_pairs_(w->ctx, &m, &n, pr, maxp);
    if (!st && n > maxp) {
        tt_free(w->ctx, pr);
        maxp = n;
        if (!(pr = tt_alloc(w->ctx, 2 * maxp * sizeof *pr)))
            st = tt_error(w->ctx, TT_ERR_NOMEM, "prepare: out of memory for %zu face pairs", n);
        else
            st = tt_mesh_self_intersection_pairs_(w->ctx, &m, &n, pr, maxp);
    }
    if (st || !n)
        goto done;
    bad = tt_calloc(w->ctx, w->n ? w->n : 1, 1);
    stack = tt_alloc(w->ctx, (w->n ? w->n : 1) * sizeof *stack);
    if (!bad || !stack) {
        st = tt_error(w->ctx, TT_ERR_NOMEM, "prepare: out of memory for %zu face pairs", n);
        goto done;
    }
    *pairs = n;
    const tt_segment *sg = tt_tree_segments(built);
    if (drop_only) {
        for (size_t i = 0; i < n && i < maxp && !st; i++) {
            int32_t v = pair_victim(w, built, m.face_segment[pr[2 * i]],
                                    m.face_segment[pr[2 * i + 1]], stack);
            if (v >= 0 && !(st = drop_subtree(w, v)))
                (*marked)++;
        }
        goto done;
    }
    for (size_t i = 0; i < n && i < maxp; i++) {
        int32_t j[2];
        for (int k = 0; k < 2; k++)
            j[k] = face_joint(built, &m, pr[2 * i + k]);
        if (!related(built, m.face_segment[pr[2 * i]], m.face_segment[pr[2 * i + 1]]) &&
            !same_joint(built, j[0], j[1])) {
            (*foreign)++; /* branches that meet at no joint here: a precondition */
            continue;
        }
        for (int k = 0; k < 2; k++) {
            if (j[k] < 0 || (size_t)j[k] >= w->nwmap)
                continue;
            bad[w->wmap[j[k]]] |= 1;
            int32_t a = m.face_segment[pr[2 * i + k]];
            if (sg[a].parent == j[k])
                bad[w->wmap[a]] |= 2; /* a child at that joint takes part */
        }
    }
    for (size_t s = 0; s < w->n; s++) {
        pp_seg *g = &w->s[s];
        if (!bad[s] || !g->alive)
            continue;
        if (!(bad[s] & 1))
            continue;
        double L = pp_length(g->p, g->n);
        int is_short = g->parent >= 0 && L < 2.0 * (g->p[0].r + g->p[g->n - 1].r);
        if (is_short && g->widened >= 1 && !g->force_merge) {
            g->force_merge = 1;
            (*marked)++;
        } else if (g->widened < MAX_WIDEN) {
            g->clear_mul = (g->clear_mul > 0 ? g->clear_mul : 1.0) * 1.5;
            g->widened++;
            (*marked)++;
        } else {
            int32_t c = drop_choice(w, (int32_t)s, bad);
            if (c >= 0 && (st = drop_subtree(w, c)))
                goto done;
            if (c >= 0)
                (*marked)++;
        }
    }
    /* nothing left to widen, merge or drop at joints: branches that cross
     * away from their joints — the smaller subtree of each crossing pair goes */
    const size_t joint_repairs = *marked;
    for (size_t i = 0; i < n && i < maxp && !joint_repairs; i++) {
        int32_t a = m.face_segment[pr[2 * i]], b = m.face_segment[pr[2 * i + 1]];
        if ((size_t)a >= w->nwmap || (size_t)b >= w->nwmap)
            continue;
        int32_t wa = w->wmap[a], wb = w->wmap[b];
        if (wa == wb || !w->s[wa].alive || !w->s[wb].alive)
            continue;
        if (related(built, a, b) ||
            same_joint(built, face_joint(built, &m, pr[2 * i]), face_joint(built, &m, pr[2 * i + 1])))
            continue;
        int32_t v = smaller_branch(w, wa, wb, stack);
        if (v < 0)
            continue; /* two roots */
        if ((st = drop_subtree(w, v)))
            goto done;
        (*marked)++;
    }
done:
    tt_free(w->ctx, stack);
    tt_free(w->ctx, pr);
    tt_free(w->ctx, bad);
    tt_mesh_free(&m);
    return st;
}
