/* Topology-preserving 3-D thinning of a binary mask to a curve skeleton
 * (26-connected foreground, 6-connected background), after Lee, Kashyap and
 * Chu (1994): six directional sub-iterations; in each, border points of that
 * direction that are simple and not line ends are collected, then deleted
 * one by one, each re-checked just before it goes, so topology is kept.
 *
 * Simple points are tested by Bertrand–Malandain topological numbers:
 * p is simple iff T26(p, X) = 1 and T6(p, complement) = 1, computed on the
 * 3x3x3 neighbourhood as 27-bit masks (no look-up table to get wrong). */
#include "extract_internal.h"

#include <string.h>

/* Bit i of a neighbourhood mask = voxel (dx,dy,dz) with i = (dx+1) + 3(dy+1) + 9(dz+1). */
static uint32_t adj26[27], adj6[27];
static uint32_t n18_mask, n6_mask;
static int tables_ready;

static void init_tables(void)
{
    if (tables_ready)
        return;
    for (int i = 0; i < 27; ++i) {
        int x = i % 3, y = (i / 3) % 3, z = i / 9;
        uint32_t a26 = 0, a6 = 0;
        for (int j = 0; j < 27; ++j) {
            int u = j % 3, v = (j / 3) % 3, w = j / 9;
            int dx = abs(u - x), dy = abs(v - y), dz = abs(w - z);
            if (j == i || dx > 1 || dy > 1 || dz > 1)
                continue;
            a26 |= 1u << j;
            if (dx + dy + dz == 1)
                a6 |= 1u << j;
        }
        adj26[i] = a26;
        adj6[i] = a6;
        int d = abs(x - 1) + abs(y - 1) + abs(z - 1);
        if (d == 1)
            n6_mask |= 1u << i;
        if (d == 1 || d == 2)
            n18_mask |= 1u << i;
    }
    tables_ready = 1; /* idempotent: racing initialisers write equal values */
}

/* Number of connected components of `set` (bits) under adjacency `adj`,
 * counting only components that contain a bit of `must` (all when must = ~0). */
static int components(uint32_t set, const uint32_t *adj, uint32_t must, int stop_at)
{
    int count = 0;
    while (set) {
        uint32_t comp = set & (~set + 1u); /* lowest bit */
        uint32_t frontier = comp;
        while (frontier) {
            uint32_t grow = 0;
            while (frontier) {
                int b = __builtin_ctz(frontier);
                frontier &= frontier - 1u;
                grow |= adj[b];
            }
            grow &= set & ~comp;
            comp |= grow;
            frontier = grow;
        }
        set &= ~comp;
        if (comp & must)
            if (++count >= stop_at)
                return count;
    }
    return count;
}

int tt_thin_is_simple_(uint32_t nb)
{
    init_tables();
    uint32_t fg = nb & ~(1u << 13);
    if (components(fg, adj26, ~0u, 2) != 1)
        return 0;
    uint32_t bg = ~nb & n18_mask;
    return components(bg, adj6, n6_mask, 2) == 1;
}

static uint32_t neighbourhood(const uint8_t *m, size_t i, const ptrdiff_t *off)
{
    uint32_t nb = 0;
    for (int b = 0; b < 27; ++b)
        if (m[(ptrdiff_t)i + off[b]])
            nb |= 1u << b;
    return nb;
}

static unsigned parity(size_t i, const size_t dim[3])
{
    size_t x = i % dim[0], y = (i / dim[0]) % dim[1], z = i / (dim[0] * dim[1]);
    return (unsigned)((x & 1) | (y & 1) << 1 | (z & 1) << 2);
}

/* Thin a padded grid (every voxel on the outer layer is 0) in place. */
static tt_status thin_padded(tt_context *ctx, const size_t dim[3], uint8_t *m, size_t *remaining)
{
    init_tables();
    const ptrdiff_t sx = 1, sy = (ptrdiff_t)dim[0], sz = (ptrdiff_t)(dim[0] * dim[1]);
    ptrdiff_t off[27];
    for (int b = 0; b < 27; ++b)
        off[b] = (b % 3 - 1) * sx + ((b / 3) % 3 - 1) * sy + (b / 9 - 1) * sz;
    const size_t n = dim[0] * dim[1] * dim[2];
    size_t count = 0;
    for (size_t i = 0; i < n; ++i)
        count += m[i] != 0;
    size_t *live = tt_alloc(ctx, (count ? count : 1) * sizeof *live);
    size_t *cand = tt_alloc(ctx, (count ? count : 1) * sizeof *cand);
    size_t *sorted = tt_alloc(ctx, (count ? count : 1) * sizeof *sorted);
    if (!live || !cand || !sorted) {
        tt_free(ctx, live);
        tt_free(ctx, cand);
        tt_free(ctx, sorted);
        return tt_error(ctx, TT_ERR_NOMEM, "thinning: out of memory for %zu voxels", count);
    }
    size_t nl = 0;
    for (size_t i = 0; i < n; ++i)
        if (m[i]) {
            m[i] = 1;
            live[nl++] = i;
        }
    /* The six border directions: the neighbour in that direction is background. */
    const int dir_bit[6] = {12, 14, 10, 16, 4, 22}; /* -x +x -y +y -z +z */
    int changed = 1;
    while (changed) {
        changed = 0;
        for (int d = 0; d < 6; ++d) {
            size_t nc = 0;
            const ptrdiff_t od = off[dir_bit[d]];
            for (size_t k = 0; k < nl; ++k) {
                size_t i = live[k];
                if (m[(ptrdiff_t)i + od])
                    continue;
                uint32_t nb = neighbourhood(m, i, off);
                if (__builtin_popcount(nb) <= 2) /* a line end (or isolated): keep */
                    continue;
                if (tt_thin_is_simple_(nb))
                    cand[nc++] = i;
            }
            /* Re-check in the order of the 8 parity classes of (x,y,z): voxels
             * of one class are never neighbours, so a 2-voxel-wide ribbon is
             * not eaten from one end by a chain of sequential deletions. */
            size_t nclass[9] = {0};
            for (size_t k = 0; k < nc; ++k)
                nclass[parity(cand[k], dim) + 1]++;
            for (int c = 0; c < 8; ++c)
                nclass[c + 1] += nclass[c];
            for (size_t k = 0; k < nc; ++k)
                sorted[nclass[parity(cand[k], dim)]++] = cand[k];
            for (size_t k = 0; k < nc; ++k) {
                size_t i = sorted[k];
                uint32_t nb = neighbourhood(m, i, off);
                if (__builtin_popcount(nb) > 2 && tt_thin_is_simple_(nb)) {
                    m[i] = 0;
                    changed = 1;
                }
            }
            if (nc) { /* compact the live list */
                size_t w = 0;
                for (size_t k = 0; k < nl; ++k)
                    if (m[live[k]])
                        live[w++] = live[k];
                nl = w;
            }
        }
    }
    tt_free(ctx, live);
    tt_free(ctx, cand);
    tt_free(ctx, sorted);
    if (remaining)
        *remaining = nl;
    return TT_OK;
}

tt_status tt_thin(tt_context *ctx, const size_t dim[3], uint8_t *mask, size_t *remaining)
{
    if (!dim || !mask)
        return tt_error(ctx, TT_ERR_USAGE, "tt_thin needs dim and mask");
    size_t lo[3] = {SIZE_MAX, SIZE_MAX, SIZE_MAX}, hi[3] = {0, 0, 0};
    int any = 0;
    for (size_t z = 0; z < dim[2]; ++z)
        for (size_t y = 0; y < dim[1]; ++y) {
            const uint8_t *row = mask + dim[0] * (y + dim[1] * z);
            for (size_t x = 0; x < dim[0]; ++x)
                if (row[x]) {
                    size_t p[3] = {x, y, z};
                    for (int a = 0; a < 3; ++a) {
                        if (p[a] < lo[a]) lo[a] = p[a];
                        if (p[a] > hi[a]) hi[a] = p[a];
                    }
                    any = 1;
                }
        }
    if (!any) {
        if (remaining)
            *remaining = 0;
        return TT_OK;
    }
    /* Work on the bounding box with one layer of background around it. */
    size_t pd[3];
    for (int a = 0; a < 3; ++a)
        pd[a] = hi[a] - lo[a] + 3;
    uint8_t *p = tt_calloc(ctx, pd[0] * pd[1], pd[2]);
    if (!p)
        return tt_error(ctx, TT_ERR_NOMEM, "thinning: out of memory for a %zux%zux%zu box",
                        pd[0], pd[1], pd[2]);
    for (size_t z = lo[2]; z <= hi[2]; ++z)
        for (size_t y = lo[1]; y <= hi[1]; ++y)
            for (size_t x = lo[0]; x <= hi[0]; ++x)
                p[(x - lo[0] + 1) + pd[0] * ((y - lo[1] + 1) + pd[1] * (z - lo[2] + 1))] =
                    mask[x + dim[0] * (y + dim[1] * z)] != 0;
    tt_status st = thin_padded(ctx, pd, p, remaining);
    if (st == TT_OK)
        for (size_t z = lo[2]; z <= hi[2]; ++z)
            for (size_t y = lo[1]; y <= hi[1]; ++y)
                for (size_t x = lo[0]; x <= hi[0]; ++x)
                    mask[x + dim[0] * (y + dim[1] * z)] =
                        p[(x - lo[0] + 1) + pd[0] * ((y - lo[1] + 1) + pd[1] * (z - lo[2] + 1))];
    tt_free(ctx, p);
    return st;
}
