/* The lumen of the vessel to extract (extract_internal.h): the seed, given
 * or automatic; the band learnt from the study (HU rules for CT, the
 * bright-tube population against its surroundings for MR and other units);
 * region growing at two levels with the leak guard; and the refusals — a
 * given seed outside any vessel (quoting the value there), a CT without
 * arterial contrast, automatic candidates lying in bone. */
#include "extract_internal.h"

#include <stdio.h>
#include <string.h>

#define BONE_SHELL_MAX 0.3 /* a candidate whose lumen's wall is more than this
                              share next to bone is bone (marrow inside cortex) */
#define HETERO_MAX 0.4     /* ... or whose interior's interquartile range is more
                              than this share of its enhancement over the
                              surroundings (trabecular bone; a contrast lumen
                              measured 0.13-0.20, the sacrum of a plain CT 0.57) */
#define CANDIDATES 3       /* automatic candidates tried on a CT            */

static void seed_lps(const tt_grid_ *g, size_t seed, double lps[3])
{
    double ijk[3] = {(double)(seed % g->dim[0]), (double)((seed / g->dim[0]) % g->dim[1]),
                     (double)(seed / (g->dim[0] * g->dim[1]))};
    tt_grid_to_lps_(g, ijk, lps);
}

/* The given seed's voxel: the brightest (below bone) within one voxel of it;
 * refused when outside the volume or when its neighbourhood reads below the
 * vessel population (CT: the enhancement floor; other units: the bright-tube
 * floor of the intensity model). */
static tt_status given_seed(tt_context *ctx, const tt_grid_ *g, const float *f,
                            const tt_extract_options *o, const tt_intensity_ *im, float high,
                            size_t *seed, float *vessel)
{
    const int ct = im->modality == TT_MODALITY_CT;
    double ijk[3];
    if (!tt_grid_from_lps_(g, o->seed, ijk))
        return tt_error(ctx, TT_ERR_INVALID, "extract: the volume's direction is singular");
    long c[3];
    for (int k = 0; k < 3; ++k) {
        c[k] = lround(ijk[k]);
        if (c[k] < 0 || c[k] >= (long)g->dim[k])
            return tt_error(ctx, TT_ERR_NOT_FOUND,
                            "extract: the seed (%.1f, %.1f, %.1f) LPS mm is outside the %s",
                            o->seed[0], o->seed[1], o->seed[2],
                            o->has_roi ? "region of interest" : "volume");
    }
    float best = -INFINITY;
    *seed = SIZE_MAX;
    for (long z = c[2] - 1; z <= c[2] + 1; ++z)
        for (long y = c[1] - 1; y <= c[1] + 1; ++y)
            for (long x = c[0] - 1; x <= c[0] + 1; ++x) {
                if (x < 0 || y < 0 || z < 0 || x >= (long)g->dim[0] || y >= (long)g->dim[1] ||
                    z >= (long)g->dim[2])
                    continue;
                size_t i = tt_grid_index_(g, (size_t)x, (size_t)y, (size_t)z);
                if (f[i] > best && f[i] <= high) {
                    best = f[i];
                    *seed = i;
                }
            }
    size_t at = tt_grid_index_(g, (size_t)c[0], (size_t)c[1], (size_t)c[2]);
    float there = tt_neighbourhood_median_(g, f, at);
    if (*seed == SIZE_MAX)
        return tt_error(ctx, TT_ERR_NOT_FOUND,
                        "extract: the seed (%.1f, %.1f, %.1f) LPS mm is in bone (%.0f HU there, "
                        "above %.0f)", o->seed[0], o->seed[1], o->seed[2], (double)there,
                        (double)high);
    *vessel = ct ? best : tt_neighbourhood_median_(g, f, *seed);
    int band_given = isfinite(o->lumen_low_hu);
    if (!band_given && ct && there < (float)o->enhancement_floor_hu)
        return tt_error(ctx, TT_ERR_NOT_FOUND,
                        "extract: the seed (%.1f, %.1f, %.1f) LPS mm reads %.0f HU (median of "
                        "its 3x3x3 neighbourhood): %s, not a contrast-filled lumen (the floor is "
                        "%.0f HU; --lumen-low/--lumen-high force a band)",
                        o->seed[0], o->seed[1], o->seed[2], (double)there,
                        tt_tissue_name_(there), o->enhancement_floor_hu);
    if (!band_given && !ct && there < im->tube_floor)
        return tt_error(ctx, TT_ERR_NOT_FOUND,
                        "extract: the seed (%.1f, %.1f, %.1f) LPS mm reads %.4g (median of its "
                        "3x3x3 neighbourhood), below this study's bright-vessel population "
                        "(from %.4g; the body's median is %.4g): not in a vessel lumen",
                        o->seed[0], o->seed[1], o->seed[2], (double)there,
                        (double)im->tube_floor, (double)im->body_median);
    return TT_OK;
}

/* A grown candidate's values: its median (stats->vessel_value, the
 * enhancement on a CT), interquartile range, the share of its wall next to
 * bone (brighter than 700 HU and than its upper quartile + 200) and the
 * heterogeneity of its interior (the voxels whose face neighbours are all
 * lumen; partial volume at the wall left out): interquartile range over the
 * median's height above the surroundings. */
static tt_status candidate_values(tt_context *ctx, const tt_grid_ *g, const float *f,
                                  const uint8_t *lumen, int ct, tt_extract_stats *stats,
                                  float *med, double *hetero)
{
    const size_t n = tt_grid_count_(g);
    float q[3], qi[3];
    tt_lumen_values_(g, f, lumen, INFINITY, q, &stats->bone_shell);
    if (ct)
        tt_lumen_values_(g, f, lumen, fmaxf(700.0f, q[2] + 200.0f), q, &stats->bone_shell);
    *med = q[1];
    stats->vessel_value = q[1];
    stats->vessel_spread = q[2] - q[0];
    uint8_t *inner = tt_alloc(ctx, n);
    if (!inner)
        return tt_error(ctx, TT_ERR_NOMEM, "extract: out of memory for the lumen's interior");
    for (size_t i = 0; i < n; ++i) {
        size_t nb[6];
        int k = tt_grid_neighbours6_(g, i, nb), all = lumen[i] && k == 6;
        for (int e = 0; e < k && all; ++e)
            all = lumen[nb[e]] != 0;
        inner[i] = (uint8_t)all;
    }
    double unused;
    tt_lumen_values_(g, f, inner, INFINITY, qi, &unused);
    tt_free(ctx, inner);
    if (!isfinite(qi[1]))
        memcpy(qi, q, sizeof q);
    double height = fmax((double)qi[1] - stats->tissue_value, 1e-6);
    *hetero = ((double)qi[2] - qi[0]) / height;
    return TT_OK;
}

/* The band around the seed and the lumen grown from it.  CT: the boundary
 * level is Otsu's threshold of the seed's neighbourhood (a box of 2.5
 * radius_max), where vessel and background both have weight, at least 100
 * HU and 50 HU below the vessel; other units: half-way between the
 * surroundings (the median below that level) and the vessel's value at the
 * seed — the half maximum, so that radii are half-widths at half maximum.
 * Growth goes lower still, half-way between the surroundings and the level,
 * so that thin vessels, whose blurred peak falls below it, stay connected;
 * if that lumen is more than 1.6 times the core it has run into organs or
 * marrow and the core is the lumen.  TT_ERR_NOT_FOUND without a message when
 * the seed is outside the band. */
static tt_status grow_band(tt_context *ctx, const tt_grid_ *g, const float *f,
                           const tt_extract_options *o, const tt_intensity_ *im, size_t seed,
                           float vessel, tt_band_ *b, uint8_t *lumen, size_t *core,
                           tt_extract_stats *stats)
{
    const size_t n = tt_grid_count_(g);
    const int ct = im->modality == TT_MODALITY_CT;
    if (!isfinite(o->lumen_high_hu) && ct && vessel + 300.0f > b->high)
        b->high = vessel + 300.0f;
    b->grow_low = b->low;
    if (!isfinite(o->lumen_low_hu)) {
        float level = NAN, below = NAN;
        float lo = ct ? -100.0f : im->p001, hi = ct ? b->high : fmaxf(im->p999, vessel);
        tt_status st = tt_surroundings_(ctx, g, f, seed, 2.5 * o->radius_max_mm, lo, hi, &level,
                                        &below);
        if (st != TT_OK)
            return st;
        if (ct) {
            if (isfinite(level)) {
                b->low = level < 100.0f ? 100.0f : level;
                if (b->low > vessel - 50.0f)
                    b->low = vessel - 50.0f;
            }
            float tissue = tt_median_in_(f, n, -100.0f, b->low);
            stats->tissue_value = tissue;
            b->grow_low = b->low;
            if (isfinite(tissue) && tissue < b->low)
                b->grow_low = tissue + 0.5f * (b->low - tissue);
        } else {
            /* the vessel's height: the seed's value, but not above the
             * bright-tube population's median (a flow jet or inflow spot at
             * the seed would set a level the rest of the tree lies below) */
            /* the surroundings: the body's tissue (MR: the dark background
             * is air or noise outside the body, not what a vessel lies in) */
            float bg = isfinite(im->body_median) ? im->body_median : below;
            float top = isfinite(im->tube_median) ? fminf(vessel, im->tube_median) : vessel;
            stats->tissue_value = bg;
            b->low = bg + 0.5f * (top - bg);
            b->grow_low = bg + 0.25f * (top - bg);
        }
    }
    tt_lumen_params_ lp = {b->low, b->high, seed, o->radius_max_mm};
    tt_status st = tt_lumen_grow_(ctx, g, f, &lp, lumen, core, &stats->leak_stopped);
    if (st == TT_OK && b->grow_low < b->low) {
        uint8_t *wide = tt_alloc(ctx, n);
        size_t nw = 0;
        int lk = 0;
        lp.low = b->grow_low;
        if (!wide)
            st = tt_error(ctx, TT_ERR_NOMEM, "extract: out of memory for the lumen");
        else
            st = tt_lumen_grow_(ctx, g, f, &lp, wide, &nw, &lk);
        if (st == TT_OK && (!ct || (double)nw <= 1.6 * (double)*core)) {
            memcpy(lumen, wide, n);
            *core = nw;
        } else if (st == TT_OK) {
            stats->leak_stopped++;
            b->grow_low = b->low;
        }
        tt_free(ctx, wide);
    }
    return st;
}

tt_status tt_lumen_find_(tt_context *ctx, const tt_grid_ *g, const float *f,
                         const tt_extract_options *o, const tt_intensity_ *im, uint8_t *lumen,
                         size_t *core, tt_band_ *b, tt_extract_stats *stats)
{
    const size_t n = tt_grid_count_(g);
    const int ct = im->modality == TT_MODALITY_CT;
    const int band_given = isfinite(o->lumen_low_hu) || isfinite(o->lumen_high_hu);
    memset(b, 0, sizeof *b);
    b->seed = SIZE_MAX;
    b->high = isfinite(o->lumen_high_hu) ? (float)o->lumen_high_hu : ct ? 700.0f : INFINITY;
    float vessel = NAN;
    tt_status st = TT_OK;
    if (o->has_seed) {
        st = given_seed(ctx, g, f, o, im, b->high, &b->seed, &vessel);
        if (st != TT_OK)
            return st;
    }
    if (isfinite(o->lumen_low_hu))
        b->low = (float)o->lumen_low_hu;
    else if (ct) {
        b->low = tt_otsu_(f, n, -100.0f, isfinite(b->high) ? b->high : 700.0f);
        if (b->low < 100.0f)
            b->low = 100.0f;
        if (isfinite(vessel) && b->low > vessel - 50.0f)
            b->low = vessel - 50.0f;
    } else {
        b->low = im->tube_floor;
        if (isfinite(vessel) && b->low > vessel)
            b->low = vessel;
    }
    if (!(b->low < b->high))
        return tt_error(ctx, TT_ERR_INVALID, "extract: lumen window %.0f..%.0f is empty",
                        (double)b->low, (double)b->high);
    if (o->has_seed) {
        st = grow_band(ctx, g, f, o, im, b->seed, vessel, b, lumen, core, stats);
        if (st == TT_ERR_NOT_FOUND)
            return tt_error(ctx, TT_ERR_NOT_FOUND,
                            "extract: the seed (%.1f, %.1f, %.1f) LPS mm is not in a lumen of "
                            "%.4g..%.4g (%.4g there)", o->seed[0], o->seed[1], o->seed[2],
                            (double)b->low, (double)b->high, (double)f[b->seed]);
        if (st == TT_OK) {
            float med;
            double hetero;
            st = candidate_values(ctx, g, f, lumen, ct, stats, &med, &hetero);
        }
        return st;
    }
    /* automatic: the widest bright tube; on a CT, candidates lying in bone
     * are refused and the next one is tried, and a vessel without arterial
     * contrast ends the search */
    uint8_t *exclude = NULL;
    const float low_auto = b->low, high_auto = b->high;
    float worst = NAN;
    for (int attempt = 0; attempt < (ct && !band_given ? CANDIDATES : 1); ++attempt) {
        b->low = low_auto;
        b->high = high_auto;
        b->seed = SIZE_MAX;
        if (o->use_vesselness) {
            b->seed = tt_seed_tubular_(ctx, g, f, b->low, b->high, im->gamma, exclude, o, stats, &st);
            if (st != TT_OK)
                break;
            b->tube_root = b->seed != SIZE_MAX;
        }
        if (b->seed == SIZE_MAX && attempt == 0) {
            size_t size;
            b->seed = tt_seed_largest_component_(ctx, g, f, b->low, b->high, &size);
        }
        if (b->seed == SIZE_MAX)
            break;
        vessel = ct ? f[b->seed] : tt_neighbourhood_median_(g, f, b->seed);
        st = grow_band(ctx, g, f, o, im, b->seed, vessel, b, lumen, core, stats);
        if (st != TT_OK)
            break;
        float med = NAN;
        double hetero = 0;
        st = candidate_values(ctx, g, f, lumen, ct, stats, &med, &hetero);
        if (st != TT_OK)
            break;
        if (!ct || band_given)
            break;
        if (stats->bone_shell > BONE_SHELL_MAX || hetero > HETERO_MAX) { /* bone: the next */
            double lps[3];
            seed_lps(g, b->seed, lps);
            tt_warn(ctx, "extract: the candidate at LPS (%.1f, %.1f, %.1f) mm (%.0f HU) is bone, not "
                    "a lumen: %.0f %% of its wall next to brighter bone, its interior's "
                    "interquartile range %.0f %% of its enhancement; refused, trying the next",
                    lps[0], lps[1], lps[2], (double)med, 100.0 * stats->bone_shell, 100.0 * hetero);
            stats->candidates_refused++;
            worst = isfinite(worst) ? fmaxf(worst, med) : med;
            if (!exclude && !(exclude = tt_calloc(ctx, n, 1))) {
                st = tt_error(ctx, TT_ERR_NOMEM, "extract: out of memory");
                break;
            }
            for (size_t i = 0; i < n; ++i)
                exclude[i] |= lumen[i];
            exclude[b->seed] = 1;
            b->seed = SIZE_MAX;
            continue;
        }
        if (med < (float)o->enhancement_floor_hu) {
            double lps[3];
            seed_lps(g, b->seed, lps);
            st = tt_error(ctx, TT_ERR_NOT_FOUND,
                          "extract: no arterial contrast: the most tubular bright structure (LPS "
                          "%.1f, %.1f, %.1f mm) reads %.0f HU (median of its lumen), below the %.0f "
                          "HU floor of contrast-enhanced blood; the study has no arterial contrast "
                          "(--lumen-low/--lumen-high force a run)", lps[0], lps[1], lps[2],
                          (double)med, o->enhancement_floor_hu);
            b->seed = SIZE_MAX;
        }
        break;
    }
    tt_free(ctx, exclude);
    if (st != TT_OK)
        return st;
    if (b->seed == SIZE_MAX) {
        if (stats->candidates_refused)
            return tt_error(ctx, TT_ERR_NOT_FOUND,
                            "extract: no arterial contrast: the %zu most tubular structures "
                            "above %.0f HU are bone (reading up to %.0f HU, not a homogeneous "
                            "lumen) and the soft tissue and blood around them read %.0f HU; the "
                            "study has no contrast-enhanced vessel (--lumen-low/--lumen-high "
                            "force a run)",
                            stats->candidates_refused, (double)low_auto, (double)worst,
                            stats->tissue_value);
        return tt_error(ctx, TT_ERR_NOT_FOUND,
                        ct ? "extract: no voxel between %.0f and %.0f HU: no contrast-filled vessel"
                           : "extract: no voxel between %.4g and %.4g: no bright vessel",
                        (double)b->low, (double)b->high);
    }
    return TT_OK;
}
