/* Two-way distance between a mesh and a tree's ideal surface (the boundary
 * of the union of its round cones, tt_ideal), for the benchmarks
 * (bench_fidelity, bench_openvdb):
 *   - mesh -> union: every vertex's |signed distance| / the local radius
 *     (vertices projected onto the union make this 0 by construction);
 *   - union -> mesh: points sampled on the union (the lateral surface of
 *     every round cone and the sphere of every section, kept where they lie
 *     on the union's boundary) -> the nearest point of the mesh's triangles
 *     (quads split along their shorter diagonal), / the local radius: this
 *     one sees the faces between the vertices and any branch the mesh lacks.
 * Zones: "joint" within TT_JOINT_ZONE joint radii of a joint centre, else
 * "tube" (as tt_measure_fidelity).  Open ends: the outer half of a leaf's
 * last sphere and of a root's first sphere is not sampled (the surface ends
 * there with an open rim, or one cap quad).  Distances are capped at
 * TW_CAP radii (a missing branch counts as TW_CAP).  Figures only. */
#ifndef TT_BENCH_TWOWAY_H
#define TT_BENCH_TWOWAY_H

#include "tubetree/mesher.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define TW_CAP 5.0
#define TW_ZONE 2.0 /* TT_JOINT_ZONE */

typedef struct tw_figures {
    double v_tube_p95, v_joint_p95;    /* mesh vertices -> union, % of r */
    double s_tube_p95, s_joint_p95;    /* union samples -> mesh, % of r  */
    double s_tube_max, s_joint_max;
    size_t samples, vertices;
    double s_all_p95;                  /* all samples -> mesh, % of r    */
    double s_near_p95;                 /* ... of the samples within 0.5 r (the surface
                                          the mesh has), % of r          */
    size_t s_far;                      /* samples farther than 0.5 r from the mesh:
                                          surface the mesh lacks (a dropped branch) */
} tw_figures;

static int tw_cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static double tw_p95(double *v, size_t n)
{
    if (!n)
        return 0;
    qsort(v, n, sizeof *v, tw_cmp);
    return v[(size_t)floor(0.95 * (double)(n - 1))];
}

/* ---- the mesh's triangles in a hashed uniform grid ---------------------- */
typedef struct tw_grid {
    const double *pts;
    uint32_t *tri;          /* [3 nt] */
    size_t nt;
    double lo[3], h;
    uint64_t *key;          /* unique cell keys, hashed */
    size_t *first, mask;    /* key slot -> range in ent */
    size_t *start;          /* per slot: start, start + count in ent */
    uint32_t *ent;
} tw_grid;

static uint64_t tw_ckey(int64_t x, int64_t y, int64_t z)
{
    return (uint64_t)(x & 0x1FFFFF) | (uint64_t)(y & 0x1FFFFF) << 21 | (uint64_t)(z & 0x1FFFFF) << 42;
}

static size_t tw_slot(const tw_grid *g, uint64_t k)
{
    size_t s = (size_t)((k * UINT64_C(0x9E3779B97F4A7C15)) >> 20) & g->mask;
    while (g->key[s] != UINT64_MAX && g->key[s] != k)
        s = (s + 1) & g->mask;
    return s;
}

static void tw_grid_free(tw_grid *g)
{
    free(g->tri);
    free(g->key);
    free(g->start);
    free(g->ent);
    memset(g, 0, sizeof *g);
}

static int tw_grid_build(tw_grid *g, const tt_mesh *m)
{
    memset(g, 0, sizeof *g);
    g->pts = m->points;
    size_t nt = m->face_size == 4 ? 2 * m->face_count : m->face_count;
    g->tri = malloc((3 * nt + 1) * sizeof *g->tri);
    if (!g->tri)
        return -1;
    const double *p = m->points;
    for (size_t f = 0, t = 0; f < m->face_count; f++) {
        const uint32_t *v = m->faces + (size_t)m->face_size * f;
        if (m->face_size == 3) {
            memcpy(g->tri + 3 * t++, v, 3 * sizeof *v);
            continue;
        }
        double d02 = 0, d13 = 0;
        for (int k = 0; k < 3; k++) {
            double a = p[3 * v[0] + k] - p[3 * v[2] + k], b = p[3 * v[1] + k] - p[3 * v[3] + k];
            d02 += a * a, d13 += b * b;
        }
        uint32_t s[2][3] = {{v[0], v[1], v[2]}, {v[0], v[2], v[3]}},
                 o[2][3] = {{v[0], v[1], v[3]}, {v[1], v[2], v[3]}};
        memcpy(g->tri + 3 * t, d02 <= d13 ? s : o, 6 * sizeof *v);
        t += 2;
    }
    g->nt = nt;
    /* cell: 2 x the mean triangle extent */
    double ext = 0;
    for (int k = 0; k < 3; k++)
        g->lo[k] = INFINITY;
    for (size_t t = 0; t < nt; t++) {
        double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
        for (int j = 0; j < 3; j++)
            for (int k = 0; k < 3; k++) {
                double x = p[3 * (size_t)g->tri[3 * t + j] + k];
                lo[k] = fmin(lo[k], x), hi[k] = fmax(hi[k], x);
            }
        for (int k = 0; k < 3; k++) {
            ext += (hi[k] - lo[k]) / 3;
            g->lo[k] = fmin(g->lo[k], lo[k]);
        }
    }
    g->h = nt ? fmax(2 * ext / (double)nt, 1e-9) : 1;
    for (int k = 0; k < 3; k++)
        g->lo[k] -= 1e6 * g->h; /* cell coordinates stay positive */
    /* (cell key << 32 | triangle) for every cell a triangle's box covers */
    size_t cap = 4 * nt + 16, n = 0;
    uint64_t *kt = malloc(cap * sizeof *kt);
    uint32_t *ktri = malloc(cap * sizeof *ktri);
    if (!kt || !ktri) {
        free(kt);
        free(ktri);
        return -1;
    }
    for (size_t t = 0; t < nt; t++) {
        int64_t c0[3], c1[3];
        for (int k = 0; k < 3; k++) {
            double lo = INFINITY, hi = -INFINITY;
            for (int j = 0; j < 3; j++) {
                double x = p[3 * (size_t)g->tri[3 * t + j] + k];
                lo = fmin(lo, x), hi = fmax(hi, x);
            }
            c0[k] = (int64_t)floor((lo - g->lo[k]) / g->h);
            c1[k] = (int64_t)floor((hi - g->lo[k]) / g->h);
        }
        for (int64_t z = c0[2]; z <= c1[2]; z++)
            for (int64_t y = c0[1]; y <= c1[1]; y++)
                for (int64_t x = c0[0]; x <= c1[0]; x++) {
                    if (n == cap) {
                        cap *= 2;
                        uint64_t *a = realloc(kt, cap * sizeof *kt);
                        uint32_t *b = a ? realloc(ktri, cap * sizeof *ktri) : NULL;
                        if (a)
                            kt = a;
                        if (b)
                            ktri = b;
                        if (!a || !b) {
                            free(kt);
                            free(ktri);
                            return -1;
                        }
                    }
                    kt[n] = tw_ckey(x, y, z);
                    ktri[n++] = (uint32_t)t;
                }
    }
    /* count per key through the hash, then fill */
    size_t slots = 16;
    while (slots < 2 * n + 2)
        slots *= 2;
    g->mask = slots - 1;
    g->key = malloc(slots * sizeof *g->key);
    g->start = calloc(slots + 1, sizeof *g->start);
    g->ent = malloc((n + 1) * sizeof *g->ent);
    size_t *cnt = calloc(slots, sizeof *cnt);
    if (!g->key || !g->start || !g->ent || !cnt) {
        free(kt);
        free(ktri);
        free(cnt);
        return -1;
    }
    memset(g->key, 0xff, slots * sizeof *g->key);
    for (size_t i = 0; i < n; i++) {
        size_t s = tw_slot(g, kt[i]);
        g->key[s] = kt[i];
        cnt[s]++;
    }
    size_t acc = 0;
    for (size_t s = 0; s < slots; s++) {
        g->start[s] = acc;
        acc += cnt[s];
        cnt[s] = g->start[s];
    }
    g->start[slots] = acc;
    for (size_t i = 0; i < n; i++)
        g->ent[cnt[tw_slot(g, kt[i])]++] = ktri[i];
    free(cnt);
    free(kt);
    free(ktri);
    return 0;
}

/* Squared distance from p to triangle abc (Ericson, Real-Time Collision
 * Detection 5.1.5). */
static double tw_tri_dist2(const double *p, const double *a, const double *b, const double *c)
{
    double ab[3], ac[3], ap[3], q[3];
    for (int k = 0; k < 3; k++)
        ab[k] = b[k] - a[k], ac[k] = c[k] - a[k], ap[k] = p[k] - a[k];
#define TW_DOT(u, v) ((u)[0] * (v)[0] + (u)[1] * (v)[1] + (u)[2] * (v)[2])
    double d1 = TW_DOT(ab, ap), d2 = TW_DOT(ac, ap);
    if (d1 <= 0 && d2 <= 0) {
        memcpy(q, a, sizeof q);
    } else {
        double bp[3], cp[3];
        for (int k = 0; k < 3; k++)
            bp[k] = p[k] - b[k], cp[k] = p[k] - c[k];
        double d3 = TW_DOT(ab, bp), d4 = TW_DOT(ac, bp), d5 = TW_DOT(ab, cp), d6 = TW_DOT(ac, cp);
        double vc = d1 * d4 - d3 * d2, vb = d5 * d2 - d1 * d6, va = d3 * d6 - d5 * d4;
        if (d3 >= 0 && d4 <= d3) {
            memcpy(q, b, sizeof q);
        } else if (vc <= 0 && d1 >= 0 && d3 <= 0) {
            double v = d1 / (d1 - d3);
            for (int k = 0; k < 3; k++)
                q[k] = a[k] + v * ab[k];
        } else if (d6 >= 0 && d5 <= d6) {
            memcpy(q, c, sizeof q);
        } else if (vb <= 0 && d2 >= 0 && d6 <= 0) {
            double w = d2 / (d2 - d6);
            for (int k = 0; k < 3; k++)
                q[k] = a[k] + w * ac[k];
        } else if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
            double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
            for (int k = 0; k < 3; k++)
                q[k] = b[k] + w * (c[k] - b[k]);
        } else {
            double den = 1 / (va + vb + vc), v = vb * den, w = vc * den;
            for (int k = 0; k < 3; k++)
                q[k] = a[k] + v * ab[k] + w * ac[k];
        }
    }
#undef TW_DOT
    double d[3] = {p[0] - q[0], p[1] - q[1], p[2] - q[2]};
    return d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
}

/* Distance from p to the mesh, searched out to `limit` (returns limit when
 * nothing is nearer): rings of cells until the ring's inner distance
 * exceeds the best found. */
static double tw_grid_dist(const tw_grid *g, const double p[3], double limit)
{
    int64_t c[3];
    for (int k = 0; k < 3; k++)
        c[k] = (int64_t)floor((p[k] - g->lo[k]) / g->h);
    double best2 = limit * limit;
    int64_t kmax = (int64_t)ceil(limit / g->h) + 1;
    for (int64_t r = 0; r <= kmax; r++) {
        if (r > 0 && (double)(r - 1) * g->h >= sqrt(best2))
            break;
        for (int64_t z = -r; z <= r; z++)
            for (int64_t y = -r; y <= r; y++)
                for (int64_t x = -r; x <= r; x++) {
                    if (r > 0 && llabs(x) != r && llabs(y) != r && llabs(z) != r)
                        continue;
                    size_t s = tw_slot(g, tw_ckey(c[0] + x, c[1] + y, c[2] + z));
                    if (g->key[s] == UINT64_MAX)
                        continue;
                    for (size_t i = g->start[s]; i < g->start[s + 1]; i++) {
                        const uint32_t *t = g->tri + 3 * (size_t)g->ent[i];
                        double d2 = tw_tri_dist2(p, g->pts + 3 * (size_t)t[0], g->pts + 3 * (size_t)t[1],
                                                 g->pts + 3 * (size_t)t[2]);
                        if (d2 < best2)
                            best2 = d2;
                    }
                }
    }
    return sqrt(best2);
}

/* ---- samples on the union ----------------------------------------------- */
/* Calls fn(user, point, local radius, joint?) for each sample of the union
 * of `tree` about `step` radii apart; returns the number. */
typedef void (*tw_sample_fn)(void *user, const double p[3], double r, int joint);

static void tw_perp(const double d[3], double u[3], double w[3])
{
    double a[3] = {0, 0, 0};
    a[fabs(d[0]) <= fabs(d[1]) && fabs(d[0]) <= fabs(d[2]) ? 0 : fabs(d[1]) <= fabs(d[2]) ? 1 : 2] = 1;
    u[0] = d[1] * a[2] - d[2] * a[1], u[1] = d[2] * a[0] - d[0] * a[2], u[2] = d[0] * a[1] - d[1] * a[0];
    double n = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
    for (int k = 0; k < 3; k++)
        u[k] /= n;
    w[0] = d[1] * u[2] - d[2] * u[1], w[1] = d[2] * u[0] - d[0] * u[2], w[2] = d[0] * u[1] - d[1] * u[0];
}

static size_t tw_keep(const tt_ideal *id, const double p[3], double r, tw_sample_fn fn, void *user)
{
    tt_ideal_info info;
    double d = tt_ideal_distance(id, p, &info);
    if (fabs(d) > 1e-6 * r)
        return 0; /* inside another cone */
    fn(user, p, info.radius, info.joint_distance < TW_ZONE * info.joint_radius);
    return 1;
}

static size_t tw_sample_union(const tt_tree *tree, const tt_ideal *id, double step, tw_sample_fn fn,
                              void *user)
{
    const tt_segment *sg = tt_tree_segments(tree);
    const tt_section *q = tt_tree_sections(tree);
    size_t n = 0;
    const int K = (int)ceil(2 * 3.14159265358979 / step);
    const int NS = (int)ceil(4 * 3.14159265358979 / (step * step));
    for (size_t s = 0; s < tt_tree_segment_count(tree); s++) {
        const tt_section *sec = q + sg[s].first;
        uint32_t m = sg[s].count;
        for (uint32_t i = 0; i < m; i++) {
            /* the sphere of section i (a child's section 0 is its parent's end) */
            if (i == 0 && sg[s].parent >= 0)
                continue;
            const tt_section *x = &sec[i];
            double out[3] = {0, 0, 0};
            int open = 0; /* a root's start or a leaf's end: its outer half is open */
            if (m >= 2 && i == 0) {
                open = 1;
                for (int k = 0; k < 3; k++)
                    out[k] = sec[0].c[k] - sec[1].c[k];
            } else if (m >= 2 && i == m - 1 && sg[s].first_child < 0) {
                open = 1;
                for (int k = 0; k < 3; k++)
                    out[k] = sec[m - 1].c[k] - sec[m - 2].c[k];
            }
            for (int j = 0; j < NS; j++) { /* Fibonacci sphere */
                double z = 1 - (2 * j + 1.0) / NS, rr = sqrt(1 - z * z), a = j * 2.399963229728653;
                double dir[3] = {rr * cos(a), rr * sin(a), z}, p[3];
                if (open && dir[0] * out[0] + dir[1] * out[1] + dir[2] * out[2] >= 0)
                    continue;
                for (int k = 0; k < 3; k++)
                    p[k] = x->c[k] + x->r * dir[k];
                n += tw_keep(id, p, x->r, fn, user);
            }
            if (i + 1 == m)
                continue;
            /* the lateral surface of slab i -> i+1 */
            const tt_section *A = &sec[i], *B = &sec[i + 1];
            double d[3] = {B->c[0] - A->c[0], B->c[1] - A->c[1], B->c[2] - A->c[2]};
            double L = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
            if (!(L > fabs(A->r - B->r)))
                continue; /* one sphere holds the other */
            for (int k = 0; k < 3; k++)
                d[k] /= L;
            double sn = (A->r - B->r) / L, cs = sqrt(1 - sn * sn), u[3], w[3];
            tw_perp(d, u, w);
            double rm = fmin(A->r, B->r);
            int along = (int)ceil(L / (step * rm));
            for (int a = 0; a < K; a++) {
                double th = 2 * 3.14159265358979 * (a + 0.5) / K, nv[3];
                for (int k = 0; k < 3; k++)
                    nv[k] = cs * (cos(th) * u[k] + sin(th) * w[k]) + sn * d[k];
                for (int b = 0; b < along; b++) {
                    double t = (b + 0.5) / along, p[3];
                    for (int k = 0; k < 3; k++)
                        p[k] = (1 - t) * (A->c[k] + A->r * nv[k]) + t * (B->c[k] + B->r * nv[k]);
                    n += tw_keep(id, p, rm, fn, user);
                }
            }
        }
    }
    return n;
}

/* ---- both directions ------------------------------------------------------ */
typedef struct tw_acc {
    const tw_grid *g;
    double *tube, *joint;
    size_t nt, nj, cap_t, cap_j;
    int fail;
} tw_acc;

static void tw_push(double **v, size_t *n, size_t *cap, double x, int *fail)
{
    if (*n == *cap) {
        size_t c = *cap ? 2 * *cap : 4096;
        double *t = realloc(*v, c * sizeof *t);
        if (!t) {
            *fail = 1;
            return;
        }
        *v = t, *cap = c;
    }
    (*v)[(*n)++] = x;
}

static void tw_on_sample(void *user, const double p[3], double r, int joint)
{
    tw_acc *a = user;
    double rel = tw_grid_dist(a->g, p, TW_CAP * r) / r;
    if (joint)
        tw_push(&a->joint, &a->nj, &a->cap_j, rel, &a->fail);
    else
        tw_push(&a->tube, &a->nt, &a->cap_t, rel, &a->fail);
}

/* Both directions of mesh m against the union of `tree`; samples about
 * `step` radii apart (0.25 is fine).  0 on success. */
static int tw_measure(tt_context *ctx, const tt_mesh *m, const tt_tree *tree, double step,
                      tw_figures *f)
{
    memset(f, 0, sizeof *f);
    tt_ideal *id;
    if (tt_ideal_create(ctx, tree, &id))
        return -1;
    tw_grid g;
    tw_acc a;
    memset(&a, 0, sizeof a);
    int rc = -1;
    if (tw_grid_build(&g, m))
        goto done;
    a.g = &g;
    for (size_t i = 0; i < m->point_count; i++) { /* vertices -> union */
        tt_ideal_info info;
        double d = fabs(tt_ideal_distance(id, m->points + 3 * i, &info)) / info.radius;
        if (info.joint_distance < TW_ZONE * info.joint_radius)
            tw_push(&a.joint, &a.nj, &a.cap_j, d, &a.fail);
        else
            tw_push(&a.tube, &a.nt, &a.cap_t, d, &a.fail);
    }
    f->vertices = m->point_count;
    f->v_tube_p95 = 100 * tw_p95(a.tube, a.nt);
    f->v_joint_p95 = 100 * tw_p95(a.joint, a.nj);
    a.nt = a.nj = 0;
    f->samples = tw_sample_union(tree, id, step, tw_on_sample, &a);
    for (size_t i = 0; i < a.nt; i++)
        f->s_far += a.tube[i] > 0.5;
    for (size_t i = 0; i < a.nj; i++)
        f->s_far += a.joint[i] > 0.5;
    {
        double *all = malloc((a.nt + a.nj + 1) * sizeof *all);
        if (all) {
            memcpy(all, a.tube, a.nt * sizeof *all);
            if (a.nj)
                memcpy(all + a.nt, a.joint, a.nj * sizeof *all);
            f->s_all_p95 = 100 * tw_p95(all, a.nt + a.nj);
            size_t nn = 0;
            for (size_t i = 0; i < a.nt + a.nj; i++)
                if (all[i] <= 0.5)
                    all[nn++] = all[i];
            f->s_near_p95 = 100 * tw_p95(all, nn);
            free(all);
        } else {
            a.fail = 1;
        }
    }
    f->s_tube_p95 = 100 * tw_p95(a.tube, a.nt);
    f->s_joint_p95 = 100 * tw_p95(a.joint, a.nj);
    f->s_tube_max = a.nt ? 100 * a.tube[a.nt - 1] : 0;
    f->s_joint_max = a.nj ? 100 * a.joint[a.nj - 1] : 0;
    rc = a.fail ? -1 : 0;
done:
    tw_grid_free(&g);
    free(a.tube);
    free(a.joint);
    tt_ideal_destroy(id);
    return rc;
}

#endif
