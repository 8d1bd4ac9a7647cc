/* Skeleton voxels -> rooted branches (extract_internal.h).
 *
 * The 26-adjacency graph of the skeleton voxels is reduced to its maximum
 * spanning forest with edge weight = the smaller distance-map radius of its
 * ends (Kruskal): real cycles (touching vessels) lose their thinnest edge,
 * and the little triangles of 26-connected staircases vanish.  Each kept
 * tree is rooted (near the requested point, else at its widest end), leaf
 * branches shorter than spur_factor x the radius at their junction are
 * pruned in rounds, and the rest is cut into branches at the junctions.
 * Iterative throughout (explicit stacks, no recursion). */
#include "extract_internal.h"

#include <math.h>
#include <string.h>

typedef struct edge_ {
    uint32_t a, b;
    float w, len;
} edge_;

static int edge_cmp(const void *x, const void *y)
{
    const edge_ *p = x, *q = y;
    if (p->w != q->w)
        return p->w > q->w ? -1 : 1;
    if (p->len != q->len)
        return p->len < q->len ? -1 : 1;
    return 0;
}

static uint32_t find(uint32_t *uf, uint32_t x)
{
    while (uf[x] != x) {
        uf[x] = uf[uf[x]];
        x = uf[x];
    }
    return x;
}

void tt_branches_free_(tt_context *ctx, tt_branches_ *b)
{
    if (!b)
        return;
    tt_free(ctx, b->parent);
    tt_free(ctx, b->tree);
    tt_free(ctx, b->first);
    tt_free(ctx, b->count);
    tt_free(ctx, b->vox);
    memset(b, 0, sizeof *b);
}

static double step_mm(const tt_grid_ *g, size_t a, size_t b)
{
    long da[3] = {(long)(a % g->dim[0]) - (long)(b % g->dim[0]),
                  (long)((a / g->dim[0]) % g->dim[1]) - (long)((b / g->dim[0]) % g->dim[1]),
                  (long)(a / (g->dim[0] * g->dim[1])) - (long)(b / (g->dim[0] * g->dim[1]))};
    double d2 = 0;
    for (int ax = 0; ax < 3; ++ax)
        d2 += (double)(da[ax] * da[ax]) * g->spacing[ax] * g->spacing[ax];
    return sqrt(d2);
}

static uint32_t degree(const uint32_t *adj_start, const uint32_t *adj, const uint8_t *removed,
                       uint32_t u)
{
    uint32_t d = 0;
    for (uint32_t k = adj_start[u]; k < adj_start[u + 1]; ++k)
        d += !removed[adj[k]];
    return d;
}

/* Nearest live node of component c (any when c = UINT32_MAX) to ijk. */
static uint32_t nearest_node(const tt_grid_ *g, const size_t *vox, uint32_t n,
                             const uint8_t *removed, uint32_t c, const uint32_t *comp,
                             const double ijk[3])
{
    double best = INFINITY;
    uint32_t bu = 0;
    for (uint32_t u = 0; u < n; ++u) {
        if ((removed && removed[u]) || (c != UINT32_MAX && comp[u] != c))
            continue;
        size_t i = vox[u];
        double d[3] = {(double)(i % g->dim[0]) - ijk[0],
                       (double)((i / g->dim[0]) % g->dim[1]) - ijk[1],
                       (double)(i / (g->dim[0] * g->dim[1])) - ijk[2]};
        double dd = 0;
        for (int a = 0; a < 3; ++a)
            dd += d[a] * d[a] * g->spacing[a] * g->spacing[a];
        if (dd < best) {
            best = dd;
            bu = u;
        }
    }
    return bu;
}

static uint32_t widest_node(const float *dist, const size_t *vox, uint32_t n,
                            const uint32_t *comp, uint32_t c)
{
    float bw = -INFINITY;
    uint32_t bu = 0;
    for (uint32_t u = 0; u < n; ++u)
        if (comp[u] == c && dist[vox[u]] > bw) {
            bw = dist[vox[u]];
            bu = u;
        }
    return bu;
}

/* The widest live end (degree <= 1) of component c; any live node if none. */
static uint32_t widest_end(const uint32_t *adj_start, const uint32_t *adj, const uint8_t *removed,
                           const float *dist, const size_t *vox, uint32_t n, const uint32_t *comp,
                           uint32_t c)
{
    float bw = -INFINITY;
    uint32_t bu = UINT32_MAX;
    for (int pass = 0; pass < 2 && bu == UINT32_MAX; ++pass)
        for (uint32_t u = 0; u < n; ++u)
            if (comp[u] == c && !removed[u] && (pass || degree(adj_start, adj, removed, u) <= 1) &&
                dist[vox[u]] > bw) {
                bw = dist[vox[u]];
                bu = u;
            }
    return bu == UINT32_MAX ? 0 : bu;
}

/* The live end nearest to u by path (BFS); parent/order are scratch. */
static uint32_t nearest_end(const uint32_t *adj_start, const uint32_t *adj, const uint8_t *removed,
                            const float *dist, const size_t *vox, uint32_t u0, uint32_t *mark,
                            uint32_t *mark2, uint32_t *queue, uint32_t n)
{
    uint32_t first = UINT32_MAX;
    if (degree(adj_start, adj, removed, u0) <= 1)
        return u0;
    for (uint32_t u = 0; u < n; ++u)
        mark[u] = UINT32_MAX;
    size_t head = 0, tail = 0;
    queue[tail++] = u0;
    mark[u0] = u0;
    while (head < tail) {
        uint32_t u = queue[head++];
        if (degree(adj_start, adj, removed, u) <= 1) {
            /* an end of the vessel itself, not of a thin side branch: as wide
             * (within a few voxels of the tip) as half the seed's radius */
            float w = 0.0f;
            uint32_t v = u;
            for (int k = 0; k < 6 && v != u0; ++k, v = mark2[v])
                w = w > dist[vox[v]] ? w : dist[vox[v]];
            if (w >= 0.5f * dist[vox[u0]])
                return u;
            if (first == UINT32_MAX)
                first = u;
        }
        for (uint32_t k = adj_start[u]; k < adj_start[u + 1]; ++k) {
            uint32_t v = adj[k];
            if (!removed[v] && mark[v] != u0) {
                mark[v] = u0;
                mark2[v] = u;
                queue[tail++] = v;
            }
        }
    }
    return first != UINT32_MAX ? first : u0;
}

/* BFS from each root over live nodes: parent (root: itself; unreached:
 * UINT32_MAX) and order; returns the number of nodes ordered. */
static size_t root_all(const uint32_t *adj_start, const uint32_t *adj, const uint8_t *removed,
                       const uint32_t *roots, size_t nroots, uint32_t *parent, uint32_t *order,
                       uint32_t n)
{
    size_t norder = 0;
    for (uint32_t u = 0; u < n; ++u)
        parent[u] = UINT32_MAX;
    for (size_t t = 0; t < nroots; ++t) {
        if (parent[roots[t]] != UINT32_MAX)
            continue;
        size_t head = norder;
        order[norder++] = roots[t];
        parent[roots[t]] = roots[t];
        while (head < norder) {
            uint32_t u = order[head++];
            for (uint32_t k = adj_start[u]; k < adj_start[u + 1]; ++k)
                if (!removed[adj[k]] && parent[adj[k]] == UINT32_MAX) {
                    parent[adj[k]] = u;
                    order[norder++] = adj[k];
                }
        }
    }
    return norder;
}

static double dist_mm(const tt_grid_ *g, size_t a, size_t b) { return step_mm(g, a, b); }

/* Is voxel `tip` inside the inscribed ball of a node on the path from j
 * toward the root, within 3 radii of j? */
static int tip_inside(const tt_grid_ *g, const size_t *vox, const float *dist,
                      const uint32_t *parent, size_t tip, uint32_t j, double hmin)
{
    double reach = 3.0 * (double)dist[vox[j]] + 2.0 * hmin, walked = 0;
    uint32_t u = j;
    for (;;) {
        if (dist_mm(g, tip, vox[u]) <= (double)dist[vox[u]] + 1.0 * hmin)
            return 1;
        uint32_t q = parent[u];
        if (q == u)
            return 0;
        walked += step_mm(g, vox[u], vox[q]);
        if (walked > reach)
            return 0;
        u = q;
    }
}

#define NOMEM() tt_error(ctx, TT_ERR_NOMEM, "skeleton: out of memory (%zu skeleton voxels)", (size_t)n)

tt_status tt_skeleton_branches_(tt_context *ctx, const tt_grid_ *g, const uint8_t *skel,
                                const float *dist, const tt_skeleton_params_ *p,
                                tt_branches_ *out)
{
    memset(out, 0, sizeof *out);
    const size_t total = tt_grid_count_(g);
    tt_status st = TT_OK;
    uint32_t n = 0;
    for (size_t i = 0; i < total; ++i)
        n += skel[i] != 0;
    if (n == 0)
        return TT_OK;
    /* node ids */
    uint32_t *node = NULL, *uf = NULL, *adj_start = NULL, *adj = NULL, *parent = NULL,
             *order = NULL, *comp = NULL, *nchild = NULL;
    size_t *vox = NULL;
    edge_ *edges = NULL;
    uint8_t *removed = NULL, *keep_comp = NULL;
    float *clen = NULL;
    int32_t *node_branch = NULL;
    node = tt_alloc(ctx, total * sizeof *node);
    vox = tt_alloc(ctx, (size_t)n * sizeof *vox);
    if (!node || !vox) {
        st = NOMEM();
        goto done;
    }
    {
        uint32_t k = 0;
        for (size_t i = 0; i < total; ++i) {
            node[i] = UINT32_MAX;
            if (skel[i]) {
                vox[k] = i;
                node[i] = k++;
            }
        }
    }
    /* edges to the 13 forward neighbours */
    size_t ne = 0, cape = (size_t)n * 4 + 16;
    edges = tt_alloc(ctx, cape * sizeof *edges);
    if (!edges) {
        st = NOMEM();
        goto done;
    }
    for (uint32_t u = 0; u < n; ++u) {
        size_t i = vox[u];
        size_t x = i % g->dim[0], y = (i / g->dim[0]) % g->dim[1], z = i / (g->dim[0] * g->dim[1]);
        for (int dz = 0; dz <= 1; ++dz)
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    if (dz == 0 && (dy < 0 || (dy == 0 && dx <= 0)))
                        continue;
                    long xx = (long)x + dx, yy = (long)y + dy, zz = (long)z + dz;
                    if (xx < 0 || yy < 0 || xx >= (long)g->dim[0] || yy >= (long)g->dim[1] ||
                        zz >= (long)g->dim[2])
                        continue;
                    size_t j = tt_grid_index_(g, (size_t)xx, (size_t)yy, (size_t)zz);
                    if (node[j] == UINT32_MAX)
                        continue;
                    if (ne == cape) {
                        edge_ *e2 = tt_realloc(ctx, edges, 2 * cape * sizeof *edges);
                        if (!e2) {
                            st = NOMEM();
                            goto done;
                        }
                        edges = e2;
                        cape *= 2;
                    }
                    double lx = dx * g->spacing[0], ly = dy * g->spacing[1], lz = dz * g->spacing[2];
                    edges[ne].a = u;
                    edges[ne].b = node[j];
                    edges[ne].w = fminf(dist[i], dist[j]);
                    edges[ne].len = (float)sqrt(lx * lx + ly * ly + lz * lz);
                    ++ne;
                }
    }
    qsort(edges, ne, sizeof *edges, edge_cmp);
    uf = tt_alloc(ctx, (size_t)n * sizeof *uf);
    adj_start = tt_calloc(ctx, (size_t)n + 1, sizeof *adj_start);
    if (!uf || !adj_start) {
        st = NOMEM();
        goto done;
    }
    for (uint32_t u = 0; u < n; ++u)
        uf[u] = u;
    size_t nt = 0;
    for (size_t e = 0; e < ne; ++e) {
        uint32_t ra = find(uf, edges[e].a), rb = find(uf, edges[e].b);
        if (ra == rb) {
            /* A real cycle, not a staircase triangle: no common neighbour. */
            size_t ia = vox[edges[e].a], ib = vox[edges[e].b];
            long ax = (long)(ia % g->dim[0]), ay = (long)((ia / g->dim[0]) % g->dim[1]),
                 az = (long)(ia / (g->dim[0] * g->dim[1]));
            long bx = (long)(ib % g->dim[0]), by = (long)((ib / g->dim[0]) % g->dim[1]),
                 bz = (long)(ib / (g->dim[0] * g->dim[1]));
            int common = 0;
            for (long z = az - 1; z <= az + 1 && !common; ++z)
                for (long y = ay - 1; y <= ay + 1 && !common; ++y)
                    for (long x = ax - 1; x <= ax + 1 && !common; ++x) {
                        if (x < 0 || y < 0 || z < 0 || x >= (long)g->dim[0] ||
                            y >= (long)g->dim[1] || z >= (long)g->dim[2])
                            continue;
                        if (labs(x - bx) > 1 || labs(y - by) > 1 || labs(z - bz) > 1)
                            continue;
                        size_t j = tt_grid_index_(g, (size_t)x, (size_t)y, (size_t)z);
                        if (j != ia && j != ib && node[j] != UINT32_MAX)
                            common = 1;
                    }
            if (!common)
                out->cycles_broken++;
            continue;
        }
        uf[ra] = rb;
        edges[nt++] = edges[e]; /* keep in place (nt <= e) */
        adj_start[edges[e].a + 1]++;
        adj_start[edges[e].b + 1]++;
    }
    for (uint32_t u = 0; u < n; ++u)
        adj_start[u + 1] += adj_start[u];
    adj = tt_alloc(ctx, (2 * nt + 1) * sizeof *adj);
    nchild = tt_calloc(ctx, (size_t)n, sizeof *nchild); /* used as fill cursor first */
    if (!adj || !nchild) {
        st = NOMEM();
        goto done;
    }
    for (size_t e = 0; e < nt; ++e) {
        uint32_t a = edges[e].a, b = edges[e].b;
        adj[adj_start[a] + nchild[a]++] = b;
        adj[adj_start[b] + nchild[b]++] = a;
    }
    /* components: label, size in mm (sum of edge lengths) */
    comp = tt_alloc(ctx, (size_t)n * sizeof *comp);
    parent = tt_alloc(ctx, (size_t)n * sizeof *parent);
    order = tt_alloc(ctx, (size_t)n * sizeof *order);
    clen = tt_calloc(ctx, (size_t)n, sizeof *clen);
    if (!comp || !parent || !order || !clen) {
        st = NOMEM();
        goto done;
    }
    uint32_t ncomp = 0;
    for (uint32_t u = 0; u < n; ++u)
        comp[u] = UINT32_MAX;
    for (uint32_t s = 0; s < n; ++s) {
        if (comp[s] != UINT32_MAX)
            continue;
        size_t head = 0, tail = 0;
        order[tail++] = s;
        comp[s] = ncomp;
        while (head < tail) {
            uint32_t u = order[head++];
            for (uint32_t k = adj_start[u]; k < adj_start[u + 1]; ++k)
                if (comp[adj[k]] == UINT32_MAX) {
                    comp[adj[k]] = ncomp;
                    order[tail++] = adj[k];
                }
        }
        ncomp++;
    }
    for (size_t e = 0; e < nt; ++e)
        clen[comp[edges[e].a]] += edges[e].len;
    /* choose trees: the one at the root point first, then the longest */
    keep_comp = tt_calloc(ctx, ncomp, 1);
    uint32_t *roots = tt_alloc(ctx, (size_t)ncomp * sizeof *roots);
    if (!keep_comp || !roots) {
        tt_free(ctx, roots);
        st = NOMEM();
        goto done;
    }
    /* 0: every tree whose centerline is at least TT_TREE_FLOOR_VOXELS_ long */
    size_t max_trees = p->max_trees ? p->max_trees : TT_MAX_TREES_;
    const float floor_len = p->max_trees ? 0.0f
                                         : (float)(TT_TREE_FLOOR_VOXELS_ *
                                                   fmin(g->spacing[0], fmin(g->spacing[1], g->spacing[2])));
    size_t ntrees = 0;
    uint32_t seed_comp = UINT32_MAX;
    if (p->has_root) {
        uint32_t bu = nearest_node(g, vox, n, NULL, UINT32_MAX, comp, p->root_ijk);
        seed_comp = comp[bu];
        keep_comp[seed_comp] = 1;
        roots[ntrees++] = widest_node(dist, vox, n, comp, seed_comp);
    }
    while (ntrees < max_trees) {
        float bl = -1.0f;
        uint32_t bc = UINT32_MAX;
        for (uint32_t c = 0; c < ncomp; ++c)
            if (!keep_comp[c] && clen[c] > bl) {
                bl = clen[c];
                bc = c;
            }
        if (bc == UINT32_MAX || bl <= 0.0f || (ntrees > 0 && bl < floor_len))
            break;
        keep_comp[bc] = 1;
        roots[ntrees++] = widest_node(dist, vox, n, comp, bc);
    }
    out->trees = ntrees;
    /* provisional roots at the widest voxels (inside, so no end is protected
     * from pruning); the final roots are chosen after pruning */
    removed = tt_calloc(ctx, (size_t)n, 1);
    if (!removed) {
        tt_free(ctx, roots);
        st = NOMEM();
        goto done;
    }
    size_t norder = root_all(adj_start, adj, removed, roots, ntrees, parent, order, n);
    /* Prune, choose the final roots, and prune again from them: re-rooting
     * turns paths that led to the provisional root into leaves. */
    for (int again = 0; again < 2; ++again) {
        /* spur pruning in rounds */
        double hmin = fmin(g->spacing[0], fmin(g->spacing[1], g->spacing[2]));
        double min_len = p->min_branch_mm > 0 ? p->min_branch_mm
                                              : 3.0 * fmin(g->spacing[0], fmin(g->spacing[1], g->spacing[2]));
        float *best_short = clen; /* per junction: its longest short leaf branch */
        uint32_t *short_count = uf; /* per junction: short leaf branches; bit 31 = one kept */
        for (int round = 0; round < 100000; ++round) {
            memset(nchild, 0, (size_t)n * sizeof *nchild);
            for (size_t k = 0; k < norder; ++k) {
                uint32_t u = order[k];
                if (!removed[u] && parent[u] != u)
                    nchild[parent[u]]++;
            }
            for (uint32_t u = 0; u < n; ++u) {
                best_short[u] = -1.0f;
                short_count[u] = 0;
            }
            size_t pruned = 0;
            for (int pass = 0; pass < 2; ++pass)
                for (size_t k = 0; k < norder; ++k) {
                    uint32_t leaf = order[k];
                    if (removed[leaf] || nchild[leaf] != 0 || parent[leaf] == leaf)
                        continue;
                    double len = 0;
                    uint32_t v = leaf;
                    for (;;) {
                        uint32_t q = parent[v];
                        len += step_mm(g, vox[v], vox[q]);
                        if (q == parent[q] || nchild[q] != 1)
                            break;
                        v = q;
                    }
                    uint32_t j = parent[v];
                    double limit = fmax(p->spur_factor * (double)dist[vox[j]], min_len);
                    if (nchild[j] < 2) /* the path ends at the root: not a spur */
                        continue;
                    /* long, but its tip never leaves the lumen around the
                     * junction (inside an inscribed ball of the path near j):
                     * a spur of a wide vessel's rough wall or a cut loop */
                    if (len >= limit && !tip_inside(g, vox, dist, parent, vox[leaf], j, hmin))
                        continue;
                    if (pass == 0) {
                        short_count[j]++;
                        if ((float)len > best_short[j])
                            best_short[j] = (float)len;
                        continue;
                    }
                    int all_short = (short_count[j] & 0x7fffffffu) >= nchild[j];
                    if (all_short && (float)len == best_short[j] && !(short_count[j] & 0x80000000u)) {
                        short_count[j] |= 0x80000000u; /* keep the longest */
                        continue;
                    }
                    for (uint32_t w = leaf;; w = parent[w]) {
                        removed[w] = 1;
                        if (w == v)
                            break;
                    }
                    pruned++;
                }
            out->spurs_pruned += pruned;
            if (!pruned)
                break;
        }
        /* final roots: near the requested point (moved to the nearest end when
         * that is inside a vessel), else the widest end */
        for (size_t t = 0; t < ntrees; ++t) {
            uint32_t c = comp[roots[t]];
            uint32_t r;
            if (c == seed_comp) {
                r = nearest_node(g, vox, n, removed, c, comp, p->root_ijk);
                r = nearest_end(adj_start, adj, removed, dist, vox, r, parent, nchild, order, n);
            } else {
                r = widest_end(adj_start, adj, removed, dist, vox, n, comp, c);
            }
            roots[t] = r;
        }
        norder = root_all(adj_start, adj, removed, roots, ntrees, parent, order, n);
    }
    /* branches: cut at nodes with != 1 child (after pruning) */
    memset(nchild, 0, (size_t)n * sizeof *nchild);
    for (size_t k = 0; k < norder; ++k) {
        uint32_t u = order[k];
        if (!removed[u] && parent[u] != u)
            nchild[parent[u]]++;
    }
    node_branch = tt_alloc(ctx, (size_t)n * sizeof *node_branch);
    size_t cap_b = 64, cap_v = (size_t)n + 64;
    out->parent = tt_alloc(ctx, cap_b * sizeof *out->parent);
    out->tree = tt_alloc(ctx, cap_b * sizeof *out->tree);
    out->first = tt_alloc(ctx, cap_b * sizeof *out->first);
    out->count = tt_alloc(ctx, cap_b * sizeof *out->count);
    out->vox = tt_alloc(ctx, cap_v * 2 * sizeof *out->vox);
    cap_v *= 2;
    if (!node_branch || !out->parent || !out->tree || !out->first || !out->count || !out->vox) {
        tt_free(ctx, roots);
        st = NOMEM();
        goto done;
    }
    /* parent-before-child: walk nodes in BFS order; a branch starts at a root
     * or at each child of a node with != 1 children. Child lists are built by
     * scanning: for each node, children = nodes whose parent is it (CSR). */
    {
        /* child CSR reusing adj (its size 2*nt >= n-1) */
        uint32_t *cstart = adj_start; /* size n+1 */
        memset(cstart, 0, ((size_t)n + 1) * sizeof *cstart);
        for (size_t k = 0; k < norder; ++k) {
            uint32_t u = order[k];
            if (!removed[u] && parent[u] != u)
                cstart[parent[u] + 1]++;
        }
        for (uint32_t u = 0; u < n; ++u)
            cstart[u + 1] += cstart[u];
        uint32_t *fill = uf;
        for (uint32_t u = 0; u < n; ++u)
            fill[u] = 0;
        for (size_t k = 0; k < norder; ++k) {
            uint32_t u = order[k];
            if (!removed[u] && parent[u] != u)
                adj[cstart[parent[u]] + fill[parent[u]]++] = u;
        }
        /* stack of (start node, parent branch) */
        uint32_t *stack_node = order; /* reuse after this point is unsafe: copy roots first */
        (void)stack_node;
        size_t sp = 0, cap_s = 64;
        uint32_t *sn = tt_alloc(ctx, cap_s * sizeof *sn);
        int32_t *sb = tt_alloc(ctx, cap_s * sizeof *sb);
        uint32_t *sj = tt_alloc(ctx, cap_s * sizeof *sj);
        if (!sn || !sb || !sj) {
            tt_free(ctx, sn); tt_free(ctx, sb); tt_free(ctx, sj); tt_free(ctx, roots);
            st = NOMEM();
            goto done;
        }
        for (size_t t = ntrees; t-- > 0;) {
            sn[sp] = roots[t];
            sb[sp] = -1;
            sj[sp] = UINT32_MAX;
            sp++;
            (void)t;
        }
        int32_t tree_of_root = -1;
        while (sp) {
            --sp;
            uint32_t u = sn[sp];
            int32_t pb = sb[sp];
            uint32_t joint = sj[sp];
            /* a root that is a lone voxel or whose tree has < 2 nodes: skip */
            if (pb < 0 && cstart[u + 1] == cstart[u])
                continue;
            if (out->nbranch == cap_b) {
                cap_b *= 2;
                int32_t *a1 = tt_realloc(ctx, out->parent, cap_b * sizeof *a1);
                if (a1) out->parent = a1;
                int32_t *a2 = tt_realloc(ctx, out->tree, cap_b * sizeof *a2);
                if (a2) out->tree = a2;
                size_t *a3 = tt_realloc(ctx, out->first, cap_b * sizeof *a3);
                if (a3) out->first = a3;
                size_t *a4 = tt_realloc(ctx, out->count, cap_b * sizeof *a4);
                if (a4) out->count = a4;
                if (!a1 || !a2 || !a3 || !a4) {
                    tt_free(ctx, sn); tt_free(ctx, sb); tt_free(ctx, sj); tt_free(ctx, roots);
                    st = NOMEM();
                    goto done;
                }
            }
            size_t b = out->nbranch++;
            if (pb < 0)
                tree_of_root++;
            out->parent[b] = pb;
            out->tree[b] = pb < 0 ? tree_of_root : out->tree[pb];
            out->first[b] = out->nvox;
            /* walk: joint, u, then single children */
            if (out->nvox + n + 1 > cap_v) {
                size_t *v2 = tt_realloc(ctx, out->vox, (cap_v * 2 + n) * sizeof *v2);
                if (!v2) {
                    tt_free(ctx, sn); tt_free(ctx, sb); tt_free(ctx, sj); tt_free(ctx, roots);
                    st = NOMEM();
                    goto done;
                }
                out->vox = v2;
                cap_v = cap_v * 2 + n;
            }
            if (joint != UINT32_MAX)
                out->vox[out->nvox++] = vox[joint];
            uint32_t w = u;
            for (;;) {
                out->vox[out->nvox++] = vox[w];
                if (cstart[w + 1] - cstart[w] != 1)
                    break;
                w = adj[cstart[w]];
            }
            out->count[b] = out->nvox - out->first[b];
            uint32_t nc = cstart[w + 1] - cstart[w];
            if (sp + nc > cap_s) {
                cap_s = (sp + nc) * 2;
                uint32_t *a1 = tt_realloc(ctx, sn, cap_s * sizeof *a1);
                if (a1) sn = a1;
                int32_t *a2 = tt_realloc(ctx, sb, cap_s * sizeof *a2);
                if (a2) sb = a2;
                uint32_t *a3 = tt_realloc(ctx, sj, cap_s * sizeof *a3);
                if (a3) sj = a3;
                if (!a1 || !a2 || !a3) {
                    tt_free(ctx, sn); tt_free(ctx, sb); tt_free(ctx, sj); tt_free(ctx, roots);
                    st = NOMEM();
                    goto done;
                }
            }
            for (uint32_t k = cstart[w]; k < cstart[w + 1]; ++k) {
                sn[sp] = adj[k];
                sb[sp] = (int32_t)b;
                sj[sp] = w;
                sp++;
            }
        }
        tt_free(ctx, sn);
        tt_free(ctx, sb);
        tt_free(ctx, sj);
    }
    tt_free(ctx, roots);
done:
    if (st != TT_OK)
        tt_branches_free_(ctx, out);
    tt_free(ctx, node);
    tt_free(ctx, uf);
    tt_free(ctx, adj_start);
    tt_free(ctx, adj);
    tt_free(ctx, parent);
    tt_free(ctx, order);
    tt_free(ctx, comp);
    tt_free(ctx, nchild);
    tt_free(ctx, vox);
    tt_free(ctx, edges);
    tt_free(ctx, removed);
    tt_free(ctx, keep_comp);
    tt_free(ctx, clen);
    tt_free(ctx, node_branch);
    return st;
}
