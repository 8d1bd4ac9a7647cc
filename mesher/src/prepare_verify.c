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
#include "selfint_cache.h"
#include "vec3.h"

#include <math.h>
#include <stdint.h>
#include <string.h>

/* Faces further than this many joint radii from every joint are not
 * charged to a joint. */
#define JOINT_REACH 8.0
#define MAX_WIDEN 3
/* A joint whose folding children are all main vessels (pp_mark_keep) is
 * widened up to this many times, then those children's first sections are
 * thinned in KEEP_THIN_STEPS steps up to keep_radius_tolerance. */
#define MAX_WIDEN_KEEP 6
#define KEEP_THIN_STEPS 3

double pp_branch_radius(const pp_seg *g)
{
    double sum = 0;
    for (size_t k = 1; k < g->n; k++)
        sum += g->p[k].r;
    return g->n > 1 ? sum / (double)(g->n - 1) : g->p[0].r;
}

/* Distance from x to the tube of slab a-b (centre line minus radius). */
static double slab_dist(const double x[3], const tt_section *a, const tt_section *b)
{
    double ab[3], ax[3];
    v3_sub(b->c, a->c, ab);
    v3_sub(x, a->c, ax);
    double L2 = v3_norm2(ab), t = L2 > 0 ? v3_dot(ax, ab) / L2 : 0;
    t = t < 0 ? 0 : t > 1 ? 1 : t;
    double d[3] = {ax[0] - t * ab[0], ax[1] - t * ab[1], ax[2] - t * ab[2]};
    return sqrt(v3_norm2(d)) - (a->r + t * (b->r - a->r));
}

/* 1 when every section centre of g (after its joint) lies inside the tubes
 * of segment h. */
static int inside_of(const pp_seg *g, const pp_seg *h)
{
    for (size_t k = 1; k < g->n; k++) {
        int inside = 0;
        for (size_t j = 0; j + 1 < h->n && !inside; j++)
            inside = slab_dist(g->p[k].c, &h->p[j], &h->p[j + 1]) <= 0;
        if (!inside)
            return 0;
    }
    return g->n > 1;
}

/* 1 when leaf s only retraces its parent or a sibling before it (a
 * duplicate path): it adds no vessel of its own. */
static int retraces(const pp_work *w, size_t s)
{
    const pp_seg *g = &w->s[s];
    if (inside_of(g, &w->s[g->parent]))
        return 1;
    for (size_t t = 0; t < s; t++)
        if (w->s[t].alive && w->s[t].parent == g->parent && inside_of(g, &w->s[t]))
            return 1;
    return 0;
}

tt_status pp_mark_keep(pp_work *w)
{
    if (w->nkeep < w->n || !w->keep) {
        size_t n = w->n ? w->n : 1;
        char *k = tt_realloc(w->ctx, w->keep, n), *b = k ? tt_realloc(w->ctx, w->kept_bad, n) : NULL;
        if (k)
            w->keep = k;
        if (b) {
            memset(b + w->nkeep, 0, n - w->nkeep);
            w->kept_bad = b;
            w->nkeep = n;
        }
        if (!k || !b)
            return tt_error(w->ctx, TT_ERR_NOMEM, "prepare: out of memory");
    }
    memset(w->keep, 0, w->nkeep);
    const tt_prepare_options *o = w->opt;
    int32_t near = -1;
    double best = INFINITY;
    for (size_t s = 0; s < w->n; s++) {
        const pp_seg *g = &w->s[s];
        if (!g->alive)
            continue;
        if (o->has_keep_point)
            for (size_t k = 0; k + 1 < g->n; k++) {
                double d = slab_dist(o->keep_point, &g->p[k], &g->p[k + 1]);
                if (d < best) {
                    best = d;
                    near = (int32_t)s;
                }
            }
        if (g->parent < 0) {
            w->keep[s] = 1;
            continue;
        }
        double r = pp_branch_radius(g);
        if ((o->keep_radius_mm > 0 && r >= o->keep_radius_mm) ||
            (o->keep_ratio > 0 && r >= o->keep_ratio * g->p[0].r))
            w->keep[s] = 1;
    }
    if (near >= 0)
        w->keep[near] = 1;
    /* a leaf that only retraces its parent or a sibling adds no vessel: it
     * is not kept (kept, it tiles onto the other's surface: degenerate
     * faces; leaves are told by a child count, before ancestors are marked) */
    {
        char *has_child = tt_calloc(w->ctx, w->n ? w->n : 1, 1);
        if (!has_child)
            return tt_error(w->ctx, TT_ERR_NOMEM, "prepare: out of memory");
        for (size_t s = 0; s < w->n; s++)
            if (w->s[s].alive && w->s[s].parent >= 0)
                has_child[w->s[s].parent] = 1;
        for (size_t s = 0; s < w->n; s++)
            if (w->keep[s] && w->s[s].alive && w->s[s].parent >= 0 && !has_child[s] &&
                retraces(w, s))
                w->keep[s] = 0;
        tt_free(w->ctx, has_child);
    }
    /* ancestors: removing one removes the main vessel with it (parents
     * have smaller indices, so one pass from the end sees children first) */
    for (size_t s = w->n; s-- > 0;)
        if (w->keep[s] && w->s[s].alive && w->s[s].parent >= 0)
            w->keep[w->s[s].parent] = 1;
    return TT_OK;
}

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
 * taking part in its pairs (bad & 2), else (passes 2) among all; never a
 * main vessel (-1: none). */
static int32_t drop_choice(pp_work *w, int32_t s, const char *bad, int passes)
{
    int32_t *stack = tt_alloc(w->ctx, (w->n ? w->n : 1) * sizeof *stack);
    if (!stack)
        return -1;
    int32_t best = -1;
    size_t bsize = SIZE_MAX;
    /* only a child taking part (pass 0) or, when none does, any (pass 1);
     * never a main vessel */
    for (int pass = 0; pass < passes && best < 0; pass++)
        for (int32_t c = w->first_child[s]; c >= 0; c = w->next_sib[c]) {
            if ((pass == 0 && !(bad[c] & 2)) || w->keep[c])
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
 * main vessel (w->keep: roots among them; -1: both are). */
static int32_t smaller_branch(pp_work *w, int32_t wa, int32_t wb, int32_t *stack)
{
    size_t za = !w->keep[wa] ? subtree_size(w, wa, stack) : SIZE_MAX;
    size_t zb = !w->keep[wb] ? subtree_size(w, wb, stack) : SIZE_MAX;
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
        return !w->keep[wa] ? wa : -1;
    if (sg[a].parent == b)
        return !w->keep[wa] ? wa : -1;
    if (sg[b].parent == a)
        return !w->keep[wb] ? wb : -1;
    return smaller_branch(w, wa, wb, stack);
}

/* Joint s folds and every child taking part is a main vessel: widen it
 * again (up to MAX_WIDEN_KEEP), then thin those children's first sections
 * a step more (up to keep_radius_tolerance).  0: nothing left to try. */
static int keep_repair(pp_work *w, int32_t s, const char *bad)
{
    pp_seg *g = &w->s[s];
    if (g->widened < MAX_WIDEN_KEEP) {
        g->clear_mul = (g->clear_mul > 0 ? g->clear_mul : 1.0) * 1.5;
        g->widened++;
        return 1;
    }
    const double tol = w->opt->keep_radius_tolerance, step = tol / KEEP_THIN_STEPS;
    int any = 0, changed = 0;
    for (int pass = 0; pass < 2 && !any; pass++)
        for (int32_t c = w->first_child[s]; c >= 0; c = w->next_sib[c]) {
            if (pass == 0 && !(bad[c] & 2))
                continue;
            any = 1;
            pp_seg *h = &w->s[c];
            if (step > 0 && h->shrink < tol - 1e-12) {
                h->shrink = fmin(tol, h->shrink + step);
                w->st->radii_lowered++;
                changed = 1;
            }
        }
    return changed;
}

/* Mark (kept_bad) the main vessels taking part in pairs no removal may end
 * (both faces' branches are main vessels); returns the number of such pairs. */
static size_t kept_pairs(pp_work *w, const tt_mesh *m, const uint32_t *pr, size_t n,
                         char *kept_bad)
{
    size_t k = 0;
    for (size_t i = 0; i < n; i++) {
        int32_t a = m->face_segment[pr[2 * i]], b = m->face_segment[pr[2 * i + 1]];
        if (a < 0 || b < 0 || (size_t)a >= w->nwmap || (size_t)b >= w->nwmap)
            continue;
        int32_t wa = w->wmap[a], wb = w->wmap[b];
        if (!w->keep[wa] || !w->keep[wb])
            continue;
        k++;
        kept_bad[w->s[wa].parent >= 0 ? wa : wb] = 1;
        if (w->s[wb].parent >= 0)
            kept_bad[wb] = 1;
    }
    return k;
}

tt_status pp_verify(pp_work *w, const tt_tree *built, int drop_only, size_t *pairs,
                    size_t *marked, size_t *foreign, size_t *kept)
{
    *pairs = *marked = *foreign = *kept = 0;
    tt_status st0 = pp_mark_keep(w);
    if (st0)
        return st0;
    memset(w->kept_bad, 0, w->nkeep);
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
        st = tt_selfint_cache_pairs(w->ctx, &w->si_cache, &m, -1, &n, pr, maxp);
    if (!st && n > maxp) {
        tt_free(w->ctx, pr);
        maxp = n;
        if (!(pr = tt_alloc(w->ctx, 2 * maxp * sizeof *pr)))
            st = tt_error(w->ctx, TT_ERR_NOMEM, "prepare: out of memory for %zu face pairs", n);
        else
            st = tt_selfint_cache_pairs(w->ctx, &w->si_cache, &m, -1, &n, pr, maxp);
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
    *kept = kept_pairs(w, &m, pr, n < maxp ? n : maxp, w->kept_bad);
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
            j[k] = face_joint(built, &m, pr[2 * i + (size_t)k]);
        if (!related(built, m.face_segment[pr[2 * i]], m.face_segment[pr[2 * i + 1]]) &&
            !same_joint(built, j[0], j[1])) {
            (*foreign)++; /* branches that meet at no joint here: a precondition */
            continue;
        }
        for (int k = 0; k < 2; k++) {
            if (j[k] < 0 || (size_t)j[k] >= w->nwmap)
                continue;
            bad[w->wmap[j[k]]] |= 1;
            int32_t a = m.face_segment[pr[2 * i + (size_t)k]];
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
            /* a thin child taking part goes; where only main vessels take
             * part they are repaired further, and only when nothing is left
             * to try there does a thin child not taking part go */
            int32_t c = drop_choice(w, (int32_t)s, bad, 1);
            if (c < 0 && keep_repair(w, (int32_t)s, bad)) {
                (*marked)++;
                continue;
            }
            if (c < 0)
                c = drop_choice(w, (int32_t)s, bad, 2);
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
