/* The intensity model of a study (extract_internal.h): what the volume is —
 * CT in HU, or MR / unknown units — from the DICOM modality and from its
 * values, and the robust statistics the lumen band is learnt from (a
 * seed's neighbourhood, the surroundings of a vessel, a lumen's values). */
#include "extract_internal.h"

#include <float.h>
#include <stdio.h>
#include <string.h>

static int cmp_float(const void *x, const void *y)
{
    float a = *(const float *)x, b = *(const float *)y;
    return (a > b) - (a < b);
}

static float quantile(const float *sorted, size_t n, double q)
{
    if (!n)
        return NAN;
    size_t k = (size_t)(q * (double)(n - 1) + 0.5);
    return sorted[k < n ? k : n - 1];
}

/* Shares of the sample within [lo, hi]. */
static double share(const float *s, size_t n, float lo, float hi)
{
    size_t c = 0;
    for (size_t i = 0; i < n; ++i)
        c += s[i] >= lo && s[i] <= hi;
    return n ? (double)c / (double)n : 0.0;
}

/* The population of the volume above its dark background (air, MR noise):
 * values above Otsu's level of p0.1..p99.9, median and robust spread. */
static void body_stats(const float *s, size_t n, float lo, float hi, float *median, float *spread)
{
    float cut = tt_otsu_(s, n, lo, hi);
    size_t k0 = 0;
    while (k0 < n && s[k0] < cut)
        ++k0;
    /* a background split off by Otsu is large and noise-like (MR noise
     * outside the body: its median within a few robust spreads of zero);
     * a darker tissue with its own level (the bias field spreads it) is body */
    if (k0 < n / 10)
        k0 = 0;
    if (k0) {
        float lmed = quantile(s, k0, 0.5);
        float *ld = malloc(k0 * sizeof *ld);
        if (ld) {
            for (size_t i = 0; i < k0; ++i)
                ld[i] = fabsf(s[i] - lmed);
            qsort(ld, k0, sizeof *ld, cmp_float);
            float lspread = 1.4826f * quantile(ld, k0, 0.5);
            free(ld);
            if (fabsf(lmed) > 3.5f * lspread)
                k0 = 0;
        }
    }
    size_t m = n - k0;
    *median = m ? quantile(s + k0, m, 0.5) : NAN;
    float *dev = m ? malloc(m * sizeof *dev) : NULL;
    if (!dev) {
        *spread = NAN;
        return;
    }
    for (size_t i = 0; i < m; ++i)
        dev[i] = fabsf(s[k0 + i] - *median);
    qsort(dev, m, sizeof *dev, cmp_float);
    *spread = 1.4826f * quantile(dev, m, 0.5);
    free(dev);
}

tt_status tt_intensity_classify_(tt_context *ctx, const float *f, size_t n,
                                 const char *dicom_modality, int forced, tt_intensity_ *m)
{
    memset(m, 0, sizeof *m);
    size_t stride = n > (1u << 20) ? n / (1u << 20) : 1, ns = (n + stride - 1) / stride;
    float *s = tt_alloc(ctx, (ns ? ns : 1) * sizeof *s);
    if (!s)
        return tt_error(ctx, TT_ERR_NOMEM, "extract: out of memory for the value sample");
    size_t k = 0;
    for (size_t i = 0; i < n && k < ns; i += stride)
        s[k++] = f[i];
    ns = k;
    qsort(s, ns, sizeof *s, cmp_float);
    m->p001 = quantile(s, ns, 0.001);
    m->p01 = quantile(s, ns, 0.01);
    m->p50 = quantile(s, ns, 0.5);
    m->p99 = quantile(s, ns, 0.99);
    m->p999 = quantile(s, ns, 0.999);
    m->air_share = share(s, ns, -1200.0f, -800.0f);
    m->fat_share = share(s, ns, -200.0f, -40.0f);
    m->water_share = share(s, ns, -40.0f, 150.0f);
    m->negative_share = share(s, ns, -FLT_MAX, -50.0f);
    body_stats(s, ns, m->p001, m->p999, &m->body_median, &m->body_spread);
    /* the bright-tube population of other units: the upper tail of the
     * body's values beyond 4 robust spreads, and its median */
    m->tube_floor = m->body_median + 4.0f * m->body_spread;
    {
        size_t k0 = 0;
        while (k0 < ns && s[k0] < m->tube_floor)
            ++k0;
        m->tube_median = k0 < ns ? quantile(s + k0, ns - k0, 0.5) : NAN;
        m->tube_share = ns ? (double)(ns - k0) / (double)ns : 0.0;
    }
    tt_free(ctx, s);
    /* CT: HU has air near -1000 and water/soft tissue near 0 (fat just below) */
    int values_ct = m->water_share >= 0.05 && (m->air_share >= 0.005 || m->fat_share >= 0.01);
    int dicom_ct = dicom_modality && !strcmp(dicom_modality, "CT");
    int dicom_mr = dicom_modality && !strcmp(dicom_modality, "MR");
    if (forced == TT_MODALITY_CT || forced == TT_MODALITY_MR) {
        m->modality = forced;
        snprintf(m->why, sizeof m->why, "--modality %s", forced == TT_MODALITY_CT ? "ct" : "mr");
    } else if (dicom_ct || dicom_mr) {
        m->modality = dicom_ct ? TT_MODALITY_CT : TT_MODALITY_MR;
        snprintf(m->why, sizeof m->why, "the DICOM modality %s", dicom_modality);
    } else if (values_ct) {
        m->modality = TT_MODALITY_CT;
        snprintf(m->why, sizeof m->why,
                 "its values: %.1f %% air (-1200..-800), %.1f %% fat, %.0f %% water/soft tissue",
                 100 * m->air_share, 100 * m->fat_share, 100 * m->water_share);
    } else if (m->negative_share < 0.001 && m->p999 > m->p50) {
        /* not HU, but nothing says MR either (a NIfTI, NRRD or MHA has no
         * modality): unknown units, read with the data-driven band */
        m->modality = TT_MODALITY_UNKNOWN;
        snprintf(m->why, sizeof m->why,
                 "no modality, and its values %.4g..%.4g (0.1-99.9 %%) are not HU: nothing "
                 "negative, no air at -1000", m->p001, m->p999);
    } else {
        /* neither: CT-like units without air or fat (a tight crop, a
         * phantom); HU rules are the cautious reading */
        m->modality = TT_MODALITY_CT;
        snprintf(m->why, sizeof m->why,
                 "its values (no air, no fat, %.1f %% below -50): read as HU",
                 100 * m->negative_share);
    }
    double contrast = (double)m->p999 - (double)m->body_median;
    m->gamma = m->modality == TT_MODALITY_CT ? 50.0 : fmax(contrast, 1e-6) / 6.0;
    return TT_OK;
}

/* The values of the box of half-size r voxels around voxel i (clipped). */
static size_t box_values(const tt_grid_ *g, const float *f, size_t i, const size_t r[3], float *out)
{
    size_t c[3] = {i % g->dim[0], (i / g->dim[0]) % g->dim[1], i / (g->dim[0] * g->dim[1])};
    size_t lo[3], hi[3], k = 0;
    for (int a = 0; a < 3; ++a) {
        lo[a] = c[a] > r[a] ? c[a] - r[a] : 0;
        hi[a] = c[a] + r[a] < g->dim[a] ? c[a] + r[a] : g->dim[a] - 1;
    }
    for (size_t z = lo[2]; z <= hi[2]; ++z)
        for (size_t y = lo[1]; y <= hi[1]; ++y)
            for (size_t x = lo[0]; x <= hi[0]; ++x)
                out[k++] = f[tt_grid_index_(g, x, y, z)];
    return k;
}

float tt_neighbourhood_median_(const tt_grid_ *g, const float *f, size_t i)
{
    float v[27];
    const size_t r[3] = {1, 1, 1};
    size_t k = box_values(g, f, i, r, v);
    qsort(v, k, sizeof *v, cmp_float);
    return quantile(v, k, 0.5);
}

tt_status tt_surroundings_(tt_context *ctx, const tt_grid_ *g, const float *f, size_t seed,
                           double half_mm, float lo, float hi, float *level, float *below)
{
    size_t r[3], cnt = 1;
    for (int a = 0; a < 3; ++a) {
        r[a] = (size_t)tt_ceil_tol_(half_mm / g->spacing[a]);
        size_t w = 2 * r[a] + 1;
        cnt *= w < g->dim[a] ? w : g->dim[a];
    }
    float *b = tt_alloc(ctx, cnt * sizeof *b);
    if (!b)
        return tt_error(ctx, TT_ERR_NOMEM, "extract: out of memory for the seed's surroundings");
    size_t k = box_values(g, f, seed, r, b);
    *level = tt_otsu_(b, k, lo, hi);
    size_t w = 0;
    for (size_t j = 0; j < k; ++j)
        if (b[j] >= lo && b[j] < *level)
            b[w++] = b[j];
    qsort(b, w, sizeof *b, cmp_float);
    *below = w ? quantile(b, w, 0.5) : NAN;
    tt_free(ctx, b);
    return TT_OK;
}

/* Median of the values in [lo, hi) (4096 bins); NAN if none. */
float tt_median_in_(const float *f, size_t n, float lo, float hi)
{
    enum { BINS = 4096 };
    if (!(hi > lo))
        return NAN;
    size_t *h = calloc(BINS, sizeof *h), total = 0;
    if (!h)
        return NAN;
    double w = ((double)hi - lo) / BINS;
    for (size_t i = 0; i < n; ++i)
        if (f[i] >= lo && f[i] < hi) {
            size_t b = (size_t)((f[i] - lo) / w);
            h[b < BINS ? b : BINS - 1]++;
            total++;
        }
    float med = NAN;
    size_t acc = 0;
    for (size_t b = 0; b < BINS && total; ++b) {
        acc += h[b];
        if (2 * acc >= total) {
            med = lo + (float)(((double)b + 0.5) * w);
            break;
        }
    }
    free(h);
    return med;
}

void tt_lumen_values_(const tt_grid_ *g, const float *f, const uint8_t *lumen, float top,
                      float q[3], double *shell_bone)
{
    const size_t n = tt_grid_count_(g), nx = g->dim[0], ny = g->dim[1], nz = g->dim[2];
    float lo = INFINITY, hi = -INFINITY;
    for (size_t i = 0; i < n; ++i)
        if (lumen[i]) {
            lo = fminf(lo, f[i]);
            hi = fmaxf(hi, f[i]);
        }
    q[0] = q[1] = q[2] = NAN;
    if (lo <= hi) {
        /* the quartiles of the lumen's values: a masked histogram */
        enum { BINS = 4096 };
        size_t *h = calloc(BINS, sizeof *h), total = 0, acc = 0;
        double w = fmax(((double)hi - lo) / BINS, 1e-6);
        if (h) {
            for (size_t i = 0; i < n; ++i)
                if (lumen[i]) {
                    size_t b = (size_t)((f[i] - lo) / w);
                    h[b < BINS ? b : BINS - 1]++;
                    total++;
                }
            int k = 0;
            for (size_t b = 0; b < BINS && k < 3; ++b) {
                acc += h[b];
                while (k < 3 && 4 * acc >= (size_t)(k + 1) * total)
                    q[k++] = lo + (float)(((double)b + 0.5) * w);
            }
            free(h);
        }
    }
    /* the lumen's outer shell (face neighbours outside it): the share next
     * to bone (a voxel above top among its 26 neighbours) */
    size_t shell = 0, bone = 0;
    *shell_bone = 0;
    if (!isfinite(top))
        return;
    for (size_t z = 0; z < nz; ++z)
        for (size_t y = 0; y < ny; ++y)
            for (size_t x = 0; x < nx; ++x) {
                size_t i = tt_grid_index_(g, x, y, z);
                if (lumen[i])
                    continue;
                size_t nb[6];
                int k = tt_grid_neighbours6_(g, i, nb), in = 0;
                for (int e = 0; e < k && !in; ++e)
                    in = lumen[nb[e]] != 0;
                if (!in)
                    continue;
                shell++;
                int near = 0;
                for (long dz = -1; dz <= 1 && !near; ++dz)
                    for (long dy = -1; dy <= 1 && !near; ++dy)
                        for (long dx = -1; dx <= 1 && !near; ++dx) {
                            long u = (long)x + dx, v = (long)y + dy, w2 = (long)z + dz;
                            if (u < 0 || v < 0 || w2 < 0 || u >= (long)nx || v >= (long)ny ||
                                w2 >= (long)nz)
                                continue;
                            near = f[tt_grid_index_(g, (size_t)u, (size_t)v, (size_t)w2)] > top;
                        }
                bone += near;
            }
    *shell_bone = shell ? (double)bone / (double)shell : 0.0;
}

const char *tt_tissue_name_(float hu)
{
    return hu < -500 ? "air" : hu < -30 ? "fat" : "soft tissue or unenhanced blood";
}
