/* The mesh checker: edges, orientation, vertex fans, degenerate faces,
 * boundary loops, components, Euler characteristic (and, on request, the
 * self-intersection test of selfint.c).
 *
 * O(F + V) time and memory (no global sort): the corners of the faces are
 * bucketed by vertex (CSR, a counting pass and a fill pass); every vertex v
 * then sees, for each of its corners, the neighbours next (edge v->next) and
 * prev (edge prev->v).  Sorting that small list by neighbour gives
 *   - the edges (v,w) with w > v, each counted once, with how many faces use
 *     them in each direction: 1 face = boundary, 2 = manifold (or, both in
 *     the same direction, misoriented), >= 3 = non-manifold;
 *   - the fan test: corners at v are united (union-find over v's corners)
 *     across every edge at v shared by exactly two faces; v is a single fan
 *     iff one class remains.
 * Face components: union-find over faces across shared edges.  Boundary
 * loops: components of the graph of boundary edges (union-find over
 * vertices).  Folds: manifold edges whose two faces' Newell normals differ
 * by more than TT_FOLD_ANGLE_DEG.  Memory for 10^7 quads: about 30 bytes per face. */
#include "selfint.h"
#include "vec3.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static uint32_t find(uint32_t *p, uint32_t x)
{
    while (p[x] != x) {
        p[x] = p[p[x]];
        x = p[x];
    }
    return x;
}

static int unite(uint32_t *p, uint32_t a, uint32_t b)
{
    a = find(p, a), b = find(p, b);
    if (a == b)
        return 0;
    if (a < b)
        p[b] = a;
    else
        p[a] = b;
    return 1;
}

typedef struct entry { /* one corner seen from vertex v */
    uint32_t w;        /* the neighbour */
    uint32_t corner;   /* local corner index at v (0..deg-1) */
    uint32_t face;
    uint32_t out;      /* 1: edge v->w in this face, 0: w->v */
} entry;

static int entry_cmp(const void *a, const void *b)
{
    const entry *x = a, *y = b;
    return x->w < y->w ? -1 : x->w > y->w;
}

static void sort_entries(entry *e, size_t n)
{
    if (n > 24) {
        qsort(e, n, sizeof *e, entry_cmp);
        return;
    }
    for (size_t i = 1; i < n; i++) {
        entry x = e[i];
        size_t j = i;
        while (j > 0 && e[j - 1].w > x.w) {
            e[j] = e[j - 1];
            j--;
        }
        e[j] = x;
    }
}

static int face_degenerate(const tt_mesh *m, const uint32_t *f, unsigned fs)
{
    for (unsigned i = 0; i < fs; i++)
        for (unsigned j = i + 1; j < fs; j++)
            if (f[i] == f[j])
                return 1;
    const double *p0 = &m->points[3 * (size_t)f[0]];
    double l2max = 0, area2 = 0; /* twice the area, summed over a fan */
    for (unsigned i = 0; i < fs; i++) {
        double e[3];
        v3_sub(&m->points[3 * (size_t)f[(i + 1) % fs]], &m->points[3 * (size_t)f[i]], e);
        double l2 = v3_norm2(e);
        if (l2 > l2max)
            l2max = l2;
    }
    for (unsigned i = 1; i + 1 < fs; i++) {
        double a[3], b[3], c[3];
        v3_sub(&m->points[3 * (size_t)f[i]], p0, a);
        v3_sub(&m->points[3 * (size_t)f[i + 1]], p0, b);
        v3_cross(a, b, c);
        area2 += sqrt(v3_norm2(c));
    }
    return !(area2 > 1e-12 * l2max);
}

/* Newell normal of a face (not normalized). */
static void face_normal(const tt_mesh *m, const uint32_t *f, unsigned fs, double n[3])
{
    n[0] = n[1] = n[2] = 0;
    for (unsigned i = 0; i < fs; i++) {
        const double *a = &m->points[3 * (size_t)f[i]], *b = &m->points[3 * (size_t)f[(i + 1) % fs]];
        n[0] += (a[1] - b[1]) * (a[2] + b[2]);
        n[1] += (a[2] - b[2]) * (a[0] + b[0]);
        n[2] += (a[0] - b[0]) * (a[1] + b[1]);
    }
}

/* Do faces f and g fold: normals more than TT_FOLD_ANGLE_DEG apart? */
static int faces_fold(const tt_mesh *m, uint32_t f, uint32_t g, unsigned fs)
{
    double a[3], b[3];
    face_normal(m, &m->faces[(size_t)fs * f], fs, a);
    face_normal(m, &m->faces[(size_t)fs * g], fs, b);
    double la = sqrt(v3_norm2(a)), lb = sqrt(v3_norm2(b));
    if (!(la > 0) || !(lb > 0))
        return 0; /* degenerate: counted as such */
    return v3_dot(a, b) < cos(TT_FOLD_ANGLE_DEG * 3.14159265358979323846 / 180) * la * lb;
}

tt_status tt_mesh_check(tt_context *ctx, const tt_mesh *mesh, const tt_check_options *opt,
                        tt_mesh_report *rep)
{
    memset(rep, 0, sizeof *rep);
    size_t V = mesh->point_count, F = mesh->face_count;
    unsigned fs = mesh->face_size;
    rep->vertices = V;
    rep->faces = F;
    if (F && fs != 3 && fs != 4)
        return tt_error(ctx, TT_ERR_USAGE, "check: face size %u is not 3 or 4", fs);
    if (V > UINT32_MAX - 1 || (F && F > (UINT32_MAX - 1) / fs))
        return tt_error(ctx, TT_ERR_LIMIT, "check: mesh of %zu points and %zu faces is too large",
                        V, F);
    size_t NC = F * fs;
    for (size_t i = 0; i < NC; i++)
        if (mesh->faces[i] >= V)
            return tt_error(ctx, TT_ERR_INVALID,
                            "check: face %zu refers to vertex %u, but the mesh has %zu", i / fs,
                            mesh->faces[i], V);
    tt_status st = TT_OK;
    uint32_t *off = tt_calloc(ctx, V + 1, sizeof *off);
    uint32_t *crn = tt_alloc(ctx, (NC ? NC : 1) * sizeof *crn);
    uint32_t *fpar = tt_alloc(ctx, (F ? F : 1) * sizeof *fpar);
    uint32_t *vpar = tt_alloc(ctx, (V ? V : 1) * sizeof *vpar);
    unsigned char *onb = tt_calloc(ctx, V ? V : 1, 1);
    entry *ent = NULL;
    uint32_t *lpar = NULL;
    size_t capent = 0;
    if (!off || !crn || !fpar || !vpar || !onb) {
        st = tt_error(ctx, TT_ERR_NOMEM, "check: out of memory checking %zu faces", F);
        goto done;
    }
    for (size_t i = 0; i < NC; i++)
        off[mesh->faces[i] + 1]++;
    for (size_t v = 0; v < V; v++)
        off[v + 1] += off[v];
    for (size_t i = 0; i < NC; i++)
        crn[off[mesh->faces[i]]++] = (uint32_t)i;
    for (size_t v = V; v > 0; v--) /* restore the offsets */
        off[v] = off[v - 1];
    off[0] = 0;
    for (size_t f = 0; f < F; f++) {
        fpar[f] = (uint32_t)f;
        rep->degenerate_faces += (size_t)face_degenerate(mesh, &mesh->faces[fs * f], fs);
    }
    for (size_t v = 0; v < V; v++)
        vpar[v] = (uint32_t)v;
    size_t E = 0;
    for (size_t v = 0; v < V; v++) {
        size_t deg = off[v + 1] - off[v];
        if (deg == 0) {
            rep->unused_vertices++;
            continue;
        }
        if (2 * deg > capent) {
            capent = 4 * deg;
            entry *ne = tt_realloc(ctx, ent, capent * sizeof *ent);
            uint32_t *nl = tt_realloc(ctx, lpar, capent * sizeof *lpar);
            if (ne)
                ent = ne;
            if (nl)
                lpar = nl;
            if (!ne || !nl) {
                st = tt_error(ctx, TT_ERR_NOMEM, "check: out of memory at vertex %zu", v);
                goto done;
            }
        }
        size_t ne = 0;
        for (size_t c = 0; c < deg; c++) {
            uint32_t h = crn[off[v] + c];
            uint32_t f = h / fs, j = h % fs;
            const uint32_t *fv = &mesh->faces[(size_t)fs * f];
            uint32_t nx = fv[(j + 1) % fs], pv = fv[(j + fs - 1) % fs];
            lpar[c] = (uint32_t)c;
            if (nx != v)
                ent[ne++] = (entry){nx, (uint32_t)c, f, 1};
            if (pv != v)
                ent[ne++] = (entry){pv, (uint32_t)c, f, 0};
        }
        sort_entries(ent, ne);
        size_t unions = 0;
        for (size_t i = 0; i < ne;) {
            size_t j = i;
            uint32_t nout = 0, nin = 0;
            while (j < ne && ent[j].w == ent[i].w) {
                nout += ent[j].out;
                nin += !ent[j].out;
                j++;
            }
            size_t n = j - i;
            if (n == 2)
                unions += (size_t)unite(lpar, ent[i].corner, ent[i + 1].corner);
            uint32_t w = ent[i].w;
            if (w > v) { /* each edge once, at its smaller end */
                E++;
                if (n == 1) {
                    rep->boundary_edges++;
                    unite(vpar, (uint32_t)v, w);
                    onb[v] = onb[w] = 1;
                } else if (n == 2) {
                    if (nout != 1 || nin != 1)
                        rep->misoriented_edges++;
                    rep->folds += (size_t)faces_fold(mesh, ent[i].face, ent[i + 1].face, fs);
                } else {
                    rep->nonmanifold_edges++;
                }
                for (size_t k = i + 1; k < j; k++)
                    unite(fpar, ent[i].face, ent[k].face);
            }
            i = j;
        }
        if (deg - unions > 1)
            rep->nonmanifold_vertices++;
    }
    rep->edges = E;
    for (size_t f = 0; f < F; f++)
        rep->components += find(fpar, (uint32_t)f) == f;
    for (size_t v = 0; v < V; v++)
        rep->boundary_loops += onb[v] && find(vpar, (uint32_t)v) == v;
    rep->euler = (long)(V - rep->unused_vertices) - (long)E + (long)F;
    rep->manifold =
        rep->nonmanifold_edges == 0 && rep->nonmanifold_vertices == 0 && rep->degenerate_faces == 0;
    rep->oriented = rep->manifold && rep->misoriented_edges == 0;
    rep->closed = rep->oriented && rep->boundary_edges == 0;
    if (opt && opt->self_intersections) {
        size_t count = 0;
        if ((st = tt_mesh_self_intersections_(ctx, mesh, &count)))
            goto done;
        rep->self_intersections = count;
        if (fs == 4 &&
            (st = tt_mesh_self_intersection_pairs_split_(ctx, mesh, &count, NULL, 0, 0)))
            goto done;
        rep->self_intersections_either_diagonal = count;
        rep->self_intersections_checked = 1;
    }
done:
    tt_free(ctx, off);
    tt_free(ctx, crn);
    tt_free(ctx, fpar);
    tt_free(ctx, vpar);
    tt_free(ctx, onb);
    tt_free(ctx, ent);
    tt_free(ctx, lpar);
    return st;
}
