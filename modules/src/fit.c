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
 *   guard (opt->fit_check, local and incremental): face pairs that intersect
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
 * evaluates a handful of cones, not the whole index. */
#include "fit.h"

#include <math.h>
#include <stdlib.h>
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

static int is_joint(const tt_ideal_info *info, double zone)
{
    return isfinite(info->joint_distance) && info->joint_distance < zone * info->joint_radius;
}

/* k-th smallest of v[0..n) (reorders v); iterative quickselect. */
static float select_kth(float *v, size_t n, size_t k)
{
    size_t lo = 0, hi = n - 1;
    while (lo < hi) {
        float pivot = v[lo + (hi - lo) / 2];
        size_t i = lo, j = hi;
        while (i <= j) {
            while (v[i] < pivot)
                i++;
            while (v[j] > pivot)
                j--;
            if (i <= j) {
                float t = v[i];
                v[i] = v[j], v[j] = t;
                i++;
                if (j == 0)
                    break;
                j--;
            }
        }
        if (k <= j)
            hi = j;
        else if (k >= i)
            lo = i;
        else
            return v[k];
    }
    return v[k];
}

static double p95(float *v, size_t n)
{
    if (n == 0)
        return 0.0;
    size_t k = (size_t)ceil(0.95 * (double)n) - 1;
    return select_kth(v, n, k < n ? k : n - 1);
}

/* Accumulates relative distances of vertices into tube/joint bins. */
typedef struct {
    float *tube, *joint;
    size_t nt, nj;
    double tube_signed, tube_max, joint_max;
} bins;

static void bins_add(bins *b, double d, const tt_ideal_info *info, double zone)
{
    double r = info->radius > 0 ? info->radius : 1.0, e = fabs(d) / r;
    if (is_joint(info, zone)) {
        b->joint[b->nj++] = (float)e;
        if (e > b->joint_max)
            b->joint_max = e;
    } else {
        b->tube[b->nt++] = (float)e;
        b->tube_signed += d / r;
        if (e > b->tube_max)
            b->tube_max = e;
    }
}

static void bins_finish(bins *b, tt_fidelity *f)
{
    memset(f, 0, sizeof *f);
    f->tube_vertices = b->nt;
    f->joint_vertices = b->nj;
    f->tube_mean_signed = b->nt ? b->tube_signed / (double)b->nt : 0.0;
    f->tube_max = b->tube_max;
    f->joint_max = b->joint_max;
    f->tube_p95 = p95(b->tube, b->nt);
    f->joint_p95 = p95(b->joint, b->nj);
    b->nt = b->nj = 0;
    b->tube_signed = b->tube_max = b->joint_max = 0;
}

static void bins_free(tt_context *ctx, bins *b)
{
    tt_free(ctx, b->tube);
    tt_free(ctx, b->joint);
    b->tube = b->joint = NULL;
}

static tt_status bins_init(tt_context *ctx, bins *b, size_t n)
{
    memset(b, 0, sizeof *b);
    b->tube = tt_calloc(ctx, n ? n : 1, sizeof(float));
    b->joint = tt_calloc(ctx, n ? n : 1, sizeof(float));
    if (!b->tube || !b->joint) {
        bins_free(ctx, b); /* leaves b empty: the caller frees it again */
        return tt_error(ctx, TT_ERR_NOMEM, "fit.c: out of memory for %zu distances", n);
    }
    return TT_OK;
}


tt_status tt_measure_fidelity(tt_context *ctx, const tt_mesh *mesh, const tt_tree *tree,
                              double joint_zone, tt_fidelity *out)
{
    if (!mesh || !tree || !out)
        return tt_error(ctx, TT_ERR_USAGE, "tt_measure_fidelity: mesh, tree and out are required");
    tt_ideal *ideal = NULL;
    tt_status st = tt_ideal_create(ctx, tree, &ideal);
    if (st)
        return st;
    bins b;
    st = bins_init(ctx, &b, mesh->point_count);
    if (!st) {
        for (size_t i = 0; i < mesh->point_count; i++) {
            tt_ideal_info info;
            double d = tt_ideal_distance(ideal, &mesh->points[3 * i], &info);
            bins_add(&b, d, &info, joint_zone);
        }
        bins_finish(&b, out);
        bins_free(ctx, &b);
    }
    tt_ideal_destroy(ideal);
    return st;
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
 * (the tube step limit, fit_max_step, may be larger) */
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
static int beyond_reach(const tt_ideal_info *info, double d, const tt_subdivide_options *opt)
{
    double r = info->radius > 0 ? info->radius : 1.0;
    return isfinite(d) && fabs(d) > fmin(opt->fit_max_step, FIT_BRIDGE_OFF) * r &&
           is_joint(info, FIT_REACH);
}

/* ---- the move along the normal ---------------------------------------- */

#define FIT_GATHER_MAX 256 /* cones gathered per vertex; more: full queries */
#define FIT_HALVINGS 6     /* halvings of a move before the vertex stays put */
#define FIT_EXTRA_ROUNDS 4 /* relaxation rounds beyond fit_relax while folds appear */
#define FIT_PAIR_PASSES 3  /* tests for new intersecting pairs during the relaxation */
#define FIT_FOLD_TURN -0.85 /* cosine: a face's normal turned more than 148 degrees */
#define FIT_SPAN_PULL 0.75  /* a spanning vertex's step towards its neighbours' centroid */
#define FIT_REPAIR_ROUNDS 8 /* rounds of the end-of-fit fold repair before halving */
#define FIT_REPAIR_PULL 0.75 /* its step towards the neighbours' centroid */
#define FIT_REPAIR_TRIES 3  /* projections tried: all the way, half, a quarter */
#define FIT_REGROW_PASSES 8 /* passes that double held-back moves again */

/* The distance function along one vertex's normal: the gathered cones when
 * they fit in the buffer, else the whole index. */
typedef struct {
    const tt_ideal *ideal;
    const uint32_t *ids;
    size_t nid;
    int all;
    const double *p, *n;
} ray;

static double ray_eval(const ray *r, double t)
{
    double q[3] = {r->p[0] + t * r->n[0], r->p[1] + t * r->n[1], r->p[2] + t * r->n[2]};
    return r->all ? tt_ideal_distance(r->ideal, q, NULL)
                  : tt_ideal_distance_among(r->ideal, r->ids, r->nid, q, NULL);
}

/* The first root of f(t) = d(p + t n) from t = 0 towards the surface
 * (t < 0 when d0 > 0), |t| <= limit, to |f| <= tol; at most `evals`
 * evaluations.  *found = 0 (and 0 returned) when the surface is not within
 * the limit. */
static double first_root(const ray *r, double d0, double limit, double tol, int evals, int *found)
{
    double dir = d0 > 0 ? -1.0 : 1.0;
    double ta = 0.0, fa = d0, tp = 0.0, fp = d0;
    *found = 0;
    int k = 0;
    for (; k < evals; k++) {
        if (fabs(fa) <= tol) {
            *found = 1;
            return ta;
        }
        double step = fabs(fa); /* sphere tracing: never past the surface */
        if (k > 0 && fp != fa) {
            double sec = fabs(fa * (ta - tp) / (fp - fa)); /* linear extrapolation to 0 */
            if (sec > step)
                step = fmin(1.1 * sec, 4.0 * step);
        }
        double tb = ta + dir * step;
        int at_limit = fabs(tb) >= limit;
        if (at_limit)
            tb = dir * limit;
        double fb = ray_eval(r, tb);
        if (fb == 0.0) {
            *found = 1;
            return tb;
        }
        if ((fb > 0) != (fa > 0)) { /* bracketed: Illinois regula falsi */
            int side = 0;
            for (k++; k < evals; k++) {
                double t = (ta * fb - tb * fa) / (fb - fa);
                double f = ray_eval(r, t);
                if (fabs(f) <= tol || f == 0.0) {
                    *found = 1;
                    return t;
                }
                if ((f > 0) == (fa > 0)) {
                    ta = t, fa = f;
                    if (side == -1)
                        fb *= 0.5;
                    side = -1;
                } else {
                    tb = t, fb = f;
                    if (side == 1)
                        fa *= 0.5;
                    side = 1;
                }
            }
            *found = 1; /* the bracket is small; its nearer end */
            return fabs(fa) < fabs(fb) ? ta : tb;
        }
        if (at_limit)
            return 0.0;
        tp = ta, fp = fa;
        ta = tb, fa = fb;
    }
    /* out of evaluations on the near side: the progress made never passes
     * the surface, keep it */
    *found = fabs(fa) < fabs(d0);
    return *found ? ta : 0.0;
}

/* ---- per-vertex moves, halved where they fold or intersect --------------- */

typedef struct {
    tt_mesh *m;
    double *p0;        /* points before the fit */
    double *p1;        /* points after the relaxation: the full moves */
    uint8_t *halved;   /* halvings applied; FIT_HALVINGS = not moved */
    size_t *vf_start;  /* vertex -> faces (CSR) */
    uint32_t *vf;
    double *fn;        /* face normals before the fit [3 * faces] (2 x vector area) */
    double *fc;        /* face normals now, kept current by refresh() [3 * faces] */
    uint8_t *fold0;    /* faces folded before the fit (by folded_at) */
} moves;

static void face_normal(const double *pts, const uint32_t *q, unsigned fs, double n[3]);

/* mv->fc of the faces around vertex v (after v moved). */
static void refresh_around(moves *mv, size_t v)
{
    const tt_mesh *m = mv->m;
    for (size_t i = mv->vf_start[v]; i < mv->vf_start[v + 1]; i++) {
        size_t f = mv->vf[i];
        face_normal(m->points, &m->faces[(size_t)m->face_size * f], m->face_size, &mv->fc[3 * f]);
    }
}

/* mv->fc of the faces list[0..n) (list NULL: all faces). */
static void refresh(moves *mv, const uint32_t *list, size_t n)
{
    const tt_mesh *m = mv->m;
    if (!list)
        n = m->face_count;
    for (size_t j = 0; j < n; j++) {
        size_t f = list ? list[j] : j;
        face_normal(m->points, &m->faces[(size_t)m->face_size * f], m->face_size, &mv->fc[3 * f]);
    }
}

static int moving(const moves *mv, size_t v)
{
    const double *a = &mv->p0[3 * v], *b = &mv->p1[3 * v];
    return mv->halved[v] < FIT_HALVINGS && (a[0] != b[0] || a[1] != b[1] || a[2] != b[2]);
}

static void place(moves *mv, size_t v)
{
    double *p = &mv->m->points[3 * v];
    const double *a = &mv->p0[3 * v], *b = &mv->p1[3 * v];
    double w = mv->halved[v] >= FIT_HALVINGS ? 0.0 : ldexp(1.0, -(int)mv->halved[v]);
    for (int k = 0; k < 3; k++)
        p[k] = w == 1.0 ? b[k] : a[k] + w * (b[k] - a[k]);
}

/* Halve the moves of face f's vertices; marks their faces in dirty.
 * Returns the number of vertices changed. */
static size_t hold_face(moves *mv, size_t f, uint8_t *dirty)
{
    const tt_mesh *m = mv->m;
    size_t changed = 0;
    for (unsigned k = 0; k < m->face_size; k++) {
        uint32_t v = m->faces[(size_t)m->face_size * f + k];
        if (!moving(mv, v))
            continue;
        mv->halved[v]++;
        place(mv, v);
        refresh_around(mv, v);
        changed++;
        for (size_t i = mv->vf_start[v]; i < mv->vf_start[v + 1]; i++)
            dirty[mv->vf[i]] = 1;
    }
    return changed;
}

static void corner(const double *pts, const uint32_t *q, unsigned fs, unsigned k, double c[3])
{
    const double *a = &pts[3 * q[(k + fs - 1) % fs]], *b = &pts[3 * q[k]], *d = &pts[3 * q[(k + 1) % fs]];
    double e[3] = {d[0] - b[0], d[1] - b[1], d[2] - b[2]}, g[3] = {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
    c[0] = e[1] * g[2] - e[2] * g[1], c[1] = e[2] * g[0] - e[0] * g[2], c[2] = e[0] * g[1] - e[1] * g[0];
}

/* 2 x the vector area of face q (the sum of its corners). */
static void face_normal(const double *pts, const uint32_t *q, unsigned fs, double n[3])
{
    n[0] = n[1] = n[2] = 0;
    for (unsigned k = 0; k < fs; k++) {
        double c[3];
        corner(pts, q, fs, k, c);
        n[0] += c[0], n[1] += c[1], n[2] += c[2];
    }
}

static int turned(const double a[3], const double b[3])
{
    double ab = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    return ab < FIT_FOLD_TURN * sqrt((a[0] * a[0] + a[1] * a[1] + a[2] * a[2]) *
                                     (b[0] * b[0] + b[1] * b[1] + b[2] * b[2]));
}

/* Face f folded with the points pts (mv->p0, or the mesh's points with
 * mv->fc current): a corner turned against the face's normal, or the normal
 * turned by more than FIT_FOLD_TURN from a face sharing a vertex (or, after
 * moving, from its own before the fit). */
static int folded_at(const moves *mv, const double *pts, size_t f)
{
    const tt_mesh *m = mv->m;
    unsigned fs = m->face_size;
    const uint32_t *q = &m->faces[(size_t)fs * f];
    const double *nrm = pts == mv->p0 ? mv->fn : mv->fc, *N = &nrm[3 * f];
    for (unsigned k = 0; k < fs; k++) {
        double a[3];
        corner(pts, q, fs, k, a);
        if (a[0] * N[0] + a[1] * N[1] + a[2] * N[2] <= 0)
            return 1;
    }
    if (pts != mv->p0 && turned(N, &mv->fn[3 * f]))
        return 1;
    for (unsigned k = 0; k < fs; k++)
        for (size_t i = mv->vf_start[q[k]]; i < mv->vf_start[q[k] + 1]; i++) {
            size_t g = mv->vf[i];
            if (g != f && turned(N, &nrm[3 * g]))
                return 1;
        }
    return 0;
}

/* Face f folded by the move: folded now, and not before the fit. */
static int folded(const moves *mv, size_t f)
{
    return !mv->fold0[f] && folded_at(mv, mv->m->points, f);
}

/* Folds among the faces marked in check (consumed), repaired by halving
 * until none is left; faces around every changed vertex are marked in
 * touched (may be NULL).  scratch: face_count bytes.  Returns repairs. */
static size_t unfold(moves *mv, uint8_t *check, uint8_t *scratch, uint8_t *touched)
{
    size_t nf = mv->m->face_count, repairs = 0;
    for (;;) {
        size_t changed = 0;
        memset(scratch, 0, nf);
        for (size_t f = 0; f < nf; f++)
            if (check[f] && folded(mv, f)) {
                changed += hold_face(mv, f, scratch);
                repairs++;
            }
        memcpy(check, scratch, nf);
        if (touched)
            for (size_t f = 0; f < nf; f++)
                touched[f] |= scratch[f];
        if (!changed)
            break;
    }
    return repairs;
}

static tt_status moves_init(tt_context *ctx, moves *mv, tt_mesh *m)
{
    memset(mv, 0, sizeof *mv);
    mv->m = m;
    size_t nv = m->point_count, nf = m->face_count, fs = m->face_size;
    mv->p0 = tt_alloc(ctx, 3 * (nv ? nv : 1) * sizeof *mv->p0);
    mv->p1 = tt_alloc(ctx, 3 * (nv ? nv : 1) * sizeof *mv->p1);
    mv->halved = tt_calloc(ctx, nv ? nv : 1, 1);
    mv->vf_start = tt_calloc(ctx, nv + 1, sizeof *mv->vf_start);
    mv->vf = tt_calloc(ctx, fs * nf + 1, sizeof *mv->vf);
    mv->fn = tt_calloc(ctx, 3 * nf + 3, sizeof *mv->fn);
    mv->fc = tt_calloc(ctx, 3 * nf + 3, sizeof *mv->fc);
    mv->fold0 = tt_calloc(ctx, nf + 1, 1);
    if (!mv->p0 || !mv->p1 || !mv->halved || !mv->vf_start || !mv->vf || !mv->fn || !mv->fc ||
        !mv->fold0)
        return tt_error(ctx, TT_ERR_NOMEM, "fit.c: out of memory for %zu points", nv);
    memcpy(mv->p0, m->points, 3 * nv * sizeof *mv->p0);
    for (size_t i = 0; i < fs * nf; i++)
        mv->vf_start[m->faces[i] + 1]++;
    for (size_t v = 0; v < nv; v++)
        mv->vf_start[v + 1] += mv->vf_start[v];
    for (size_t f = 0; f < nf; f++)
        for (size_t k = 0; k < fs; k++) {
            uint32_t v = m->faces[fs * f + k];
            mv->vf[mv->vf_start[v]++] = (uint32_t)f;
        }
    for (size_t v = nv; v > 0; v--)
        mv->vf_start[v] = mv->vf_start[v - 1];
    mv->vf_start[0] = 0;
    for (size_t f = 0; f < nf; f++) { /* sum of the corners: 2 x vector area */
        double *N = &mv->fn[3 * f];
        for (unsigned k = 0; k < fs; k++) {
            double c[3];
            corner(mv->p0, &m->faces[fs * f], (unsigned)fs, k, c);
            N[0] += c[0], N[1] += c[1], N[2] += c[2];
        }
    }
    for (size_t f = 0; f < nf; f++)
        mv->fold0[f] = (uint8_t)folded_at(mv, mv->p0, f);
    return TT_OK;
}

static void moves_free(tt_context *ctx, moves *mv)
{
    tt_free(ctx, mv->p0);
    tt_free(ctx, mv->p1);
    tt_free(ctx, mv->halved);
    tt_free(ctx, mv->vf_start);
    tt_free(ctx, mv->vf);
    tt_free(ctx, mv->fn);
    tt_free(ctx, mv->fc);
    tt_free(ctx, mv->fold0);
}

/* Largest squared move of face f's vertices as they are placed now. */
static double face_move(const moves *mv, size_t f)
{
    const tt_mesh *m = mv->m;
    double worst = 0.0;
    for (unsigned k = 0; k < m->face_size; k++) {
        size_t v = m->faces[(size_t)m->face_size * f + k];
        const double *p = &m->points[3 * v], *o = &mv->p0[3 * v];
        double e = (p[0] - o[0]) * (p[0] - o[0]) + (p[1] - o[1]) * (p[1] - o[1]) +
                   (p[2] - o[2]) * (p[2] - o[2]);
        if (e > worst)
            worst = e;
    }
    return worst;
}

/* 1 if a face around vertex v folds by the move (mv->fc current). */
static int folds_around(const moves *mv, size_t v)
{
    for (size_t i = mv->vf_start[v]; i < mv->vf_start[v + 1]; i++)
        if (folded(mv, mv->vf[i]))
            return 1;
    return 0;
}

/* Marks in dirty the faces whose fold test can change when v moves: the
 * faces around v and the faces sharing a vertex with them. */
static void mark_near(const moves *mv, size_t v, uint8_t *dirty)
{
    const tt_mesh *m = mv->m;
    for (size_t i = mv->vf_start[v]; i < mv->vf_start[v + 1]; i++) {
        const uint32_t *q = &m->faces[(size_t)m->face_size * mv->vf[i]];
        for (unsigned k = 0; k < m->face_size; k++)
            for (size_t j = mv->vf_start[q[k]]; j < mv->vf_start[q[k] + 1]; j++)
                dirty[mv->vf[j]] = 1;
    }
}

/* 1 if a face whose fold test depends on where v is folds by the move: the
 * faces around the corners of v's faces (mv->fc current). */
static int folds_near(const moves *mv, size_t v)
{
    const tt_mesh *m = mv->m;
    for (size_t i = mv->vf_start[v]; i < mv->vf_start[v + 1]; i++) {
        const uint32_t *q = &m->faces[(size_t)m->face_size * mv->vf[i]];
        for (unsigned k = 0; k < m->face_size; k++)
            if (folds_around(mv, q[k]))
                return 1;
    }
    return 0;
}

/* Vertex v's move doubled back (one halving undone) when that folds no face
 * and (idx not NULL) makes no new intersecting pair with the faces around
 * it; else it stays.  dirty: face_count zero bytes (left zero).  *ok = 1 if
 * it grew. */
static tt_status grow_one(tt_context *ctx, moves *mv, const tt_selfint_delta *idx, size_t v,
                          uint8_t *dirty, int *ok)
{
    tt_status st = TT_OK;
    mv->halved[v]--;
    place(mv, v);
    refresh_around(mv, v);
    int bad = folds_near(mv, v);
    if (!bad && idx) {
        size_t count = 0;
        for (size_t i = mv->vf_start[v]; i < mv->vf_start[v + 1]; i++)
            dirty[mv->vf[i]] = 1;
        st = tt_selfint_delta_new_pairs(ctx, idx, mv->m, dirty, &count, NULL, 0);
        for (size_t i = mv->vf_start[v]; i < mv->vf_start[v + 1]; i++)
            dirty[mv->vf[i]] = 0;
        bad = st || count > 0;
    }
    if (bad) {
        mv->halved[v]++;
        place(mv, v);
        refresh_around(mv, v);
    }
    *ok = !bad;
    return st;
}

/* The growing vertices (up[v] = 1) at the corners of face f go back to
 * their held place and wait for their turn alone (up[v] = 2); returns how
 * many. */
static size_t ungrow_face(moves *mv, size_t f, uint8_t *up)
{
    const tt_mesh *m = mv->m;
    const uint32_t *q = &m->faces[(size_t)m->face_size * f];
    size_t n = 0;
    for (unsigned k = 0; k < m->face_size; k++)
        if (up[q[k]] == 1) {
            up[q[k]] = 2;
            mv->halved[q[k]]++;
            place(mv, q[k]);
            refresh_around(mv, q[k]);
            n++;
        }
    return n;
}

/* Moves held back (halved by unfold or the guard) grown again.  The halving
 * holds back all four corners of a face, and of a pair the face that moved
 * more, until the pair is gone: where two walls move towards each other (a
 * radius jump's ball beside a branch, fitted to the same target) both stay
 * far short of where they would meet.  Each pass doubles every held move
 * back at once; while a face folds or (idx not NULL) a new pair meets, the
 * growing vertices near it go back, and those then try alone (grow_one), in
 * turn: one test for the many that fit, one each for those that compete for
 * the same room.  Passes until one grows none, at most FIT_REGROW_PASSES.
 * *grown = moves doubled and kept. */
static tt_status regrow(tt_context *ctx, moves *mv, const tt_selfint_delta *idx, size_t *grown)
{
    tt_mesh *m = mv->m;
    size_t nv = m->point_count, nf = m->face_count, cap = 4096;
    uint8_t *up = tt_calloc(ctx, nv + 1, 1), *near = tt_calloc(ctx, nf + 1, 1);
    uint32_t *pairs = tt_alloc(ctx, 2 * cap * sizeof *pairs);
    tt_status st = TT_OK;
    *grown = 0;
    if (!up || !near || !pairs)
        st = tt_error(ctx, TT_ERR_NOMEM, "fit.c: out of memory for regrowing the moves of %zu faces", nf);
    for (int pass = 0; !st && pass < FIT_REGROW_PASSES; pass++) {
        size_t n = 0;
        for (size_t v = 0; v < nv; v++) {
            const double *a = &mv->p0[3 * v], *b = &mv->p1[3 * v];
            if (mv->halved[v] && (a[0] != b[0] || a[1] != b[1] || a[2] != b[2])) {
                mv->halved[v]--;
                place(mv, v);
                up[v] = 1;
                n++;
            }
        }
        for (size_t v = 0; v < nv; v++)
            if (up[v])
                refresh_around(mv, v);
        while (!st && n) { /* all at once, until nothing folds or meets anew */
            memset(near, 0, nf);
            for (size_t v = 0; v < nv; v++)
                if (up[v] == 1)
                    mark_near(mv, v, near);
            size_t back = 0;
            for (size_t f = 0; f < nf; f++)
                if (near[f] && folded(mv, f))
                    for (size_t i = 0; i < m->face_size; i++) { /* the faces around its corners */
                        uint32_t c = m->faces[(size_t)m->face_size * f + i];
                        for (size_t j = mv->vf_start[c]; j < mv->vf_start[c + 1]; j++)
                            back += ungrow_face(mv, mv->vf[j], up);
                    }
            size_t count = 0;
            if (idx) {
                memset(near, 0, nf);
                for (size_t v = 0; v < nv; v++)
                    if (up[v] == 1)
                        for (size_t i = mv->vf_start[v]; i < mv->vf_start[v + 1]; i++)
                            near[mv->vf[i]] = 1;
                st = tt_selfint_delta_new_pairs(ctx, idx, m, near, &count, pairs, cap);
            }
            for (size_t i = 0; !st && i < (count < cap ? count : cap); i++)
                back += ungrow_face(mv, pairs[2 * i], up) + ungrow_face(mv, pairs[2 * i + 1], up);
            n -= back;
            if (!back)
                break;
        }
        memset(near, 0, nf);
        for (size_t v = 0; !st && v < nv; v++) /* those that went back, alone */
            if (up[v] == 2) {
                int ok = 0;
                st = grow_one(ctx, mv, idx, v, near, &ok);
                n += (size_t)ok;
            }
        memset(up, 0, nv);
        *grown += n;
        if (!n)
            break;
    }
    tt_free(ctx, up);
    tt_free(ctx, near);
    tt_free(ctx, pairs);
    return st;
}

/* The guard: new intersecting pairs (tt_selfint_delta) held back by halving
 * (then folds around them repaired) until none is left; only the faces
 * around changed vertices are tested again.  *left = new pairs that remain
 * when nothing more can be held back (does not happen: a pair whose
 * vertices are all back where subdivision put them is not new). */
static tt_status guard(tt_context *ctx, moves *mv, size_t *repairs, size_t *left, size_t *grown)
{
    tt_mesh *m = mv->m;
    size_t nf = m->face_count, cap = 4096, count = 0;
    tt_selfint_delta *idx = NULL;
    uint8_t *dirty = tt_calloc(ctx, nf + 1, 1), *check = tt_calloc(ctx, nf + 1, 1),
            *scratch = tt_calloc(ctx, nf + 1, 1);
    uint32_t *pairs = tt_alloc(ctx, 2 * cap * sizeof *pairs);
    tt_status st = TT_OK;
    *grown = 0;
    if (!dirty || !check || !scratch || !pairs)
        st = tt_error(ctx, TT_ERR_NOMEM, "fit.c: out of memory for the guard of %zu faces", nf);
    if (!st) /* the boxes swept from p0 to p1 hold every halved state */
        st = tt_selfint_delta_create(ctx, &(tt_mesh){.points = mv->p1, .point_count = m->point_count,
                                                     .faces = m->faces, .face_count = nf,
                                                     .face_size = m->face_size},
                                     mv->p0, &idx);
    *repairs = *left = 0;
    /* first round: every face that moved */
    for (size_t f = 0; !st && f < nf; f++)
        for (unsigned k = 0; k < m->face_size; k++)
            if (moving(mv, m->faces[(size_t)m->face_size * f + k]))
                dirty[f] = 1;
    while (!st) {
        st = tt_selfint_delta_new_pairs(ctx, idx, m, dirty, &count, pairs, cap);
        if (st || count == 0)
            break;
        if (count > cap)
            count = cap; /* repair these; the others show up again */
        memset(dirty, 0, nf);
        size_t changed = 0;
        for (size_t i = 0; i < count; i++) {
            /* the face that moved more first; the other when it cannot */
            uint32_t a = pairs[2 * i], b = pairs[2 * i + 1];
            if (face_move(mv, b) > face_move(mv, a))
                a = b, b = pairs[2 * i];
            size_t c = hold_face(mv, a, dirty);
            changed += c ? c : hold_face(mv, b, dirty);
        }
        *repairs += count;
        if (!changed) {
            *left = count;
            break;
        }
        memcpy(check, dirty, nf);
        *repairs += unfold(mv, check, scratch, dirty);
    }
    if (!st)
        st = regrow(ctx, mv, idx, grown);
    tt_free(ctx, dirty);
    tt_free(ctx, check);
    tt_free(ctx, scratch);
    tt_free(ctx, pairs);
    tt_selfint_delta_destroy(idx);
    return st;
}

/* ---- the relaxation: projection rounds with tangential smoothing between -- */

typedef struct {
    size_t *start; /* vertex -> gathered cones (CSR); full[v]: use the index */
    uint32_t *ids;
    uint8_t *full, *active, *boundary;
    double *limit, *weight;
    size_t *nb_start; /* vertex -> edge neighbours (CSR) */
    uint32_t *nb;
} relax;

static void relax_free(tt_context *ctx, relax *rx)
{
    tt_free(ctx, rx->start);
    tt_free(ctx, rx->ids);
    tt_free(ctx, rx->full);
    tt_free(ctx, rx->active);
    tt_free(ctx, rx->boundary);
    tt_free(ctx, rx->limit);
    tt_free(ctx, rx->weight);
    tt_free(ctx, rx->nb_start);
    tt_free(ctx, rx->nb);
}

/* Edge neighbours of every vertex (deduplicated) and boundary vertices (on
 * an edge of one face). */
static tt_status neighbours(tt_context *ctx, const tt_mesh *m, relax *rx)
{
    size_t nv = m->point_count, nf = m->face_count, fs = m->face_size;
    rx->nb_start = tt_calloc(ctx, nv + 1, sizeof *rx->nb_start);
    rx->nb = tt_calloc(ctx, 2 * fs * nf + 1, sizeof *rx->nb);
    rx->boundary = tt_calloc(ctx, nv + 1, 1);
    if (!rx->nb_start || !rx->nb || !rx->boundary)
        return tt_error(ctx, TT_ERR_NOMEM, "fit.c: out of memory for the neighbours of %zu points", nv);
    for (size_t f = 0; f < nf; f++)
        for (size_t k = 0; k < fs; k++) {
            rx->nb_start[m->faces[fs * f + k] + 1]++;
            rx->nb_start[m->faces[fs * f + (k + 1) % fs] + 1]++;
        }
    for (size_t v = 0; v < nv; v++)
        rx->nb_start[v + 1] += rx->nb_start[v];
    for (size_t f = 0; f < nf; f++)
        for (size_t k = 0; k < fs; k++) {
            uint32_t a = m->faces[fs * f + k], b = m->faces[fs * f + (k + 1) % fs];
            rx->nb[rx->nb_start[a]++] = b;
            rx->nb[rx->nb_start[b]++] = a;
        }
    for (size_t v = nv; v > 0; v--)
        rx->nb_start[v] = rx->nb_start[v - 1];
    rx->nb_start[0] = 0;
    /* dedupe in place: an interior edge is listed twice (once per face), a
     * boundary edge once */
    size_t out = 0;
    for (size_t v = 0; v < nv; v++) {
        size_t b = rx->nb_start[v], e = rx->nb_start[v + 1], first = out;
        rx->nb_start[v] = first;
        for (size_t i = b; i < e; i++) {
            uint32_t w = rx->nb[i];
            int seen = 0, times = 0;
            for (size_t j = first; j < out; j++)
                seen |= rx->nb[j] == w;
            for (size_t j = b; j < e; j++)
                times += rx->nb[j] == w;
            if (times == 1)
                rx->boundary[v] = 1;
            if (!seen)
                rx->nb[out++] = w;
        }
    }
    rx->nb_start[nv] = out;
    return TT_OK;
}

static double eval_at(const tt_ideal *ideal, const relax *rx, size_t v, const double q[3])
{
    return rx->full[v] ? tt_ideal_distance(ideal, q, NULL)
                       : tt_ideal_distance_among(ideal, rx->ids + rx->start[v],
                                                 rx->start[v + 1] - rx->start[v], q, NULL);
}

static double eval_at_info(const tt_ideal *ideal, const relax *rx, size_t v, const double q[3],
                           tt_ideal_info *info)
{
    return rx->full[v] ? tt_ideal_distance(ideal, q, info)
                       : tt_ideal_distance_among(ideal, rx->ids + rx->start[v],
                                                 rx->start[v + 1] - rx->start[v], q, info);
}

/* One projection round: every projecting vertex — tube parts (round 0
 * only) along their current normal to the first crossing, joint regions
 * (relaxing and spanning) to the closest point — if that stays within its
 * limit of p0.  Counts the vertices that found no surface in unreached[0]
 * (joint regions) and unreached[1] (tube parts). */
static void project(const tt_ideal *ideal, const relax *rx, tt_mesh *m, const double *p0,
                    const tt_subdivide_options *opt, int round, size_t unreached[2])
{
    unreached[0] = unreached[1] = 0;
    for (size_t v = 0; v < m->point_count; v++) {
        uint8_t a = rx->active[v];
        if (a != 1 && a != 2 && !(a == 3 && round == 0))
            continue;
        double *p = &m->points[3 * v];
        const double *o = &p0[3 * v];
        double lim = rx->limit[v], tol = 1e-6 * lim, q[3];
        int found = 0;
        if (a == 3) {
            const float *nf = &m->normals[3 * v];
            double n[3] = {nf[0], nf[1], nf[2]};
            if (n[0] == 0.0 && n[1] == 0.0 && n[2] == 0.0)
                continue;
            double d = eval_at(ideal, rx, v, p);
            if (fabs(d) <= tol)
                continue;
            /* every query point stays within lim of p0, where the gathered
             * cones are exact */
            double e = sqrt((p[0] - o[0]) * (p[0] - o[0]) + (p[1] - o[1]) * (p[1] - o[1]) +
                            (p[2] - o[2]) * (p[2] - o[2]));
            ray R = {ideal, rx->ids + rx->start[v], rx->start[v + 1] - rx->start[v], rx->full[v], p, n};
            double t = e < lim ? first_root(&R, d, lim - e, tol, opt->fit_iterations, &found) : 0.0;
            for (int k = 0; k < 3; k++)
                q[k] = p[k] + t * n[k];
        } else {
            /* p is within lim of p0, so its nearest cone is gathered */
            tt_ideal_info info;
            double d = rx->full[v] ? tt_ideal_distance(ideal, p, &info)
                                   : tt_ideal_distance_among(ideal, rx->ids + rx->start[v],
                                                             rx->start[v + 1] - rx->start[v], p, &info);
            if (fabs(d) <= tol)
                continue;
            found = isfinite(d);
            memcpy(q, info.closest, sizeof q);
        }
        double e2 = (q[0] - o[0]) * (q[0] - o[0]) + (q[1] - o[1]) * (q[1] - o[1]) +
                    (q[2] - o[2]) * (q[2] - o[2]);
        if (!found || e2 > lim * lim)
            unreached[a == 3]++;
        else
            memcpy(p, q, sizeof q);
    }
}

/* One round of tangential Laplacian smoothing (Jacobi, half way to the
 * neighbours' centroid, the normal component removed; spanning vertices
 * FIT_SPAN_PULL of the way, in full) of the active interior vertices, each
 * kept within its limit of p0; tmp: 3 x points. */
static void smooth(const relax *rx, tt_mesh *m, const double *p0, double *tmp)
{
    size_t nv = m->point_count;
    memcpy(tmp, m->points, 3 * nv * sizeof *tmp);
    for (size_t v = 0; v < nv; v++) {
        size_t b = rx->nb_start[v], e = rx->nb_start[v + 1];
        if ((rx->active[v] != 1 && rx->active[v] != 2) || rx->boundary[v] || e == b)
            continue;
        double c[3] = {0, 0, 0};
        for (size_t i = b; i < e; i++)
            for (int k = 0; k < 3; k++)
                c[k] += tmp[3 * (size_t)rx->nb[i] + k];
        const double *p = &tmp[3 * v];
        const float *n = &m->normals[3 * v];
        double D[3];
        for (int k = 0; k < 3; k++)
            D[k] = c[k] / (double)(e - b) - p[k];
        /* a vertex that folded in an earlier round (active 2) is smoothed in
         * full: it spans the fold between its projected neighbours */
        double dn = rx->active[v] == 2 ? 0.0 : D[0] * n[0] + D[1] * n[1] + D[2] * n[2];
        double q[3], e2 = 0;
        for (int k = 0; k < 3; k++) {
            q[k] = p[k] + (rx->active[v] == 2 ? FIT_SPAN_PULL : 0.5) * (D[k] - dn * n[k]);
            e2 += (q[k] - p0[3 * v + k]) * (q[k] - p0[3 * v + k]);
        }
        if (e2 <= rx->limit[v] * rx->limit[v])
            memcpy(&m->points[3 * v], q, sizeof q);
    }
}

/* Faces with a relaxing or spanning vertex into jf; returns their count. */
static size_t joint_faces(const moves *mv, const relax *rx, uint32_t *jf)
{
    const tt_mesh *m = mv->m;
    size_t n = 0;
    for (size_t f = 0; f < m->face_count; f++)
        for (unsigned k = 0; k < m->face_size; k++) {
            uint8_t a = rx->active[m->faces[(size_t)m->face_size * f + k]];
            if (a == 1 || a == 2) {
                jf[n++] = (uint32_t)f;
                break;
            }
        }
    return n;
}

/* Area-weighted unit normals of the relaxing and spanning vertices, from
 * the joint faces jf (every face around such a vertex is one of them). */
static void local_normals(moves *mv, const relax *rx, const uint32_t *jf, size_t njf)
{
    tt_mesh *m = mv->m;
    unsigned fs = m->face_size;
    for (size_t j = 0; j < njf; j++)
        for (unsigned k = 0; k < fs; k++) {
            uint32_t v = m->faces[(size_t)fs * jf[j] + k];
            if (rx->active[v] == 1 || rx->active[v] == 2)
                m->normals[3 * (size_t)v] = m->normals[3 * (size_t)v + 1] = m->normals[3 * (size_t)v + 2] = 0;
        }
    for (size_t j = 0; j < njf; j++) {
        const uint32_t *q = &m->faces[(size_t)fs * jf[j]];
        double n[3] = {0, 0, 0};
        for (unsigned k = 0; k < fs; k++) {
            double c[3];
            corner(m->points, q, fs, k, c);
            n[0] += c[0], n[1] += c[1], n[2] += c[2];
        }
        for (unsigned k = 0; k < fs; k++)
            if (rx->active[q[k]] == 1 || rx->active[q[k]] == 2)
                for (int i = 0; i < 3; i++)
                    m->normals[3 * (size_t)q[k] + i] += (float)n[i];
    }
    for (size_t j = 0; j < njf; j++)
        for (unsigned k = 0; k < fs; k++) {
            uint32_t v = m->faces[(size_t)fs * jf[j] + k];
            if (rx->active[v] != 1 && rx->active[v] != 2)
                continue;
            float *n = &m->normals[3 * (size_t)v];
            double len = sqrt((double)n[0] * n[0] + (double)n[1] * n[1] + (double)n[2] * n[2]);
            if (len > 0 && fabs(len - 1.0) > 1e-6)
                for (int i = 0; i < 3; i++)
                    n[i] = (float)(n[i] / len);
        }
}

/* New intersecting face pairs among the faces of joint regions (a relaxing
 * or spanning vertex) after a round: their vertices stop projecting and
 * span.  *fresh = vertices newly spanning. */
static tt_status span_new_pairs(tt_context *ctx, moves *mv, relax *rx, size_t *fresh)
{
    tt_mesh *m = mv->m;
    size_t nf = m->face_count, cap = 4096, count = 0;
    *fresh = 0;
    uint8_t *dirty = tt_calloc(ctx, nf + 1, 1);
    uint32_t *pairs = tt_alloc(ctx, 2 * cap * sizeof *pairs);
    tt_selfint_delta *idx = NULL;
    tt_status st = TT_OK;
    if (!dirty || !pairs)
        st = tt_error(ctx, TT_ERR_NOMEM, "fit.c: out of memory for the guard of %zu faces", nf);
    size_t any = 0;
    for (size_t f = 0; !st && f < nf; f++)
        for (unsigned k = 0; k < m->face_size; k++) {
            uint8_t a = rx->active[m->faces[(size_t)m->face_size * f + k]];
            if (a == 1 || a == 2)
                dirty[f] = 1;
        }
    for (size_t f = 0; !st && f < nf; f++)
        any += dirty[f];
    if (!st && any)
        st = tt_selfint_delta_create(ctx, m, mv->p0, &idx);
    if (!st && any)
        st = tt_selfint_delta_new_pairs(ctx, idx, m, dirty, &count, pairs, cap);
    if (count > cap)
        count = cap;
    for (size_t i = 0; !st && i < 2 * count; i++)
        for (unsigned k = 0; k < m->face_size; k++) {
            uint32_t v = m->faces[(size_t)m->face_size * pairs[i] + k];
            if (rx->active[v] == 1 || rx->active[v] == 3)
                rx->active[v] = 2, (*fresh)++;
        }
    tt_selfint_delta_destroy(idx);
    tt_free(ctx, dirty);
    tt_free(ctx, pairs);
    return st;
}

/* ---- the end-of-fit fold repair: span and project again, not retreat ---- */

/* Faces that fold after the relaxation, before any move is halved: their
 * joint-region vertices (relaxing or spanning, not on a boundary) span —
 * FIT_REPAIR_PULL of the way to their neighbours' centroid, within their
 * limit of p0 — and then each goes onto the closest point of the ideal
 * surface again where that folds none of its faces.  Up to FIT_REPAIR_ROUNDS
 * rounds, each testing only the faces near the vertices that moved.  Where
 * the base mesh is distorted (a thin branch on a thick parent) the
 * relaxation ends with a few folded faces at the crotch; halving their moves
 * pulls the crotch back towards where subdivision put it (up to a radius off
 * the surface), spanning them leaves it on the fillet between its projected
 * neighbours.  dirty: face_count bytes, the faces to test first (consumed); set
 * (vertices spanning, points_count bytes) and list (points_count indices)
 * scratch.  Returns the vertices that span. */
static size_t repair_folds(const tt_ideal *ideal, moves *mv, const relax *rx, uint8_t *dirty,
                           uint8_t *set, uint32_t *list, double *tmp)
{
    tt_mesh *m = mv->m;
    size_t nf = m->face_count, n = 0;
    memset(set, 0, m->point_count);
    for (int round = 0; round < FIT_REPAIR_ROUNDS; round++) {
        size_t fresh = 0;
        for (size_t f = 0; f < nf; f++) {
            if (!dirty[f])
                continue;
            dirty[f] = 0;
            if (!folded(mv, f))
                continue;
            const uint32_t *q = &m->faces[(size_t)m->face_size * f];
            for (unsigned k = 0; k < m->face_size; k++) {
                uint32_t v = q[k];
                if ((rx->active[v] == 1 || rx->active[v] == 2) && !rx->boundary[v] && !set[v] &&
                    rx->nb_start[v + 1] > rx->nb_start[v])
                    set[v] = 1, list[n++] = v, fresh++;
            }
        }
        if (!fresh)
            break;
        for (size_t j = 0; j < n; j++) { /* span (Jacobi over the set) */
            size_t v = list[j], b = rx->nb_start[v], e = rx->nb_start[v + 1];
            double c[3] = {0, 0, 0}, e2 = 0;
            for (size_t i = b; i < e; i++)
                for (int k = 0; k < 3; k++)
                    c[k] += m->points[3 * (size_t)rx->nb[i] + k];
            for (int k = 0; k < 3; k++) {
                double p = m->points[3 * v + k];
                tmp[3 * j + k] = p + FIT_REPAIR_PULL * (c[k] / (double)(e - b) - p);
                e2 += (tmp[3 * j + k] - mv->p0[3 * v + k]) * (tmp[3 * j + k] - mv->p0[3 * v + k]);
            }
            if (e2 > rx->limit[v] * rx->limit[v])
                memcpy(&tmp[3 * j], &m->points[3 * v], 3 * sizeof *tmp);
        }
        for (size_t j = 0; j < n; j++) {
            memcpy(&m->points[3 * list[j]], &tmp[3 * j], 3 * sizeof *tmp);
            refresh_around(mv, list[j]);
        }
        for (size_t j = 0; j < n; j++) { /* onto the surface where that folds nothing */
            size_t v = list[j];
            double *p = &m->points[3 * v], keep[3], e2 = 0;
            tt_ideal_info info;
            double d = eval_at_info(ideal, rx, v, p, &info);
            if (!isfinite(d))
                continue;
            for (int k = 0; k < 3; k++)
                e2 += (info.closest[k] - mv->p0[3 * v + k]) * (info.closest[k] - mv->p0[3 * v + k]);
            if (e2 > rx->limit[v] * rx->limit[v])
                continue;
            memcpy(keep, p, sizeof keep);
            double frac = 1.0;
            for (int t = 0; t < FIT_REPAIR_TRIES; t++, frac *= 0.5) {
                for (int k = 0; k < 3; k++)
                    p[k] = keep[k] + frac * (info.closest[k] - keep[k]);
                refresh_around(mv, v);
                if (!folds_around(mv, v))
                    break;
                memcpy(p, keep, sizeof keep);
                refresh_around(mv, v);
            }
        }
        for (size_t j = 0; j < n; j++)
            mark_near(mv, list[j], dirty);
    }
    return n;
}

tt_status tt_fit_ideal(tt_context *ctx, tt_mesh *mesh, const tt_tree *tree,
                       const tt_subdivide_options *opt, tt_subdivide_stats *s)
{
    if (!mesh->normals)
        return tt_error(ctx, TT_ERR_INTERNAL, "fit.c: the mesh has no normals to move along");
    tt_ideal *ideal = NULL;
    tt_status st = tt_ideal_create(ctx, tree, &ideal);
    if (st)
        return st;
    size_t nv = mesh->point_count, nf = mesh->face_count;
    bins before, after;
    moves mv;
    relax rx;
    uint8_t *check = NULL, *scratch = NULL;
    double *tmp = NULL;
    memset(&before, 0, sizeof before);
    memset(&after, 0, sizeof after);
    memset(&mv, 0, sizeof mv);
    memset(&rx, 0, sizeof rx);
    int ready = 0; /* mv.p0 holds the points as they came */
    st = bins_init(ctx, &before, nv);
    if (!st)
        st = bins_init(ctx, &after, nv);
    if (!st)
        st = moves_init(ctx, &mv, mesh);
    ready = !st;
    if (!st)
        st = neighbours(ctx, mesh, &rx);
    if (!st) {
        check = tt_alloc(ctx, nf + 1);
        scratch = tt_alloc(ctx, nf + 1);
        tmp = tt_alloc(ctx, 3 * (nv ? nv : 1) * sizeof *tmp);
        rx.start = tt_calloc(ctx, nv + 1, sizeof *rx.start);
        rx.full = tt_calloc(ctx, nv + 1, 1);
        rx.active = tt_calloc(ctx, nv + 1, 1);
        rx.limit = tt_calloc(ctx, nv + 1, sizeof *rx.limit);
        rx.weight = tt_calloc(ctx, nv + 1, sizeof *rx.weight);
        if (!check || !scratch || !tmp || !rx.start || !rx.full || !rx.active || !rx.limit || !rx.weight)
            st = tt_error(ctx, TT_ERR_NOMEM, "fit.c: out of memory for %zu points", nv);
    }
    /* each vertex: where it is, its weight and limit, and the cones that
     * can be nearest within its limit of p0 (slack 2 x limit), where all its
     * queries stay */
    const double zone = TT_JOINT_ZONE;
    size_t cap = 0, used = 0;
    uint32_t ids[FIT_GATHER_MAX];
    /* the first walk guesses a tube vertex's slack from the previous
     * vertex's radius (neighbours in memory are near); joint regions, with
     * their larger limit, walk again */
    double lim_guess = 0.0;
    for (size_t i = 0; !st && i < nv; i++) {
        const double *p = &mv.p0[3 * i];
        tt_ideal_info info;
        double d, slack = 2.0 * lim_guess;
        size_t k = tt_ideal_gather(ideal, p, slack, ids, FIT_GATHER_MAX, &d, &info);
        bins_add(&before, d, &info, zone);
        double x = tube_factor(&info, opt->fit_blend_start, opt->fit_blend_end);
        double xl = tube_factor(&info, opt->fit_blend_end, 1.5 * opt->fit_blend_end);
        if (near_end(tree, &info, p)) /* a cap onto the end's half sphere: like a joint */
            x = xl = 0.0;
        if (x > 0.0 && beyond_reach(&info, d, opt)) /* a shallow branch's crotch: like a joint */
            x = xl = 0.0;
        double w = opt->fit_joint_weight + (1.0 - opt->fit_joint_weight) * x;
        double r = info.radius > 0 ? info.radius : 1.0;
        /* in a joint region the step is measured in the joint's radius where
         * that is larger: around a thin branch on a thick parent the tiler's
         * base mesh is off by a fraction of the parent's radius, not the
         * branch's */
        double rl = r;
        if (isfinite(info.joint_distance) && info.joint_radius > r)
            rl = r + (1.0 - xl) * (info.joint_radius - r);
        double limit = rl * (opt->fit_max_step_joint + (opt->fit_max_step - opt->fit_max_step_joint) * xl);
        rx.start[i] = used;
        rx.limit[i] = limit;
        rx.weight[i] = w;
        rx.active[i] = !(w > 0.0 && isfinite(d) && limit > 0) ? 0 : x < 1.0 ? 1 : 3;
        if (!rx.active[i])
            continue;
        lim_guess = opt->fit_max_step * r;
        if (2.0 * limit > slack) /* the guess was short: gather again */
            k = tt_ideal_gather(ideal, p, 2.0 * limit, ids, FIT_GATHER_MAX, NULL, NULL);
        if (k > FIT_GATHER_MAX) {
            rx.full[i] = 1;
            continue;
        }
        if (used + k > cap) {
            size_t nc = cap ? 2 * cap : 8 * (nv + 1);
            while (nc < used + k)
                nc *= 2;
            uint32_t *grown = tt_realloc(ctx, rx.ids, nc * sizeof *grown);
            if (!grown) {
                st = tt_error(ctx, TT_ERR_NOMEM, "fit.c: out of memory for %zu cone indices", nc);
                break;
            }
            rx.ids = grown, cap = nc;
        }
        memcpy(rx.ids + used, ids, k * sizeof *ids);
        used += k;
    }
    if (!st)
        rx.start[nv] = used;
    size_t unreached = 0, folds = 0, held = 0, left = 0, regrown = 0;
    /* rounds: project, then let the vertices of faces that fold span (they
     * are smoothed in full from then on, not only tangentially, which
     * untangles the fold between their neighbours, and projected again),
     * smooth; at least fit_relax rounds of smoothing, more while new folds
     * appear */
    /* the faces of the joint regions: all that moves after round 0 (faces
     * that fold in round 0 join them through their spanning vertices) */
    size_t njf = 0;
    uint32_t *jf = st ? NULL : tt_alloc(ctx, (nf + 1) * sizeof *jf);
    if (!st && !jf)
        st = tt_error(ctx, TT_ERR_NOMEM, "fit.c: out of memory for %zu faces", nf);
    size_t spanned = 0, unreached_tube = 0;
    int pair_passes = 0, last = opt->fit_relax + FIT_EXTRA_ROUNDS;
    for (int round = 0; !st; round++) {
        if (round > 0) /* normals of the joint regions (the rest no longer move) */
            local_normals(&mv, &rx, jf, njf);
        size_t u[2];
        project(ideal, &rx, mesh, mv.p0, opt, round, u);
        /* what moved: every face in round 0, the joint faces after */
        refresh(&mv, round == 0 ? NULL : jf, njf);
        if (round == 0)
            unreached_tube = u[1];
        unreached = unreached_tube + u[0];
        size_t fresh = 0;
        for (size_t j = 0; j < (round == 0 ? nf : njf); j++) {
            size_t f = round == 0 ? j : jf[j];
            if (folded(&mv, f))
                for (unsigned k = 0; k < mesh->face_size; k++) {
                    uint32_t v = mesh->faces[(size_t)mesh->face_size * f + k];
                    if (rx.active[v] == 1 || rx.active[v] == 3)
                        rx.active[v] = 2, fresh++;
                }
        }
        if (round >= opt->fit_relax && !fresh && opt->fit_check && pair_passes < FIT_PAIR_PASSES &&
            round < last) {
            /* faces of the joint regions that intersect anew span too */
            size_t more = 0;
            st = span_new_pairs(ctx, &mv, &rx, &more);
            pair_passes++;
            fresh += more;
            if (more && last < round + opt->fit_relax)
                last = round + opt->fit_relax;
        }
        spanned += fresh;
        if (st || (round >= opt->fit_relax && (!fresh || round >= last)))
            break;
        if (round == 0 || fresh)
            njf = joint_faces(&mv, &rx, jf);
        smooth(&rx, mesh, mv.p0, tmp);
    }
    /* a relaxing vertex the last round could not bring onto the surface
     * (smoothed away from where it was, and no surface within its limit),
     * and a spanning one farther from the surface than before, go back:
     * smoothing alone must not make a vertex worse — back onto the closest
     * point from where subdivision put it when that is within its limit
     * (the folds that makes are repaired below), else back there */
    for (size_t i = 0; !st && i < nv; i++)
        if (rx.active[i] == 1 || rx.active[i] == 2) {
            double *p = &mesh->points[3 * i];
            const double *o = &mv.p0[3 * i];
            double d = fabs(eval_at(ideal, &rx, i, p));
            if (rx.active[i] == 1 && d <= 1e-5 * rx.limit[i])
                continue;
            tt_ideal_info info;
            double d0 = eval_at_info(ideal, &rx, i, o, &info);
            if (rx.active[i] == 1 || d > fabs(d0)) {
                double e2 = 0;
                for (int k = 0; k < 3; k++)
                    e2 += (info.closest[k] - o[k]) * (info.closest[k] - o[k]);
                memcpy(p, isfinite(d0) && e2 <= rx.limit[i] * rx.limit[i] ? info.closest : o,
                       3 * sizeof(double));
            }
        }
    if (!st) { /* the full moves, weighted; folds anywhere, then the guard */
        for (size_t i = 0; i < nv; i++)
            for (int k = 0; k < 3; k++) {
                double a = mv.p0[3 * i + k], b = mesh->points[3 * i + k];
                mv.p1[3 * i + k] = rx.weight[i] == 1.0 ? b : a + rx.weight[i] * (b - a);
                mesh->points[3 * i + k] = mv.p1[3 * i + k];
            }
        refresh(&mv, NULL, 0);
        /* folds at the joints: span and project again (repair_folds),
         * then what still folds anywhere is held back by halving */
        uint8_t *set = tt_alloc(ctx, nv + 1);
        uint32_t *list = tt_alloc(ctx, (nv + 1) * sizeof *list);
        if (!set || !list) {
            st = tt_error(ctx, TT_ERR_NOMEM, "fit.c: out of memory for the fold repair of %zu points", nv);
        } else {
            memset(check, 0, nf);
            for (size_t j = 0; j < njf; j++)
                check[jf[j]] = 1;
            spanned += repair_folds(ideal, &mv, &rx, check, set, list, tmp);
            memcpy(mv.p1, mesh->points, 3 * nv * sizeof *mv.p1);
        }
        tt_free(ctx, set);
        tt_free(ctx, list);
        memset(check, 1, nf);
        if (!st)
            folds = unfold(&mv, check, scratch, NULL);
        if (!st && opt->fit_check)
            st = guard(ctx, &mv, &held, &left, &regrown);
        else if (!st)
            st = regrow(ctx, &mv, NULL, &regrown);
    }
    size_t moved = 0;
    double max_step = 0.0;
    for (size_t i = 0; !st && i < nv; i++) {
        tt_ideal_info info;
        const double *p = &mesh->points[3 * i], *o = &mv.p0[3 * i];
        /* the gathered cones are exact within the limit of p0 */
        double d = rx.active[i] && !rx.full[i]
                       ? tt_ideal_distance_among(ideal, rx.ids + rx.start[i],
                                                 rx.start[i + 1] - rx.start[i], p, &info)
                       : tt_ideal_distance(ideal, p, &info);
        bins_add(&after, d, &info, zone);
        if (p[0] != o[0] || p[1] != o[1] || p[2] != o[2]) {
            double r = info.radius > 0 ? info.radius : 1.0;
            double step = sqrt((p[0] - o[0]) * (p[0] - o[0]) + (p[1] - o[1]) * (p[1] - o[1]) +
                               (p[2] - o[2]) * (p[2] - o[2])) / r;
            moved++;
            if (step > max_step)
                max_step = step;
        }
    }
    if (!st) {
        s->moved_vertices = moved;
        s->max_step = max_step;
        s->fit_unreached = unreached;
        s->fit_spanned = spanned;
        s->fit_folds_held = folds;
        s->fit_guard_held = held;
        s->fit_regrown = regrown;
        s->fit_new_intersections = left;
        bins_finish(&before, &s->before_fit);
        bins_finish(&after, &s->after_fit);
    } else if (ready) { /* leave the mesh as it came */
        memcpy(mesh->points, mv.p0, 3 * nv * sizeof *mesh->points);
    }
    tt_free(ctx, check);
    tt_free(ctx, scratch);
    tt_free(ctx, tmp);
    tt_free(ctx, jf);
    relax_free(ctx, &rx);
    moves_free(ctx, &mv);
    bins_free(ctx, &before);
    bins_free(ctx, &after);
    tt_ideal_destroy(ideal);
    return st;
}
