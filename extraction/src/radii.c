/* Branches of skeleton voxels -> tree sections with sub-voxel centres and
 * radii (extract_internal.h).
 *
 * Per branch: the voxel path is smoothed (ends fixed), then each point is
 * re-centred in the plane normal to the path by casting 16 rays to the
 * boundary f = level (trilinear, bisected to 1/64 voxel) and solving for the
 * shift that makes opposite crossings symmetric; the radius is the median
 * ray length.  Rays that run off into a side branch (much longer than the
 * median) are ignored.  Where rays fail the radius is the distance map's
 * value plus half a voxel (Maurer distances are between voxel centres, the
 * boundary lies half a voxel beyond the last inside centre).
 * MR and unknown units (half_max): the boundary of each section is its own
 * half maximum, between its peak and its local background, so that radii
 * are half-widths at half maximum under a bias field or inflow brightening
 * (one global level made the MR phantom's radii 19.5 % off, now 5 %).
 * Work is in "box mm": ijk * spacing, an isometry of LPS. */
#include "extract_internal.h"

#include <math.h>
#include <string.h>

#define NRAYS 16

typedef struct field_ {
    const tt_grid_ *g;
    const float *f;
    float level;
    double hmin;  /* smallest spacing */
    int half_max; /* the boundary is each section's own half maximum */
} field_;

static float at(const field_ *F, const double x[3])
{
    double ijk[3] = {x[0] / F->g->spacing[0], x[1] / F->g->spacing[1], x[2] / F->g->spacing[2]};
    return tt_grid_sample_(F->g, F->f, ijk, -INFINITY) - F->level;
}

/* Distance from c along unit u to the first boundary crossing, or -1. */
static double ray(const field_ *F, const double c[3], const double u[3], double rmax)
{
    double step = 0.25 * F->hmin, t0 = 0.0;
    double x[3];
    if (!(at(F, c) > 0))
        return -1.0;
    /* counted steps (t += step rounds differently as the spacing's last
     * digits change: the last step was taken or not) */
    const int nsteps = (int)floor(rmax / step + TT_GEOMETRY_TOL_ * fmax(1.0, rmax / step));
    for (int si = 1; si <= nsteps; ++si) {
        const double t = si * step;
        for (int a = 0; a < 3; ++a)
            x[a] = c[a] + t * u[a];
        if (!(at(F, x) > 0)) {
            double lo = t0, hi = t;
            for (int it = 0; it < 5; ++it) {
                double m = 0.5 * (lo + hi);
                for (int a = 0; a < 3; ++a)
                    x[a] = c[a] + m * u[a];
                if (at(F, x) > 0)
                    lo = m;
                else
                    hi = m;
            }
            /* linear interpolation of the level inside the last bracket */
            double xa[3], xb[3];
            for (int a = 0; a < 3; ++a) {
                xa[a] = c[a] + lo * u[a];
                xb[a] = c[a] + hi * u[a];
            }
            double fa = at(F, xa), fb = at(F, xb);
            if (isfinite(fa) && isfinite(fb) && fa > fb)
                return lo + (hi - lo) * fa / (fa - fb);
            return 0.5 * (lo + hi);
        }
        t0 = t;
    }
    return -1.0;
}

/* The half maximum of the cross-section at c (plane e1, e2; radius guess
 * r0): half-way between its peak (the brightest of c and 8 points at 0.4 r0
 * around it) and its local background (per ray the median value between
 * 1.5 r0 and 2.5 r0 + 2 voxels, past the blurred wall; the median over the
 * rays, so that a neighbour on a few rays does not count).  The global level when the section
 * shows no contrast of its own (peak - background below a quarter of the
 * global level's height over that background).  Values, not f - level. */
static float section_half_max(const field_ *F, const double c[3], const double e1[3],
                              const double e2[3], double r0)
{
    double peak = at(F, c), step = 0.25 * F->hmin, rb = 2.5 * r0 + 2.0 * F->hmin;
    double bgs[NRAYS], x[3];
    for (int k = 0; k < NRAYS; ++k) {
        double a = 2.0 * M_PI * k / NRAYS, u[3];
        for (int d = 0; d < 3; ++d)
            u[d] = cos(a) * e1[d] + sin(a) * e2[d];
        if (k % 2 == 0) {
            for (int d = 0; d < 3; ++d)
                x[d] = c[d] + 0.4 * r0 * u[d];
            peak = fmax(peak, at(F, x));
        }
        double prof[64];
        size_t np = 0;
        for (double t = 1.5 * r0; t <= rb && np < 64; t += step) {
            for (int d = 0; d < 3; ++d)
                x[d] = c[d] + t * u[d];
            double v = at(F, x);
            if (isfinite(v))
                prof[np++] = v;
        }
        bgs[k] = np ? tt_median_(prof, np) : INFINITY;
    }
    double bg = tt_median_(bgs, NRAYS);
    if (!isfinite(peak) || !isfinite(bg) || -bg <= 0 || peak - bg < 0.25 * -bg)
        return F->level;
    return (float)((double)F->level + 0.5 * (peak + bg));
}

/* Re-centre c (in place) in the plane normal to t and return the radius,
 * or -1 when the rays do not see a closed boundary. */
static double section(const field_ *F0, double c[3], const double t_in[3], double r0, int iters)
{
    double t[3], e1[3], e2[3];
    tt_section_plane_(t_in, t, e1, e2);
    double rmax = fmax(3.0 * r0, r0 + 4.0 * F0->hmin);
    double radius = -1.0;
    field_ local = *F0;
    const field_ *F = &local;
    for (int it = 0; it <= iters; ++it) {
        double len[NRAYS], u[NRAYS][3], sorted[NRAYS];
        int ok = 0;
        if (F0->half_max)
            local.level = section_half_max(F0, c, e1, e2, radius > 0 ? radius : r0);
        for (int k = 0; k < NRAYS; ++k) {
            double a = 2.0 * M_PI * k / NRAYS;
            for (int d = 0; d < 3; ++d)
                u[k][d] = cos(a) * e1[d] + sin(a) * e2[d];
            len[k] = ray(F, c, u[k], rmax);
            if (len[k] >= 0)
                sorted[ok++] = len[k];
        }
        if (ok < NRAYS / 2)
            return radius;
        double med = tt_median_(sorted, (size_t)ok);
        radius = med;
        if (it == iters)
            break;
        /* shift s in the plane: for each good opposite pair (k, k+N/2),
         * s . u_k = (len_k - len_opp) / 2; least squares over pairs */
        double A[2][2] = {{0, 0}, {0, 0}}, bv[2] = {0, 0};
        int pairs = 0;
        for (int k = 0; k < NRAYS / 2; ++k) {
            double l1 = len[k], l2 = len[k + NRAYS / 2];
            if (l1 < 0 || l2 < 0 || l1 > 1.5 * med || l2 > 1.5 * med)
                continue;
            double a = 2.0 * M_PI * k / NRAYS;
            double cu = cos(a), su = sin(a), dlt = 0.5 * (l1 - l2);
            A[0][0] += cu * cu;
            A[0][1] += cu * su;
            A[1][1] += su * su;
            bv[0] += cu * dlt;
            bv[1] += su * dlt;
            pairs++;
        }
        if (pairs < 3)
            break;
        double det = A[0][0] * A[1][1] - A[0][1] * A[0][1];
        if (fabs(det) < 1e-9)
            break;
        double s1 = (bv[0] * A[1][1] - bv[1] * A[0][1]) / det;
        double s2 = (A[0][0] * bv[1] - A[0][1] * bv[0]) / det;
        double lim = fmin(0.5 * med, F->hmin);
        double sl = sqrt(s1 * s1 + s2 * s2);
        if (sl > lim) {
            s1 *= lim / sl;
            s2 *= lim / sl;
        }
        for (int d = 0; d < 3; ++d)
            c[d] += s1 * e1[d] + s2 * e2[d];
    }
    return radius;
}

static void smooth(double (*p)[3], size_t n, int rounds)
{
    if (n < 3)
        return;
    for (int r = 0; r < rounds; ++r) {
        double prev[3] = {p[0][0], p[0][1], p[0][2]};
        for (size_t k = 1; k + 1 < n; ++k) {
            double cur[3];
            for (int a = 0; a < 3; ++a) {
                cur[a] = p[k][a];
                p[k][a] = 0.25 * prev[a] + 0.5 * p[k][a] + 0.25 * p[k + 1][a];
                prev[a] = cur[a];
            }
        }
    }
}

/* 1 when at least 80 % of the n sections s lie inside a section of the
 * tree (ball in ball, within tol mm). */
static int swallowed(const tt_tree *tree, const tt_section *s, size_t n, double tol)
{
    const tt_section *t = tt_tree_sections(tree);
    size_t nt = tt_tree_section_count(tree), in = 0;
    for (size_t k = 0; k < n; ++k)
        for (size_t j = 0; j < nt; ++j) {
            double d = sqrt((s[k].c[0] - t[j].c[0]) * (s[k].c[0] - t[j].c[0]) +
                            (s[k].c[1] - t[j].c[1]) * (s[k].c[1] - t[j].c[1]) +
                            (s[k].c[2] - t[j].c[2]) * (s[k].c[2] - t[j].c[2]));
            if (d + s[k].r <= t[j].r + tol) {
                in++;
                break;
            }
        }
    return n > 0 && 5 * in >= 4 * n;
}

tt_status tt_branches_to_tree_(tt_context *ctx, const tt_grid_ *g, const tt_branches_ *b,
                               const float *dist, const float *f, float level, int half_max,
                               tt_outer_wall_ *outer, tt_tree *tree)
{
    if (b->nbranch == 0)
        return TT_OK;
    field_ F = {g, f, level, fmin(g->spacing[0], fmin(g->spacing[1], g->spacing[2])), half_max};
    size_t maxc = 0;
    for (size_t i = 0; i < b->nbranch; ++i)
        if (b->count[i] > maxc)
            maxc = b->count[i];
    double (*p)[3] = tt_alloc(ctx, maxc * sizeof *p);
    double *r = tt_alloc(ctx, maxc * sizeof *r);
    tt_section *sec = tt_alloc(ctx, maxc * sizeof *sec);
    int32_t *seg_of = tt_alloc(ctx, b->nbranch * sizeof *seg_of);
    double (*last)[4] = tt_alloc(ctx, b->nbranch * sizeof *last); /* centre (box mm), r */
    uint8_t *has_child = tt_calloc(ctx, b->nbranch, 1);
    uint8_t *tails = outer ? tt_calloc(ctx, b->nbranch, TT_OUTER_WINDOW_) : NULL;
    uint8_t *took = outer ? tt_calloc(ctx, b->nbranch, 1) : NULL;
    double (*p_lumen)[3] = outer ? tt_alloc(ctx, maxc * sizeof *p_lumen) : NULL;
    double (*shifts)[3] = outer ? tt_calloc(ctx, b->nbranch, sizeof *shifts) : NULL;
    double *r_lumen = outer ? tt_alloc(ctx, maxc * sizeof *r_lumen) : NULL;
    tt_status st = TT_OK;
    if (!p || !r || !sec || !seg_of || !last || !has_child ||
        (outer && (!tails || !took || !p_lumen || !r_lumen || !shifts))) {
        st = tt_error(ctx, TT_ERR_NOMEM, "extract: out of memory (%zu branches)", b->nbranch);
        goto done;
    }
    for (size_t i = 0; i < b->nbranch; ++i)
        if (b->parent[i] >= 0)
            has_child[b->parent[i]] = 1;
    for (size_t i = 0; i < b->nbranch; ++i) {
        size_t n = b->count[i];
        const size_t *v = b->vox + b->first[i];
        seg_of[i] = -1;
        for (size_t k = 0; k < n; ++k) {
            size_t x = v[k] % g->dim[0], y = (v[k] / g->dim[0]) % g->dim[1],
                   z = v[k] / (g->dim[0] * g->dim[1]);
            p[k][0] = (double)x * g->spacing[0];
            p[k][1] = (double)y * g->spacing[1];
            p[k][2] = (double)z * g->spacing[2];
            r[k] = (double)dist[v[k]] + 0.5 * F.hmin;
            if (r[k] < 0.5 * F.hmin)
                r[k] = 0.5 * F.hmin;
        }
        int32_t par = b->parent[i];
        int joint = par >= 0 && seg_of[par] >= 0;
        if (joint) {
            memcpy(p[0], last[par], sizeof p[0]);
            r[0] = last[par][3];
        }
        smooth(p, n, 3);
        /* re-centre and measure; the joint (k = 0 of a child) is the parent's */
        for (size_t k = joint ? 1 : 0; k < n; ++k) {
            size_t k0 = k > 0 ? k - 1 : 0, k1 = k + 1 < n ? k + 1 : n - 1;
            double t[3] = {p[k1][0] - p[k0][0], p[k1][1] - p[k0][1], p[k1][2] - p[k0][2]};
            if (t[0] == 0 && t[1] == 0 && t[2] == 0)
                t[2] = 1;
            double c[3] = {p[k][0], p[k][1], p[k][2]};
            double rr = section(&F, c, t, r[k], 2);
            if (rr > 0 && rr < 3.0 * r[k] + 2.0 * F.hmin) {
                memcpy(p[k], c, sizeof c);
                r[k] = rr;
            }
        }
        /* a leaf ends where its balls stop reaching beyond the earlier ones */
        if (!has_child[i]) {
            while (n > 2) {
                size_t q = n - 1;
                int inside = 0;
                for (size_t k = q; k-- > 0 && !inside;) {
                    double d = sqrt((p[q][0] - p[k][0]) * (p[q][0] - p[k][0]) +
                                    (p[q][1] - p[k][1]) * (p[q][1] - p[k][1]) +
                                    (p[q][2] - p[k][2]) * (p[q][2] - p[k][2]));
                    if (d > 2.0 * r[k] + 2.0 * F.hmin)
                        break;
                    if (d + r[q] <= r[k])
                        inside = 1;
                }
                if (!inside)
                    break;
                --n;
            }
        }
        if (outer) {
            memcpy(p_lumen, p, n * sizeof *p);
            memcpy(r_lumen, r, n * sizeof *r);
            size_t before = outer->sections;
            st = tt_outer_wall_branch_(ctx, outer, g, p, r, n, joint ? 1 : 0,
                                       joint ? tails + TT_OUTER_WINDOW_ * (size_t)par : NULL,
                                       tails + TT_OUTER_WINDOW_ * i,
                                       joint ? shifts[par] : NULL, shifts[i]);
            if (st != TT_OK)
                goto done;
            took[i] = outer->sections > before;
        }
        for (size_t k = 0; k < n; ++k) {
            double ijk[3] = {p[k][0] / g->spacing[0], p[k][1] / g->spacing[1],
                             p[k][2] / g->spacing[2]};
            tt_grid_to_lps_(g, ijk, sec[k].c);
            sec[k].r = r[k];
        }
        /* One outer wall is one tube: a section whose outer ball lies inside
         * a tube the tree has already (another channel's branch through the
         * same vessel) keeps its lumen, instead of a second tube on top. */
        if (outer && took[i])
            for (size_t k = joint ? 1 : 0; k < n; ++k) {
                if (!(r[k] > r_lumen[k]) || !swallowed(tree, sec + k, 1, 0.5 * F.hmin))
                    continue;
                double ijk[3] = {p_lumen[k][0] / g->spacing[0], p_lumen[k][1] / g->spacing[1],
                                 p_lumen[k][2] / g->spacing[2]};
                tt_grid_to_lps_(g, ijk, sec[k].c);
                sec[k].r = r[k] = r_lumen[k];
                memcpy(p[k], p_lumen[k], sizeof p[k]);
            }
        /* The outer wall makes the channels of a dissection one tube: a
         * leaf next to it (a channel's own piece of skeleton) that now lies
         * inside the tree's tubes adds nothing but overlap. */
        if (outer && joint && !has_child[i] && (took[i] || took[par]) &&
            swallowed(tree, sec + 1, n - 1, 0.5 * F.hmin)) {
            seg_of[i] = -1;
            continue;
        }
        last[i][0] = p[n - 1][0];
        last[i][1] = p[n - 1][1];
        last[i][2] = p[n - 1][2];
        last[i][3] = r[n - 1];
        if (joint) {
            if (n < 2)
                continue;
            st = tt_tree_add_segment(ctx, tree, seg_of[par], n - 1, sec + 1, &seg_of[i]);
        } else {
            if (n < 2)
                continue;
            st = tt_tree_add_segment(ctx, tree, -1, n, sec, &seg_of[i]);
        }
        if (st != TT_OK)
            goto done;
    }
done:
    tt_free(ctx, p);
    tt_free(ctx, r);
    tt_free(ctx, sec);
    tt_free(ctx, seg_of);
    tt_free(ctx, last);
    tt_free(ctx, has_child);
    tt_free(ctx, tails);
    tt_free(ctx, took);
    tt_free(ctx, p_lumen);
    tt_free(ctx, shifts);
    tt_free(ctx, r_lumen);
    return st;
}
