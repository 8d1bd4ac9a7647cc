/* The automatic seed (extract_internal.h): a voxel of the widest bright tube
 * of the study, found on Hessian objectness (ITK) of a block-averaged copy;
 * without vesselness the largest bright component. */
#include "extract_internal.h"
#include "itk_filters.h"

#include <math.h>
#include <string.h>

static double hmin_of(const double s[3]) { return fmin(s[0], fmin(s[1], s[2])); }

/* Whether a 26-neighbour of voxel (x, y, z) is brighter than top (bone:
 * tt_lumen_blocked_ keeps growth away from it). */
static int near_above(const tt_grid_ *g, const float *f, size_t x, size_t y, size_t z, float top)
{
    for (long dz = -1; dz <= 1; ++dz)
        for (long dy = -1; dy <= 1; ++dy)
            for (long dx = -1; dx <= 1; ++dx) {
                long xx = (long)x + dx, yy = (long)y + dy, zz = (long)z + dz;
                if (xx < 0 || yy < 0 || zz < 0 || xx >= (long)g->dim[0] ||
                    yy >= (long)g->dim[1] || zz >= (long)g->dim[2])
                    continue;
                if (f[tt_grid_index_(g, (size_t)xx, (size_t)yy, (size_t)zz)] > top)
                    return 1;
            }
    return 0;
}

/* The least value of block j (s^3 voxels of g) of the block grid d. */
static float block_min(const tt_grid_ *g, const float *f, size_t s, const size_t d[3], size_t j)
{
    size_t bx = j % d[0], by = (j / d[0]) % d[1], bz = j / (d[0] * d[1]);
    float m = INFINITY;
    for (size_t z = bz * s; z < (bz + 1) * s && z < g->dim[2]; ++z)
        for (size_t y = by * s; y < (by + 1) * s && y < g->dim[1]; ++y)
            for (size_t x = bx * s; x < (bx + 1) * s && x < g->dim[0]; ++x)
                m = fminf(m, f[tt_grid_index_(g, x, y, z)]);
    return m;
}

/* The automatic seed: a voxel of the widest bright tube (the aorta of a chest
 * or abdomen CTA, the portal root of a liver tree).  Multi-scale Hessian
 * objectness (ITK) with its best scale on a block-averaged copy of the box
 * (at most 250 k voxels, so a whole study stays fast).  A strong tube voxel
 * (objectness >= 0.5, in the window low..high) is wide when its best scale is
 * at least half the widest well-supported one (the largest scale below the
 * top that >= 5 strong voxels hold); the top scale is left out: a structure
 * that answers there is as wide as the range or wider (heart chambers, whose
 * objectness at that scale is as high as a tube's: Frangi's blob term does
 * not tell them at 4.5 mm blocks).  The wide voxels are split into
 * 6-connected clusters and the one with the largest sum of objectness x
 * scale^2 (a tube's cross-section along its length) wins.  Of its blocks
 * with at least half its largest objectness x scale^2, the one whose least
 * voxel is brightest is taken (wholly inside the lumen: not at the wall nor
 * in a poorly enhanced layer, and calcium or noise spikes do not raise a
 * minimum as they raise a mean), and in it the brightest voxel growth may
 * start from (not next to a voxel above the window, whose top tt_extract
 * raises to the seed + 300 HU as for a given seed).  (Scored by the sum of
 * objectness over bright components, the pulmonary tree won a chest CTA:
 * more tube length.)  Without a wide voxel the bright components are the
 * clusters.  Returns SIZE_MAX when there is no bright voxel. */
#define SEED_SCALES 8 /* vesselness scales of the automatic seed, logarithmic */
typedef struct cluster_ {
    double score;
    size_t start, arg;
} cluster_;

static int cmp_cluster(const void *a, const void *b)
{
    double x = ((const cluster_ *)a)->score, y = ((const cluster_ *)b)->score;
    return (x < y) - (x > y); /* descending */
}

/* Among the blocks of the cluster holding block `start` (state 1) with at
 * least half the cluster's largest objectness x scale^2 (at arg), the one
 * whose least voxel is brightest: all lumen (no wall, no poorly enhanced
 * layer), and spikes (calcium, noise) do not raise it.  Marks the cluster
 * 3; returns the block. */
static size_t widest_block(const tt_grid_ *g, const float *f, const tt_grid_ *gd, size_t s,
                           const size_t d[3], const float *ves, const float *sig,
                           uint8_t *state, size_t *q, size_t start, size_t arg)
{
    const double wmax = (double)ves[arg] * sig[arg] * sig[arg];
    size_t best = arg;
    float best_min = block_min(g, f, s, d, best);
    size_t h = 0, tl = 0;
    q[tl++] = start;
    state[start] = 3;
    while (h < tl) {
        size_t i = q[h++];
        if ((double)ves[i] * sig[i] * sig[i] >= 0.5 * wmax) {
            float m = block_min(g, f, s, d, i);
            if (m > best_min) {
                best_min = m;
                best = i;
            }
        }
        size_t nb[6];
        int k = tt_grid_neighbours6_(gd, i, nb);
        for (int m = 0; m < k; ++m)
            if (state[nb[m]] == 1) {
                state[nb[m]] = 3;
                q[tl++] = nb[m];
            }
    }
    return best;
}

/* Block `best` back to full resolution: its brightest voxel in the window
 * that growth may start from (not next to a voxel above the window, whose
 * top tt_extract raises to the seed + 300 HU as for a given seed), else
 * its brightest in the window; SIZE_MAX when none. */
static size_t block_voxel(const tt_grid_ *g, const float *f, size_t s, const size_t d[3],
                          size_t best, float low, float high, const tt_extract_options *o)
{
    size_t bx = best % d[0], by = (best / d[0]) % d[1], bz = best / (d[0] * d[1]);
    size_t fb = SIZE_MAX, any = SIZE_MAX; /* any: the brightest, next to bone or not */
    for (size_t z = bz * s; z < (bz + 1) * s && z < g->dim[2]; ++z)
        for (size_t y = by * s; y < (by + 1) * s && y < g->dim[1]; ++y)
            for (size_t x = bx * s; x < (bx + 1) * s && x < g->dim[0]; ++x) {
                size_t i = tt_grid_index_(g, x, y, z);
                if (!(f[i] >= low && f[i] <= high))
                    continue;
                float top_i = isfinite(o->lumen_high_hu) ? high : fmaxf(high, f[i] + 300.0f);
                if (any == SIZE_MAX || f[i] > f[any])
                    any = i;
                if ((fb == SIZE_MAX || f[i] > f[fb]) && !near_above(g, f, x, y, z, top_i))
                    fb = i;
            }
    return fb != SIZE_MAX ? fb : any;
}

/* The worker of tt_seed_tubular_ and tt_seed_tubular_list_: up to max
 * seeds, one per cluster, best cluster first, with their scores. */
static size_t seed_tubular(tt_context *ctx, const tt_grid_ *g, const float *f, float low,
                           float high, double gamma, const uint8_t *exclude,
                           const tt_extract_options *o, tt_extract_stats *stats, tt_status *st,
                           size_t *out, double *out_score, size_t max)
{
    const size_t n = tt_grid_count_(g);
    size_t s = 1;
    while (n / (s * s * s) > 250000)
        ++s;
    size_t d[3];
    double sp[3];
    for (int a = 0; a < 3; ++a) {
        d[a] = (g->dim[a] + s - 1) / s;
        sp[a] = g->spacing[a] * (double)s;
    }
    const size_t nd = d[0] * d[1] * d[2];
    float *v = tt_calloc(ctx, nd, sizeof *v), *ves = tt_alloc(ctx, nd * sizeof *ves);
    float *sig = tt_alloc(ctx, nd * sizeof *sig);
    uint8_t *state = tt_alloc(ctx, nd);
    size_t *q = tt_alloc(ctx, nd * sizeof *q), *cnt = tt_calloc(ctx, nd, sizeof *cnt);
    cluster_ *cl = NULL;
    size_t ncl = 0, cap = 0, nout = 0;
    *st = TT_OK;
    if (!v || !ves || !sig || !state || !q || !cnt) {
        *st = tt_error(ctx, TT_ERR_NOMEM, "automatic seed: out of memory for the vesselness copy");
        goto done;
    }
    for (size_t z = 0; z < g->dim[2]; ++z)
        for (size_t y = 0; y < g->dim[1]; ++y)
            for (size_t x = 0; x < g->dim[0]; ++x) {
                size_t j = x / s + d[0] * (y / s + d[1] * (z / s));
                v[j] += f[tt_grid_index_(g, x, y, z)];
                cnt[j]++;
            }
    for (size_t j = 0; j < nd; ++j)
        v[j] /= (float)(cnt[j] ? cnt[j] : 1);
    double t = tt_now_();
    tt_itk_vesselness_params vp;
    vp.sigma_min_mm = fmax(o->radius_min_mm, 0.5 * hmin_of(sp)) * 0.70710678118654752;
    vp.sigma_max_mm = fmax(o->radius_max_mm * 0.70710678118654752, vp.sigma_min_mm);
    vp.steps = SEED_SCALES;
    vp.alpha = 0.5;
    vp.beta = 0.5;
    vp.gamma = gamma; /* CT: 50 HU (Hessian norms of contrast vessels are tens to
                         hundreds); other units: scaled to the study's contrast */
    vp.threads = o->threads;
    char err[512];
    int r_ = tt_itk_vesselness(v, d, sp, &vp, ves, sig, err, sizeof err);
    if (r_ != 0) {
        *st = tt_error(ctx, r_ == TT_ADAPTER_NOMEM ? TT_ERR_NOMEM : TT_ERR_INTERNAL,
                       "vesselness filter failed: %s", err);
        goto done;
    }
    stats->seconds_vesselness += tt_now_() - t;
    tt_grid_ gd = *g;
    memcpy(gd.dim, d, sizeof d);
    memcpy(gd.spacing, sp, sizeof sp);
    tt_lumen_blocked_(&gd, v, low, high, state);
    if (exclude) /* blocks holding an excluded voxel (a candidate refused before) */
        for (size_t z = 0; z < g->dim[2]; ++z)
            for (size_t y = 0; y < g->dim[1]; ++y)
                for (size_t x = 0; x < g->dim[0]; ++x)
                    if (exclude[tt_grid_index_(g, x, y, z)])
                        state[x / s + d[0] * (y / s + d[1] * (z / s))] = 2;
    /* the widest well-supported scale below the top */
    const double ratio = vp.sigma_max_mm > vp.sigma_min_mm * 1.0001
                             ? pow(vp.sigma_max_mm / vp.sigma_min_mm, 1.0 / (SEED_SCALES - 1))
                             : 1.0;
    const float top = ratio > 1.0 ? (float)(vp.sigma_max_mm / sqrt(ratio)) : INFINITY;
    size_t support[SEED_SCALES] = {0};
    for (size_t i = 0; i < nd; ++i)
        if (!state[i] && ves[i] >= 0.5f && sig[i] < top && ratio > 1.0) {
            long l = lround(log(sig[i] / vp.sigma_min_mm) / log(ratio));
            support[l < 0 ? 0 : l >= SEED_SCALES ? SEED_SCALES - 1 : l]++;
        }
    float wide = -1.0f; /* -1: no wide voxel, the bright components are the clusters */
    for (int l = SEED_SCALES - 1; l >= 0 && wide < 0; --l)
        if (support[l] >= 5)
            wide = max > 1 ? 0.0f /* every tree: tubes of any width */
                           : (float)(0.5 * vp.sigma_min_mm * pow(ratio, l));
    for (size_t i = 0; i < nd; ++i)
        if (!state[i] && wide >= 0 && !(ves[i] >= 0.5f && sig[i] >= wide && sig[i] < top))
            state[i] = 2;
    for (size_t s0 = 0; s0 < nd; ++s0) {
        if (state[s0])
            continue;
        size_t h = 0, tl = 0, arg = s0;
        double score = 0;
        q[tl++] = s0;
        state[s0] = 1;
        while (h < tl) {
            size_t i = q[h++];
            double w = (double)ves[i] * sig[i] * sig[i];
            score += w;
            if (w > (double)ves[arg] * sig[arg] * sig[arg])
                arg = i;
            size_t nb[6];
            int k = tt_grid_neighbours6_(&gd, i, nb);
            for (int m = 0; m < k; ++m)
                if (!state[nb[m]]) {
                    state[nb[m]] = 1;
                    q[tl++] = nb[m];
                }
        }
        if (!(score > 0))
            continue;
        if (ncl == cap) {
            size_t nc = cap ? 2 * cap : 64;
            cluster_ *grown = tt_realloc(ctx, cl, nc * sizeof *cl);
            if (!grown) {
                *st = tt_error(ctx, TT_ERR_NOMEM, "automatic seed: out of memory for the clusters");
                goto done;
            }
            cl = grown;
            cap = nc;
        }
        cl[ncl++] = (cluster_){score, s0, arg};
    }
    if (ncl)
        qsort(cl, ncl, sizeof *cl, cmp_cluster);
    for (size_t c = 0; c < ncl && nout < max; ++c) {
        size_t b = widest_block(g, f, &gd, s, d, ves, sig, state, q, cl[c].start, cl[c].arg);
        size_t vox = block_voxel(g, f, s, d, b, low, high, o);
        if (vox == SIZE_MAX)
            continue;
        out[nout] = vox;
        if (out_score)
            out_score[nout] = cl[c].score;
        nout++;
    }
done:
    tt_free(ctx, v);
    tt_free(ctx, ves);
    tt_free(ctx, sig);
    tt_free(ctx, state);
    tt_free(ctx, q);
    tt_free(ctx, cnt);
    tt_free(ctx, cl);
    return nout;
}

size_t tt_seed_tubular_(tt_context *ctx, const tt_grid_ *g, const float *f, float low,
                        float high, double gamma, const uint8_t *exclude,
                        const tt_extract_options *o, tt_extract_stats *stats, tt_status *st)
{
    size_t seed = SIZE_MAX;
    return seed_tubular(ctx, g, f, low, high, gamma, exclude, o, stats, st, &seed, NULL, 1) ? seed
                                                                                           : SIZE_MAX;
}

size_t tt_seed_tubular_list_(tt_context *ctx, const tt_grid_ *g, const float *f, float low,
                             float high, double gamma, const tt_extract_options *o,
                             tt_extract_stats *stats, size_t *seeds, double *scores, size_t max,
                             tt_status *st)
{
    return seed_tubular(ctx, g, f, low, high, gamma, NULL, o, stats, st, seeds, scores, max);
}

/* Largest 6-connected component of the voxels growth may enter
 * (tt_lumen_blocked_); returns one of its voxels or SIZE_MAX. */
size_t tt_seed_largest_component_(tt_context *ctx, const tt_grid_ *g, const float *f, float low,
                                  float high, size_t *size)
{
    const size_t n = tt_grid_count_(g);
    uint8_t *seen = tt_alloc(ctx, n);
    size_t *q = tt_alloc(ctx, n * sizeof *q);
    size_t best = SIZE_MAX, best_size = 0;
    if (!seen || !q)
        goto done;
    tt_lumen_blocked_(g, f, low, high, seen);
    for (size_t s = 0; s < n; ++s) {
        if (seen[s])
            continue;
        size_t head = 0, tail = 0;
        q[tail++] = s;
        seen[s] = 1;
        while (head < tail) {
            size_t i = q[head++];
            size_t nb[6];
            int k = tt_grid_neighbours6_(g, i, nb);
            for (int m = 0; m < k; ++m)
                if (!seen[nb[m]]) {
                    seen[nb[m]] = 1;
                    q[tail++] = nb[m];
                }
        }
        if (tail > best_size) {
            best_size = tail;
            best = s;
        }
    }
done:
    tt_free(ctx, seen);
    tt_free(ctx, q);
    *size = best_size;
    return best;
}
