/* The radius-exact fit (beyond the paper): after Catmull–Clark, move every
 * vertex along its normal onto the ideal surface (the union of round cones,
 * mesher's tt_ideal) — on tube parts and at joints alike.
 *
 *   move (tube parts): the first crossing of the ideal surface along the
 *     vertex normal n, towards the surface (inward when outside), within a
 *     step limit: sphere tracing (the signed distance d is 1-Lipschitz, so a
 *     step of |d| never passes the surface) sped up by secant extrapolation,
 *     then the bracket refined by regula falsi.  No crossing within the
 *     limit: no move (a vertex buried in a neighbouring branch stays where
 *     it is).
 *   move (joint regions and caps): the closest point of the ideal surface,
 *     within the step limit of where subdivision put the vertex.  At a joint
 *     the ideal union has a concave crease that the subdivided surface spans
 *     with a fillet, and the tiler's crotch can lie deep inside a child (a
 *     T's crotch about 0.8 r below the crease): a normal there points into
 *     the notch and misses the near wall, the closest point does not.  The
 *     relaxation rounds (tangential smoothing, then projecting again) spread
 *     the vertices that bunch on the crease.
 *   weight and limit: weight w(x) = joint_weight + (1 - joint_weight) x and
 *     step limit from max_step_joint (x = 0) to max_step (x = 1) local radii
 *     (towards the joint the radius blends into the joint's, when larger),
 *     x = smoothstep of (distance to the nearest joint centre / its radius)
 *     between blend_start and blend_end (1 without joints); x = 0 also for
 *     a vertex within FIT_REACH joint radii of a joint centre that lies
 *     farther from the ideal surface than max_step (a shallow branch's
 *     crotch, several joint radii from the centre: beyond_reach).
 *   fold control (local): a face folds when, as the points are now, one of
 *     its corners turns against its own normal, or its normal turns more
 *     than FIT_FOLD_TURN from a face sharing a vertex with it or from its
 *     own normal before the fit — and it did not before the fit.  (Not "a
 *     corner turned against the normal before the fit": at a crotch the
 *     fillet's faces turn by 90 degrees and more onto the walls, which is
 *     the fit working, not a fold; and faces on the two walls of a sharp
 *     crease rightly turn 120 degrees and more from each other — a Y's
 *     children at 30 degrees meet at 120 — so a fold is a face turned back
 *     onto its neighbours, nearer 180.)  During the relaxation a folding face's
 *     vertices stop projecting tangentially and are smoothed in full
 *     (spanning); at the end a face that still folds first has its
 *     joint-region vertices span and project again (repair_folds: towards
 *     their neighbours' centroid, then onto the closest point where that
 *     folds nothing), and only a face that folds after that has the moves
 *     of its vertices halved, then the faces around them are checked again;
 *     after FIT_HALVINGS halvings a vertex stays where subdivision put it.
 *   guard (opt->check, local and incremental): face pairs that intersect
 *     after the move but did not before (mesher's exact test over the boxes
 *     swept by the move, tt_selfint_delta) have their vertices' moves halved
 *     the same way, and only the faces around those vertices are tested
 *     again, until no new pair is left.
 *   regrow (after the halvings): a halving holds back all four corners of
 *     a face, and of a pair the face that moved more, until the pair is
 *     gone — where two walls move towards each other both end far short of
 *     where they would meet.  So every held move is doubled back again, all
 *     at once, the growing vertices near a face that then folds or at a new
 *     pair going back and trying alone (regrow); up to FIT_REGROW_PASSES.
 * Cost: one nearest-cone query per vertex plus one gather of the cones that
 * can matter within its step limit (tt_ideal_gather), so the root finding
 * evaluates a handful of cones, not the whole index.
 *
 * Files: fidelity.c (the measure), fit_project.c (the ray, the relaxation,
 * the fold repair), fit_hold.c (fold tests, halving, the guard, regrow);
 * this file the weights and limits and the order of the stages. */
#include "fit_internal.h"

#include <string.h>

/* 0 at (or closer than) blend start, 1 from blend end on, smoothstep between;
 * 1 without joints. */
static double tube_factor(const tt_ideal_info *info, double a, double b)
{
    if (!isfinite(info->joint_distance) || !(info->joint_radius > 0))
        return 1.0;
    double t = info->joint_distance / info->joint_radius;
    if (t <= a)
        return 0.0;
    if (t >= b)
        return 1.0;
    double x = (t - a) / (b - a);
    return x * x * (3.0 - 2.0 * x);
}

/* joint radii: how far from a joint centre a crotch or the tiler's bridge
 * to a branch can lie.  A shallow branch's crotch lies about 5 joint radii
 * out at 23 degrees; on crowded random trees (bench_fidelity's random seeds)
 * the bridges of joints that preparation widened lie 7-12 joint radii out,
 * 0.3-0.9 r off the surface: at 6, 2.5 % of seed 2's tube vertices stayed
 * there (tube mean 2.06 %, 1.17 % at 12). */
#define FIT_REACH 12.0
/* local radii: a vertex near a joint (within FIT_REACH) this far off the
 * ideal surface lies on the tiler's bridge to a shallow branch, not on a tube
 * (the tube step limit, opt->max_step, may be larger) */
#define FIT_BRIDGE_OFF 0.1

/* p within 1.5 radii of an open end of the tree (a root's first section, a
 * leaf's last) whose slab is p's nearest cone: a cap there (tt_tile's caps)
 * lies up to a radius inside the ideal surface's half sphere. */
static int near_end(const tt_tree *tree, const tt_ideal_info *info, const double p[3])
{
    if (info->segment < 0 || (size_t)info->segment >= tt_tree_segment_count(tree))
        return 0;
    const tt_segment *g = &tt_tree_segments(tree)[info->segment];
    const tt_section *e = NULL;
    if (info->slab == 0 && g->parent < 0)
        e = &tt_tree_sections(tree)[g->first];
    else if (info->slab + 2 == g->count && g->first_child < 0)
        e = &tt_tree_sections(tree)[g->first + g->count - 1];
    if (!e)
        return 0;
    double dx = p[0] - e->c[0], dy = p[1] - e->c[1], dz = p[2] - e->c[2];
    return dx * dx + dy * dy + dz * dz < 2.25 * e->r * e->r;
}

/* p (at signed distance d) past the blend zone of a joint but within
 * FIT_REACH joint radii of its centre, and farther from the ideal surface
 * than a tube vertex may move (or FIT_BRIDGE_OFF): where a shallow branch
 * leaves its parent.
 * Its crotch lies about (r_parent + r_child) / sin(angle) from the joint
 * centre (5 joint radii at 23 degrees), beyond blend_end, and the tiler's
 * bridge from the parent's quad to the child's first ring lies up to 2 r
 * off the surface there; with a tube's step limit those vertices stayed
 * where subdivision put them. */
static int beyond_reach(const tt_ideal_info *info, double d, const tt_fit_options *opt)
{
    double r = info->radius > 0 ? info->radius : 1.0;
    return isfinite(d) && fabs(d) > fmin(opt->max_step, FIT_BRIDGE_OFF) * r &&
           fit_is_joint(info, FIT_REACH);
}

void tt_fit_options_default(tt_fit_options *opt)
{
    memset(opt, 0, sizeof *opt);
    opt->blend_start = 0.8;
    opt->blend_end = 2.0;
    opt->joint_weight = 1.0;
    opt->check = 1;
    opt->max_step = 0.3;
    opt->max_step_joint = 1.0;
    opt->iterations = 16;
    opt->relax = 8; /* a T's crotch needs 5 rounds to come onto the crease */
}

/* One run of the fit: the mesh, its moves and relaxation state, scratch,
 * and the counts for tt_fit_stats. */
typedef struct {
    tt_context *ctx;
    tt_mesh *mesh;
    const tt_tree *tree;
    const tt_fit_options *opt;
    tt_ideal *ideal;
    fit_bins before, after;
    fit_moves mv;
    fit_relax rx;
    uint8_t *check, *scratch; /* face_count bytes each */
    double *tmp;              /* 3 x points */
    uint32_t *jf;             /* the faces of the joint regions */
    size_t njf;
    size_t unreached, spanned, folds, held, left, regrown, moved;
    double max_step;
} fit_run;

static tt_status run_alloc(fit_run *r)
{
    tt_context *ctx = r->ctx;
    size_t nv = r->mesh->point_count, nf = r->mesh->face_count;
    fit_relax *rx = &r->rx;
    r->check = tt_alloc(ctx, nf + 1);
    r->scratch = tt_alloc(ctx, nf + 1);
    r->tmp = tt_alloc(ctx, 3 * (nv ? nv : 1) * sizeof *r->tmp);
    rx->start = tt_calloc(ctx, nv + 1, sizeof *rx->start);
    rx->full = tt_calloc(ctx, nv + 1, 1);
    rx->active = tt_calloc(ctx, nv + 1, 1);
    rx->limit = tt_calloc(ctx, nv + 1, sizeof *rx->limit);
    rx->weight = tt_calloc(ctx, nv + 1, sizeof *rx->weight);
    if (!r->check || !r->scratch || !r->tmp || !rx->start || !rx->full || !rx->active ||
        !rx->limit || !rx->weight)
        return tt_error(ctx, TT_ERR_NOMEM, "the fit: out of memory for %zu points", nv);
    return TT_OK;
}

/* Each vertex: where it is (the before bins), its weight and limit, and the
 * cones that can be nearest within its limit of p0 (slack 2 x limit), where
 * all its queries stay. */
static tt_status weigh_vertices(fit_run *r)
{
    const tt_fit_options *opt = r->opt;
    fit_relax *rx = &r->rx;
    size_t nv = r->mesh->point_count;
    const double zone = TT_JOINT_ZONE;
    size_t cap = 0, used = 0;
    uint32_t ids[FIT_GATHER_MAX];
    /* the first walk guesses a tube vertex's slack from the previous
     * vertex's radius (neighbours in memory are near); joint regions, with
     * their larger limit, walk again */
    double lim_guess = 0.0;
    for (size_t i = 0; i < nv; i++) {
        const double *p = &r->mv.p0[3 * i];
        tt_ideal_info info;
        double d, slack = 2.0 * lim_guess;
        size_t k = tt_ideal_gather(r->ideal, p, slack, ids, FIT_GATHER_MAX, &d, &info);
        fit_bins_add(&r->before, d, &info, zone);
        double x = tube_factor(&info, opt->blend_start, opt->blend_end);
        double xl = tube_factor(&info, opt->blend_end, 1.5 * opt->blend_end);
        if (near_end(r->tree, &info, p)) /* a cap onto the end's half sphere: like a joint */
            x = xl = 0.0;
        if (x > 0.0 && beyond_reach(&info, d, opt)) /* a shallow branch's crotch: like a joint */
            x = xl = 0.0;
        double w = opt->joint_weight + (1.0 - opt->joint_weight) * x;
        double rad = info.radius > 0 ? info.radius : 1.0;
        /* in a joint region the step is measured in the joint's radius where
         * that is larger: around a thin branch on a thick parent the tiler's
         * base mesh is off by a fraction of the parent's radius, not the
         * branch's */
        double rl = rad;
        if (isfinite(info.joint_distance) && info.joint_radius > rad)
            rl = rad + (1.0 - xl) * (info.joint_radius - rad);
        double limit = rl * (opt->max_step_joint + (opt->max_step - opt->max_step_joint) * xl);
        rx->start[i] = used;
        rx->limit[i] = limit;
        rx->weight[i] = w;
        rx->active[i] = !(w > 0.0 && isfinite(d) && limit > 0) ? 0 : x < 1.0 ? 1 : 3;
        if (!rx->active[i])
            continue;
        lim_guess = opt->max_step * rad;
        if (2.0 * limit > slack) /* the guess was short: gather again */
            k = tt_ideal_gather(r->ideal, p, 2.0 * limit, ids, FIT_GATHER_MAX, NULL, NULL);
        if (k > FIT_GATHER_MAX) {
            rx->full[i] = 1;
            continue;
        }
        if (used + k > cap) {
            size_t nc = cap ? 2 * cap : 8 * (nv + 1);
            while (nc < used + k)
                nc *= 2;
            uint32_t *grown = tt_realloc(r->ctx, rx->ids, nc * sizeof *grown);
            if (!grown)
                return tt_error(r->ctx, TT_ERR_NOMEM, "the fit: out of memory for %zu cone indices",
                                nc);
            rx->ids = grown, cap = nc;
        }
        memcpy(rx->ids + used, ids, k * sizeof *ids);
        used += k;
    }
    rx->start[nv] = used;
    return TT_OK;
}

/* The rounds: project, then let the vertices of faces that fold span (they
 * are smoothed in full from then on, not only tangentially, which untangles
 * the fold between their neighbours, and projected again), smooth; at least
 * opt->relax rounds of smoothing, more while new folds appear.  r->jf: the
 * faces of the joint regions, all that moves after round 0 (faces that fold
 * in round 0 join them through their spanning vertices). */
static tt_status relax_rounds(fit_run *r)
{
    const tt_fit_options *opt = r->opt;
    tt_mesh *mesh = r->mesh;
    size_t nf = mesh->face_count;
    tt_status st = TT_OK;
    r->jf = tt_alloc(r->ctx, (nf + 1) * sizeof *r->jf);
    if (!r->jf)
        return tt_error(r->ctx, TT_ERR_NOMEM, "the fit: out of memory for %zu faces", nf);
    size_t unreached_tube = 0;
    int pair_passes = 0, last = opt->relax + FIT_EXTRA_ROUNDS;
    for (int round = 0; !st; round++) {
        if (round > 0) /* normals of the joint regions (the rest no longer move) */
            fit_local_normals(&r->mv, &r->rx, r->jf, r->njf);
        size_t u[2];
        fit_project(r->ideal, &r->rx, mesh, r->mv.p0, opt, round, u);
        /* what moved: every face in round 0, the joint faces after */
        fit_refresh(&r->mv, round == 0 ? NULL : r->jf, r->njf);
        if (round == 0)
            unreached_tube = u[1];
        r->unreached = unreached_tube + u[0];
        size_t fresh = 0;
        for (size_t j = 0; j < (round == 0 ? nf : r->njf); j++) {
            size_t f = round == 0 ? j : r->jf[j];
            if (fit_folded(&r->mv, f))
                for (unsigned k = 0; k < mesh->face_size; k++) {
                    uint32_t v = mesh->faces[(size_t)mesh->face_size * f + k];
                    if (r->rx.active[v] == 1 || r->rx.active[v] == 3)
                        r->rx.active[v] = 2, fresh++;
                }
        }
        if (round >= opt->relax && !fresh && opt->check && pair_passes < FIT_PAIR_PASSES &&
            round < last) {
            /* faces of the joint regions that intersect anew span too */
            size_t more = 0;
            st = fit_span_new_pairs(r->ctx, &r->mv, &r->rx, &more);
            pair_passes++;
            fresh += more;
            if (more && last < round + opt->relax)
                last = round + opt->relax;
        }
        r->spanned += fresh;
        if (st || (round >= opt->relax && (!fresh || round >= last)))
            break;
        if (round == 0 || fresh)
            r->njf = fit_joint_faces(&r->mv, &r->rx, r->jf);
        fit_smooth(&r->rx, mesh, r->mv.p0, r->tmp);
    }
    return st;
}

/* A relaxing vertex the last round could not bring onto the surface
 * (smoothed away from where it was, and no surface within its limit), and a
 * spanning one farther from the surface than before, go back: smoothing
 * alone must not make a vertex worse — back onto the closest point from
 * where subdivision put it when that is within its limit (the folds that
 * makes are repaired later), else back there. */
static void settle(fit_run *r)
{
    const fit_relax *rx = &r->rx;
    for (size_t i = 0; i < r->mesh->point_count; i++)
        if (rx->active[i] == 1 || rx->active[i] == 2) {
            double *p = &r->mesh->points[3 * i];
            const double *o = &r->mv.p0[3 * i];
            double d = fabs(fit_eval_at(r->ideal, rx, i, p));
            if (rx->active[i] == 1 && d <= 1e-5 * rx->limit[i])
                continue;
            tt_ideal_info info;
            double d0 = fit_eval_at_info(r->ideal, rx, i, o, &info);
            if (rx->active[i] == 1 || d > fabs(d0)) {
                double e2 = 0;
                for (int k = 0; k < 3; k++)
                    e2 += (info.closest[k] - o[k]) * (info.closest[k] - o[k]);
                memcpy(p, isfinite(d0) && e2 <= rx->limit[i] * rx->limit[i] ? info.closest : o,
                       3 * sizeof(double));
            }
        }
}

/* The full moves, weighted; folds at the joints spanned and projected again
 * (fit_repair_folds), then what still folds anywhere held back by halving,
 * then the guard (opt->check) and regrowing. */
static tt_status hold_back(fit_run *r)
{
    tt_context *ctx = r->ctx;
    tt_mesh *mesh = r->mesh;
    fit_moves *mv = &r->mv;
    size_t nv = mesh->point_count, nf = mesh->face_count;
    tt_status st = TT_OK;
    for (size_t i = 0; i < nv; i++)
        for (int k = 0; k < 3; k++) {
            double a = mv->p0[3 * i + (size_t)k], b = mesh->points[3 * i + (size_t)k];
            mv->p1[3 * i + (size_t)k] = r->rx.weight[i] == 1.0 ? b : a + r->rx.weight[i] * (b - a);
            mesh->points[3 * i + (size_t)k] = mv->p1[3 * i + (size_t)k];
        }
    fit_refresh(mv, NULL, 0);
    uint8_t *set = tt_alloc(ctx, nv + 1);
    uint32_t *list = tt_alloc(ctx, (nv + 1) * sizeof *list);
    if (!set || !list) {
        st = tt_error(ctx, TT_ERR_NOMEM, "the fit: out of memory for the fold repair of %zu points",
                      nv);
    } else {
        memset(r->check, 0, nf);
        for (size_t j = 0; j < r->njf; j++)
            r->check[r->jf[j]] = 1;
        r->spanned += fit_repair_folds(r->ideal, mv, &r->rx, r->check, set, list, r->tmp);
        memcpy(mv->p1, mesh->points, 3 * nv * sizeof *mv->p1);
    }
    tt_free(ctx, set);
    tt_free(ctx, list);
    memset(r->check, 1, nf);
    if (!st)
        r->folds = fit_unfold(mv, r->check, r->scratch, NULL);
    if (!st && r->opt->check)
        st = fit_guard(ctx, mv, &r->held, &r->left, &r->regrown);
    else if (!st)
        st = fit_regrow(ctx, mv, NULL, &r->regrown);
    return st;
}

/* Where every vertex ended (the after bins), how many moved, the largest
 * step in local radii. */
static void measure_moves(fit_run *r)
{
    const fit_relax *rx = &r->rx;
    for (size_t i = 0; i < r->mesh->point_count; i++) {
        tt_ideal_info info;
        const double *p = &r->mesh->points[3 * i], *o = &r->mv.p0[3 * i];
        /* the gathered cones are exact within the limit of p0 */
        double d = rx->active[i] && !rx->full[i]
                       ? tt_ideal_distance_among(r->ideal, rx->ids + rx->start[i],
                                                 rx->start[i + 1] - rx->start[i], p, &info)
                       : tt_ideal_distance(r->ideal, p, &info);
        fit_bins_add(&r->after, d, &info, TT_JOINT_ZONE);
        if (p[0] != o[0] || p[1] != o[1] || p[2] != o[2]) {
            double rad = info.radius > 0 ? info.radius : 1.0;
            double step = sqrt((p[0] - o[0]) * (p[0] - o[0]) + (p[1] - o[1]) * (p[1] - o[1]) +
                               (p[2] - o[2]) * (p[2] - o[2])) / rad;
            r->moved++;
            if (step > r->max_step)
                r->max_step = step;
        }
    }
}

static tt_status check_args(tt_context *ctx, const tt_mesh *mesh, const tt_tree *tree,
                            const tt_fit_options *o)
{
    if (!mesh || !tree)
        return tt_error(ctx, TT_ERR_USAGE, "tt_fit_ideal: mesh and tree are required");
    if (!(o->blend_start >= 0 && o->blend_end > o->blend_start && o->max_step > 0 &&
          o->max_step_joint > 0 && o->iterations >= 1 && o->relax >= 0 && o->relax <= 100 &&
          o->joint_weight >= 0 && o->joint_weight <= 1))
        return tt_error(ctx, TT_ERR_USAGE,
                        "tt_fit_ideal: the fit needs 0 <= blend_start < blend_end, max steps > 0, "
                        "iterations >= 1, relax in 0..100, joint weight in [0, 1]");
    if (!mesh->normals)
        return tt_error(ctx, TT_ERR_USAGE, "tt_fit_ideal: the mesh has no normals to move along");
    return TT_OK;
}

static void run_free(fit_run *r)
{
    tt_free(r->ctx, r->check);
    tt_free(r->ctx, r->scratch);
    tt_free(r->ctx, r->tmp);
    tt_free(r->ctx, r->jf);
    fit_relax_free(r->ctx, &r->rx);
    fit_moves_free(r->ctx, &r->mv);
    fit_bins_free(r->ctx, &r->before);
    fit_bins_free(r->ctx, &r->after);
    tt_ideal_destroy(r->ideal);
}

tt_status tt_fit_ideal(tt_context *ctx, tt_mesh *mesh, const tt_tree *tree,
                       const tt_fit_options *opt_in, tt_fit_stats *stats)
{
    tt_fit_options opt;
    if (opt_in)
        opt = *opt_in;
    else
        tt_fit_options_default(&opt);
    tt_status st = check_args(ctx, mesh, tree, &opt);
    if (st)
        return st;
    fit_run r;
    memset(&r, 0, sizeof r);
    r.ctx = ctx, r.mesh = mesh, r.tree = tree, r.opt = &opt;
    st = tt_ideal_create(ctx, tree, &r.ideal);
    if (st)
        return st;
    size_t nv = mesh->point_count;
    st = fit_bins_init(ctx, &r.before, nv);
    if (!st)
        st = fit_bins_init(ctx, &r.after, nv);
    if (!st)
        st = fit_moves_init(ctx, &r.mv, mesh);
    int ready = !st; /* mv.p0 holds the points as they came */
    if (!st)
        st = fit_neighbours(ctx, mesh, &r.rx);
    if (!st)
        st = run_alloc(&r);
    if (!st)
        st = weigh_vertices(&r);
    if (!st)
        st = relax_rounds(&r);
    if (!st)
        settle(&r);
    if (!st)
        st = hold_back(&r);
    if (!st)
        measure_moves(&r);
    if (!st && stats) {
        memset(stats, 0, sizeof *stats);
        stats->moved_vertices = r.moved;
        stats->max_step = r.max_step;
        stats->unreached = r.unreached;
        stats->spanned = r.spanned;
        stats->folds_held = r.folds;
        stats->guard_held = r.held;
        stats->regrown = r.regrown;
        stats->new_intersections = r.left;
        fit_bins_finish(&r.before, &stats->before);
        fit_bins_finish(&r.after, &stats->after);
    } else if (st && ready) { /* leave the mesh as it came */
        memcpy(mesh->points, r.mv.p0, 3 * nv * sizeof *mesh->points);
    }
    run_free(&r);
    return st;
}
