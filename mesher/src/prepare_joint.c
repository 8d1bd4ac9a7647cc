/* tt_prepare at joints and bends.
 *
 * Joints (the paper's §4 "skipping cross-sections that would overlap"): at a
 * joint J every branch — the parent read backwards and each child — gets a
 * clear offset t: the first arc length from J where the ball of radius
 * clearance x r around the branch's centre lies outside the round cones of
 * the other branches of J.  The ball contains the cross-section's square
 * (ring_scale <= clearance), so a first kept section there cannot overlap
 * the parent's or a sibling's tube; this is the "centre distance below the
 * sum of radii" rule of the paper made exact for any branch angle (for a
 * child at angle a to a straight host of radius R it gives
 * t ~ (R + c r cos a) / sin a, the Fig. 9 balance: steps shorter overlap,
 * longer ones only widen the joint).  The one exception is the pair (parent,
 * straightest child), which continues through J's square: that pair is kept
 * apart by the crossing rule below instead.
 *
 * Bends: consecutive cross-sections i, i+1 (discs of radius clearance x r,
 * normals as the tiler computes them: eq. 2 inside a segment, n_avg at a
 * joint) must not cross: disc i+1 lies in front of plane i and disc i behind
 * plane i+1.  Where they cross, the interior section of the pair goes (the
 * bend becomes a mitre with longer slabs, which always separates the discs:
 * a single slab's end planes are the joint / end planes). */
#include "prepare_internal.h"
#include "derived.h"
#include "ideal_internal.h"
#include "vec3.h"

#include <math.h>
#include <string.h>

void pp_children(pp_work *w)
{
    for (size_t i = 0; i < w->n; i++)
        w->first_child[i] = w->next_sib[i] = -1;
    for (size_t k = w->n; k-- > 0;) {
        pp_seg *g = &w->s[k];
        if (!g->alive || g->parent < 0)
            continue;
        w->next_sib[k] = w->first_child[g->parent];
        w->first_child[g->parent] = (int32_t)k;
    }
}

size_t pp_child_count(const pp_work *w, int32_t s)
{
    size_t c = 0;
    for (int32_t k = w->first_child[s]; k >= 0; k = w->next_sib[k])
        c++;
    return c;
}

/* One branch at a joint: segment index and direction of reading. */
typedef struct {
    int32_t seg;
    int reversed; /* the parent, read from J backwards */
    double len;
    double dir[3]; /* initial direction from J */
} branch;

#define MAX_BRANCHES 64

static const tt_section *bpt(const pp_work *w, const branch *b, size_t k)
{
    const pp_seg *g = &w->s[b->seg];
    return b->reversed ? &g->p[g->n - 1 - k] : &g->p[k];
}

/* Distance from x to the round cones of branch b within arc length lim of J. */
static double branch_dist(const pp_work *w, const branch *b, const double x[3], double lim)
{
    const pp_seg *g = &w->s[b->seg];
    double best = INFINITY, acc = 0;
    for (size_t k = 0; k + 1 < g->n && acc <= lim; k++) {
        const tt_section *A = bpt(w, b, k), *B = bpt(w, b, k + 1);
        double d = tt_round_cone_distance_(A->c, A->r, B->c, B->r, x);
        if (d < best)
            best = d;
        double e[3];
        v3_sub(B->c, A->c, e);
        acc += sqrt(v3_norm2(e));
    }
    return best;
}

static void init_dir(const pp_work *w, branch *b, double rJ)
{
    const pp_seg *g = &w->s[b->seg];
    tt_section x;
    pp_at(g->p, g->n, b->reversed, fmin(rJ, b->len), &x);
    v3_sub(x.c, bpt(w, b, 0)->c, b->dir);
    if (!v3_normalize_if(b->dir, 1e-300)) {
        b->dir[0] = 0, b->dir[1] = 0, b->dir[2] = 1;
    }
}

/* Is the ball of branch bi at arc t clear of the others?  skip = index of the
 * one other branch exempt (-1 none). */
static int clear_at(const pp_work *w, const branch *br, size_t nb, size_t bi, long skip, double t,
                    double lim, double clearance)
{
    const pp_seg *g = &w->s[br[bi].seg];
    tt_section x;
    pp_at(g->p, g->n, br[bi].reversed, t, &x);
    double need = clearance * x.r;
    for (size_t o = 0; o < nb; o++) {
        if (o == bi || (long)o == skip)
            continue;
        if (branch_dist(w, &br[o], x.c, lim) < need)
            return 0;
    }
    return 1;
}

/* First arc length from J where branch b's ball (clearance x r) is clear of
 * the others (INFINITY: never): march in steps of a fifth of the local
 * radius, then bisect. */
static double clear_offset(const pp_work *w, const branch *br, size_t nb, size_t b, long skip,
                           const tt_section *J, double rmax, double clr)
{
    double L = br[b].len;
    double lim = 4.0 * rmax * (1.0 + clr) + 1e-9;
    double prev = 0, x = 0;
    while (x <= L) {
        tt_section at;
        pp_at(w->s[br[b].seg].p, w->s[br[b].seg].n, br[b].reversed, x, &at);
        double lm = x + lim;
        if (clear_at(w, br, nb, b, skip, x, lm, clr)) {
            double lo = prev, hi = x;
            for (int it = 0; it < 20 && x > 0; it++) {
                double mid = 0.5 * (lo + hi);
                if (clear_at(w, br, nb, b, skip, mid, lm, clr)) hi = mid;
                else lo = mid;
            }
            return hi;
        }
        prev = x;
        if (x == L)
            break;
        x = fmin(L, x + 0.2 * fmin(at.r, J->r));
    }
    return INFINITY;
}

/* The tiler's n_avg at a joint (§2.2.2, derived.c) and its straightest
 * child, from the incoming direction nin and the children's directions
 * dir[0..n): n_avg = norm(nin + sum of the children leaving forward of nin),
 * the straightest the forward child closest to it, ties as
 * TT_STRAIGHTEST_TIE.  Returns its index, -1 when no child is forward. */
static long navg_straightest(const double nin[3], const double (*dir)[3], size_t n,
                             double navg[3])
{
    v3_copy(nin, navg);
    for (size_t k = 0; k < n; k++)
        if (v3_dot(dir[k], nin) > 0)
            v3_add(navg, dir[k], navg);
    if (!v3_normalize_if(navg, 1e-300))
        v3_copy(nin, navg);
    long best = -1;
    double bd = 0;
    for (size_t k = 0; k < n; k++) {
        double d = v3_dot(dir[k], navg);
        if (d > 0 && (best < 0 || d > bd + TT_STRAIGHTEST_TIE)) {
            best = (long)k;
            bd = d;
        }
    }
    return best;
}

/* The tiler's straightest child among br[1..nb) (br[0] is the parent, read
 * backwards; the children's first slabs point as their initial directions
 * here), n_avg into navg.  -1: no child is forward. */
static long straightest_branch(const branch *br, size_t nb, double navg[3])
{
    double nin[3] = {-br[0].dir[0], -br[0].dir[1], -br[0].dir[2]}, dir[MAX_BRANCHES][3];
    for (size_t b = 1; b < nb; b++)
        v3_copy(br[b].dir, dir[b - 1]);
    long k = navg_straightest(nin, (const double (*)[3])dir, nb - 1, navg);
    return k < 0 ? -1 : k + 1;
}

/* The least arc length along the straightest child h at which its first
 * cross-section (a disc of clearance x r, normal h's direction) lies in front
 * of the joint square's plane (normal n_avg) and the joint's disc behind its
 * own plane: the two discs do not cross (the rule of pp_uncross).  At most
 * tmax (the clear offset). */
static double front_of_joint(const pp_work *w, const branch *h, const tt_section *J,
                             const double navg[3], double tmax, double clr)
{
    double c = v3_dot(h->dir, navg);
    double s = sqrt(fmax(0.0, 1.0 - c * c));
    if (c <= 1e-3)
        return tmax;
    tt_section x;
    pp_at(w->s[h->seg].p, w->s[h->seg].n, 0, tmax, &x);
    return fmin(tmax, clr * s * fmax(J->r, x.r / c));
}

static void joint_offsets(pp_work *w, branch *br, size_t nb, const tt_section *J, double clr,
                          double *tb);

tt_status pp_joint_offsets(pp_work *w)
{
    for (size_t i = 0; i < w->n; i++)
        w->s[i].t0 = w->s[i].t1 = 0;
    branch br[MAX_BRANCHES];
    for (size_t s = 0; s < w->n; s++) {
        pp_seg *g = &w->s[s];
        if (!g->alive)
            continue;
        size_t nc = pp_child_count(w, (int32_t)s);
        if (nc < 2)
            continue;
        if (nc + 1 > MAX_BRANCHES)
            return tt_error(w->ctx, TT_ERR_UNSUPPORTED,
                            "prepare: a joint of %zu children (segment %zu) is more than %d", nc, s,
                            MAX_BRANCHES - 1);
        const tt_section *J = &g->p[g->n - 1];
        size_t nb = 0;
        br[nb].seg = (int32_t)s;
        br[nb].reversed = 1;
        br[nb].len = pp_length(g->p, g->n);
        nb++;
        for (int32_t c = w->first_child[s]; c >= 0; c = w->next_sib[c]) {
            br[nb].seg = c;
            br[nb].reversed = 0;
            br[nb].len = pp_length(w->s[c].p, w->s[c].n);
            nb++;
        }
        double tb[MAX_BRANCHES];
        double clr = w->opt->clearance * (g->clear_mul > 0 ? g->clear_mul : 1.0);
        int32_t segs[MAX_BRANCHES];
        for (size_t b = 0; b < nb; b++)
            segs[b] = br[b].seg;
        if (!pp_memo_get(w, s, segs, nb, clr, tb)) {
            joint_offsets(w, br, nb, J, clr, tb);
            pp_memo_put(w, s, nb, tb);
        }
        for (size_t b = 0; b < nb; b++) {
            pp_seg *h = &w->s[br[b].seg];
            if (br[b].reversed) h->t1 = tb[b];
            else h->t0 = tb[b];
        }
    }
    return TT_OK;
}

/* The clear offsets tb[0..nb) of joint J (branches br: the parent, then
 * the children; clearance clr). */
static void joint_offsets(pp_work *w, branch *br, size_t nb, const tt_section *J, double clr,
                          double *tb)
{
    {
        double rmax = 0;
        for (size_t b = 0; b < nb; b++) {
            init_dir(w, &br[b], J->r);
            const pp_seg *h = &w->s[br[b].seg];
            for (size_t k = 0; k < h->n; k++)
                rmax = fmax(rmax, h->p[k].r);
        }
        /* straightest: the tiler's (derived.c), when it continues the
         * parent's direction within 60 degrees (else no branch is exempt) */
        double navg[3];
        long sstar = straightest_branch(br, nb, navg);
        if (sstar > 0 && -v3_dot(br[sstar].dir, br[0].dir) <= 0.5)
            sstar = -1;
        for (size_t b = 0; b < nb; b++) {
            long skip = -1;
            if (b == 0) skip = sstar;
            else if ((long)b == sstar) skip = 0;
            tb[b] = clear_offset(w, br, nb, b, skip, J, rmax, clr);
            /* a branch that never clears a widened joint keeps the plain
             * offset: widening must not drop short leaves wholesale (if it
             * still folds, verification removes it as the last resort) */
            if (isinf(tb[b]) && clr > w->opt->clearance)
                tb[b] = clear_offset(w, br, nb, b, skip, J, rmax, w->opt->clearance);
        }
        /* The hosts' first slabs (straightest: J -> N1, parent: its last
         * slab) end where the children they host stand: a hole that reaches
         * past a child's first section folds the child's first slab back
         * (Fig. 9, step too large).  So a host's first kept section moves in
         * to the smallest axial position, along the host, of the centres of
         * the first sections of the children leaving on its side — never
         * nearer J than a quarter of J's radius (measured on hand-made side
         * branches at 20-45 degrees: with the cut none self-intersects,
         * without it the child's first slab folds).  Its ball test against those children is not
         * needed: the children's tubes start at their first sections, which
         * are clear of the host. */
        for (size_t hb = 0; hb < nb; hb++) {
            if (!(hb == 0 || (long)hb == sstar) || !isfinite(tb[hb]))
                continue;
            double lim_axial = INFINITY;
            for (size_t c = 1; c < nb; c++) {
                if ((long)c == sstar || !isfinite(tb[c]))
                    continue;
                double cd = v3_dot(br[c].dir, br[hb].dir); /* cos of the angle to the host */
                if (cd <= 0.05)
                    continue; /* hosted by the other side */
                tt_section X;
                pp_at(w->s[br[c].seg].p, w->s[br[c].seg].n, 0, tb[c], &X);
                double v[3];
                v3_sub(X.c, J->c, v);
                double ax = v3_dot(v, br[hb].dir);
                if (ax < lim_axial)
                    lim_axial = ax;
            }
            if (!isfinite(lim_axial))
                continue;
            double t = fmax(0.25 * J->r, fmin(tb[hb], lim_axial));
            if (hb > 0) /* the straightest: its first square in front of J's */
                t = fmin(tb[hb], fmax(t, front_of_joint(w, &br[hb], J, navg, tb[hb], clr)));
            tb[hb] = t;
        }
    }
}

/* ---- bends: consecutive cross-sections must not cross -------------------- */

static void sdir(const tt_section *a, const tt_section *b, double d[3])
{
    v3_sub(b->c, a->c, d);
    if (!v3_normalize_if(d, 1e-300))
        d[0] = 0, d[1] = 0, d[2] = 1;
}

/* n_avg at the end joint of segment s (the tiler's §2.2.2), and whether
 * child c is its straightest forward child. */
static void joint_navg(const pp_work *w, int32_t s, double navg[3], int32_t *straightest)
{
    const pp_seg *g = &w->s[s];
    double nin[3], dir[MAX_BRANCHES][3];
    int32_t id[MAX_BRANCHES];
    sdir(&g->q[g->nq - 2], &g->q[g->nq - 1], nin);
    size_t n = 0; /* pp_joint_offsets refused joints of more children */
    for (int32_t c = w->first_child[s]; c >= 0 && n < MAX_BRANCHES; c = w->next_sib[c], n++) {
        sdir(&w->s[c].q[0], &w->s[c].q[1], dir[n]);
        id[n] = c;
    }
    long k = navg_straightest(nin, (const double (*)[3])dir, n, navg);
    *straightest = k < 0 ? -1 : id[k];
}

static int discs_cross(const tt_section *a, const double na[3], const tt_section *b,
                       const double nb[3], double clearance)
{
    double e[3];
    v3_sub(b->c, a->c, e);
    double c = v3_dot(na, nb);
    double s = sqrt(fmax(0.0, 1.0 - c * c));
    double front = v3_dot(na, e) - clearance * b->r * s;
    double back = v3_dot(nb, e) - clearance * a->r * s;
    return !(front > 0 && back > 0);
}

tt_status pp_uncross(pp_work *w)
{
    for (int round = 0; round < 1000; round++) {
        int changed = 0;
        w->st->crossing_unresolved = 0;
        for (size_t s = 0; s < w->n; s++) {
            pp_seg *g = &w->s[s];
            if (!g->alive || g->nq < 2)
                continue;
            /* start normal: root -> dir0; straightest child -> n_avg; other
             * children start from a hole, not a plane: first pair unchecked */
            double n0[3], nlast[3];
            int check_first = 1;
            if (g->parent < 0)
                sdir(&g->q[0], &g->q[1], n0);
            else {
                int32_t st;
                joint_navg(w, g->parent, n0, &st);
                if (pp_child_count(w, g->parent) == 1)
                    st = (int32_t)s;
                check_first = st == (int32_t)s;
            }
            if (w->first_child[s] >= 0) {
                int32_t st;
                joint_navg(w, (int32_t)s, nlast, &st);
            } else
                sdir(&g->q[g->nq - 2], &g->q[g->nq - 1], nlast);
            for (size_t i = 0; i + 1 < g->nq; i++) {
                if (i == 0 && !check_first)
                    continue;
                double na[3], nb[3], d0[3], d1[3];
                if (i == 0) v3_copy(n0, na);
                else {
                    sdir(&g->q[i - 1], &g->q[i], d0);
                    sdir(&g->q[i], &g->q[i + 1], d1);
                    v3_add(d0, d1, na);
                    if (!v3_normalize_if(na, 1e-24)) v3_copy(d1, na);
                }
                if (i + 1 == g->nq - 1) v3_copy(nlast, nb);
                else {
                    sdir(&g->q[i], &g->q[i + 1], d0);
                    sdir(&g->q[i + 1], &g->q[i + 2], d1);
                    v3_add(d0, d1, nb);
                    if (!v3_normalize_if(nb, 1e-24)) v3_copy(d1, nb);
                }
                if (!discs_cross(&g->q[i], na, &g->q[i + 1], nb, w->opt->clearance))
                    continue;
                if (g->nq == 2) {
                    w->st->crossing_unresolved++;
                    break;
                }
                /* drop the interior one of the pair: the one with the larger turn */
                size_t drop;
                if (i == 0) drop = 1;
                else if (i + 1 == g->nq - 1) drop = i;
                else {
                    double ta[3], tb[3], tc[3];
                    sdir(&g->q[i - 1], &g->q[i], ta);
                    sdir(&g->q[i], &g->q[i + 1], tb);
                    sdir(&g->q[i + 1], &g->q[i + 2], tc);
                    drop = v3_dot(ta, tb) < v3_dot(tb, tc) ? i : i + 1;
                }
                memmove(&g->q[drop], &g->q[drop + 1], (g->nq - drop - 1) * sizeof *g->q);
                g->nq--;
                w->st->crossing_sections_removed++;
                changed = 1;
                break; /* normals changed: rescan this segment next round */
            }
        }
        if (!changed)
            return TT_OK;
    }
    return TT_OK;
}

/* ---- siblings that run inside each other: move their joint --------------
 * The paper (§3): "if the joints are not precisely located, the centerlines
 * which originate from the joints can overlap ... between the wrong joint and
 * the true branch".  When child b starts inside sibling a's tube (its
 * centreline lies within a's round cones for more than its radius) the true
 * branch point is where b's centreline leaves a: a is split there and b is
 * re-attached to the new joint, from the point where it leaves. */

static tt_status add_segment(pp_work *w, int32_t *idx)
{
    size_t n = w->n + 1;
    pp_seg *s = tt_realloc(w->ctx, w->s, n * sizeof *s);
    if (!s)
        return tt_error(w->ctx, TT_ERR_NOMEM, "prepare: out of memory for %zu segments", n);
    w->s = s;
    int32_t *f = tt_realloc(w->ctx, w->first_child, n * sizeof *f);
    if (!f)
        return tt_error(w->ctx, TT_ERR_NOMEM, "prepare: out of memory for %zu segments", n);
    w->first_child = f;
    int32_t *g = tt_realloc(w->ctx, w->next_sib, n * sizeof *g);
    if (!g)
        return tt_error(w->ctx, TT_ERR_NOMEM, "prepare: out of memory for %zu segments", n);
    w->next_sib = g;
    memset(&w->s[w->n], 0, sizeof *w->s);
    w->first_child[w->n] = w->next_sib[w->n] = -1;
    *idx = (int32_t)w->n;
    w->n = n;
    return TT_OK;
}

/* Arc length on polyline p of the point nearest to x. */
static double nearest_arc(const tt_section *p, size_t n, const double x[3])
{
    double best = INFINITY, bs = 0, acc = 0;
    for (size_t k = 0; k + 1 < n; k++) {
        double e[3], v[3];
        v3_sub(p[k + 1].c, p[k].c, e);
        v3_sub(x, p[k].c, v);
        double L2 = v3_norm2(e), L = sqrt(L2);
        double f = L2 > 0 ? v3_dot(v, e) / L2 : 0;
        if (f < 0) f = 0;
        if (f > 1) f = 1;
        double q[3] = {p[k].c[0] + f * e[0], p[k].c[1] + f * e[1], p[k].c[2] + f * e[2]};
        double d[3];
        v3_sub(x, q, d);
        double dd = v3_norm2(d);
        if (dd < best) {
            best = dd;
            bs = acc + f * L;
        }
        acc += L;
    }
    return bs;
}

/* Split segment a at arc s: a keeps [0, s], a new segment gets [s, end] and
 * a's children.  *tail = the new segment. */
static tt_status split_at(pp_work *w, int32_t a, double s, int32_t *tail)
{
    int32_t t = -1;
    tt_status st = add_segment(w, &t);
    if (st)
        return st;
    pp_seg *g = &w->s[a], *h = &w->s[t];
    size_t k = 0;
    double acc = 0;
    for (; k + 1 < g->n; k++) {
        double e[3];
        v3_sub(g->p[k + 1].c, g->p[k].c, e);
        double d = sqrt(v3_norm2(e));
        if (acc + d > s)
            break;
        acc += d;
    }
    tt_section mid;
    pp_at(g->p, g->n, 0, s, &mid);
    /* tail: mid, p[k+1 ..] */
    if ((st = pp_reserve(w->ctx, h, g->n - k + 1)))
        return st;
    h->p[0] = mid;
    memcpy(&h->p[1], &g->p[k + 1], (g->n - k - 1) * sizeof *h->p);
    h->n = g->n - k;
    h->parent = a;
    h->alive = 1;
    h->source_id = g->source_id;
    for (size_t i = 0; i < w->n; i++)
        if (w->s[i].alive && w->s[i].parent == a && (int32_t)i != t)
            w->s[i].parent = t;
    g->source_id = -1;
    h->pinned = g->pinned;
    h->clear_mul = g->clear_mul;
    h->widened = g->widened;
    g->clear_mul = 1;
    g->widened = 0;
    g->pinned = 1;
    g->p[k + 1] = mid;
    g->n = k + 2;
    *tail = t;
    return TT_OK;
}

tt_status pp_reattach_parallel(pp_work *w, int *changed)
{
    *changed = 0;
    branch br[MAX_BRANCHES];
    size_t n0 = w->n;
    for (size_t s = 0; s < n0; s++) {
        if (!w->s[s].alive)
            continue;
        size_t nc = pp_child_count(w, (int32_t)s);
        if (nc < 2 || nc > MAX_BRANCHES)
            continue;
        const tt_section J = w->s[s].p[w->s[s].n - 1];
        size_t nb = 0;
        for (int32_t c = w->first_child[s]; c >= 0; c = w->next_sib[c]) {
            br[nb].seg = c;
            br[nb].reversed = 0;
            br[nb].len = pp_length(w->s[c].p, w->s[c].n);
            nb++;
        }
        /* the pair (b inside a) with the longest run of b's centre inside a */
        long ba = -1, bb = -1;
        double best_run = 0;
        for (size_t b = 0; b < nb; b++) {
            const pp_seg *gb = &w->s[br[b].seg];
            for (size_t a = 0; a < nb; a++) {
                if (a == b)
                    continue;
                const pp_seg *ga = &w->s[br[a].seg];
                if (ga->no_reattach || gb->no_reattach)
                    continue; /* children of a joint merged by pp_verify */
                if (gb->p[gb->n - 1].r > ga->p[ga->n - 1].r * 1.5)
                    continue; /* only the thinner moves onto the thicker */
                double t = 0, step = 0.25 * J.r, run = 0;
                while (t <= br[b].len) {
                    tt_section x;
                    pp_at(gb->p, gb->n, 0, t, &x);
                    if (branch_dist(w, &br[a], x.c, t + 4.0 * (J.r + x.r)) >= 0)
                        break;
                    run = t;
                    t += fmax(step, 1e-6);
                }
                /* inside for more than the joint radius plus its own radius */
                tt_section xb;
                pp_at(gb->p, gb->n, 0, run, &xb);
                if (run > J.r + xb.r && run > best_run && run < br[b].len) {
                    best_run = run;
                    ba = (long)a;
                    bb = (long)b;
                }
            }
        }
        if (ba < 0)
            continue;
        int32_t A = br[ba].seg, B = br[bb].seg;
        tt_section xb;
        pp_at(w->s[B].p, w->s[B].n, 0, best_run, &xb);
        double sa = nearest_arc(w->s[A].p, w->s[A].n, xb.c);
        double La = br[ba].len;
        if (!(sa > 0.25 * J.r && sa < La - 0.25 * J.r))
            continue; /* a ends (or b leaves) too near a joint: leave it to the offsets */
        int32_t tail;
        tt_status st = split_at(w, A, sa, &tail);
        if (st)
            return st;
        /* b from the new joint: [joint, b's points after best_run] */
        pp_seg *gb = &w->s[B];
        const tt_section jn = w->s[A].p[w->s[A].n - 1];
        size_t k = 0;
        double acc = 0;
        for (; k + 1 < gb->n; k++) {
            double e[3];
            v3_sub(gb->p[k + 1].c, gb->p[k].c, e);
            double d = sqrt(v3_norm2(e));
            if (acc + d > best_run)
                break;
            acc += d;
        }
        /* keep points after best_run: p[k+1 ..]; prepend the new joint */
        if (k + 1 >= gb->n)
            k = gb->n - 2; /* keep at least b's end */
        size_t keep = gb->n - (k + 1);
        memmove(&gb->p[1], &gb->p[k + 1], keep * sizeof *gb->p);
        gb->p[0] = jn;
        gb->n = keep + 1;
        gb->parent = A;
        w->st->parallel_siblings++;
        *changed = 1;
        pp_children(w);
    }
    return TT_OK;
}
