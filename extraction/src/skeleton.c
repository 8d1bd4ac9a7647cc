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

/* The working arrays of one tt_skeleton_branches_ call; every step reads
 * and fills them, the caller frees them. */
typedef struct sk_ {
    const tt_grid_ *g;
    const float *dist;
    uint32_t n;                                    /* skeleton voxels (nodes)        */
    uint32_t *node;                                /* per voxel: node id or MAX      */
    size_t *vox;                                   /* per node: voxel index          */
    edge_ *edges;                                  /* all, then the forest's first nt */
    size_t ne, nt;
    uint32_t *uf, *adj_start, *adj, *parent, *order, *comp, *nchild, *roots;
    uint8_t *removed, *keep_comp;
    float *clen;
    int32_t *node_branch;
    uint32_t ncomp, seed_comp;
    size_t ntrees, norder;
} sk_;

/* Node ids for the skeleton voxels. */
static tt_status index_nodes(tt_context *ctx, sk_ *s, const uint8_t *skel, size_t total)
{
    const uint32_t n = s->n;
    s->node = tt_alloc(ctx, total * sizeof *s->node);
    s->vox = tt_alloc(ctx, (size_t)n * sizeof *s->vox);
    if (!s->node || !s->vox)
        return NOMEM();
    uint32_t k = 0;
    for (size_t i = 0; i < total; ++i) {
        s->node[i] = UINT32_MAX;
        if (skel[i]) {
            s->vox[k] = i;
            s->node[i] = k++;
        }
    }
    return TT_OK;
}

/* Edges to the 13 forward neighbours, sorted widest first. */
static tt_status collect_edges(tt_context *ctx, sk_ *s)
{
    const tt_grid_ *g = s->g;
    const uint32_t n = s->n;
    size_t ne = 0, cape = (size_t)n * 4 + 16;
    s->edges = tt_alloc(ctx, cape * sizeof *s->edges);
    if (!s->edges)
        return NOMEM();
    for (uint32_t u = 0; u < n; ++u) {
        size_t i = s->vox[u];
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
                    if (s->node[j] == UINT32_MAX)
                        continue;
                    if (ne == cape) {
                        edge_ *e2 = tt_realloc(ctx, s->edges, 2 * cape * sizeof *s->edges);
                        if (!e2) {
                            s->ne = ne;
                            return NOMEM();
                        }
                        s->edges = e2;
                        cape *= 2;
                    }
                    double lx = dx * g->spacing[0], ly = dy * g->spacing[1], lz = dz * g->spacing[2];
                    s->edges[ne].a = u;
                    s->edges[ne].b = s->node[j];
                    s->edges[ne].w = fminf(s->dist[i], s->dist[j]);
                    s->edges[ne].len = (float)sqrt(lx * lx + ly * ly + lz * lz);
                    ++ne;
                }
    }
    s->ne = ne;
    qsort(s->edges, ne, sizeof *s->edges, edge_cmp);
    return TT_OK;
}

/* Do skeleton voxels ia and ib (26-neighbours) share a skeleton neighbour?
 * (Then their edge closes a staircase triangle, not a real cycle.) */
static int common_neighbour(const sk_ *s, size_t ia, size_t ib)
{
    const tt_grid_ *g = s->g;
    long ax = (long)(ia % g->dim[0]), ay = (long)((ia / g->dim[0]) % g->dim[1]),
         az = (long)(ia / (g->dim[0] * g->dim[1]));
    long bx = (long)(ib % g->dim[0]), by = (long)((ib / g->dim[0]) % g->dim[1]),
         bz = (long)(ib / (g->dim[0] * g->dim[1]));
    int common = 0;
    for (long z = az - 1; z <= az + 1 && !common; ++z)
        for (long y = ay - 1; y <= ay + 1 && !common; ++y)
            for (long x = ax - 1; x <= ax + 1 && !common; ++x) {
                if (x < 0 || y < 0 || z < 0 || x >= (long)g->dim[0] || y >= (long)g->dim[1] ||
                    z >= (long)g->dim[2])
                    continue;
                if (labs(x - bx) > 1 || labs(y - by) > 1 || labs(z - bz) > 1)
                    continue;
                size_t j = tt_grid_index_(g, (size_t)x, (size_t)y, (size_t)z);
                if (j != ia && j != ib && s->node[j] != UINT32_MAX)
                    common = 1;
            }
    return common;
}

/* Kruskal: the maximum spanning forest (its edges kept in place as the first
 * nt), the real cycles it broke counted, and its adjacency as CSR. */
static tt_status spanning_forest(tt_context *ctx, sk_ *s, tt_branches_ *out)
{
    const uint32_t n = s->n;
    s->uf = tt_alloc(ctx, (size_t)n * sizeof *s->uf);
    s->adj_start = tt_calloc(ctx, (size_t)n + 1, sizeof *s->adj_start);
    if (!s->uf || !s->adj_start)
        return NOMEM();
    uint32_t *uf = s->uf, *adj_start = s->adj_start;
    edge_ *edges = s->edges;
    for (uint32_t u = 0; u < n; ++u)
        uf[u] = u;
    size_t nt = 0;
    for (size_t e = 0; e < s->ne; ++e) {
        uint32_t ra = find(uf, edges[e].a), rb = find(uf, edges[e].b);
        if (ra == rb) {
            /* A real cycle, not a staircase triangle: no common neighbour. */
            if (!common_neighbour(s, s->vox[edges[e].a], s->vox[edges[e].b]))
                out->cycles_broken++;
            continue;
        }
        uf[ra] = rb;
        edges[nt++] = edges[e]; /* keep in place (nt <= e) */
        adj_start[edges[e].a + 1]++;
        adj_start[edges[e].b + 1]++;
    }
    s->nt = nt;
    for (uint32_t u = 0; u < n; ++u)
        adj_start[u + 1] += adj_start[u];
    s->adj = tt_alloc(ctx, (2 * nt + 1) * sizeof *s->adj);
    s->nchild = tt_calloc(ctx, (size_t)n, sizeof *s->nchild); /* used as fill cursor first */
    if (!s->adj || !s->nchild)
        return NOMEM();
    for (size_t e = 0; e < nt; ++e) {
        uint32_t a = edges[e].a, b = edges[e].b;
        s->adj[adj_start[a] + s->nchild[a]++] = b;
        s->adj[adj_start[b] + s->nchild[b]++] = a;
    }
    return TT_OK;
}

/* Components of the forest: label, size in mm (sum of edge lengths). */
static tt_status label_components(tt_context *ctx, sk_ *s)
{
    const uint32_t n = s->n;
    s->comp = tt_alloc(ctx, (size_t)n * sizeof *s->comp);
    s->parent = tt_alloc(ctx, (size_t)n * sizeof *s->parent);
    s->order = tt_alloc(ctx, (size_t)n * sizeof *s->order);
    s->clen = tt_calloc(ctx, (size_t)n, sizeof *s->clen);
    if (!s->comp || !s->parent || !s->order || !s->clen)
        return NOMEM();
    uint32_t *comp = s->comp, *order = s->order, ncomp = 0;
    for (uint32_t u = 0; u < n; ++u)
        comp[u] = UINT32_MAX;
    for (uint32_t r = 0; r < n; ++r) {
        if (comp[r] != UINT32_MAX)
            continue;
        size_t head = 0, tail = 0;
        order[tail++] = r;
        comp[r] = ncomp;
        while (head < tail) {
            uint32_t u = order[head++];
            for (uint32_t k = s->adj_start[u]; k < s->adj_start[u + 1]; ++k)
                if (comp[s->adj[k]] == UINT32_MAX) {
                    comp[s->adj[k]] = ncomp;
                    order[tail++] = s->adj[k];
                }
        }
        ncomp++;
    }
    s->ncomp = ncomp;
    for (size_t e = 0; e < s->nt; ++e)
        s->clen[comp[s->edges[e].a]] += s->edges[e].len;
    return TT_OK;
}

/* Choose the trees (the one at the root point first, then the longest) and
 * root them provisionally at their widest voxels (inside, so no end is
 * protected from pruning); the final roots are chosen after pruning. */
static tt_status choose_trees(tt_context *ctx, sk_ *s, const tt_skeleton_params_ *p,
                              tt_branches_ *out)
{
    const uint32_t n = s->n;
    s->keep_comp = tt_calloc(ctx, s->ncomp, 1);
    s->roots = tt_alloc(ctx, (size_t)s->ncomp * sizeof *s->roots);
    if (!s->keep_comp || !s->roots)
        return NOMEM();
    /* 0: every tree whose centerline is at least TT_TREE_FLOOR_VOXELS_ long */
    size_t max_trees = p->max_trees ? p->max_trees : TT_MAX_TREES_;
    const float floor_len =
        p->max_trees ? 0.0f
                     : (float)(TT_TREE_FLOOR_VOXELS_ *
                               fmin(s->g->spacing[0], fmin(s->g->spacing[1], s->g->spacing[2])));
    size_t ntrees = 0;
    s->seed_comp = UINT32_MAX;
    if (p->has_root) {
        uint32_t bu = nearest_node(s->g, s->vox, n, NULL, UINT32_MAX, s->comp, p->root_ijk);
        s->seed_comp = s->comp[bu];
        s->keep_comp[s->seed_comp] = 1;
        s->roots[ntrees++] = widest_node(s->dist, s->vox, n, s->comp, s->seed_comp);
    }
    while (ntrees < max_trees) {
        float bl = -1.0f;
        uint32_t bc = UINT32_MAX;
        for (uint32_t c = 0; c < s->ncomp; ++c)
            if (!s->keep_comp[c] && s->clen[c] > bl) {
                bl = s->clen[c];
                bc = c;
            }
        if (bc == UINT32_MAX || bl <= 0.0f || (ntrees > 0 && bl < floor_len))
            break;
        s->keep_comp[bc] = 1;
        s->roots[ntrees++] = widest_node(s->dist, s->vox, n, s->comp, bc);
    }
    s->ntrees = ntrees;
    out->trees = ntrees;
    s->removed = tt_calloc(ctx, (size_t)n, 1);
    if (!s->removed)
        return NOMEM();
    s->norder = root_all(s->adj_start, s->adj, s->removed, s->roots, ntrees, s->parent, s->order, n);
    return TT_OK;
}

/* nchild = the live children of every node under the current rooting. */
static void count_children(sk_ *s)
{
    memset(s->nchild, 0, (size_t)s->n * sizeof *s->nchild);
    for (size_t k = 0; k < s->norder; ++k) {
        uint32_t u = s->order[k];
        if (!s->removed[u] && s->parent[u] != u)
            s->nchild[s->parent[u]]++;
    }
}

/* One round of spur pruning: leaf branches shorter than spur_factor x the
 * radius at their junction (or whose tip stays in the lumen there) are
 * removed, all but the longest when all of a junction's leaves are short.
 * Returns the number pruned. */
static size_t prune_round(sk_ *s, const tt_skeleton_params_ *p, double hmin, double min_len)
{
    const tt_grid_ *g = s->g;
    const uint32_t *parent = s->parent, *order = s->order, *nchild = s->nchild;
    const size_t *vox = s->vox;
    float *best_short = s->clen; /* per junction: its longest short leaf branch */
    uint32_t *short_count = s->uf; /* per junction: short leaf branches; bit 31 = one kept */
    count_children(s);
    for (uint32_t u = 0; u < s->n; ++u) {
        best_short[u] = -1.0f;
        short_count[u] = 0;
    }
    size_t pruned = 0;
    for (int pass = 0; pass < 2; ++pass)
        for (size_t k = 0; k < s->norder; ++k) {
            uint32_t leaf = order[k];
            if (s->removed[leaf] || nchild[leaf] != 0 || parent[leaf] == leaf)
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
            double limit = fmax(p->spur_factor * (double)s->dist[vox[j]], min_len);
            if (nchild[j] < 2) /* the path ends at the root: not a spur */
                continue;
            /* long, but its tip never leaves the lumen around the
             * junction (inside an inscribed ball of the path near j):
             * a spur of a wide vessel's rough wall or a cut loop */
            if (len >= limit && !tip_inside(g, vox, s->dist, parent, vox[leaf], j, hmin))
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
                s->removed[w] = 1;
                if (w == v)
                    break;
            }
            pruned++;
        }
    return pruned;
}

/* Prune, choose the final roots, and prune again from them: re-rooting
 * turns paths that led to the provisional root into leaves. */
static void prune_and_root(sk_ *s, const tt_skeleton_params_ *p, tt_branches_ *out)
{
    const tt_grid_ *g = s->g;
    const uint32_t n = s->n;
    for (int again = 0; again < 2; ++again) {
        /* spur pruning in rounds */
        double hmin = fmin(g->spacing[0], fmin(g->spacing[1], g->spacing[2]));
        double min_len = p->min_branch_mm > 0 ? p->min_branch_mm
                                              : 3.0 * fmin(g->spacing[0], fmin(g->spacing[1], g->spacing[2]));
        for (int round = 0; round < 100000; ++round) {
            size_t pruned = prune_round(s, p, hmin, min_len);
            out->spurs_pruned += pruned;
            if (!pruned)
                break;
        }
        /* final roots: near the requested point (moved to the nearest end when
         * that is inside a vessel), else the widest end */
        for (size_t t = 0; t < s->ntrees; ++t) {
            uint32_t c = s->comp[s->roots[t]];
            uint32_t r;
            if (c == s->seed_comp) {
                r = nearest_node(g, s->vox, n, s->removed, c, s->comp, p->root_ijk);
                r = nearest_end(s->adj_start, s->adj, s->removed, s->dist, s->vox, r, s->parent,
                                s->nchild, s->order, n);
            } else {
                r = widest_end(s->adj_start, s->adj, s->removed, s->dist, s->vox, n, s->comp, c);
            }
            s->roots[t] = r;
        }
        s->norder = root_all(s->adj_start, s->adj, s->removed, s->roots, s->ntrees, s->parent,
                             s->order, n);
    }
}

/* The child lists as CSR: cstart reuses adj_start (size n+1), the lists
 * reuse adj (its size 2*nt >= n-1), uf is the fill cursor. */
static void child_lists(sk_ *s)
{
    const uint32_t n = s->n;
    uint32_t *cstart = s->adj_start;
    memset(cstart, 0, ((size_t)n + 1) * sizeof *cstart);
    for (size_t k = 0; k < s->norder; ++k) {
        uint32_t u = s->order[k];
        if (!s->removed[u] && s->parent[u] != u)
            cstart[s->parent[u] + 1]++;
    }
    for (uint32_t u = 0; u < n; ++u)
        cstart[u + 1] += cstart[u];
    uint32_t *fill = s->uf;
    for (uint32_t u = 0; u < n; ++u)
        fill[u] = 0;
    for (size_t k = 0; k < s->norder; ++k) {
        uint32_t u = s->order[k];
        if (!s->removed[u] && s->parent[u] != u)
            s->adj[cstart[s->parent[u]] + fill[s->parent[u]]++] = u;
    }
}

/* The walk's stack of (start node, parent branch, joint node). */
typedef struct branch_stack_ {
    size_t sp, cap;
    uint32_t *sn;
    int32_t *sb;
    uint32_t *sj;
} branch_stack_;

static void stack_free(tt_context *ctx, branch_stack_ *k)
{
    tt_free(ctx, k->sn);
    tt_free(ctx, k->sb);
    tt_free(ctx, k->sj);
}

/* Room for `more` entries; 0 when out of memory. */
static int stack_reserve(tt_context *ctx, branch_stack_ *k, size_t more)
{
    if (k->sp + more <= k->cap)
        return 1;
    k->cap = (k->sp + more) * 2;
    uint32_t *a1 = tt_realloc(ctx, k->sn, k->cap * sizeof *a1);
    if (a1) k->sn = a1;
    int32_t *a2 = tt_realloc(ctx, k->sb, k->cap * sizeof *a2);
    if (a2) k->sb = a2;
    uint32_t *a3 = tt_realloc(ctx, k->sj, k->cap * sizeof *a3);
    if (a3) k->sj = a3;
    return a1 && a2 && a3;
}

/* Room for one more branch; 0 when out of memory. */
static int branches_reserve(tt_context *ctx, tt_branches_ *out, size_t *cap_b)
{
    if (out->nbranch != *cap_b)
        return 1;
    *cap_b *= 2;
    int32_t *a1 = tt_realloc(ctx, out->parent, *cap_b * sizeof *a1);
    if (a1) out->parent = a1;
    int32_t *a2 = tt_realloc(ctx, out->tree, *cap_b * sizeof *a2);
    if (a2) out->tree = a2;
    size_t *a3 = tt_realloc(ctx, out->first, *cap_b * sizeof *a3);
    if (a3) out->first = a3;
    size_t *a4 = tt_realloc(ctx, out->count, *cap_b * sizeof *a4);
    if (a4) out->count = a4;
    return a1 && a2 && a3 && a4;
}

/* Branches: cut at nodes with != 1 child (after pruning), parent before
 * child: from each root, a branch starts at a root or at each child of a
 * node with != 1 children and runs (from its joint) down single children. */
static tt_status cut_branches(tt_context *ctx, sk_ *s, tt_branches_ *out)
{
    const uint32_t n = s->n;
    count_children(s);
    s->node_branch = tt_alloc(ctx, (size_t)n * sizeof *s->node_branch);
    size_t cap_b = 64, cap_v = (size_t)n + 64;
    out->parent = tt_alloc(ctx, cap_b * sizeof *out->parent);
    out->tree = tt_alloc(ctx, cap_b * sizeof *out->tree);
    out->first = tt_alloc(ctx, cap_b * sizeof *out->first);
    out->count = tt_alloc(ctx, cap_b * sizeof *out->count);
    out->vox = tt_alloc(ctx, cap_v * 2 * sizeof *out->vox);
    cap_v *= 2;
    if (!s->node_branch || !out->parent || !out->tree || !out->first || !out->count || !out->vox)
        return NOMEM();
    child_lists(s);
    const uint32_t *cstart = s->adj_start, *adj = s->adj;
    branch_stack_ k = {0, 64, NULL, NULL, NULL};
    k.sn = tt_alloc(ctx, k.cap * sizeof *k.sn);
    k.sb = tt_alloc(ctx, k.cap * sizeof *k.sb);
    k.sj = tt_alloc(ctx, k.cap * sizeof *k.sj);
    if (!k.sn || !k.sb || !k.sj) {
        stack_free(ctx, &k);
        return NOMEM();
    }
    for (size_t t = s->ntrees; t-- > 0;) {
        k.sn[k.sp] = s->roots[t];
        k.sb[k.sp] = -1;
        k.sj[k.sp] = UINT32_MAX;
        k.sp++;
    }
    int32_t tree_of_root = -1;
    while (k.sp) {
        --k.sp;
        uint32_t u = k.sn[k.sp];
        int32_t pb = k.sb[k.sp];
        uint32_t joint = k.sj[k.sp];
        /* a root that is a lone voxel or whose tree has < 2 nodes: skip */
        if (pb < 0 && cstart[u + 1] == cstart[u])
            continue;
        if (!branches_reserve(ctx, out, &cap_b)) {
            stack_free(ctx, &k);
            return NOMEM();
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
                stack_free(ctx, &k);
                return NOMEM();
            }
            out->vox = v2;
            cap_v = cap_v * 2 + n;
        }
        if (joint != UINT32_MAX)
            out->vox[out->nvox++] = s->vox[joint];
        uint32_t w = u;
        for (;;) {
            out->vox[out->nvox++] = s->vox[w];
            if (cstart[w + 1] - cstart[w] != 1)
                break;
            w = adj[cstart[w]];
        }
        out->count[b] = out->nvox - out->first[b];
        uint32_t nc = cstart[w + 1] - cstart[w];
        if (!stack_reserve(ctx, &k, nc)) {
            stack_free(ctx, &k);
            return NOMEM();
        }
        for (uint32_t c = cstart[w]; c < cstart[w + 1]; ++c) {
            k.sn[k.sp] = adj[c];
            k.sb[k.sp] = (int32_t)b;
            k.sj[k.sp] = w;
            k.sp++;
        }
    }
    stack_free(ctx, &k);
    return TT_OK;
}

tt_status tt_skeleton_branches_(tt_context *ctx, const tt_grid_ *g, const uint8_t *skel,
                                const float *dist, const tt_skeleton_params_ *p,
                                tt_branches_ *out)
{
    memset(out, 0, sizeof *out);
    const size_t total = tt_grid_count_(g);
    uint32_t n = 0;
    for (size_t i = 0; i < total; ++i)
        n += skel[i] != 0;
    if (n == 0)
        return TT_OK;
    sk_ s;
    memset(&s, 0, sizeof s);
    s.g = g;
    s.dist = dist;
    s.n = n;
    tt_status st = index_nodes(ctx, &s, skel, total);
    if (st == TT_OK)
        st = collect_edges(ctx, &s);
    if (st == TT_OK)
        st = spanning_forest(ctx, &s, out);
    if (st == TT_OK)
        st = label_components(ctx, &s);
    if (st == TT_OK)
        st = choose_trees(ctx, &s, p, out);
    if (st == TT_OK) {
        prune_and_root(&s, p, out);
        st = cut_branches(ctx, &s, out);
    }
    if (st != TT_OK)
        tt_branches_free_(ctx, out);
    tt_free(ctx, s.node);
    tt_free(ctx, s.uf);
    tt_free(ctx, s.adj_start);
    tt_free(ctx, s.adj);
    tt_free(ctx, s.parent);
    tt_free(ctx, s.order);
    tt_free(ctx, s.comp);
    tt_free(ctx, s.nchild);
    tt_free(ctx, s.vox);
    tt_free(ctx, s.edges);
    tt_free(ctx, s.removed);
    tt_free(ctx, s.keep_comp);
    tt_free(ctx, s.clen);
    tt_free(ctx, s.node_branch);
    tt_free(ctx, s.roots);
    return st;
}
