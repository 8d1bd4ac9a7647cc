/* Seeded random vessel trees for tests, benchmarks and fuzzing.
 *
 * Breadth-first growth (or depth-first with opt->depth_first: a LIFO, and
 * segments stored in depth-first order): open segment ends; each end becomes a
 * leaf, a chain joint (one child) or a branching joint (2..max_children),
 * until exactly target_slabs slabs exist (the last open end is never made a
 * leaf while slabs remain).  Children: the first continues forward within a
 * third of max_branch_angle; the others leave forward within
 * max_branch_angle; any child leaves backwards (95..170 degrees) with
 * backward_probability (the first child a quarter as often: joints whose
 * children all leave backwards, tubes that turn back); with same_quadrant_probability a child takes the
 * azimuth of its previous sibling (jittered): several children per quadrant,
 * some nearly parallel.  Sections follow a random walk of the direction (at
 * most about curvature_deg per slab) with slowly varying radius.
 *
 * Determinism: splitmix64 integers; doubles from 53 random bits; geometry
 * uses only + - * / and sqrt (IEEE correctly rounded), angles of the options
 * go through a fixed Taylor series — no libm transcendental functions. */
#include "tree_internal.h"
#include "vec3.h"

#include <string.h>

typedef struct rng {
    uint64_t s;
} rng;

static uint64_t next64(rng *r)
{
    uint64_t z = (r->s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

static double unif(rng *r) { return (double)(next64(r) >> 11) * (1.0 / 9007199254740992.0); }
static double range(rng *r, double a, double b) { return a + (b - a) * unif(r); }
static unsigned below(rng *r, unsigned n) { return (unsigned)(unif(r) * n) % n; }

/* cos(x) for |x| <= 2 pi by its Taylor series: only + * /, bit-reproducible. */
static double det_cos(double x)
{
    double term = 1, sum = 1, x2 = x * x;
    for (int k = 1; k < 30; k++) {
        term *= -x2 / ((2.0 * k - 1) * (2.0 * k));
        sum += term;
    }
    return sum;
}

static double deg2rad(double d) { return d * (3.14159265358979323846 / 180.0); }

/* e1, e2: deterministic orthonormal basis perpendicular to unit d */
static void basis(const double d[3], double e1[3], double e2[3])
{
    double ax = fabs(d[0]), ay = fabs(d[1]), az = fabs(d[2]);
    double e[3] = {0, 0, 0};
    if (ax <= ay && ax <= az)
        e[0] = 1;
    else if (ay <= az)
        e[1] = 1;
    else
        e[2] = 1;
    v3_cross(d, e, e1);
    v3_normalize_if(e1, 0);
    v3_cross(d, e1, e2);
}

/* a random unit vector perpendicular to unit d (rejection in the disc) */
static void random_perp(rng *r, const double d[3], double out[3])
{
    double e1[3], e2[3];
    basis(d, e1, e2);
    for (;;) {
        double a = range(r, -1, 1), b = range(r, -1, 1), l2 = a * a + b * b;
        if (l2 > 1 || l2 < 1e-6)
            continue;
        double s = 1.0 / sqrt(l2);
        for (int j = 0; j < 3; j++)
            out[j] = (a * e1[j] + b * e2[j]) * s;
        return;
    }
}

static void random_unit(rng *r, double out[3])
{
    for (;;) {
        double v[3] = {range(r, -1, 1), range(r, -1, 1), range(r, -1, 1)};
        double l2 = v3_norm2(v);
        if (l2 > 1 || l2 < 1e-6)
            continue;
        v3_scale(v, 1.0 / sqrt(l2));
        v3_copy(v, out);
        return;
    }
}

void tt_random_tree_options_default(tt_random_tree_options *o)
{
    memset(o, 0, sizeof *o);
    o->seed = 1;
    o->target_slabs = 1000;
    o->roots = 1;
    o->max_children = 4;
    o->leaf_probability = 0.25;
    o->chain_probability = 0.1;
    o->backward_probability = 0.1;
    o->same_quadrant_probability = 0.15;
    o->max_branch_angle_deg = 75;
    o->curvature_deg = 8;
    o->min_segment_slabs = 1;
    o->max_segment_slabs = 12;
    o->one_slab_probability = 0.1;
    o->min_radius = 0.5;
    o->max_radius = 6;
    o->step = 1.5;
}

typedef struct open_end {
    int32_t seg;
    double dir[3];
} open_end;

typedef struct gen {
    tt_context *ctx;
    const tt_random_tree_options *o;
    rng r;
    tt_tree *t;
    tt_section *buf;
    double kappa;
    open_end *q;
    size_t nq, capq, head;
} gen;

static unsigned seg_len(gen *G)
{
    const tt_random_tree_options *o = G->o;
    if (unif(&G->r) < o->one_slab_probability)
        return 1;
    return o->min_segment_slabs + below(&G->r, o->max_segment_slabs - o->min_segment_slabs + 1);
}

static double clamp_r(const gen *G, double r)
{
    return r < G->o->min_radius ? G->o->min_radius : r > G->o->max_radius ? G->o->max_radius : r;
}

/* Walk L slabs from centre c (radius r) in direction d; fills buf[0..L-1]
 * and leaves the last direction in d. */
static void walk(gen *G, double c[3], double r, double d[3], unsigned L)
{
    for (unsigned j = 0; j < L; j++) {
        v3_axpy(G->o->step * r, d, c);
        r = clamp_r(G, r * (1 + 0.04 * (unif(&G->r) - 0.5)));
        v3_copy(c, G->buf[j].c);
        G->buf[j].r = r;
        if (G->kappa > 0) {
            double p[3];
            random_perp(&G->r, d, p);
            v3_axpy(G->kappa * unif(&G->r), p, d);
            v3_normalize_if(d, 0);
        }
    }
}

static tt_status enqueue(gen *G, int32_t seg, const double dir[3])
{
    if (G->nq == G->capq) {
        size_t c = G->capq ? 2 * G->capq : 64;
        open_end *nq = tt_realloc(G->ctx, G->q, c * sizeof *nq);
        if (!nq)
            return tt_error(G->ctx, TT_ERR_NOMEM, "random tree: out of memory");
        G->q = nq;
        G->capq = c;
    }
    G->q[G->nq].seg = seg;
    v3_copy(dir, G->q[G->nq].dir);
    G->nq++;
    return TT_OK;
}

static tt_status grow_tree(gen *G)
{
    const tt_random_tree_options *o = G->o;
    size_t remaining = o->target_slabs;
    tt_status st;
    double cos_first = det_cos(deg2rad(o->max_branch_angle_deg / 3));
    double cos_max = det_cos(deg2rad(o->max_branch_angle_deg));
    double cos_min = det_cos(deg2rad(10));
    double cos_b0 = det_cos(deg2rad(95)), cos_b1 = det_cos(deg2rad(170));
    for (size_t i = 0; i < o->roots; i++) {
        size_t left_roots = o->roots - i - 1;
        unsigned L = seg_len(G);
        if (L > remaining - left_roots)
            L = (unsigned)(remaining - left_roots);
        double c[3] = {(double)i * 60.0 * o->max_radius, 0, 0}, d[3];
        random_unit(&G->r, d);
        double r = clamp_r(G, o->max_radius * range(&G->r, 0.6, 1.0));
        tt_section first = {{c[0], c[1], c[2]}, r};
        G->buf[0] = first;
        double cc[3] = {c[0], c[1], c[2]};
        tt_section *save = G->buf;
        G->buf = save + 1;
        walk(G, cc, r, d, L);
        G->buf = save;
        int32_t idx;
        if ((st = tt_tree_add_segment(G->ctx, G->t, -1, L + 1, G->buf, &idx)))
            return st;
        remaining -= L;
        if ((st = enqueue(G, idx, d)))
            return st;
    }
    while (remaining > 0 && G->head < G->nq) {
        /* breadth-first: a FIFO of open ends; depth-first: a LIFO */
        open_end e = o->depth_first ? G->q[--G->nq] : G->q[G->head++];
        int last = G->head == G->nq;
        unsigned k;
        double u = unif(&G->r);
        if (!last && u < o->leaf_probability)
            k = 0;
        else if (u < o->leaf_probability + o->chain_probability || o->max_children < 2)
            k = 1;
        else
            k = 2 + below(&G->r, o->max_children - 1);
        const tt_segment *g = &G->t->seg[e.seg];
        tt_section joint = G->t->sec[g->first + g->count - 1];
        size_t added = 0;
        double prev_azi[3] = {0, 0, 0};
        double prev_cos = 1;
        for (unsigned j = 0; j < k && remaining > 0; j++) {
            double ct;
            double pb = j == 0 ? o->backward_probability / 4 : o->backward_probability;
            if (unif(&G->r) < pb)
                ct = range(&G->r, cos_b1, cos_b0);
            else if (j == 0)
                ct = range(&G->r, cos_first, 1);
            else
                ct = range(&G->r, cos_max < cos_min ? cos_max : cos_min, cos_min);
            double azi[3];
            if (j > 0 && unif(&G->r) < o->same_quadrant_probability) {
                double p[3];
                random_perp(&G->r, e.dir, p);
                v3_copy(prev_azi, azi);
                v3_axpy(0.15 * unif(&G->r), p, azi);
                v3_axpy(-v3_dot(azi, e.dir), e.dir, azi);
                if (!v3_normalize_if(azi, 1e-12))
                    random_perp(&G->r, e.dir, azi);
                /* mirrored at +-1, never clamped: two clamped siblings along
                 * the parent's axis would be the same tube (a degenerate
                 * input, not a tree of the kind promised here) */
                ct = prev_cos + 0.05 * (unif(&G->r) - 0.5);
                if (ct > 1)
                    ct = 2 - ct;
                if (ct < -1)
                    ct = -2 - ct;
            } else {
                random_perp(&G->r, e.dir, azi);
            }
            v3_copy(azi, prev_azi);
            prev_cos = ct;
            double stt = sqrt(1 - ct * ct), d[3];
            for (int q = 0; q < 3; q++)
                d[q] = ct * e.dir[q] + stt * azi[q];
            v3_normalize_if(d, 0);
            double r = clamp_r(G, joint.r * (j == 0 ? range(&G->r, 0.8, 1.0) : range(&G->r, 0.5, 0.9)));
            unsigned L = seg_len(G);
            if (L > remaining)
                L = (unsigned)remaining;
            double c[3] = {joint.c[0], joint.c[1], joint.c[2]};
            walk(G, c, r, d, L);
            int32_t idx;
            if ((st = tt_tree_add_segment(G->ctx, G->t, e.seg, L, G->buf, &idx)))
                return st;
            remaining -= L;
            if ((st = enqueue(G, idx, d)))
                return st;
            added++;
        }
        if (o->depth_first && added >= 2) { /* first child on top: expanded first */
            for (size_t a = G->nq - added, b = G->nq - 1; a < b; a++, b--) {
                open_end x = G->q[a];
                G->q[a] = G->q[b];
                G->q[b] = x;
            }
        }
    }
    return TT_OK;
}

tt_status tt_tree_random(tt_context *ctx, const tt_random_tree_options *opt, tt_tree **out)
{
    *out = NULL;
    tt_random_tree_options def;
    if (!opt) {
        tt_random_tree_options_default(&def);
        opt = &def;
    }
    const tt_random_tree_options *o = opt;
    if (o->roots < 1 || o->target_slabs < o->roots || o->max_children < 1 ||
        o->max_children > 64 || o->min_segment_slabs < 1 ||
        o->max_segment_slabs < o->min_segment_slabs || !(o->min_radius > 0) ||
        !(o->max_radius >= o->min_radius) || !(o->step > 0) || !isfinite(o->max_radius) ||
        !isfinite(o->step) || !(o->curvature_deg >= 0) || !(o->curvature_deg < 90) ||
        !(o->max_branch_angle_deg >= 0) || !(o->max_branch_angle_deg <= 180))
        return tt_error(ctx, TT_ERR_USAGE,
                        "tt_tree_random: inconsistent options (roots >= 1, target_slabs >= roots, "
                        "1 <= max_children <= 64, 1 <= min_segment_slabs <= max_segment_slabs, "
                        "0 < min_radius <= max_radius, step > 0, curvature in [0,90), angle in "
                        "[0,180])");
    gen G;
    memset(&G, 0, sizeof G);
    G.ctx = ctx;
    G.o = o;
    G.r.s = o->seed;
    G.kappa = deg2rad(o->curvature_deg); /* ~tan for small angles: turn <= curvature */
    tt_status st = tt_tree_create(ctx, &G.t);
    if (st)
        return st;
    G.buf = tt_alloc(ctx, ((size_t)o->max_segment_slabs + 2) * sizeof *G.buf);
    if (!G.buf)
        st = tt_error(ctx, TT_ERR_NOMEM, "random tree: out of memory");
    if (!st) {
        size_t est = o->target_slabs + o->target_slabs / 2 + 16;
        st = tt_tree_reserve_(G.t, est, o->target_slabs / 2 + 16);
    }
    if (!st)
        st = grow_tree(&G);
    tt_free(ctx, G.buf);
    tt_free(ctx, G.q);
    if (st) {
        tt_tree_destroy(G.t);
        return st;
    }
    *out = G.t;
    return TT_OK;
}
