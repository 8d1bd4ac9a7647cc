/* bench_mr_radii: the MR radius target (issue 14): radii within 15 % of the
 * half-width at half maximum (HWHM) measured across the vessel.  For each
 * inner section of the extracted tree (not the two at either end of a
 * segment, where joints and tips confuse a profile) this program measures,
 * on the raw volume (not the smoothed field the extraction uses), 32
 * profiles perpendicular to the centerline in steps of 0.05 voxel: the peak
 * is the brightest sample within 0.3 r of the centre, the local background
 * the median of the plane's samples in the annulus 1.5..3 HWHM that lie
 * below the half maximum (a neighbour vessel is not background), iterated
 * three times from the section's radius; the HWHM is the median over the
 * profiles of the first crossing of half-way between the two.
 * Printed per study: sections measured, the median and 90th percentile of
 * |r - HWHM| / HWHM, the share within 15 %, the median signed error (r too
 * wide: positive), and for the phantom the median
 * radius error against the truth (tt_tree_compare).
 *   bench_mr_radii [SHARED_DATA_DIR]
 * Studies: the MR phantom (tubetree phantom --kind mr, seeded at its root,
 * and automatic) and carotid-mra/carotid.mha (automatic; skipped when
 * absent). */
#include "tubetree/extraction.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define PROFILES 32
#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

static int cmp_d(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median(double *v, size_t n)
{
    if (!n)
        return NAN;
    qsort(v, n, sizeof *v, cmp_d);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

static double value(const tt_volume *v, const double c[3], const double u[3], double t)
{
    double p[3] = {c[0] + t * u[0], c[1] + t * u[1], c[2] + t * u[2]};
    return tt_volume_sample_lps(v, p, NAN);
}

/* HWHM (mm) of the section at c with tangent t, starting from radius r; NAN
 * when the profiles do not show a vessel. */
static double hwhm(const tt_volume *v, const double c[3], const double t_in[3], double r)
{
    double t[3], len = sqrt(t_in[0] * t_in[0] + t_in[1] * t_in[1] + t_in[2] * t_in[2]);
    if (!(len > 0))
        return NAN;
    for (int a = 0; a < 3; ++a)
        t[a] = t_in[a] / len;
    double e1[3], helper[3] = {1, 0, 0};
    if (fabs(t[0]) > 0.9)
        helper[0] = 0, helper[1] = 1;
    e1[0] = helper[1] * t[2] - helper[2] * t[1];
    e1[1] = helper[2] * t[0] - helper[0] * t[2];
    e1[2] = helper[0] * t[1] - helper[1] * t[0];
    double l1 = sqrt(e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2]);
    for (int a = 0; a < 3; ++a)
        e1[a] /= l1;
    double e2[3] = {t[1] * e1[2] - t[2] * e1[1], t[2] * e1[0] - t[0] * e1[2],
                    t[0] * e1[1] - t[1] * e1[0]};
    double h = fmin(v->spacing[0], fmin(v->spacing[1], v->spacing[2]));
    double step = 0.05 * h, u[PROFILES][3];
    for (int k = 0; k < PROFILES; ++k) {
        double a = 2.0 * M_PI * k / PROFILES;
        for (int d = 0; d < 3; ++d)
            u[k][d] = cos(a) * e1[d] + sin(a) * e2[d];
    }
    double est = r;
    static double ann[PROFILES * 4096];
    for (int iter = 0; iter < 3; ++iter) {
        double peak = value(v, c, u[0], 0);
        for (int k = 0; k < PROFILES; ++k)
            for (double s = step; s <= 0.3 * est; s += step)
                peak = fmax(peak, value(v, c, u[k], s));
        /* background: the annulus 1.5..3 est, below the half maximum of the
         * previous estimate (the first pass: below the peak's half over the
         * annulus minimum) */
        size_t na = 0;
        double lo = INFINITY;
        for (int k = 0; k < PROFILES; ++k)
            for (double s = 1.5 * est; s <= 3.0 * est + h && na < sizeof ann / sizeof *ann;
                 s += 0.25 * h) {
                double x = value(v, c, u[k], s);
                if (isfinite(x)) {
                    ann[na++] = x;
                    lo = fmin(lo, x);
                }
            }
        if (!na || !isfinite(peak))
            return NAN;
        double cut = 0.5 * (peak + lo);
        size_t w = 0;
        for (size_t i = 0; i < na; ++i)
            if (ann[i] < cut)
                ann[w++] = ann[i];
        double bg = median(ann, w);
        double half = 0.5 * (peak + bg);
        if (!(peak - bg > 0))
            return NAN;
        double cross[PROFILES];
        size_t nc = 0;
        for (int k = 0; k < PROFILES; ++k) {
            double prev = value(v, c, u[k], 0);
            for (double s = step; s <= 4.0 * est + 4 * h; s += step) {
                double x = value(v, c, u[k], s);
                if (!isfinite(x))
                    break;
                if (x < half) {
                    cross[nc++] = s - step + step * (prev - half) / fmax(prev - x, 1e-12);
                    break;
                }
                prev = x;
            }
        }
        if (nc < PROFILES / 2)
            return NAN;
        est = median(cross, nc);
    }
    return est;
}

/* Radius errors of tree against the HWHM on vol; prints one line. */
static void measure(const char *name, const tt_volume *vol, const tt_tree *tree, double truth_err)
{
    const tt_segment *seg = tt_tree_segments(tree);
    const tt_section *sec = tt_tree_sections(tree);
    size_t ns = tt_tree_section_count(tree), n = 0, within = 0;
    double *err = malloc((ns ? ns : 1) * sizeof *err), *hw = malloc((ns ? ns : 1) * sizeof *hw);
    double *sgn = malloc((ns ? ns : 1) * sizeof *sgn);
    if (!err || !hw || !sgn) {
        free(err);
        free(hw);
        free(sgn);
        return;
    }
    for (size_t s = 0; s < tt_tree_segment_count(tree); ++s)
        for (uint32_t k = 2; k + 2 < seg[s].count; ++k) {
            const tt_section *p = sec + seg[s].first + k;
            double t[3];
            for (int a = 0; a < 3; ++a)
                t[a] = p[1].c[a] - p[-1].c[a];
            double h = hwhm(vol, p->c, t, p->r);
            if (!isfinite(h) || !(h > 0))
                continue;
            hw[n] = h;
            err[n] = fabs(p->r - h) / h;
            sgn[n] = (p->r - h) / h;
            within += err[n] <= 0.15;
            n++;
        }
    double med_hw = median(hw, n), bias = median(sgn, n);
    double e50 = median(err, n), e90 = n ? err[(size_t)(0.9 * (double)(n - 1))] : NAN;
    printf("  %-34s %4zu sections  HWHM median %.2f mm  |r - HWHM|/HWHM median %5.1f %%  p90 "
           "%5.1f %%  within 15 %%: %5.1f %%  bias (r - HWHM)/HWHM median %+.1f %%",
           name, n, med_hw, 100 * e50, 100 * e90, n ? 100.0 * (double)within / (double)n : 0.0,
           100 * bias);
    if (isfinite(truth_err))
        printf("  (radius error vs truth %.1f %%)", 100 * truth_err);
    printf("\n");
    free(err);
    free(hw);
    free(sgn);
}

static int phantom(void)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_phantom_options o;
    tt_phantom_options_default(&o);
    tt_phantom_options_kind(&o, TT_PHANTOM_MR);
    tt_tree *truth = NULL;
    tt_volume vol;
    tt_volume_init(&vol);
    if (tt_phantom_tree(ctx, &o, &truth) || tt_phantom_volume(ctx, &o, truth, &vol)) {
        printf("  MR phantom: %s\n", tt_context_message(ctx));
        return 1;
    }
    measure("MR phantom, the truth's own radii", &vol, truth, NAN);
    for (int seeded = 1; seeded >= 0; --seeded) {
        tt_extract_options eo;
        tt_extract_options_default(&eo);
        eo.has_seed = seeded;
        memcpy(eo.seed, tt_tree_sections(truth)[0].c, sizeof eo.seed);
        tt_tree *got = NULL;
        if (tt_extract(ctx, &vol, &eo, &got, NULL)) {
            printf("  MR phantom: %s\n", tt_context_message(ctx));
            continue;
        }
        tt_compare_options co;
        tt_compare_options_default(&co);
        co.branch_min_radius_mm = 1.5 * o.spacing[0];
        tt_compare_result r;
        double te = tt_tree_compare(ctx, got, truth, &co, &r) ? NAN : r.radius_error_median;
        measure(seeded ? "MR phantom, root seed" : "MR phantom, automatic", &vol, got, te);
        tt_tree_destroy(got);
    }
    tt_tree_destroy(truth);
    tt_volume_free(&vol);
    tt_context_destroy(ctx);
    return 0;
}

static void study(const char *dir, const char *rel)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/%s", dir, rel);
    FILE *fp = fopen(path, "rb");
    if (!fp) {
        printf("  %s: absent, skipped\n", rel);
        return;
    }
    fclose(fp);
    tt_context *ctx = tt_context_create(NULL);
    tt_volume vol;
    tt_volume_init(&vol);
    tt_tree *got = NULL;
    if (tt_volume_read(ctx, path, NULL, &vol) || tt_extract(ctx, &vol, NULL, &got, NULL))
        printf("  %s: %s\n", rel, tt_context_message(ctx));
    else
        measure(rel, &vol, got, NAN);
    tt_tree_destroy(got);
    tt_volume_free(&vol);
    tt_context_destroy(ctx);
}

int main(int argc, char **argv)
{
    const char *dir = argc > 1 ? argv[1] : TT_SHARED_DATA_DEFAULT;
    printf("bench_mr_radii: radius against the HWHM across the vessel (target within 15 %%)\n");
    phantom();
    study(dir, "carotid-mra/carotid.mha");
    return 0;
}
