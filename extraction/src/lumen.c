/* The vessel lumen: region growing on HU from a seed (extract_internal.h).
 *
 * Growth is 6-connected over voxels with low <= HU <= high.  Voxels brighter
 * than `high` are bone (or calcium): they and their 26-neighbours (the
 * partial-volume shell around bone, which has vessel-like HU) block growth.
 * Leak guard: growth proceeds in breadth-first fronts; a connected piece of
 * a front that is much wider than a vessel cross-section of max_radius_mm
 * (growth has spilled into a chamber or organ) is not expanded further,
 * and counted. */
#include "extract_internal.h"

#include <math.h>
#include <string.h>

float tt_otsu_(const float *f, size_t n, float lo, float hi)
{
    enum { BINS = 256 };
    double hist[BINS] = {0};
    double w = (hi - lo) / BINS;
    size_t total = 0;
    for (size_t i = 0; i < n; ++i) {
        float v = f[i];
        if (!(v >= lo && v < hi))
            continue;
        int b = (int)((v - lo) / w);
        if (b >= BINS)
            b = BINS - 1;
        hist[b] += 1;
        total++;
    }
    if (total == 0)
        return 0.5f * (lo + hi);
    double sum = 0;
    for (int b = 0; b < BINS; ++b)
        sum += b * hist[b];
    double w0 = 0, s0 = 0, best = -1;
    int bt = BINS / 2;
    for (int b = 0; b < BINS; ++b) {
        w0 += hist[b];
        s0 += b * hist[b];
        double w1 = (double)total - w0;
        if (w0 <= 0 || w1 <= 0)
            continue;
        double m0 = s0 / w0, m1 = (sum - s0) / w1;
        double between = w0 * w1 * (m0 - m1) * (m0 - m1);
        if (between > best) {
            best = between;
            bt = b;
        }
    }
    return lo + (float)((bt + 1) * w);
}

void tt_lumen_blocked_(const tt_grid_ *g, const float *f, float low, float high, uint8_t *state)
{
    const size_t n = tt_grid_count_(g);
    const size_t nx = g->dim[0], ny = g->dim[1], nz = g->dim[2];
    /* state: 0 free, 1 lumen, 2 blocked (bone or its shell, or out of window) */
    /* every voxel written: callers may pass uninitialised memory (valgrind
     * found tubular_seed's state read before it was set) */
    for (size_t i = 0; i < n; ++i)
        state[i] = f[i] >= low && f[i] <= high ? 0 : 2;
    for (size_t z = 0; z < nz; ++z)
        for (size_t y = 0; y < ny; ++y)
            for (size_t x = 0; x < nx; ++x) {
                size_t i = tt_grid_index_(g, x, y, z);
                if (!(f[i] > high))
                    continue;
                for (int dz = -1; dz <= 1; ++dz)
                    for (int dy = -1; dy <= 1; ++dy)
                        for (int dx = -1; dx <= 1; ++dx) {
                            long xx = (long)x + dx, yy = (long)y + dy, zz = (long)z + dz;
                            if (xx < 0 || yy < 0 || zz < 0 || xx >= (long)nx || yy >= (long)ny ||
                                zz >= (long)nz)
                                continue;
                            state[tt_grid_index_(g, (size_t)xx, (size_t)yy, (size_t)zz)] = 2;
                        }
            }
}

tt_status tt_lumen_grow_(tt_context *ctx, const tt_grid_ *g, const float *f,
                         const tt_lumen_params_ *p, uint8_t *lumen, size_t *voxels, int *leaks)
{
    const size_t n = tt_grid_count_(g);
    const size_t nx = g->dim[0], ny = g->dim[1], nz = g->dim[2];
    memset(lumen, 0, n);
    *voxels = 0;
    *leaks = 0;
    tt_lumen_blocked_(g, f, p->low, p->high, lumen);
    if (p->seed >= n || lumen[p->seed] != 0) {
        for (size_t i = 0; i < n; ++i)
            lumen[i] = 0;
        return TT_ERR_NOT_FOUND; /* the caller words the message */
    }
    size_t cap = 1 << 16;
    size_t *cur = tt_alloc(ctx, cap * sizeof *cur), *next = tt_alloc(ctx, cap * sizeof *next);
    size_t cap_next = cap;
    if (!cur || !next) {
        tt_free(ctx, cur);
        tt_free(ctx, next);
        return tt_error(ctx, TT_ERR_NOMEM, "extract: out of memory");
    }
    double vmm = g->spacing[0] * g->spacing[1] * g->spacing[2];
    double hmin = fmin(g->spacing[0], fmin(g->spacing[1], g->spacing[2]));
    /* A connected piece of the breadth-first front through a tube of radius
     * R is about one cross-section, pi R^2 (6-connected growth puts one front
     * voxel per column); allow three of the widest vessel's. */
    size_t front_cap = p->max_radius_mm > 0
                           ? (size_t)(3.0 * M_PI * p->max_radius_mm * p->max_radius_mm * hmin / vmm) + 64
                           : SIZE_MAX;
    size_t nc = 0, nn = 0, total = 0, cap_comp = 0;
    size_t *comp = NULL;
    cur[nc++] = p->seed;
    lumen[p->seed] = 1;
    total = 1;
    const ptrdiff_t off[6] = {-1, 1, -(ptrdiff_t)nx, (ptrdiff_t)nx, -(ptrdiff_t)(nx * ny),
                              (ptrdiff_t)(nx * ny)};
    tt_status st = TT_OK;
    while (nc) {
        nn = 0;
        for (size_t k = 0; k < nc; ++k) {
            size_t i = cur[k];
            size_t x = i % nx, y = (i / nx) % ny, z = i / (nx * ny);
            for (int d = 0; d < 6; ++d) {
                if ((d == 0 && x == 0) || (d == 1 && x + 1 == nx) || (d == 2 && y == 0) ||
                    (d == 3 && y + 1 == ny) || (d == 4 && z == 0) || (d == 5 && z + 1 == nz))
                    continue;
                size_t j = (size_t)((ptrdiff_t)i + off[d]);
                if (lumen[j] != 0)
                    continue;
                lumen[j] = 3; /* in the new front */
                if (nn == cap_next) {
                    size_t *n2 = tt_realloc(ctx, next, 2 * cap_next * sizeof *n2);
                    if (!n2) {
                        st = tt_error(ctx, TT_ERR_NOMEM, "extract: out of memory");
                        goto done;
                    }
                    next = n2;
                    cap_next *= 2;
                }
                next[nn++] = j;
            }
        }
        total += nn;
        if (front_cap != SIZE_MAX && nn > front_cap) {
            /* Front guard, per connected piece of the front (26-connected):
             * a piece wider than a few cross-sections of the widest vessel
             * has entered a chamber or organ; it stays in the lumen but
             * grows no further. */
            if (nn > cap_comp) {
                size_t *c2 = tt_realloc(ctx, comp, nn * sizeof *c2);
                if (!c2) {
                    st = tt_error(ctx, TT_ERR_NOMEM, "extract: out of memory");
                    goto done;
                }
                comp = c2;
                cap_comp = nn;
            }
            for (size_t k = 0; k < nn; ++k) {
                size_t s0 = next[k];
                if (lumen[s0] != 3)
                    continue;
                size_t h = 0, t = 0;
                comp[t++] = s0;
                lumen[s0] = 4;
                while (h < t) {
                    size_t i = comp[h++];
                    long x = (long)(i % nx), y = (long)((i / nx) % ny), z = (long)(i / (nx * ny));
                    for (int dz = -1; dz <= 1; ++dz)
                        for (int dy = -1; dy <= 1; ++dy)
                            for (int dx = -1; dx <= 1; ++dx) {
                                long u = x + dx, v = y + dy, w = z + dz;
                                if (u < 0 || v < 0 || w < 0 || u >= (long)nx || v >= (long)ny ||
                                    w >= (long)nz)
                                    continue;
                                size_t j = (size_t)u + nx * ((size_t)v + ny * (size_t)w);
                                if (lumen[j] == 3) {
                                    lumen[j] = 4;
                                    comp[t++] = j;
                                }
                            }
                }
                int wide = t > front_cap;
                if (wide)
                    (*leaks)++;
                for (size_t m = 0; m < t; ++m)
                    lumen[comp[m]] = wide ? 5 : 6; /* 5: stop here, 6: grow on */
            }
            size_t w = 0;
            for (size_t k = 0; k < nn; ++k) {
                size_t i = next[k];
                if (lumen[i] == 6)
                    next[w++] = i;
                lumen[i] = 1;
            }
            nn = w;
        }
        for (size_t k = 0; k < nn; ++k)
            lumen[next[k]] = 1;
        size_t *t = cur;
        cur = next;
        next = t;
        size_t tc = cap;
        cap = cap_next;
        cap_next = tc;
        nc = nn;
    }
done:
    for (size_t i = 0; i < n; ++i)
        lumen[i] = lumen[i] == 1;
    *voxels = total;
    tt_free(ctx, comp);
    tt_free(ctx, cur);
    tt_free(ctx, next);
    return st;
}

tt_status tt_lumen_fill_holes_(tt_context *ctx, const tt_grid_ *g, uint8_t *lumen)
{
    const size_t n = tt_grid_count_(g);
    const size_t nx = g->dim[0], ny = g->dim[1], nz = g->dim[2];
    size_t *q = tt_alloc(ctx, (n ? n : 1) * sizeof *q);
    if (!q)
        return tt_error(ctx, TT_ERR_NOMEM, "extract: out of memory filling holes");
    size_t head = 0, tail = 0;
    /* mark background reachable from the border as 2 */
    for (size_t z = 0; z < nz; ++z)
        for (size_t y = 0; y < ny; ++y)
            for (size_t x = 0; x < nx; ++x) {
                if (!(x == 0 || y == 0 || z == 0 || x + 1 == nx || y + 1 == ny || z + 1 == nz))
                    continue;
                size_t i = tt_grid_index_(g, x, y, z);
                if (lumen[i] == 0) {
                    lumen[i] = 2;
                    q[tail++] = i;
                }
            }
    while (head < tail) {
        size_t i = q[head++];
        size_t nb[6];
        int k = tt_grid_neighbours6_(g, i, nb);
        for (int m = 0; m < k; ++m)
            if (lumen[nb[m]] == 0) {
                lumen[nb[m]] = 2;
                q[tail++] = nb[m];
            }
    }
    for (size_t i = 0; i < n; ++i)
        lumen[i] = lumen[i] != 2;
    tt_free(ctx, q);
    return TT_OK;
}

tt_status tt_lumen_keep_components_(tt_context *ctx, const tt_grid_ *g, uint8_t *mask,
                                    const size_t *seeds, size_t nseeds, size_t *voxels)
{
    const size_t n = tt_grid_count_(g);
    *voxels = 0;
    size_t *q = tt_alloc(ctx, n * sizeof *q);
    if (!q)
        return tt_error(ctx, TT_ERR_NOMEM, "lumen: out of memory keeping the seeds' components");
    size_t head = 0, tail = 0;
    for (size_t k = 0; k < nseeds; ++k)
        if (seeds[k] < n && mask[seeds[k]] == 1) {
            mask[seeds[k]] = 2;
            q[tail++] = seeds[k];
        }
    while (head < tail) {
        size_t i = q[head++];
        size_t nb[6];
        int k = tt_grid_neighbours6_(g, i, nb);
        for (int m = 0; m < k; ++m)
            if (mask[nb[m]] == 1) {
                mask[nb[m]] = 2;
                q[tail++] = nb[m];
            }
    }
    for (size_t i = 0; i < n; ++i)
        mask[i] = mask[i] == 2;
    *voxels = tail;
    tt_free(ctx, q);
    return TT_OK;
}

tt_status tt_lumen_keep_component_(tt_context *ctx, const tt_grid_ *g, uint8_t *mask, size_t seed,
                                   size_t *voxels)
{
    const size_t n = tt_grid_count_(g);
    *voxels = 0;
    if (seed >= n || !mask[seed]) {
        memset(mask, 0, n);
        return TT_OK;
    }
    return tt_lumen_keep_components_(ctx, g, mask, &seed, 1, voxels);
}
