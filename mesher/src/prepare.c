/* tt_prepare: the centerline tree as tracked -> a tree that tiles cleanly.
 * Order of the passes (each iterative, in segment index order):
 *   1. clean every polyline (duplicates, zero-length slabs, 180-degree spikes)
 *   2. light smoothing of densely sampled parts, radius-slope limit
 *   3. repeat: join single-child chains; clear offsets at every joint; drop
 *      leaves that never leave their joint's clearance; merge joints whose
 *      connecting segment is shorter than the two clear offsets into one
 *      n-furcation — until nothing changes
 *   4. resample each segment between its clear offsets (spacing x diameter,
 *      denser on bends)
 *   5. thin sections where consecutive cross-sections would cross
 *   6. radius-slope limit on the result, build the tree (parents first). */
#include "prepare_internal.h"
#include "tree_internal.h"
#include "selfint_cache.h"

#include <math.h>
#include <string.h>

/* Verification rounds after opt.verify_rounds that only remove branches. */
#define FINISH_ROUNDS 8

void tt_prepare_options_default(tt_prepare_options *o)
{
    memset(o, 0, sizeof *o);
    o->spacing_factor = 1.0;
    o->smoothing = 1;
    o->merge_joints = 1;
    o->clearance = 1.25;
    o->max_radius_slope = 0.5;
    o->bend_tolerance = 0.02;
    o->parallel_deg = 15.0;
    o->verify_rounds = 16;
    o->keep_radius_mm = 2.0;
    o->keep_ratio = 0.5;
    o->keep_radius_tolerance = 0.15;
    o->ring_scale = 1.0;
}

static tt_status check_options(tt_context *ctx, const tt_prepare_options *o)
{
    if (!(o->spacing_factor >= 0.05 && o->spacing_factor <= 20))
        return tt_error(ctx, TT_ERR_INVALID, "prepare: spacing_factor %g is outside [0.05, 20]",
                        o->spacing_factor);
    if (!(o->clearance >= 0.5 && o->clearance <= 5))
        return tt_error(ctx, TT_ERR_INVALID, "prepare: clearance %g is outside [0.5, 5]", o->clearance);
    if (!(o->max_radius_slope > 0 && o->max_radius_slope <= 10))
        return tt_error(ctx, TT_ERR_INVALID, "prepare: max_radius_slope %g is outside (0, 10]",
                        o->max_radius_slope);
    if (!(o->bend_tolerance >= 0.001 && o->bend_tolerance <= 1))
        return tt_error(ctx, TT_ERR_INVALID, "prepare: bend_tolerance %g is outside [0.001, 1]",
                        o->bend_tolerance);
    if (!(o->ring_scale > 0 && o->ring_scale <= 5))
        return tt_error(ctx, TT_ERR_INVALID, "prepare: ring_scale %g is outside (0, 5]", o->ring_scale);
    if (o->verify_rounds < 0 || o->verify_rounds > 100)
        return tt_error(ctx, TT_ERR_INVALID, "prepare: verify_rounds %d is outside [0, 100]",
                        o->verify_rounds);
    if (!(o->keep_radius_mm >= 0 && o->keep_radius_mm <= 1e6))
        return tt_error(ctx, TT_ERR_INVALID, "prepare: keep_radius_mm %g is outside [0, 1e6]",
                        o->keep_radius_mm);
    if (!(o->keep_ratio >= 0 && o->keep_ratio <= 10))
        return tt_error(ctx, TT_ERR_INVALID, "prepare: keep_ratio %g is outside [0, 10]",
                        o->keep_ratio);
    if (!(o->keep_radius_tolerance >= 0 && o->keep_radius_tolerance <= 0.5))
        return tt_error(ctx, TT_ERR_INVALID,
                        "prepare: keep_radius_tolerance %g is outside [0, 0.5]",
                        o->keep_radius_tolerance);
    if (o->has_keep_point && !(isfinite(o->keep_point[0]) && isfinite(o->keep_point[1]) &&
                               isfinite(o->keep_point[2])))
        return tt_error(ctx, TT_ERR_INVALID, "prepare: keep_point is not finite");
    if (!(o->parallel_deg >= 0 && o->parallel_deg <= 90))
        return tt_error(ctx, TT_ERR_INVALID, "prepare: parallel_deg %g is outside [0, 90]",
                        o->parallel_deg);
    return TT_OK;
}

static void work_free(pp_work *w)
{
    if (w->s)
        for (size_t i = 0; i < w->n; i++) {
            tt_free(w->ctx, w->s[i].p);
            tt_free(w->ctx, w->s[i].q);
        }
    tt_free(w->ctx, w->s);
    tt_free(w->ctx, w->first_child);
    tt_free(w->ctx, w->next_sib);
    tt_free(w->ctx, w->wmap);
    tt_free(w->ctx, w->keep);
    tt_free(w->ctx, w->kept_bad);
    tt_selfint_cache_destroy(w->ctx, w->si_cache);
    pp_memo_free(w);
}

static tt_status load(pp_work *w, const tt_tree *t)
{
    size_t n = tt_tree_segment_count(t);
    const tt_segment *seg = tt_tree_segments(t);
    const tt_section *sec = tt_tree_sections(t);
    w->n = n;
    w->s = tt_calloc(w->ctx, n ? n : 1, sizeof *w->s);
    w->first_child = tt_calloc(w->ctx, n ? n : 1, sizeof *w->first_child);
    w->next_sib = tt_calloc(w->ctx, n ? n : 1, sizeof *w->next_sib);
    if (!w->s || !w->first_child || !w->next_sib)
        return tt_error(w->ctx, TT_ERR_NOMEM, "prepare: out of memory for %zu segments", n);
    for (size_t i = 0; i < n; i++) {
        pp_seg *g = &w->s[i];
        tt_status st = pp_reserve(w->ctx, g, seg[i].count);
        if (st)
            return st;
        memcpy(g->p, &sec[seg[i].first], seg[i].count * sizeof *g->p);
        g->n = seg[i].count;
        g->parent = seg[i].parent;
        g->alive = 1;
        g->clear_mul = 1;
        g->source_id = seg[i].source_id;
        if (g->parent >= (int32_t)i)
            return tt_error(w->ctx, TT_ERR_TOPOLOGY, "prepare: segment %zu has parent %d after it",
                            i, g->parent);
    }
    return TT_OK;
}

/* child.p = par.p[0 .. n-2] ++ child.p  (child.p[0] == par.p[n-1]) */
static tt_status prefix(pp_work *w, pp_seg *c, const pp_seg *par)
{
    size_t add = par->n - 1;
    tt_status st = pp_reserve(w->ctx, c, c->n + add);
    if (st)
        return st;
    memmove(&c->p[add], c->p, c->n * sizeof *c->p);
    memcpy(c->p, par->p, add * sizeof *c->p);
    c->n += add;
    return TT_OK;
}

/* Join every single-child joint: the child's points are appended to the
 * parent and the child's children become the parent's. */
static tt_status join_chains(pp_work *w)
{
    pp_children(w);
    for (size_t s = 0; s < w->n; s++) {
        pp_seg *g = &w->s[s];
        while (g->alive && w->first_child[s] >= 0 && w->next_sib[w->first_child[s]] < 0) {
            int32_t c = w->first_child[s];
            pp_seg *h = &w->s[c];
            tt_status st = pp_reserve(w->ctx, g, g->n + h->n - 1);
            if (st)
                return st;
            memcpy(&g->p[g->n], &h->p[1], (h->n - 1) * sizeof *g->p);
            g->n += h->n - 1;
            g->source_id = h->source_id;
            g->pinned = h->pinned;
            g->clear_mul = h->clear_mul;
            g->widened = h->widened;
            g->force_merge = h->force_merge;
            h->alive = 0;
            w->first_child[s] = -1;
            /* re-parent c's children (they come after c, so after s) */
            int32_t last = -1;
            for (int32_t k = w->first_child[c]; k >= 0; k = w->next_sib[k]) {
                w->s[k].parent = (int32_t)s;
                last = k;
            }
            if (last >= 0)
                w->first_child[s] = w->first_child[c];
            w->first_child[c] = -1;
            w->st->chains_joined++;
        }
    }
    pp_children(w);
    return TT_OK;
}

/* Drop leaves that never clear their joint, merge too-short inner segments
 * into their start joint.  *changed = something happened. */
/* A root whose open end lies on its own end joint (its polyline goes out
 * and comes back: a re-rooted tree whose first leaf was dropped) has no
 * direction, and its tube would tile into degenerate faces.  It is given
 * one: straight back from the joint, against its children's mean
 * direction, two of the joint's largest radii long.  Returns how many. */
static size_t lengthen_point_roots(pp_work *w)
{
    size_t done = 0;
    for (size_t i = 0; i < w->n; i++) {
        pp_seg *g = &w->s[i];
        if (!g->alive || g->parent >= 0 || g->n < 2)
            continue;
        const tt_section *e = &g->p[g->n - 1];
        double chord = 0;
        for (int k = 0; k < 3; k++)
            chord += (e->c[k] - g->p[0].c[k]) * (e->c[k] - g->p[0].c[k]);
        if (sqrt(chord) > 1e-3 * (1.0 + e->r))
            continue;
        double dir[3] = {0, 0, 0}, rmax = e->r;
        for (size_t j = 0; j < w->n; j++) {
            const pp_seg *c = &w->s[j];
            if (!c->alive || c->parent != (int32_t)i || c->n < 2)
                continue;
            double d[3], len = 0;
            for (int k = 0; k < 3; k++) {
                d[k] = c->p[c->n - 1].c[k] - c->p[0].c[k];
                len += d[k] * d[k];
            }
            len = sqrt(len);
            for (int k = 0; k < 3 && len > 0; k++)
                dir[k] += d[k] / len;
            rmax = fmax(rmax, c->p[0].r);
        }
        double dl = sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
        if (!(dl > 1e-12)) {
            dir[0] = dir[1] = 0;
            dir[2] = dl = 1;
        }
        const double L = 2.0 * fmax(rmax, 1e-3);
        for (size_t k = 0; k + 1 < g->n; k++) {
            double f = L * (double)(g->n - 1 - k) / (double)(g->n - 1);
            for (int a = 0; a < 3; a++)
                g->p[k].c[a] = e->c[a] - dir[a] / dl * f;
        }
        done++;
    }
    return done;
}

static tt_status merge_and_drop(pp_work *w, int *changed)
{
    *changed = 0;
    tt_status st = pp_mark_keep(w);
    if (st)
        return st;
    char *touched = tt_calloc(w->ctx, w->n ? w->n : 1, 1);
    if (!touched)
        return tt_error(w->ctx, TT_ERR_NOMEM, "prepare: out of memory");
    for (size_t s = 0; s < w->n && !st; s++) {
        pp_seg *g = &w->s[s];
        if (!g->alive || g->parent < 0 || touched[g->parent] || touched[s])
            continue;
        double L = pp_length(g->p, g->n);
        int leaf = w->first_child[s] < 0;
        if (leaf) {
            /* a main vessel stays (resampled below) unless it is a stub
             * inside its parent's tube (no longer than the joint's radius) */
            if (isinf(g->t0) && (!w->keep[s] || L <= g->p[0].r)) {
                tt_warn(w->ctx,
                        "prepare: removed the short leaf leaving (%.1f, %.1f, %.1f) mm, radius "
                        "%.2f mm, %.1f mm long (inside its joint's clearance)",
                        g->p[0].c[0], g->p[0].c[1], g->p[0].c[2], pp_branch_radius(g), L);
                g->alive = 0;
                w->st->short_leaves_removed++;
                touched[s] = 1;
                touched[g->parent] = 1;
                *changed = 1;
            }
            continue;
        }
        if (!g->force_merge && (!w->opt->merge_joints || g->pinned || !(g->t0 + g->t1 > L)))
            continue;
        /* the merged joint keeps the wider of the two clearances */
        pp_seg *par = &w->s[g->parent];
        if (g->clear_mul > par->clear_mul)
            par->clear_mul = g->clear_mul;
        if (g->widened > par->widened)
            par->widened = g->widened;
        for (int32_t c = w->first_child[s]; c >= 0 && !st; c = w->next_sib[c]) {
            st = prefix(w, &w->s[c], g);
            w->s[c].parent = g->parent;
            if (g->force_merge)
                w->s[c].no_reattach = 1; /* else it would split the merged joint again */
            touched[c] = 1;
        }
        g->alive = 0;
        touched[s] = 1;
        touched[g->parent] = 1; /* its child list is stale until pp_children */
        w->st->joints_merged++;
        *changed = 1;
    }
    tt_free(w->ctx, touched);
    if (*changed)
        pp_children(w);
    return st;
}

/* A kept branch's first sections thinned by g->shrink (pp_verify), fading
 * out over two of its radii of arc length from the joint. */
static void thin_start(pp_seg *g)
{
    double r = g->nq > 1 ? g->q[1].r : g->q[0].r, acc = 0;
    for (size_t k = 1; k < g->nq; k++) {
        const double *a = g->q[k - 1].c, *b = g->q[k].c;
        acc += sqrt((b[0] - a[0]) * (b[0] - a[0]) + (b[1] - a[1]) * (b[1] - a[1]) +
                    (b[2] - a[2]) * (b[2] - a[2]));
        if (acc >= 2.0 * r)
            break;
        g->q[k].r *= 1.0 - g->shrink * (1.0 - acc / (2.0 * r));
    }
}

/* The tree of the alive working segments, parents first (breadth-first from
 * each root).  dense = 0: the resampled sections q, radius-slope limit
 * applied, w->wmap set (the prepared tree).  dense = 1: the cleaned dense
 * polylines p as they are (the fit target, tt_prepare_with_target); w->wmap
 * is left as the prepared tree's. */
static tt_status build(pp_work *w, int dense, tt_tree **out)
{
    tt_tree *t;
    tt_status st = tt_tree_create(w->ctx, &t);
    if (st)
        return st;
    int32_t *map = tt_calloc(w->ctx, w->n ? w->n : 1, sizeof *map);
    if (!dense) {
        tt_free(w->ctx, w->wmap);
        w->nwmap = 0;
        w->wmap = tt_calloc(w->ctx, w->n ? w->n : 1, sizeof *w->wmap);
    }
    int32_t *queue = tt_calloc(w->ctx, w->n ? w->n : 1, sizeof *queue);
    if (!map || !queue || (!dense && !w->wmap)) {
        st = tt_error(w->ctx, TT_ERR_NOMEM, "prepare: out of memory");
        goto done;
    }
    pp_children(w);
    for (size_t r = 0; r < w->n && !st; r++) {
        if (!w->s[r].alive || w->s[r].parent >= 0)
            continue;
        size_t head = 0, tail = 0;
        queue[tail++] = (int32_t)r;
        while (head < tail && !st) {
            int32_t s = queue[head++];
            pp_seg *g = &w->s[s];
            int32_t idx;
            tt_section *q = dense ? g->p : g->q;
            size_t nq = dense ? g->n : g->nq;
            if (!dense) {
                if (g->parent >= 0)
                    g->q[0] = w->s[g->parent].q[w->s[g->parent].nq - 1];
                w->st->radius_jumps +=
                    pp_clamp_radius(g->q, g->nq, w->opt->max_radius_slope, g->parent >= 0);
                if (g->parent >= 0 && g->shrink > 0)
                    thin_start(g);
            }
            if (dense && nq < 2) {
                st = tt_error(w->ctx, TT_ERR_INTERNAL, "prepare: segment %d has %zu sections",
                              (int)s, nq);
                break;
            }
            /* a child's joint copy is the parent's end, as tt_tree_add_segment prepends it */
            if (g->parent < 0)
                st = tt_tree_add_segment(w->ctx, t, -1, nq, q, &idx);
            else
                st = tt_tree_add_segment(w->ctx, t, map[g->parent], nq - 1, q + 1, &idx);
            if (st)
                break;
            map[s] = idx;
            if (!dense) {
                w->wmap[idx] = s;
                w->nwmap = (size_t)idx + 1 > w->nwmap ? (size_t)idx + 1 : w->nwmap;
            }
            t->seg[idx].source_id = g->source_id;
            for (int32_t c = w->first_child[s]; c >= 0; c = w->next_sib[c])
                queue[tail++] = c;
        }
    }
done:
    tt_free(w->ctx, map);
    tt_free(w->ctx, queue);
    if (st) {
        tt_tree_destroy(t);
        return st;
    }
    *out = t;
    return TT_OK;
}

/* One warning per main vessel left with face pairs it takes part in. */
static void warn_kept(pp_work *w)
{
    for (size_t s = 0; s < w->n && s < w->nkeep; s++) {
        const pp_seg *g = &w->s[s];
        if (!w->kept_bad[s] || !g->alive)
            continue;
        w->st->branches_kept++;
        tt_warn(w->ctx,
                "prepare: kept the %s at (%.1f, %.1f, %.1f) mm, radius %.2f mm, although its "
                "surface still intersects itself there (a main vessel is never removed: "
                "--keep-radius, --keep-ratio)",
                g->parent < 0 ? "root vessel starting" : "branch leaving", g->p[0].c[0],
                g->p[0].c[1], g->p[0].c[2], pp_branch_radius(g));
    }
}

static size_t points_before(const tt_section *p, size_t n, double t)
{
    size_t k = 0;
    double acc = 0;
    for (size_t i = 1; i < n; i++) {
        double d[3] = {p[i].c[0] - p[i - 1].c[0], p[i].c[1] - p[i - 1].c[1], p[i].c[2] - p[i - 1].c[2]};
        acc += sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        if (acc < t && i + 1 < n)
            k++;
    }
    return k;
}

/* A lone root whose ends coincide (see below). */
static int tree_collapses(const tt_tree *t)
{
    for (size_t i = 0; i < tt_tree_segment_count(t); i++) {
        const tt_segment *g = &tt_tree_segments(t)[i];
        const tt_section *q = tt_tree_sections(t) + g->first;
        if (g->parent < 0 && g->first_child < 0 && pp_length(q, g->count) < 1e-3 * q[0].r)
            return 1;
    }
    return 0;
}

tt_status tt_prepare(tt_context *ctx, const tt_tree *in, const tt_prepare_options *opt_in,
                     tt_tree **out, tt_prepare_stats *stats)
{
    return tt_prepare_with_target(ctx, in, opt_in, out, NULL, stats);
}

tt_status tt_prepare_with_target(tt_context *ctx, const tt_tree *in,
                                 const tt_prepare_options *opt_in, tt_tree **out,
                                 tt_tree **fit_target, tt_prepare_stats *stats)
{
    *out = NULL;
    if (fit_target)
        *fit_target = NULL;
    tt_prepare_options opt;
    if (opt_in)
        opt = *opt_in;
    else
        tt_prepare_options_default(&opt);
    tt_status st = check_options(ctx, &opt);
    if (st)
        return st;
    tt_prepare_stats local;
    memset(&local, 0, sizeof local);
    pp_work w;
    memset(&w, 0, sizeof w);
    w.ctx = ctx;
    w.opt = &opt;
    w.st = &local;
    local.segments_in = tt_tree_segment_count(in);
    local.sections_in = tt_tree_section_count(in);
    if ((st = load(&w, in)))
        goto done;
    /* 1-2: clean, smooth, limit the radius slope (parents first, so a child's
     * joint copy follows its parent's end) */
    for (size_t i = 0; i < w.n; i++) {
        pp_seg *g = &w.s[i];
        if (g->parent >= 0)
            g->p[0] = w.s[g->parent].p[w.s[g->parent].n - 1];
        pp_clean(&w, g);
        if (opt.smoothing)
            pp_smooth(&w, g);
        local.radius_jumps += pp_clamp_radius(g->p, g->n, opt.max_radius_slope, g->parent >= 0);
    }
    for (size_t i = 0; i < w.n; i++)
        if (w.s[i].parent < 0 && w.s[i].n == 2 && pp_length(w.s[i].p, 2) < 1e-3 * w.s[i].p[0].r) {
            st = tt_error(ctx, TT_ERR_INVALID,
                          "prepare: root segment %zu has zero length (its two ends coincide at "
                          "%g %g %g)", i, w.s[i].p[0].c[0], w.s[i].p[0].c[1], w.s[i].p[0].c[2]);
            goto done;
        }
    /* the fit target: the cleaned input, every segment (see mesher.h) */
    if (fit_target && (st = build(&w, 1, fit_target)))
        goto done;
    /* 3-6, then 7: verify (tile, find intersecting face pairs, widen the
     * joints they sit at) and redo 3-6 until clean or verify_rounds ran */
    const tt_prepare_stats before = local;
    int warned_short_root = 0;

    for (int round = 0;; round++) {
        local.child_sections_skipped = before.child_sections_skipped;
        local.bend_sections_added = before.bend_sections_added;
        local.crossing_sections_removed = before.crossing_sections_removed;
        local.crossing_unresolved = before.crossing_unresolved;
        local.radius_jumps = before.radius_jumps;
        /* 3: joints */
        size_t max_iter = w.n + 16;
        for (size_t iter = 0; iter <= max_iter; iter++) {
            int changed, moved;
            if ((st = join_chains(&w)) || (st = pp_reattach_parallel(&w, &moved)))
                goto done;
            if (moved && (st = join_chains(&w)))
                goto done;
            if ((st = pp_joint_offsets(&w)) || (st = merge_and_drop(&w, &changed)))
                goto done;
            if (!changed && !moved)
                break;
        }
        if ((st = join_chains(&w)) || (st = pp_joint_offsets(&w)))
            goto done;
        if (lengthen_point_roots(&w) && (st = pp_joint_offsets(&w)))
            goto done;
        /* 4: resample */
        for (size_t i = 0; i < w.n; i++) {
            pp_seg *g = &w.s[i];
            if (!g->alive)
                continue;
            if (g->parent >= 0 && g->t0 > 0)
                local.child_sections_skipped += points_before(g->p, g->n, g->t0);
            if (isinf(g->t1)) {
                g->t1 = 0; /* a root whose open end lies in its joint's clearance */
                if (!warned_short_root++)
                    tt_warn(ctx, "prepare: root segment %zu is shorter than its joint's clearance",
                            i);
            }
            if (isinf(g->t0)) /* a main vessel's leaf inside its joint's clearance, kept */
                g->t0 = 0.5 * pp_length(g->p, g->n);
            if ((st = pp_resample(&w, g)))
                goto done;
        }
        /* 5: bends */
        if ((st = pp_uncross(&w)))
            goto done;
        /* 6: radius slope on the result and the tree (in build, parents first) */
        if ((st = build(&w, 0, out)))
            goto done;
        /* the rounds spent and pairs still left: up to FINISH_ROUNDS more
         * that only remove the branches taking part (a clean surface rather
         * than every branch) */
        const int drop_only = round >= opt.verify_rounds;
        if (!opt.verify_rounds || round >= opt.verify_rounds + FINISH_ROUNDS ||
            tree_collapses(*out))
            break;
        /* 7: verify */
        size_t pairs = 0, marked = 0, foreign = 0, kept = 0;
        if ((st = pp_verify(&w, *out, drop_only, &pairs, &marked, &foreign, &kept))) {
            tt_tree_destroy(*out);
            *out = NULL;
            goto done;
        }
        local.verify_rounds = (size_t)round + 1;
        local.self_intersections_left = pairs;
        local.self_intersections_foreign = foreign;
        local.kept_pairs_left = kept;
        if (!pairs || !marked)
            break;
        if (!drop_only)
            local.joints_widened += marked;
        tt_tree_destroy(*out);
        *out = NULL;
    }
    /* repairs may leave a lone root whose ends coincide (all its children
     * dropped or merged into it): nothing to tile, refuse it like a zero-length
     * input root (found by tests/fuzz/fuzz_tree_mesh) */
    for (size_t i = 0; i < tt_tree_segment_count(*out); i++) {
        const tt_segment *g = &tt_tree_segments(*out)[i];
        const tt_section *q = tt_tree_sections(*out) + g->first;
        if (g->parent < 0 && g->first_child < 0 && pp_length(q, g->count) < 1e-3 * q[0].r) {
            st = tt_error(ctx, TT_ERR_INVALID,
                          "prepare: tree %d collapses to a point at %g %g %g (its branches are "
                          "shorter than their radii)", (int)g->component, q[0].c[0], q[0].c[1],
                          q[0].c[2]);
            tt_tree_destroy(*out);
            *out = NULL;
            goto done;
        }
    }
    warn_kept(&w);
    local.segments_out = tt_tree_segment_count(*out);
    local.sections_out = tt_tree_section_count(*out);
    {
        const struct { const char *what; size_t n; } rep[] = {
            {"duplicate points removed", local.duplicate_points},
            {"zero-length slabs merged", local.zero_length_slabs},
            {"180-degree turns removed", local.sharp_turns},
            {"radius jumps lowered", local.radius_jumps},
            {"joints merged", local.joints_merged},
            {"short leaves removed", local.short_leaves_removed},
            {"nearly parallel sibling pairs", local.parallel_siblings},
            {"sections removed in tight bends", local.crossing_sections_removed},
            {"slabs whose cross-sections still cross", local.crossing_unresolved},
            {"joints widened against self-intersections", local.joints_widened},
            {"branches removed against self-intersections", local.branches_removed},
            {"thinning steps on kept branches' first sections", local.radii_lowered},
            {"self-intersecting face pairs left", local.self_intersections_left},
            {"of them between main vessels, kept rather than removed", local.kept_pairs_left},
            {"of them between branches that meet at no joint there (crossing or touching "
             "vessels: not repaired)", local.self_intersections_foreign},
        };
        for (size_t k = 0; k < sizeof rep / sizeof rep[0]; k++)
            if (rep[k].n)
                tt_warn(ctx, "prepare: %zu %s", rep[k].n, rep[k].what);
    }
done:
    work_free(&w);
    if (st && fit_target) {
        tt_tree_destroy(*fit_target);
        *fit_target = NULL;
    }
    if (stats)
        *stats = local;
    return st;
}
