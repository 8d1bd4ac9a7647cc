/* tt_subdivide: Catmull–Clark refinement through the OpenSubdiv adapter, the
 * radius-true ring scale, vertex normals, and the radius-exact fit (fit.c). */
#define _POSIX_C_SOURCE 200809L
#include "tubetree/modules.h"

#include "fit.h"
#include "osd_adapter.h"

#include <math.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

static double now_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Mean radius of the closed uniform cubic B-spline whose 4 control points are
 * the corners of the unit square at radius 1 (the Catmull–Clark limit of a
 * straight 4-ring tube, and of its open end rings with VTX_BOUNDARY_EDGE_ONLY).
 * By symmetry one span suffices; midpoint rule in the curve parameter, which
 * is how a uniformly refined mesh samples the limit. */
static double unit_square_limit_mean_radius(void)
{
    const double P[4][2] = {{0, -1}, {1, 0}, {0, 1}, {-1, 0}}; /* P_{i-1} .. P_{i+2} */
    const int n = 4096;
    double sum = 0.0;
    for (int s = 0; s < n; s++) {
        double u = (s + 0.5) / n, v = 1.0 - u;
        double b[4] = {v * v * v / 6.0, (3 * u * u * u - 6 * u * u + 4) / 6.0,
                       (-3 * u * u * u + 3 * u * u + 3 * u + 1) / 6.0, u * u * u / 6.0};
        double x = 0, y = 0;
        for (int k = 0; k < 4; k++)
            x += b[k] * P[k][0], y += b[k] * P[k][1];
        sum += sqrt(x * x + y * y);
    }
    return sum / n;
}

double tt_ring_scale_for_limit(void)
{
    return 1.0 / unit_square_limit_mean_radius();
}

void tt_subdivide_options_default(tt_subdivide_options *opt)
{
    memset(opt, 0, sizeof *opt);
    opt->level = 2;
    opt->limit = 0;
    opt->fit = TT_FIT_IDEAL;
    opt->fit_blend_start = 0.8;
    opt->fit_blend_end = 2.0;
    opt->fit_joint_weight = 1.0;
    opt->fit_check = 1;
    opt->fit_max_step = 0.3;
    opt->fit_max_step_joint = 1.0;
    opt->fit_iterations = 16;
    opt->fit_relax = 8; /* a T's crotch needs 5 rounds to come onto the crease */
}

/* Area-weighted face normals summed into acc (float: at most a few faces
 * meet at a vertex, so float sums lose nothing that matters for a normal,
 * and the accumulator can be the output array itself).  Quads use the cross
 * of the diagonals (2 × vector area), triangles the cross of two edges; one
 * loop per face size so the corner loop is unrolled (it runs once per face
 * of a 16 M-quad level-2 mesh). */
static void add_normal(float *acc, uint32_t v, const float n[3])
{
    float *o = &acc[3 * (size_t)v];
    o[0] += n[0], o[1] += n[1], o[2] += n[2];
}

static void cross_to_float(const double e[3], const double g[3], float n[3])
{
    n[0] = (float)(e[1] * g[2] - e[2] * g[1]);
    n[1] = (float)(e[2] * g[0] - e[0] * g[2]);
    n[2] = (float)(e[0] * g[1] - e[1] * g[0]);
}

static void accumulate_face_normals(const tt_mesh *m, float *acc)
{
    const double *p = m->points;
    const uint32_t *q = m->faces;
    memset(acc, 0, 3 * m->point_count * sizeof *acc);
    if (m->face_size == 4) {
        for (size_t f = 0; f < m->face_count; f++, q += 4) {
            const double *a = &p[3 * (size_t)q[0]], *b = &p[3 * (size_t)q[1]];
            const double *c = &p[3 * (size_t)q[2]], *d = &p[3 * (size_t)q[3]];
            double e[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
            double g[3] = {d[0] - b[0], d[1] - b[1], d[2] - b[2]};
            float n[3];
            cross_to_float(e, g, n);
            for (int k = 0; k < 4; k++)
                add_normal(acc, q[k], n);
        }
    } else {
        for (size_t f = 0; f < m->face_count; f++, q += 3) {
            const double *a = &p[3 * (size_t)q[0]], *b = &p[3 * (size_t)q[1]];
            const double *c = &p[3 * (size_t)q[2]];
            double e[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
            double g[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
            float n[3];
            cross_to_float(e, g, n);
            for (int k = 0; k < 3; k++)
                add_normal(acc, q[k], n);
        }
    }
}

static void normalize_all(float *n, size_t count)
{
    for (size_t i = 0; i < count; i++, n += 3) {
        double len = sqrt((double)n[0] * n[0] + (double)n[1] * n[1] + (double)n[2] * n[2]);
        double s = len > 0 ? 1.0 / len : 0.0;
        for (int j = 0; j < 3; j++)
            n[j] = (float)(n[j] * s);
    }
}

tt_status tt_mesh_compute_normals(tt_context *ctx, tt_mesh *m)
{
    if (!m->normals) {
        tt_status st = tt_mesh_reserve(ctx, m, m->point_count, m->face_count, m->face_size, 1,
                                       m->face_segment != NULL);
        if (st)
            return st;
    }
    accumulate_face_normals(m, m->normals);
    normalize_all(m->normals, m->point_count);
    return TT_OK;
}

/* Limit normals are tan1 × tan2; make them agree with the face orientation
 * and replace degenerate ones by the face-based normal. */
static tt_status orient_limit_normals(tt_context *ctx, tt_mesh *m)
{
    float *acc = tt_alloc(ctx, 3 * (m->point_count ? m->point_count : 1) * sizeof *acc); /* zeroed by accumulate_face_normals */
    if (!acc)
        return tt_error(ctx, TT_ERR_NOMEM, "subdivide.c: out of memory for %zu normals",
                        m->point_count);
    accumulate_face_normals(m, acc);
    normalize_all(acc, m->point_count);
    for (size_t i = 0; i < m->point_count; i++) {
        float *n = &m->normals[3 * i];
        const float *a = &acc[3 * i];
        double dot = (double)n[0] * a[0] + (double)n[1] * a[1] + (double)n[2] * a[2];
        double nn = (double)n[0] * n[0] + (double)n[1] * n[1] + (double)n[2] * n[2];
        if (nn < 0.25) { /* degenerate tangents */
            for (int j = 0; j < 3; j++)
                n[j] = a[j];
        } else if (dot < 0) {
            for (int j = 0; j < 3; j++)
                n[j] = -n[j];
        }
    }
    tt_free(ctx, acc);
    return TT_OK;
}

/* Each output face's segment is its base face's: tt_osd_refine returns the
 * children of base face f as the consecutive faces [f·k, (f+1)·k)
 * (OpenSubdiv's parent-major order, checked there), k = 4^level for a quad
 * base, 3·4^(level-1) for a triangle base. */
static tt_status carry_face_segment(tt_context *ctx, const tt_mesh *base, int level, tt_mesh *m)
{
    if (!base->face_segment)
        return TT_OK;
    size_t k = level == 0 ? 1 : (size_t)(base->face_size == 3 ? 3 : 4) << (2 * (level - 1));
    if (m->face_count != k * base->face_count)
        return tt_error(ctx, TT_ERR_INTERNAL, "subdivide.c: %zu faces at level %d of %zu base faces",
                        m->face_count, level, base->face_count);
    tt_status st = tt_mesh_reserve(ctx, m, m->point_count, m->face_count, m->face_size,
                                   m->normals != NULL, 1);
    if (st)
        return st;
    int32_t *dst = m->face_segment;
    for (size_t f = 0; f < base->face_count; f++)
        for (size_t j = 0; j < k; j++)
            *dst++ = base->face_segment[f];
    return TT_OK;
}

/* The fit (fit.c: along the normals onto the ideal surface, folds and, with
 * opt->fit_check, new self-intersections held back locally), then normals
 * of the fitted surface. */
static tt_status fit_checked(tt_context *ctx, tt_mesh *m, const tt_tree *tree,
                             const tt_subdivide_options *opt, tt_subdivide_stats *s)
{
    tt_status st = tt_fit_ideal(ctx, m, tree, opt, s);
    if (!st)
        st = tt_mesh_compute_normals(ctx, m);
    if (!st && s->fit_new_intersections)
        tt_warn(ctx, "tt_subdivide: the fit left %zu new intersecting face pairs",
                s->fit_new_intersections);
    return st;
}

uint64_t tt_machine_max_faces(void)
{
    long pages = sysconf(_SC_PHYS_PAGES), size = sysconf(_SC_PAGESIZE);
    if (pages <= 0 || size <= 0)
        return 400000000ull;
    return (uint64_t)((double)pages * (double)size / 2.0 / TT_BYTES_PER_FACE);
}

tt_status tt_subdivide_guard(tt_context *ctx, size_t base_faces, unsigned face_size, int level)
{
    /* quads x4 per level, triangles x3 then x4 */
    double faces = (double)base_faces * (face_size == 3 && level > 0 ? 0.75 : 1.0) *
                   pow(4.0, level);
    const uint64_t limit = tt_context_limit(ctx, TT_LIMIT_MESH_FACES);
    if (faces <= (double)limit)
        return TT_OK;
    return tt_error(ctx, TT_ERR_LIMIT,
                    "subdivision level %d of %zu base faces would make %.3g faces (about %.1f GB "
                    "at %d bytes per face), over the limit of %llu faces (--max-faces; a lower "
                    "--level fits)", level, base_faces, faces,
                    faces * TT_BYTES_PER_FACE / 1e9, TT_BYTES_PER_FACE,
                    (unsigned long long)limit);
}

tt_status tt_subdivide(tt_context *ctx, const tt_mesh *base, const tt_tree *tree,
                       const tt_subdivide_options *opt_in, tt_mesh *out, tt_subdivide_stats *stats)
{
    tt_subdivide_options opt;
    if (opt_in)
        opt = *opt_in;
    else
        tt_subdivide_options_default(&opt);
    if (!base || !out)
        return tt_error(ctx, TT_ERR_USAGE, "tt_subdivide: base and out are required");
    if (opt.fit != TT_FIT_NONE && opt.fit != TT_FIT_IDEAL)
        return tt_error(ctx, TT_ERR_USAGE, "tt_subdivide: unknown fit mode %d", (int)opt.fit);
    if (opt.fit == TT_FIT_IDEAL &&
        !(opt.fit_blend_start >= 0 && opt.fit_blend_end > opt.fit_blend_start &&
          opt.fit_max_step > 0 && opt.fit_max_step_joint > 0 && opt.fit_iterations >= 1 &&
          opt.fit_relax >= 0 && opt.fit_relax <= 100 &&
          opt.fit_joint_weight >= 0 && opt.fit_joint_weight <= 1))
        return tt_error(ctx, TT_ERR_USAGE,
                        "tt_subdivide: fit needs 0 <= blend_start < blend_end, max steps > 0, "
                        "iterations >= 1, relax in 0..100, joint weight in [0, 1]");
    tt_subdivide_stats local;
    tt_subdivide_stats *s = stats ? stats : &local;
    memset(s, 0, sizeof *s);
    s->level = opt.level;
    s->base_faces = base->face_count;

    double t0 = now_seconds();
    tt_status st = tt_subdivide_guard(ctx, base->face_count, base->face_size, opt.level);
    if (st)
        return st;
    st = tt_osd_refine(ctx, base, opt.level, opt.limit, out);
    if (st)
        return st;
    st = carry_face_segment(ctx, base, opt.level, out);
    if (!st)
        st = opt.limit ? orient_limit_normals(ctx, out) : tt_mesh_compute_normals(ctx, out);
    double t1 = now_seconds();
    s->seconds_refine = t1 - t0;
    if (!st && opt.fit == TT_FIT_IDEAL) {
        if (!tree) {
            tt_warn(ctx, "tt_subdivide: no tree given, radius-exact fit skipped");
        } else {
            st = fit_checked(ctx, out, tree, &opt, s);
            s->fitted = st == TT_OK;
        }
    }
    if (st) {
        tt_mesh_free(out);
        return st;
    }
    s->seconds_fit = now_seconds() - t1;
    s->seconds = now_seconds() - t0;
    s->faces = out->face_count;
    s->points = out->point_count;
    return TT_OK;
}
