/* tt_prepare, per polyline: cleaning, light smoothing, the radius-slope
 * limit and the arc-length resampling (spacing x diameter, denser on bends). */
#include "prepare_internal.h"
#include "vec3.h"

#include <math.h>
#include <string.h>

static tt_status grow(tt_context *ctx, tt_section **p, size_t *cap, size_t n)
{
    if (n <= *cap)
        return TT_OK;
    size_t c = *cap ? *cap : 8;
    while (c < n)
        c *= 2;
    tt_section *q = tt_realloc(ctx, *p, c * sizeof *q);
    if (!q)
        return tt_error(ctx, TT_ERR_NOMEM, "prepare: out of memory for %zu cross-sections", n);
    *p = q;
    *cap = c;
    return TT_OK;
}

tt_status pp_reserve(tt_context *ctx, pp_seg *g, size_t n) { return grow(ctx, &g->p, &g->cap, n); }
tt_status pp_reserve_q(tt_context *ctx, pp_seg *g, size_t n) { return grow(ctx, &g->q, &g->capq, n); }

static double dist(const tt_section *a, const tt_section *b)
{
    double d[3];
    v3_sub(a->c, b->c, d);
    return sqrt(v3_norm2(d));
}

static void erase(pp_seg *g, size_t i)
{
    memmove(&g->p[i], &g->p[i + 1], (g->n - i - 1) * sizeof *g->p);
    g->n--;
}

/* turn at b of a -> b -> c sharper than 150 degrees */
static int sharp(const pp_seg *g, size_t a, size_t b, size_t c)
{
    double u[3], v[3];
    v3_sub(g->p[b].c, g->p[a].c, u);
    v3_sub(g->p[c].c, g->p[b].c, v);
    double nu = sqrt(v3_norm2(u)), nv = sqrt(v3_norm2(v));
    return nu > 0 && nv > 0 && v3_dot(u, v) < -0.8660254037844386 * nu * nv;
}

void pp_clean(pp_work *w, pp_seg *g)
{
    /* duplicates and zero-length slabs: keep the end nodes, drop the interior one */
    for (size_t i = 0; i + 1 < g->n;) {
        tt_section *a = &g->p[i], *b = &g->p[i + 1];
        double d = dist(a, b), r = fmin(a->r, b->r);
        if (d >= 1e-3 * r) {
            i++;
            continue;
        }
        if (d == 0)
            w->st->duplicate_points++;
        else
            w->st->zero_length_slabs++;
        if (g->n == 2)
            break; /* a zero-length segment: the joint pass merges or drops it */
        if (i + 1 == g->n - 1)
            erase(g, i); /* keep the end node */
        else
            erase(g, i + 1);
    }
    /* 180-degree spikes: an interior point where the path turns back.  Of
     * two consecutive sharp turns (A B C D with C going back) the point whose
     * removal leaves the straighter path goes. */
    int changed = 1;
    while (changed) {
        changed = 0;
        for (size_t i = 1; i + 1 < g->n; i++) {
            if (!sharp(g, i - 1, i, i + 1))
                continue;
            size_t drop = i;
            if (i + 2 < g->n && sharp(g, i, i + 1, i + 2) && !sharp(g, i - 1, i, i + 2))
                drop = i + 1;
            erase(g, drop);
            w->st->sharp_turns++;
            changed = 1;
            break;
        }
    }
}

void pp_smooth(pp_work *w, pp_seg *g)
{
    /* (1 2 1)/4 twice on positions and radii, only where both neighbours are
     * closer than half the radius (tracker output, sub-voxel noise); a
     * sparse, hand-made polyline is left as it is.  End nodes never move. */
    if (g->n < 3)
        return;
    tt_section prev;
    size_t count = 0;
    for (int it = 0; it < 2; it++) {
        prev = g->p[0];
        for (size_t i = 1; i + 1 < g->n; i++) {
            tt_section cur = g->p[i], *nx = &g->p[i + 1];
            double r = cur.r;
            if (dist(&prev, &cur) < 0.5 * r && dist(&cur, nx) < 0.5 * r) {
                for (int k = 0; k < 3; k++)
                    g->p[i].c[k] = 0.25 * prev.c[k] + 0.5 * cur.c[k] + 0.25 * nx->c[k];
                g->p[i].r = 0.25 * prev.r + 0.5 * cur.r + 0.25 * nx->r;
                if (it == 0)
                    count++;
            }
            prev = cur;
        }
    }
    w->st->smoothed_points += count;
}

size_t pp_clamp_radius(tt_section *p, size_t n, double slope, int keep_first)
{
    /* Lipschitz limit from below: r_i <= r_j + slope |c_i - c_j| for
     * neighbours; only lowers radii (spikes go, stenoses stay). */
    size_t count = 0;
    if (n < 2)
        return 0;
    for (int pass = 0; pass < 2; pass++) {
        for (size_t k = 1; k < n; k++) {
            size_t i = pass == 0 ? k : n - 1 - k; /* the one that may be lowered */
            size_t j = pass == 0 ? k - 1 : n - k;
            if (i == 0 && keep_first)
                continue;
            double lim = p[j].r + slope * dist(&p[i], &p[j]);
            if (p[i].r > lim * (1 + 1e-9)) {
                if (p[i].r > 1.01 * lim)
                    count++;
                p[i].r = lim;
            }
        }
    }
    return count;
}

double pp_length(const tt_section *p, size_t n)
{
    double L = 0;
    for (size_t i = 0; i + 1 < n; i++)
        L += dist(&p[i], &p[i + 1]);
    return L;
}

void pp_at(const tt_section *p, size_t n, int reversed, double t, tt_section *out)
{
    double acc = 0;
    for (size_t k = 0; k + 1 < n; k++) {
        const tt_section *a = reversed ? &p[n - 1 - k] : &p[k];
        const tt_section *b = reversed ? &p[n - 2 - k] : &p[k + 1];
        double d = dist(a, b);
        if (t <= acc + d || k + 2 == n) {
            double f = d > 0 ? (t - acc) / d : 0;
            if (f < 0) f = 0;
            if (f > 1) f = 1;
            for (int i = 0; i < 3; i++)
                out->c[i] = a->c[i] + f * (b->c[i] - a->c[i]);
            out->r = a->r + f * (b->r - a->r);
            return;
        }
        acc += d;
    }
    *out = reversed ? p[n - 1] : p[0];
}

/* Curvature at dense point i from chords to points at least w away. */
static double curvature(const tt_section *p, size_t n, size_t i)
{
    if (i == 0 || i + 1 >= n)
        return 0;
    double w = 0.5 * p[i].r;
    size_t a = i, b = i;
    double da = 0, db = 0;
    while (a > 0 && da < w) {
        da += dist(&p[a], &p[a - 1]);
        a--;
    }
    while (b + 1 < n && db < w) {
        db += dist(&p[b], &p[b + 1]);
        b++;
    }
    double u[3], v[3];
    v3_sub(p[i].c, p[a].c, u);
    v3_sub(p[b].c, p[i].c, v);
    double nu = sqrt(v3_norm2(u)), nv = sqrt(v3_norm2(v));
    if (!(nu > 0 && nv > 0))
        return 0;
    double c = v3_dot(u, v) / (nu * nv);
    if (c > 1) c = 1;
    if (c < -1) c = -1;
    return acos(c) / (0.5 * (nu + nv));
}

/* Sections per mm at dense point i: spacing x diameter, or denser where the
 * chord of a bend of curvature k would deviate more than tol x r:
 * chord = 2 sqrt(2 tol r / k). */
static double density(const pp_work *w, const tt_section *p, size_t n, size_t i, double *base)
{
    double r = p[i].r;
    double d0 = 1.0 / (2.0 * w->opt->spacing_factor * r);
    double k = curvature(p, n, i);
    double d1 = k > 0 ? 1.0 / (2.0 * sqrt(2.0 * w->opt->bend_tolerance * r / k)) : 0;
    *base = d0;
    return d0 > d1 ? d0 : d1;
}

tt_status pp_resample(pp_work *w, pp_seg *g)
{
    size_t n = g->n;
    double L = pp_length(g->p, n);
    double lo = g->t0, hi = L - g->t1;
    if (lo < 0) lo = 0;
    if (hi > L) hi = L;
    if (lo > hi) lo = hi = 0.5 * (lo + hi);
    /* tau(t) = integral of the density: trapezoids over the dense points */
    double tau = 0, tau0 = 0, acc = 0, base_a, base_b;
    size_t m_est = 4;
    double da = density(w, g->p, n, 0, &base_a);
    for (size_t i = 0; i + 1 < n; i++) {
        double d = dist(&g->p[i], &g->p[i + 1]);
        double db = density(w, g->p, n, i + 1, &base_b);
        double s0 = fmax(acc, lo), s1 = fmin(acc + d, hi);
        if (s1 > s0) {
            tau += 0.5 * (da + db) * (s1 - s0);
            tau0 += 0.5 * (base_a + base_b) * (s1 - s0);
        }
        acc += d;
        da = db;
        base_a = base_b;
    }
    int sA = lo > 1e-9 * (L + 1), sB = hi < L - 1e-9 * (L + 1);
    long m = (long)floor(tau + 0.5);
    long m0 = (long)floor(tau0 + 0.5);
    if (m < 1) m = 1;
    if (m0 < 1) m0 = 1;
    if (m > m0)
        w->st->bend_sections_added += (size_t)(m - m0);
    if (hi - lo <= 1e-9 * (L + 1)) { /* one clear point */
        m = 0;
    }
    m_est = (size_t)m + 4;
    tt_status st = pp_reserve_q(w->ctx, g, m_est);
    if (st)
        return st;
    g->nq = 0;
    g->q[g->nq++] = g->p[0];
    /* positions tau-uniform in [lo, hi]: invert tau by walking the points */
    if (m == 0) {
        if (sA && sB)
            pp_at(g->p, n, 0, lo, &g->q[g->nq++]);
    } else {
        double target_step = tau / (double)m;
        long k = sA ? 0 : 1, kend = sB ? m : m - 1;
        double t = 0, accu = 0;
        acc = 0;
        da = density(w, g->p, n, 0, &base_a);
        size_t i = 0;
        for (; k <= kend; k++) {
            double want = (double)k * target_step; /* tau from lo */
            /* advance along the polyline until accu + piece >= want */
            while (i + 1 < n) {
                double d = dist(&g->p[i], &g->p[i + 1]);
                double db = density(w, g->p, n, i + 1, &base_b);
                double s0 = fmax(acc, lo), s1 = fmin(acc + d, hi);
                double piece = s1 > s0 ? 0.5 * (da + db) * (s1 - s0) : 0;
                if (s1 > s0 && accu + piece >= want - 1e-12) {
                    double rho = 0.5 * (da + db);
                    t = s0 + (want - accu) / rho;
                    if (t > s1) t = s1;
                    break;
                }
                accu += piece;
                acc += d;
                da = db;
                i++;
            }
            if (i + 1 >= n)
                t = hi;
            if (k == 0) t = lo;
            if (k == m) t = hi;
            /* interpolate on the current piece (pp_at would walk from the
             * start: quadratic on long dense segments) */
            if (i + 1 < n && t >= acc) {
                double d = dist(&g->p[i], &g->p[i + 1]);
                double f = d > 0 ? (t - acc) / d : 0;
                if (f > 1) f = 1;
                tt_section *o = &g->q[g->nq++];
                for (int c = 0; c < 3; c++)
                    o->c[c] = g->p[i].c[c] + f * (g->p[i + 1].c[c] - g->p[i].c[c]);
                o->r = g->p[i].r + f * (g->p[i + 1].r - g->p[i].r);
            } else
                pp_at(g->p, n, 0, t, &g->q[g->nq++]);
        }
    }
    g->q[g->nq++] = g->p[n - 1];
    /* drop coincident neighbours (lo == 0 rounding, a zero-length segment) */
    size_t o = 1;
    for (size_t j = 1; j < g->nq; j++) {
        if (dist(&g->q[j], &g->q[o - 1]) < 1e-6 * fmin(g->q[j].r, g->q[o - 1].r) && j + 1 < g->nq)
            continue;
        if (dist(&g->q[j], &g->q[o - 1]) < 1e-6 * fmin(g->q[j].r, g->q[o - 1].r) && o > 1) {
            g->q[o - 1] = g->q[j]; /* keep the end node */
            continue;
        }
        g->q[o++] = g->q[j];
    }
    g->nq = o;
    return TT_OK;
}
