/* Every tree (extract_internal.h): after the automatic seed's lumen, the
 * other bright tubular clusters of the study that do not connect to it (both
 * carotids and the vertebro-basilar system of a head MRA, two iliac systems
 * past an occlusion) are grown in the same band and added to the lumen, each
 * its own tree.  A cluster counts when its tube score (objectness x scale^2
 * summed over it) is at least TREE_SCORE_SHARE of the best cluster's; on a CT
 * its lumen must also be enhanced blood, not bone (the rules of the first
 * candidate, lumen_band.c), and enhanced like the first tree (SAME_BOLUS). */
#include "extract_internal.h"

#include <string.h>

#define TREE_SCORE_SHARE 0.05 /* smaller clusters are noise, calcium, a vein */
#define TREE_CANDIDATES 32    /* clusters looked at                          */
#define MORE_BONE_SHELL 0.3   /* as lumen_band.c's BONE_SHELL_MAX           */
#define MORE_HETERO 0.4       /* as lumen_band.c's HETERO_MAX               */
#define SAME_BOLUS 0.4        /* on a CT another arterial tree is enhanced by the
                                 same bolus: its lumen's height over the tissue
                                 within this share of the first tree's (a
                                 contrast phantom's occluded subtree: 0.12; the
                                 skull vertex beside a head CT's first
                                 candidate: 0.44) */

/* Whether the candidate lumen m (nv voxels) is bone or unenhanced on a CT. */
static tt_status refused_ct(tt_context *ctx, const tt_grid_ *g, const float *f, const uint8_t *m,
                            double floor_hu, double tissue, double first, int *refused)
{
    const size_t n = tt_grid_count_(g);
    float q[3], qi[3];
    double shell = 0, unused;
    tt_lumen_values_(g, f, m, INFINITY, q, &shell);
    tt_lumen_values_(g, f, m, fmaxf(700.0f, q[2] + 200.0f), q, &shell);
    uint8_t *inner = tt_alloc(ctx, n);
    if (!inner)
        return tt_error(ctx, TT_ERR_NOMEM, "automatic seed: out of memory for a tree's interior");
    for (size_t i = 0; i < n; ++i) {
        size_t nb[6];
        int k = tt_grid_neighbours6_(g, i, nb), all = m[i] && k == 6;
        for (int e = 0; e < k && all; ++e)
            all = m[nb[e]] != 0;
        inner[i] = (uint8_t)all;
    }
    tt_lumen_values_(g, f, inner, INFINITY, qi, &unused);
    tt_free(ctx, inner);
    if (!isfinite(qi[1]))
        memcpy(qi, q, sizeof q);
    double height = fmax((double)qi[1] - (isfinite(tissue) ? tissue : 50.0), 1e-6);
    double hetero = ((double)qi[2] - qi[0]) / height;
    double t = isfinite(tissue) ? tissue : 50.0, h1 = first - t, bolus = 0;
    if (isfinite(first) && h1 > 0)
        bolus = fabs(((double)q[1] - t) - h1) / h1;
    *refused = shell > MORE_BONE_SHELL || hetero > MORE_HETERO || !((double)q[1] >= floor_hu) ||
               bolus > SAME_BOLUS;
    return TT_OK;
}

tt_status tt_more_trees_(tt_context *ctx, const tt_grid_ *g, const float *f,
                         const tt_intensity_ *im, const tt_extract_options *o, float low,
                         float high, uint8_t *lumen, size_t *voxels, size_t *seeds,
                         size_t *nseeds, size_t max_seeds, tt_extract_stats *stats)
{
    const size_t n = tt_grid_count_(g);
    size_t limit = o->max_trees ? o->max_trees : max_seeds;
    if (limit > max_seeds)
        limit = max_seeds;
    if (*nseeds >= limit || !o->use_vesselness)
        return TT_OK;
    size_t cand[TREE_CANDIDATES];
    double score[TREE_CANDIDATES];
    tt_status st = TT_OK;
    size_t nc = tt_seed_tubular_list_(ctx, g, f, low, high, im->gamma, o, stats, cand, score,
                                      TREE_CANDIDATES, &st);
    if (st != TT_OK || nc == 0)
        return st;
    uint8_t *m = tt_alloc(ctx, n);
    if (!m)
        return tt_error(ctx, TT_ERR_NOMEM, "automatic seed: out of memory for another tree");
    for (size_t c = 0; c < nc && *nseeds < limit; ++c) {
        if (score[c] < TREE_SCORE_SHARE * score[0])
            break;
        if (lumen[cand[c]])
            continue;
        size_t nv = 0;
        int leaks = 0;
        tt_lumen_params_ lp = {low, high, cand[c], o->radius_max_mm};
        st = tt_lumen_grow_(ctx, g, f, &lp, m, &nv, &leaks);
        if (st == TT_ERR_NOT_FOUND) { /* its voxel is not in the band after all */
            st = TT_OK;
            continue;
        }
        if (st != TT_OK)
            break;
        int touches = 0;
        for (size_t i = 0; i < n && !touches; ++i)
            touches = m[i] && lumen[i];
        if (nv == 0 || touches)
            continue;
        if (im->modality == TT_MODALITY_CT) {
            int refused = 0;
            st = refused_ct(ctx, g, f, m, o->enhancement_floor_hu, stats->tissue_value,
                            stats->vessel_value, &refused);
            if (st != TT_OK)
                break;
            if (refused)
                continue;
        }
        for (size_t i = 0; i < n; ++i)
            lumen[i] |= m[i];
        *voxels += nv;
        seeds[(*nseeds)++] = cand[c];
    }
    tt_free(ctx, m);
    return st;
}
