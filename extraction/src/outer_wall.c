/* The outer wall of a vessel whose enhanced lumen lies inside a layer of
 * poorly enhanced blood (a dissection's false lumen): extract_internal.h,
 * tt_outer_wall_branch_.
 *
 * The clinical diameter of such a vessel is wall to wall; the lumen's radius
 * misses the layer.  (Thrombus at soft tissue's HU ends a ray at the lumen,
 * like the oesophagus beside it would: it is not measured.)
 * Per section, in the plane normal to the centreline, 32
 * rays leave the centre on the volume's HU (mean of 3 samples half a voxel
 * apart), cross the lumen's boundary (lumen_hu) and end at the vessel's
 * outer edge.  The ray stops at the first of
 *  - a sample below fat_hu (fat, lung, air);
 *  - a stretch of soft_mm whose mean is below soft_hu (oesophagus, heart,
 *    muscle; a dissection flap is thinner and is crossed), at its start;
 *  - bone or calcium above bone_hu, where the edge is the sample before;
 * the edge is then where the HU crosses half-way between the layer just
 * inside (the brightest of the last voxel) and the outside (a blurred
 * step's edge; without a layer that is at the lumen's own edge).
 * A ray says nothing when it meets none within 3 lumen radii, when it
 * leaves the lumen beyond 1.5 lumen radii + a voxel (it ran along a
 * branch: a junction), or when the layer it crossed got as bright as this
 * lumen (layer_max_rel: it ran through a thin wall into a neighbouring
 * vessel or chamber).
 * With at least half the rays at an edge, the outer contour is the circle
 * through three of the edge points about 120 degrees apart that most edge
 * points lie on (within a voxel + 5 % of the lumen radius: a neighbour the
 * rays ran into is a bump off it), least squares over those.  It counts
 * when it holds half the rays, its median residual is at most 10 % of its
 * radius + half a voxel, the lumen lies inside it, and the layer is thick:
 * its radius exceeds the lumen's by more than thick_min_vox (coarsest)
 * voxels and thick_min_rel x the lumen radius (a healthy wall and the blur
 * of the lumen's edge are thinner).  The section then takes the contour's
 * radius and centre, so that the tube fills the vessel and does not poke
 * out of it on the lumen's side.
 * Along a branch the decision is a majority of 5 consecutive sections; at
 * a child's start the window reaches back into its parent's last sections,
 * elsewhere a window cut short by the branch's end counts the missing ones
 * as no (a thin child's first sections lie in its junction, which is not
 * round), except at a root, which starts at the seed inside a vessel;
 * radius and centre shift take their medians there, and next to such a
 * stretch radius and shift ease back to the lumen's (slope <= 1/2, from
 * the parent's end into a child: no kink where the stretch ends).  A lumen in
 * soft tissue or fat with no layer (the phantoms: tissue at 60 HU) keeps
 * its radius: the edge is at the lumen's boundary. */
#include "extract_internal.h"

#include <math.h>
#include <string.h>

#define NRAYS 32
#define WINDOW TT_OUTER_WINDOW_

/* Mean of three samples step apart along the ray (noise), NAN outside. */
static double sample3(const tt_outer_wall_ *w, const double c[3], const double du[3], double t,
                      double step)
{
    double s = 0;
    for (int q = -1; q <= 1; ++q) {
        double x[3];
        for (int a = 0; a < 3; ++a)
            x[a] = c[a] + (t + q * step) * du[a];
        float v = tt_grid_sample_(w->g, w->hu, x, NAN);
        if (isnan(v))
            return NAN;
        s += v;
    }
    return s / 3.0;
}

/* Distance from the centre (voxel ijk c, du = ijk per mm along the ray) to
 * the outer edge, or -1 when the ray meets none within cap mm.  Past the
 * lumen's boundary the edge is the first sample below fat_hu (interpolated),
 * the last sample before bone, or the start of the first stretch of at
 * least soft_mm below soft_hu (soft tissue: a flap is thinner). */
static double ray_edge(const tt_outer_wall_ *w, const double c[3], const double du[3],
                       double step, double cap, double exit_max)
{
    enum { WMAX = 64, LMAX = 1024 };
    int in_lumen = 1, nwin = (int)tt_ceil_tol_(w->soft_mm / step), filled = 0, head = 0;
    if (nwin < 1)
        nwin = 1;
    if (nwin > WMAX)
        nwin = WMAX;
    double win[WMAX], wsum = 0, lay[LMAX], t0 = 0; /* lay[i]: the layer at t0 + i step */
    int nl = 0, stop = -1;
    double outside = 0, lsum = 0, ln = 0, peak = -INFINITY;
    /* samples i step for i = 0..cap/step, counted (not t += step, whose
     * rounding decided whether the last one was taken as the spacing's last
     * digits changed) */
    const int nsamples = (int)floor(cap / step + TT_GEOMETRY_TOL_ * fmax(1.0, cap / step)) + 1;
    for (int si = 0; si < nsamples; ++si) {
        const double t = si * step;
        double v = sample3(w, c, du, t, step);
        if (isnan(v))
            return -1;
        if (in_lumen) {
            in_lumen = !(v < w->lumen_hu);
            if (in_lumen) {
                lsum += v;
                ln += 1;
                continue;
            }
            t0 = t;
            if (t0 > exit_max) /* along a branch's lumen: a junction */
                return -1;
        }
        if (nl == LMAX)
            return -1;
        lay[nl++] = v;
        /* the last nwin samples (soft_mm) past the lumen */
        if (filled == nwin)
            wsum -= win[head];
        else
            filled++;
        win[head] = v;
        wsum += v;
        head = (head + 1) % nwin;
        if (v < w->fat_hu || v > w->bone_hu) {
            stop = nl - 1;
            outside = v;
            break;
        }
        if (filled == nwin && wsum < (double)nwin * w->soft_hu) {
            stop = nl - nwin; /* the stretch's start */
            outside = wsum / nwin;
            break;
        }
        if (v >= w->soft_hu)
            peak = v > peak ? v : peak;
    }
    if (stop < 0 || !(ln > 0))
        return -1;
    /* the layer is poorly enhanced: a ray that reached blood as bright as
     * this lumen's ran into a neighbouring vessel or chamber */
    double core = lsum / ln;
    if (peak > w->soft_hu + w->layer_max_rel * (core - w->soft_hu))
        return -1;
    if (outside > w->bone_hu) /* bone touches the vessel: the last sample before it */
        return t0 + (stop > 0 ? stop - 1 : 0) * step;
    /* the edge of a blurred step is at its half level: between the layer
     * just inside (the brightest of the voxel before the stop) and the
     * outside; a lumen without a layer has its edge right at the lumen's */
    double inside = -INFINITY;
    int back = (int)tt_ceil_tol_(
        fmax(w->g->spacing[0], fmax(w->g->spacing[1], w->g->spacing[2])) / step);
    for (int i = stop; i >= 0 && i >= stop - back; --i)
        inside = lay[i] > inside ? lay[i] : inside;
    double half = 0.5 * (inside + (outside < w->fat_hu ? fmax(outside, -200.0) : outside));
    int i = stop;
    while (i > 0 && lay[i] < half)
        --i;
    if (i < stop && lay[i] > lay[i + 1])
        return t0 + (i + (lay[i] - half) / (lay[i] - lay[i + 1])) * step;
    return t0 + i * step;
}

/* Circle through the points x[k], y[k] (least squares on x^2 + y^2 + Dx +
 * Ey + F = 0) over those with use[k]; 0 when degenerate. */
static int fit_circle(const double *x, const double *y, const uint8_t *use, int n, double *cx,
                      double *cy, double *R)
{
    double m[3][4] = {{0}};
    int cnt = 0;
    for (int k = 0; k < n; ++k) {
        if (!use[k])
            continue;
        double row[3] = {x[k], y[k], 1.0}, b = -(x[k] * x[k] + y[k] * y[k]);
        for (int i = 0; i < 3; ++i) {
            for (int j = 0; j < 3; ++j)
                m[i][j] += row[i] * row[j];
            m[i][3] += row[i] * b;
        }
        cnt++;
    }
    if (cnt < 3)
        return 0;
    for (int c = 0; c < 3; ++c) { /* Gauss-Jordan with partial pivoting */
        int p = c;
        for (int r = c + 1; r < 3; ++r)
            if (fabs(m[r][c]) > fabs(m[p][c]))
                p = r;
        if (fabs(m[p][c]) < 1e-12)
            return 0;
        for (int j = 0; j < 4; ++j) {
            double tmp = m[c][j];
            m[c][j] = m[p][j];
            m[p][j] = tmp;
        }
        for (int r = 0; r < 3; ++r) {
            if (r == c)
                continue;
            double f = m[r][c] / m[c][c];
            for (int j = c; j < 4; ++j)
                m[r][j] -= f * m[c][j];
        }
    }
    double D = m[0][3] / m[0][0], E = m[1][3] / m[1][1], F = m[2][3] / m[2][2];
    *cx = -0.5 * D;
    *cy = -0.5 * E;
    double rr = *cx * *cx + *cy * *cy - F;
    if (!(rr > 0))
        return 0;
    *R = sqrt(rr);
    return 1;
}

/* The outer contour around LPS centre c (tangent t, lumen radius r): 1 and
 * its radius and centre, or 0 when it is not there or not to be used. */
static int outer_section(const tt_outer_wall_ *w, const double c[3], const double t_in[3],
                         double r, double hmin, double *R_out, double c_out[3])
{
    double t[3], e1[3], e2[3];
    if (!tt_section_plane_(t_in, t, e1, e2))
        return 0;
    double ci[3];
    if (!tt_grid_from_lps_(w->g, c, ci))
        return 0;
    const double hmax = fmax(w->g->spacing[0], fmax(w->g->spacing[1], w->g->spacing[2]));
    const double cap = 3.0 * r + 2.0 * hmin, step = 0.5 * hmin;
    double x[NRAYS], y[NRAYS], d[NRAYS];
    uint8_t use[NRAYS];
    int found = 0;
    for (int k = 0; k < NRAYS; ++k) {
        double a = 2.0 * M_PI * k / NRAYS, u[3], pu[3], ui[3];
        for (int q = 0; q < 3; ++q) {
            u[q] = cos(a) * e1[q] + sin(a) * e2[q];
            pu[q] = c[q] + u[q];
        }
        tt_grid_from_lps_(w->g, pu, ui);
        for (int q = 0; q < 3; ++q)
            ui[q] -= ci[q];
        double len = ray_edge(w, ci, ui, step, cap, 1.5 * r + hmax);
        use[k] = len > 0;
        x[k] = len * cos(a);
        y[k] = len * sin(a);
        found += use[k];
    }
    if (2 * found < NRAYS)
        return 0;
    /* the circle through three edge points about 120 degrees apart that
     * most edge points lie on (a neighbouring vessel the rays ran into is a
     * bump off it), then least squares over those points */
    double cx = 0, cy = 0, R = 0, best_err = INFINITY;
    const double tol = hmin + 0.05 * r; /* absolute: a wide band favours big circles */
    int best = 0;
    for (int k = 0; k < NRAYS; ++k)
        for (int s1 = NRAYS / 4; s1 <= NRAYS / 2; s1 += 2)
            for (int s2 = s1 + NRAYS / 4; s2 < NRAYS - NRAYS / 8 && s2 <= s1 + NRAYS / 2; s2 += 2) {
                int a = k, b = (k + s1) % NRAYS, e = (k + s2) % NRAYS;
                if (!use[a] || !use[b] || !use[e])
                    continue;
                double px[3] = {x[a], x[b], x[e]}, py[3] = {y[a], y[b], y[e]}, qx, qy, qR;
                uint8_t all[3] = {1, 1, 1};
                if (!fit_circle(px, py, all, 3, &qx, &qy, &qR) || qR > cap)
                    continue;
                int in = 0;
                double err = 0;
                for (int q = 0; q < NRAYS; ++q) {
                    double dq = fabs(hypot(x[q] - qx, y[q] - qy) - qR);
                    if (use[q] && dq <= tol) {
                        in++;
                        err += dq;
                    }
                }
                if (in > best || (in == best && err < best_err)) {
                    best = in;
                    best_err = err;
                    cx = qx;
                    cy = qy;
                    R = qR;
                }
            }
    if (2 * best < NRAYS)
        return 0;
    for (int k = 0; k < NRAYS; ++k)
        if (use[k])
            use[k] = fabs(hypot(x[k] - cx, y[k] - cy) - R) <= tol;
    if (!fit_circle(x, y, use, NRAYS, &cx, &cy, &R))
        return 0;
    int m = 0;
    for (int k = 0; k < NRAYS; ++k)
        if (use[k])
            d[m++] = hypot(x[k] - cx, y[k] - cy);
    R = tt_median_(d, (size_t)m);
    for (int k = 0; k < m; ++k)
        d[k] = fabs(d[k] - R);
    double resid = tt_median_(d, (size_t)m), off = hypot(cx, cy);
    if (resid > 0.1 * R + 0.5 * hmin || off + r > R + hmin || R > cap)
        return 0;
    /* the blur of an edge spans the coarsest spacing */
    if (!(R - r > w->thick_min_vox * hmax && R - r > w->thick_min_rel * r))
        return 0;
    *R_out = R;
    for (int q = 0; q < 3; ++q)
        c_out[q] = c[q] + cx * e1[q] + cy * e2[q];
    return 1;
}

tt_status tt_outer_wall_branch_(tt_context *ctx, tt_outer_wall_ *w, const tt_grid_ *box,
                                double (*p)[3], double *r, size_t n, size_t k0,
                                const uint8_t head[TT_OUTER_WINDOW_],
                                uint8_t tail[TT_OUTER_WINDOW_], const double parent_shift[3],
                                double last_shift[3])
{
    memset(tail, 0, TT_OUTER_WINDOW_);
    if (n < 2 || k0 >= n)
        return TT_OK;
    const double hmin = fmin(w->g->spacing[0], fmin(w->g->spacing[1], w->g->spacing[2]));
    double *R = tt_alloc(ctx, n * sizeof *R), (*c)[3] = tt_alloc(ctx, n * sizeof *c),
           (*shift)[3] = tt_alloc(ctx, n * sizeof *shift),
           *buf = tt_alloc(ctx, (2 * WINDOW + 1) * sizeof *buf),
           *newr = tt_alloc(ctx, n * sizeof *newr);
    double (*sh)[3] = tt_calloc(ctx, n, sizeof *sh); /* the centre's shift, LPS */
    uint8_t *ok = tt_alloc(ctx, n), *take = tt_alloc(ctx, n);
    tt_status st = TT_OK;
    if (last_shift)
        memset(last_shift, 0, 3 * sizeof *last_shift);
    if (!R || !c || !shift || !buf || !newr || !ok || !take || !sh) {
        st = tt_error(ctx, TT_ERR_NOMEM, "outer wall: out of memory for %zu sections", n);
        goto done;
    }
    for (size_t k = 0; k < n; ++k) {
        double ijk[3] = {p[k][0] / box->spacing[0], p[k][1] / box->spacing[1],
                         p[k][2] / box->spacing[2]};
        tt_grid_to_lps_(box, ijk, c[k]);
    }
    size_t any = 0;
    for (size_t k = k0; k < n; ++k) {
        size_t a = k > 0 ? k - 1 : 0, b = k + 1 < n ? k + 1 : n - 1;
        double t[3] = {c[b][0] - c[a][0], c[b][1] - c[a][1], c[b][2] - c[a][2]}, cn[3];
        ok[k] = (uint8_t)outer_section(w, c[k], t, r[k], hmin, &R[k], cn);
        if (ok[k])
            for (int q = 0; q < 3; ++q)
                shift[k][q] = cn[q] - c[k][q];
        any += ok[k];
    }
    for (size_t j = 0; j < WINDOW; ++j) /* the last sections' say, for the children */
        tail[j] = n - 1 >= k0 + j ? ok[n - 1 - j] : head && j - (n - 1 - k0) - 1 < WINDOW
                                                        ? head[j - (n - 1 - k0) - 1] : 0;
    if (!any)
        goto done;
    /* majority of the window; radius and shift their medians there */
    for (size_t k = k0; k < n; ++k) {
        size_t a = k >= k0 + WINDOW ? k - WINDOW : k0, b = k + WINDOW < n ? k + WINDOW : n - 1;
        size_t m = 0;
        for (size_t q = a; q <= b; ++q)
            m += ok[q];
        for (size_t q = a - k0; head && q < WINDOW && q + k0 + WINDOW > k; ++q)
            m += head[q]; /* before the start: the parent's last sections */
        /* cut short by the start of a child: the rest say no (a root starts
         * at the seed, inside a vessel: its own sections decide) */
        take[k] = 2 * m > (k0 == 0 && k < WINDOW ? b - a + 1 : 2 * WINDOW + 1);
        newr[k] = r[k];
        if (!take[k])
            continue;
        double s[3];
        size_t j = 0;
        for (size_t q = a; q <= b; ++q)
            if (ok[q])
                buf[j++] = R[q];
        newr[k] = fmax(r[k], tt_median_(buf, j));
        for (int e = 0; e < 3; ++e) {
            j = 0;
            for (size_t q = a; q <= b; ++q)
                if (ok[q])
                    buf[j++] = shift[q][e];
            s[e] = tt_median_(buf, j);
        }
        memcpy(sh[k], s, sizeof s);
        w->sections++;
    }
    /* ease back to the lumen's radius and centre next to a stretch (slope
     * <= 1/2), from the parent's last section on (a child starts where its
     * parent's recentred end is); only from a taken or eased section */
    for (size_t k = 0; k < k0; ++k) { /* the joint: the parent's end */
        newr[k] = r[k];
        take[k] = head && head[0];
        if (parent_shift)
            memcpy(sh[k], parent_shift, sizeof sh[k]);
    }
    for (int pass = 0; pass < 2; ++pass)
        for (size_t i = k0 > 0 ? k0 : 1; i < n; ++i) {
            size_t k = pass ? n - 1 - i + (k0 > 0 ? k0 : 1) - 1 : i, prev = pass ? k + 1 : k - 1;
            if ((pass && k < k0) || take[k] == 1 || !take[prev])
                continue;
            double ds = tt_dist3_(c[k], c[prev]);
            if (newr[k] < newr[prev] - 0.5 * ds) {
                newr[k] = newr[prev] - 0.5 * ds;
                take[k] = 2; /* eased: eases its next one */
            }
            double lp = sqrt(sh[prev][0] * sh[prev][0] + sh[prev][1] * sh[prev][1] +
                             sh[prev][2] * sh[prev][2]),
                   lk = sqrt(sh[k][0] * sh[k][0] + sh[k][1] * sh[k][1] + sh[k][2] * sh[k][2]);
            if (lk < lp - 0.5 * ds) {
                for (int e = 0; e < 3; ++e)
                    sh[k][e] = sh[prev][e] * (lp - 0.5 * ds) / lp;
                take[k] = 2;
            }
        }
    for (size_t k = k0; k < n; ++k) {
        r[k] = newr[k];
        double lps[3] = {c[k][0] + sh[k][0], c[k][1] + sh[k][1], c[k][2] + sh[k][2]}, ijk[3];
        if ((sh[k][0] != 0 || sh[k][1] != 0 || sh[k][2] != 0) && tt_grid_from_lps_(box, lps, ijk))
            for (int e = 0; e < 3; ++e)
                p[k][e] = ijk[e] * box->spacing[e];
    }
    if (last_shift)
        memcpy(last_shift, sh[n - 1], sizeof sh[n - 1]);
done:
    tt_free(ctx, R);
    tt_free(ctx, c);
    tt_free(ctx, shift);
    tt_free(ctx, buf);
    tt_free(ctx, newr);
    tt_free(ctx, ok);
    tt_free(ctx, take);
    tt_free(ctx, sh);
    return st;
}
