/* Leaks through a neck (extract_internal.h): where the grown lumen has run
 * into a neighbour of similar brightness that touches the vessel (a vein
 * alongside an artery, a chamber or organ met side-on), the union is two
 * tubes joined by a waist much narrower than either.
 *
 * At each scale rho, from 0.6 of the lumen's deepest radius down to 0.6 of
 * the vessel's radius at the seed (steps of 1.5, not below 1.5 voxels), the
 * lumen's distance map (inside positive, mm) is cut at rho; each
 * 26-connected piece of the deeper core (at least 8 voxels) is a label, and
 * every lumen voxel goes to the label that reaches it first (geodesic
 * breadth-first growth from all cores at once, 6-connected, inside the
 * lumen).  Two labels that meet are one vessel when the deepest voxel pair
 * where they touch is at least NECK_RATIO of the smaller of their two peak
 * radii (a tube whose radius wavers around rho, or a branch's mouth);
 * labels joined so to the seed's are kept, the rest (a waist narrower than
 * that: a neighbour touching the vessel) leave the lumen as their core's
 * tube (core and peak radius around it: the vessel's branches that the
 * neighbour's growth reached first stay), counted and reported.
 * Known limit: a dissection's two channels meet through fenestrations the
 * same way, so on a CT with the outer wall (extract.c) it is not called. */
#include "extract_internal.h"
#include "itk_filters.h"

#include <string.h>

#define NECK_RATIO 0.6   /* waist / smaller peak radius below this: a neck   */
#define RHO_SHARE 0.6    /* core depth: this share of the seed's radius       */
#define MAX_LABELS 1024  /* more core pieces than this: not cut (too noisy)    */
#define MIN_CORE 8       /* core pieces smaller than this are not labels      */

static uint32_t find(uint32_t *parent, uint32_t a)
{
    while (parent[a] != a)
        a = parent[a] = parent[parent[a]];
    return a;
}

/* Labels of the core pieces (dist > rho, 26-connected, >= MIN_CORE voxels)
 * in lab (0: none), their peak radii in peak[1..]; returns the count, or
 * 0 on too many; q: n-sized work queue. */
static uint32_t label_cores(const tt_grid_ *g, const float *dist, float rho, uint32_t *lab,
                            size_t *q, float *peak)
{
    const size_t n = tt_grid_count_(g), nx = g->dim[0], ny = g->dim[1], nz = g->dim[2];
    uint32_t nl = 0;
    for (size_t s = 0; s < n; ++s) {
        if (!(dist[s] > rho) || lab[s])
            continue;
        if (nl + 1 >= MAX_LABELS)
            return 0;
        uint32_t id = ++nl;
        size_t h = 0, t = 0;
        q[t++] = s;
        lab[s] = id;
        float pk = dist[s];
        while (h < t) {
            size_t i = q[h++];
            long x = (long)(i % nx), y = (long)((i / nx) % ny), z = (long)(i / (nx * ny));
            for (int dz = -1; dz <= 1; ++dz)
                for (int dy = -1; dy <= 1; ++dy)
                    for (int dx = -1; dx <= 1; ++dx) {
                        long u = x + dx, v = y + dy, w = z + dz;
                        if (u < 0 || v < 0 || w < 0 || u >= (long)nx || v >= (long)ny ||
                            w >= (long)nz)
                            continue;
                        size_t j = (size_t)u + nx * ((size_t)v + ny * (size_t)w);
                        if (!lab[j] && dist[j] > rho) {
                            lab[j] = id;
                            q[t++] = j;
                            if (dist[j] > pk)
                                pk = dist[j];
                        }
                    }
        }
        peak[id] = pk;
        if (t < MIN_CORE) { /* too small to be a label: claimed by growth */
            for (size_t k = 0; k < t; ++k)
                lab[q[k]] = 0;
            --nl;
        }
    }
    return nl;
}

/* Work buffers of the cut. */
typedef struct neck_work_ {
    const tt_grid_ *g;
    const float *dist; /* the lumen's distance map (inside positive, mm) */
    float *dist2;      /* a second distance map (the cut cores)         */
    uint32_t *lab;
    size_t *q;
    float *peak, *meet;
    uint8_t *core;
    int threads;
} neck_work_;

/* One scale: cores deeper than rho, labels grown over the lumen, labels
 * joined where they touch deep enough; those not joined to the seed's
 * label leave the lumen (their core's tube).  Adds to *cut and *necks. */
static tt_status cut_level(tt_context *ctx, neck_work_ *w, uint8_t *lumen, const size_t *seeds,
                           size_t nseeds, float rho,
                           size_t *cut_voxels, size_t *necks)
{
    const tt_grid_ *g = w->g;
    const size_t n = tt_grid_count_(g);
    const float *dist = w->dist;
    uint32_t *lab = w->lab, parent[MAX_LABELS];
    memset(lab, 0, n * sizeof *lab);
    uint32_t nl = label_cores(g, dist, rho, lab, w->q, w->peak);
    if (nl < 2)
        return TT_OK;
    /* every lumen voxel to the first core that reaches it */
    size_t h = 0, t = 0;
    for (size_t i = 0; i < n; ++i)
        if (lab[i])
            w->q[t++] = i;
    while (h < t) {
        size_t i = w->q[h++], nb[6];
        int k = tt_grid_neighbours6_(g, i, nb);
        for (int e = 0; e < k; ++e)
            if (lumen[nb[e]] && !lab[nb[e]]) {
                lab[nb[e]] = lab[i];
                w->q[t++] = nb[e];
            }
    }
    if (!lab[seeds[0]])
        return TT_OK;
    /* where labels touch: the deepest touching pair */
    size_t m = (size_t)nl + 1;
    float *meet = w->meet;
    memset(meet, 0, m * m * sizeof *meet);
    for (size_t i = 0; i < n; ++i) {
        if (!lab[i] || !lumen[i])
            continue;
        size_t nb[6];
        int k = tt_grid_neighbours6_(g, i, nb);
        for (int e = 0; e < k; ++e) {
            uint32_t a = lab[i], b = lab[nb[e]];
            if (!b || a == b || !lumen[nb[e]])
                continue;
            float d = fminf(dist[i], dist[nb[e]]);
            if (d > meet[a * m + b])
                meet[a * m + b] = meet[b * m + a] = d;
        }
    }
    for (uint32_t a = 0; a <= nl; ++a)
        parent[a] = a;
    for (uint32_t a = 1; a <= nl; ++a)
        for (uint32_t b = a + 1; b <= nl; ++b)
            if (meet[a * m + b] > 0 &&
                meet[a * m + b] >= NECK_RATIO * fminf(w->peak[a], w->peak[b]))
                parent[find(parent, a)] = find(parent, b);
    /* kept: the labels joined to any seed's (every tree of the study) */
    uint8_t cut[MAX_LABELS], kept[MAX_LABELS];
    memset(kept, 0, sizeof kept);
    for (size_t k = 0; k < nseeds; ++k)
        if (seeds[k] < n && lab[seeds[k]])
            kept[find(parent, lab[seeds[k]])] = 1;
    size_t nc = 0;
    float deep_cut = 0;
    for (uint32_t a = 1; a <= nl; ++a) {
        cut[a] = !kept[find(parent, a)];
        nc += cut[a];
    }
    if (!nc)
        return TT_OK;
    for (size_t i = 0; i < n; ++i) {
        w->core[i] = lab[i] && cut[lab[i]] && dist[i] > rho;
        if (w->core[i] && dist[i] > deep_cut)
            deep_cut = dist[i];
    }
    char err[512];
    int r_ = tt_itk_signed_distance(w->core, g->dim, g->spacing, w->threads, w->dist2, err,
                                    sizeof err);
    if (r_ != 0)
        return tt_error(ctx, r_ == TT_ADAPTER_NOMEM ? TT_ERR_NOMEM : TT_ERR_INTERNAL,
                        "ITK signed Maurer distance failed: %s", err);
    /* the cut neighbour is its core's tube (the core and its peak radius
     * around it); a branch of the vessel that the neighbour's growth reached
     * first, beyond that tube, stays */
    double hmin = fmin(g->spacing[0], fmin(g->spacing[1], g->spacing[2]));
    size_t before = *cut_voxels;
    for (size_t i = 0; i < n; ++i)
        if (lumen[i] && lab[i] && cut[lab[i]] && w->dist2[i] > -(deep_cut + hmin)) {
            lumen[i] = 0;
            ++*cut_voxels;
        }
    if (*cut_voxels > before)
        *necks += nc;
    return TT_OK;
}

tt_status tt_lumen_cut_necks_(tt_context *ctx, const tt_grid_ *g, uint8_t *lumen,
                              const size_t *seeds, size_t nseeds, int threads, size_t *voxels,
                              size_t *cut_voxels, size_t *necks)
{
    const size_t n = tt_grid_count_(g);
    const size_t seed = nseeds ? seeds[0] : n;
    *cut_voxels = 0;
    *necks = 0;
    if (seed >= n || !lumen[seed])
        return TT_OK;
    neck_work_ w;
    memset(&w, 0, sizeof w);
    w.g = g;
    w.threads = threads;
    float *dist = tt_alloc(ctx, n * sizeof *dist);
    w.dist = dist;
    w.dist2 = tt_alloc(ctx, n * sizeof *w.dist2);
    w.lab = tt_alloc(ctx, n * sizeof *w.lab);
    w.q = tt_alloc(ctx, n * sizeof *w.q);
    w.core = tt_alloc(ctx, n);
    w.peak = tt_alloc(ctx, MAX_LABELS * sizeof *w.peak);
    w.meet = tt_alloc(ctx, (size_t)MAX_LABELS * MAX_LABELS * sizeof *w.meet);
    tt_status st = TT_OK;
    char err[512];
    if (!dist || !w.dist2 || !w.lab || !w.q || !w.core || !w.peak || !w.meet) {
        st = tt_error(ctx, TT_ERR_NOMEM, "lumen: out of memory for the neck cut");
        goto done;
    }
    int r_ = tt_itk_signed_distance(lumen, g->dim, g->spacing, threads, dist, err, sizeof err);
    if (r_ != 0) {
        st = tt_error(ctx, r_ == TT_ADAPTER_NOMEM ? TT_ERR_NOMEM : TT_ERR_INTERNAL,
                      "ITK signed Maurer distance failed: %s", err);
        goto done;
    }
    /* scales: from the deepest vessel down to the one at the seed */
    float top = 0, at_seed = 0;
    size_t sx = seed % g->dim[0], sy = (seed / g->dim[0]) % g->dim[1],
           sz = seed / (g->dim[0] * g->dim[1]);
    for (size_t i = 0; i < n; ++i)
        top = fmaxf(top, dist[i]);
    for (long dz = -2; dz <= 2; ++dz)
        for (long dy = -2; dy <= 2; ++dy)
            for (long dx = -2; dx <= 2; ++dx) {
                long u = (long)sx + dx, v = (long)sy + dy, z = (long)sz + dz;
                if (u < 0 || v < 0 || z < 0 || u >= (long)g->dim[0] || v >= (long)g->dim[1] ||
                    z >= (long)g->dim[2])
                    continue;
                size_t j = tt_grid_index_(g, (size_t)u, (size_t)v, (size_t)z);
                if (lumen[j])
                    at_seed = fmaxf(at_seed, dist[j]);
            }
    double hmin = fmin(g->spacing[0], fmin(g->spacing[1], g->spacing[2]));
    float floor_rho = fmaxf((float)(RHO_SHARE * at_seed), (float)(1.5 * hmin));
    for (float rho = (float)(RHO_SHARE * top); rho >= floor_rho && st == TT_OK; rho /= 1.5f)
        st = cut_level(ctx, &w, lumen, seeds, nseeds, rho, cut_voxels, necks);
    if (st != TT_OK || !*necks)
        goto done;
    /* what the cut left unconnected to every seed goes too */
    size_t left = 0;
    st = tt_lumen_keep_components_(ctx, g, lumen, seeds, nseeds, &left);
    if (st == TT_OK) {
        *cut_voxels = *voxels > left ? *voxels - left : *cut_voxels;
        *voxels = left;
        tt_warn(ctx, "extract: lumen leak cut: %zu voxels beyond %zu waist%s narrower than %.0f %% "
                "of the vessels on either side (a vein, organ or chamber touching the vessel, "
                "%.1f mm deep at the seed) left the lumen", *cut_voxels, *necks,
                *necks == 1 ? "" : "s", 100.0 * NECK_RATIO, (double)at_seed);
    }
done:
    tt_free(ctx, dist);
    tt_free(ctx, w.dist2);
    tt_free(ctx, w.lab);
    tt_free(ctx, w.q);
    tt_free(ctx, w.core);
    tt_free(ctx, w.peak);
    tt_free(ctx, w.meet);
    return st;
}
