/* Segmentations in: the two radii of a mask (extraction.h, "Segmentations").
 *  - tt_mask_inscribed_radius: the radius of the largest ball centred at a
 *    point that stays inside the mask (VMTK's MaximumInscribedSphereRadius).
 *  - tt_mesh_to_mask_wall: a surface built from the mask's tree (round
 *    tubes) pulled onto the mask's wall, where sections are not round. */
#include "extract_internal.h"
#include "tubetree/extraction.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static size_t vox(const size_t dim[3], long x, long y, long z)
{
    return (size_t)x + dim[0] * ((size_t)y + dim[1] * (size_t)z);
}

double tt_mask_inscribed_radius(const tt_volume *grid, const uint8_t *mask, const double p[3],
                                double reach)
{
    double ijk[3];
    if (!grid || !mask || !tt_volume_lps_to_index(grid, p, ijk))
        return 0.0;
    long lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
        long w = (long)ceil(reach / grid->spacing[a]) + 1;
        lo[a] = (long)floor(ijk[a]) - w;
        hi[a] = (long)ceil(ijk[a]) + w;
    }
    double best = reach * reach;
    for (long z = lo[2]; z <= hi[2]; ++z)
        for (long y = lo[1]; y <= hi[1]; ++y)
            for (long x = lo[0]; x <= hi[0]; ++x) {
                int out = x < 0 || y < 0 || z < 0 || x >= (long)grid->dim[0] ||
                          y >= (long)grid->dim[1] || z >= (long)grid->dim[2] ||
                          !mask[vox(grid->dim, x, y, z)];
                if (!out)
                    continue;
                /* an outside voxel is its whole box (centre +- half a voxel) */
                const double v[3] = {(double)x, (double)y, (double)z};
                double d2 = 0.0;
                for (int a = 0; a < 3; ++a) {
                    double e = fmax(fabs(ijk[a] - v[a]) - 0.5, 0.0) * grid->spacing[a];
                    d2 += e * e;
                }
                best = d2 < best ? d2 : best;
            }
    return sqrt(best);
}

/* ---- the wall ------------------------------------------------------------ */

typedef struct wall_field_ {
    const tt_volume *grid;
    const float *f; /* the mask, 0 or 1 */
} wall_field_;

/* Trilinear value at LPS p (0 outside the grid). */
static double field_at(const wall_field_ *W, const double p[3])
{
    double ijk[3];
    if (!tt_volume_lps_to_index(W->grid, p, ijk))
        return 0.0;
    const size_t *d = W->grid->dim;
    long b[3];
    double t[3];
    for (int a = 0; a < 3; ++a) {
        b[a] = (long)floor(ijk[a]);
        t[a] = ijk[a] - (double)b[a];
    }
    double v = 0.0;
    for (int c = 0; c < 8; ++c) {
        long x = b[0] + (c & 1), y = b[1] + (c >> 1 & 1), z = b[2] + (c >> 2 & 1);
        if (x < 0 || y < 0 || z < 0 || x >= (long)d[0] || y >= (long)d[1] || z >= (long)d[2])
            continue;
        double w = (c & 1 ? t[0] : 1 - t[0]) * (c >> 1 & 1 ? t[1] : 1 - t[1]) *
                   (c >> 2 & 1 ? t[2] : 1 - t[2]);
        v += w * W->f[vox(d, x, y, z)];
    }
    return v;
}

/* Signed step along n from p to the field's 0.5 level: outward (t > 0) from
 * inside, inward from outside; 0 when none lies within reach. */
static double to_wall(const wall_field_ *W, const double p[3], const double n[3], double reach,
                      double step)
{
    double x[3];
    int inside = field_at(W, p) > 0.5;
    double dir = inside ? 1.0 : -1.0, prev = 0.0;
    for (double t = step; t <= reach + 1e-9; t += step) {
        for (int a = 0; a < 3; ++a)
            x[a] = p[a] + dir * t * n[a];
        if ((field_at(W, x) > 0.5) != inside) {
            double lo = prev, hi = t; /* lo on p's side */
            for (int it = 0; it < 8; ++it) {
                double m = 0.5 * (lo + hi);
                for (int a = 0; a < 3; ++a)
                    x[a] = p[a] + dir * m * n[a];
                if ((field_at(W, x) > 0.5) == inside)
                    lo = m;
                else
                    hi = m;
            }
            return dir * 0.5 * (lo + hi);
        }
        prev = t;
    }
    return 0.0;
}

/* The mask as a float field (its trilinear 0.5 level: the voxels' faces,
 * corners rounded within a voxel). */
static tt_status as_field(tt_context *ctx, const tt_volume *grid, const uint8_t *mask, float **out)
{
    const size_t n = tt_volume_voxel_count(grid);
    float *f = tt_alloc(ctx, n * sizeof *f);
    if (!f)
        return tt_error(ctx, TT_ERR_NOMEM, "mask: out of memory for the wall field (%zu voxels)",
                        n);
    for (size_t i = 0; i < n; ++i)
        f[i] = mask[i] ? 1.0f : 0.0f;
    *out = f;
    return TT_OK;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Area-weighted vertex normals (Newell per face), pointing out of the
 * enclosed volume whichever way the faces are oriented. */
static void vertex_normals(const tt_mesh *m, double *nrm)
{
    memset(nrm, 0, 3 * m->point_count * sizeof *nrm);
    const unsigned fs = m->face_size;
    for (size_t f = 0; f < m->face_count; ++f) {
        const uint32_t *v = m->faces + (size_t)fs * f;
        double s[3] = {0, 0, 0};
        for (unsigned k = 0; k < fs; ++k) {
            const double *a = m->points + 3 * v[k], *b = m->points + 3 * v[(k + 1) % fs];
            s[0] += (a[1] - b[1]) * (a[2] + b[2]);
            s[1] += (a[2] - b[2]) * (a[0] + b[0]);
            s[2] += (a[0] - b[0]) * (a[1] + b[1]);
        }
        for (unsigned k = 0; k < fs; ++k)
            for (int a = 0; a < 3; ++a)
                nrm[3 * v[k] + a] += s[a];
    }
    /* 3 x signed volume = sum over points of p . (their share of the area
     * vectors); its sign says whether the faces turn outward */
    double vol = 0.0;
    for (size_t i = 0; i < m->point_count; ++i)
        for (int a = 0; a < 3; ++a)
            vol += m->points[3 * i + a] * nrm[3 * i + a];
    double sign = vol < 0 ? -1.0 : 1.0;
    for (size_t i = 0; i < m->point_count; ++i) {
        double *q = nrm + 3 * i, l = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]);
        for (int a = 0; a < 3; ++a)
            q[a] = l > 0 ? sign * q[a] / l : 0.0;
    }
}

/* One round of averaging each vertex's step with its face neighbours'. */
static void smooth_steps(const tt_mesh *m, double *t, double *sum, double *cnt)
{
    memset(sum, 0, m->point_count * sizeof *sum);
    memset(cnt, 0, m->point_count * sizeof *cnt);
    const unsigned fs = m->face_size;
    for (size_t f = 0; f < m->face_count; ++f) {
        const uint32_t *v = m->faces + (size_t)fs * f;
        for (unsigned k = 0; k < fs; ++k) {
            uint32_t a = v[k], b = v[(k + 1) % fs];
            sum[a] += t[b];
            cnt[a] += 1.0;
            sum[b] += t[a];
            cnt[b] += 1.0;
        }
    }
    for (size_t i = 0; i < m->point_count; ++i)
        if (cnt[i] > 0)
            t[i] = 0.5 * t[i] + 0.5 * sum[i] / cnt[i];
}

tt_status tt_mesh_to_mask_wall(tt_context *ctx, const tt_volume *grid, const uint8_t *mask,
                               tt_mesh *mesh, double reach, tt_mask_wall_stats *stats)
{
    tt_mask_wall_stats s;
    memset(&s, 0, sizeof s);
    if (stats)
        *stats = s;
    if (!grid || !grid->data || !mask || !mesh)
        return tt_error(ctx, TT_ERR_USAGE, "tt_mesh_to_mask_wall: needs a grid, a mask and a mesh");
    const size_t np = mesh->point_count;
    if (np == 0 || mesh->face_count == 0)
        return TT_OK;
    double hmin = fmin(grid->spacing[0], fmin(grid->spacing[1], grid->spacing[2]));
    if (!(reach > 0))
        reach = 6.0 * hmin;
    float *f = NULL;
    tt_status st = as_field(ctx, grid, mask, &f);
    if (st)
        return st;
    double *from = tt_alloc(ctx, 3 * np * sizeof *from), *nrm = tt_alloc(ctx, 3 * np * sizeof *nrm);
    double *t = tt_alloc(ctx, np * sizeof *t), *to = tt_alloc(ctx, 3 * np * sizeof *to);
    double *sum = tt_alloc(ctx, np * sizeof *sum), *cnt = tt_alloc(ctx, np * sizeof *cnt);
    if (!from || !nrm || !t || !to || !sum || !cnt) {
        st = tt_error(ctx, TT_ERR_NOMEM, "mask: out of memory for the wall of %zu points", np);
        goto done;
    }
    memcpy(from, mesh->points, 3 * np * sizeof *from);
    vertex_normals(mesh, nrm);
    wall_field_ W = {grid, f};
    for (size_t i = 0; i < np; ++i)
        t[i] = to_wall(&W, from + 3 * i, nrm + 3 * i, reach, 0.25 * hmin);
    smooth_steps(mesh, t, sum, cnt); /* the staircase's steps halved */
    for (size_t i = 0; i < np; ++i)
        for (int a = 0; a < 3; ++a)
            to[3 * i + a] = from[3 * i + a] + t[i] * nrm[3 * i + a];
    /* no new self-intersection (tt_mesh_move_guarded) */
    if ((st = tt_mesh_move_guarded(ctx, mesh, to, &s.restored, &s.held)))
        goto done;
    double *moved = sum; /* reuse: |step| of every point */
    for (size_t i = 0; i < np; ++i) {
        double e2 = 0.0;
        for (int a = 0; a < 3; ++a)
            e2 += (mesh->points[3 * i + a] - from[3 * i + a]) *
                  (mesh->points[3 * i + a] - from[3 * i + a]);
        moved[i] = sqrt(e2);
        s.moved += moved[i] > 1e-9;
        s.max_mm = fmax(s.max_mm, moved[i]);
    }
    for (size_t i = 0; i < np; ++i) /* median by sorting a copy */
        cnt[i] = moved[i];
    qsort(cnt, np, sizeof *cnt, cmp_double);
    s.median_mm = cnt[np / 2];
    if (mesh->normals) { /* the mesh's own normals follow the points */
        vertex_normals(mesh, nrm);
        for (size_t i = 0; i < 3 * np; ++i)
            mesh->normals[i] = (float)nrm[i];
    }
    if (stats)
        *stats = s;
done:
    tt_free(ctx, cnt);
    tt_free(ctx, sum);
    tt_free(ctx, to);
    tt_free(ctx, t);
    tt_free(ctx, nrm);
    tt_free(ctx, from);
    tt_free(ctx, f);
    return st;
}

/* ---- the ends ------------------------------------------------------------ */

static int inside_at(const tt_volume *grid, const uint8_t *mask, const double p[3])
{
    double ijk[3];
    if (!tt_volume_lps_to_index(grid, p, ijk))
        return 0;
    long v[3];
    for (int a = 0; a < 3; ++a) {
        v[a] = lround(ijk[a]);
        if (v[a] < 0 || v[a] >= (long)grid->dim[a])
            return 0;
    }
    return mask[vox(grid->dim, v[0], v[1], v[2])] != 0;
}

/* How far the mask goes on from end point e in direction d (unit): the
 * centre walks in quarter voxels while it is inside, at most `reach` mm. */
static double run_on(const tt_volume *grid, const uint8_t *mask, const double e[3],
                     const double d[3], double reach, double step)
{
    double t = 0.0, x[3];
    for (double s = step; s <= reach + 1e-9; s += step) {
        for (int a = 0; a < 3; ++a)
            x[a] = e[a] + s * d[a];
        if (!inside_at(grid, mask, x))
            break;
        t = s;
    }
    return t;
}

tt_status tt_mask_extend_ends_(tt_context *ctx, const tt_volume *grid, const uint8_t *mask,
                               tt_tree **tree, size_t *extended)
{
    size_t n = 0;
    double *xyz = NULL, *r = NULL;
    int64_t *parent = NULL;
    *extended = 0;
    tt_status st = tt_tree_to_points(ctx, *tree, &n, &xyz, &r, &parent);
    if (st || n < 2) {
        tt_free(ctx, xyz);
        tt_free(ctx, r);
        tt_free(ctx, parent);
        return st;
    }
    size_t cap = 2 * n;
    double *X = tt_alloc(ctx, 3 * cap * sizeof *X), *R = tt_alloc(ctx, cap * sizeof *R);
    int64_t *P = tt_alloc(ctx, cap * sizeof *P);
    int *kids = tt_calloc(ctx, n, sizeof *kids);
    int64_t *child = tt_alloc(ctx, n * sizeof *child);
    if (!X || !R || !P || !kids || !child) {
        st = tt_error(ctx, TT_ERR_NOMEM, "mask: out of memory for the tree's ends");
        goto done;
    }
    memcpy(X, xyz, 3 * n * sizeof *X);
    memcpy(R, r, n * sizeof *R);
    memcpy(P, parent, n * sizeof *P);
    for (size_t i = 0; i < n; ++i)
        if (parent[i] >= 0) {
            kids[parent[i]]++;
            child[parent[i]] = (int64_t)i;
        }
    double hmin = fmin(grid->spacing[0], fmin(grid->spacing[1], grid->spacing[2]));
    size_t m = n;
    for (size_t i = 0; i < n; ++i) {
        int leaf = kids[i] == 0 && parent[i] >= 0, root = parent[i] < 0 && kids[i] == 1;
        if (!leaf && !root)
            continue;
        /* the end's direction over about a radius of the path behind it */
        int64_t j = (int64_t)i;
        double back = 0.0;
        for (int k = 0; k < 64 && back < fmax(r[i], 2.0 * hmin); ++k) {
            int64_t nx = leaf ? parent[j] : (kids[j] == 1 ? child[j] : -1);
            if (nx < 0)
                break;
            double dd = 0;
            for (int a = 0; a < 3; ++a)
                dd += (xyz[3 * nx + a] - xyz[3 * j + a]) * (xyz[3 * nx + a] - xyz[3 * j + a]);
            back += sqrt(dd);
            j = nx;
        }
        double d[3], len = 0;
        for (int a = 0; a < 3; ++a) {
            d[a] = xyz[3 * i + a] - xyz[3 * j + a];
            len += d[a] * d[a];
        }
        len = sqrt(len);
        if (!(len > 0))
            continue;
        for (int a = 0; a < 3; ++a)
            d[a] /= len;
        /* thinning stops about a radius short of a tube's end */
        double t = run_on(grid, mask, xyz + 3 * i, d, 1.5 * r[i] + 2.0 * hmin, 0.25 * hmin);
        if (t < 0.5 * hmin)
            continue;
        for (int a = 0; a < 3; ++a)
            X[3 * m + a] = xyz[3 * i + a] + t * d[a];
        R[m] = r[i];
        if (leaf) {
            P[m] = (int64_t)i;
        } else {
            P[m] = -1;
            P[i] = (int64_t)m;
        }
        m++;
        (*extended)++;
    }
    if (*extended) {
        tt_tree *out = NULL;
        st = tt_tree_from_points(ctx, m, X, R, P, NULL, &out);
        if (st == TT_OK) {
            tt_tree_destroy(*tree);
            *tree = out;
        }
    }
done:
    tt_free(ctx, X);
    tt_free(ctx, R);
    tt_free(ctx, P);
    tt_free(ctx, kids);
    tt_free(ctx, child);
    tt_free(ctx, xyz);
    tt_free(ctx, r);
    tt_free(ctx, parent);
    return st;
}
