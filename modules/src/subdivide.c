/* tt_subdivide: OpenSubdiv, then the fit.  Catmull–Clark refinement through
 * the OpenSubdiv adapter, the radius-true ring scale, vertex normals, and
 * the radius-exact fit (mesher's tt_fit_ideal, tubetree/fit.h). */
#define _POSIX_C_SOURCE 200809L
#include "tubetree/modules.h"

#include "osd_adapter.h"

#include <math.h>
#include <string.h>
#include <unistd.h>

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
    tt_fit_options f;
    tt_fit_options_default(&f);
    opt->fit_blend_start = f.blend_start;
    opt->fit_blend_end = f.blend_end;
    opt->fit_joint_weight = f.joint_weight;
    opt->fit_check = f.check;
    opt->fit_max_step = f.max_step;
    opt->fit_max_step_joint = f.max_step_joint;
    opt->fit_iterations = f.iterations;
    opt->fit_relax = f.relax;
}

/* Limit normals are tan1 × tan2; make them agree with the face orientation
 * (the area-weighted normals, tt_mesh_compute_normals) and replace
 * degenerate ones by the face-based normal. */
static tt_status orient_limit_normals(tt_context *ctx, tt_mesh *m)
{
    size_t n3 = 3 * m->point_count;
    float *lim = tt_alloc(ctx, (n3 ? n3 : 1) * sizeof *lim);
    if (!lim)
        return tt_error(ctx, TT_ERR_NOMEM, "tt_subdivide: out of memory for %zu normals",
                        m->point_count);
    memcpy(lim, m->normals, n3 * sizeof *lim);
    tt_status st = tt_mesh_compute_normals(ctx, m); /* m->normals: face-based */
    for (size_t i = 0; !st && i < m->point_count; i++) {
        const float *n = &lim[3 * i];
        float *a = &m->normals[3 * i];
        double dot = (double)n[0] * a[0] + (double)n[1] * a[1] + (double)n[2] * a[2];
        double nn = (double)n[0] * n[0] + (double)n[1] * n[1] + (double)n[2] * n[2];
        if (nn < 0.25) /* degenerate tangents: the face-based normal */
            continue;
        for (int j = 0; j < 3; j++)
            a[j] = dot < 0 ? -n[j] : n[j];
    }
    tt_free(ctx, lim);
    return st;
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
        return tt_error(ctx, TT_ERR_INTERNAL, "tt_subdivide: %zu faces at level %d of %zu base faces",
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

/* The fit (tt_fit_ideal: along the normals onto the ideal surface, folds
 * and, with opt->fit_check, new self-intersections held back locally), then
 * normals of the fitted surface. */
static tt_status fit_checked(tt_context *ctx, tt_mesh *m, const tt_tree *tree,
                             const tt_subdivide_options *opt, tt_subdivide_stats *s)
{
    tt_fit_options fo = {
        .blend_start = opt->fit_blend_start, .blend_end = opt->fit_blend_end,
        .joint_weight = opt->fit_joint_weight, .check = opt->fit_check,
        .max_step = opt->fit_max_step, .max_step_joint = opt->fit_max_step_joint,
        .iterations = opt->fit_iterations, .relax = opt->fit_relax};
    tt_fit_stats fs;
    tt_status st = tt_fit_ideal(ctx, m, tree, &fo, &fs);
    if (!st) {
        s->moved_vertices = fs.moved_vertices;
        s->max_step = fs.max_step;
        s->fit_unreached = fs.unreached;
        s->fit_spanned = fs.spanned;
        s->fit_folds_held = fs.folds_held;
        s->fit_guard_held = fs.guard_held;
        s->fit_regrown = fs.regrown;
        s->fit_new_intersections = fs.new_intersections;
        s->before_fit = fs.before;
        s->after_fit = fs.after;
        st = tt_mesh_compute_normals(ctx, m);
    }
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

    double t0 = tt_clock_seconds();
    tt_status st = tt_subdivide_guard(ctx, base->face_count, base->face_size, opt.level);
    if (st)
        return st;
    st = tt_osd_refine(ctx, base, opt.level, opt.limit, out);
    if (st)
        return st;
    st = carry_face_segment(ctx, base, opt.level, out);
    if (!st)
        st = opt.limit ? orient_limit_normals(ctx, out) : tt_mesh_compute_normals(ctx, out);
    double t1 = tt_clock_seconds();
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
    s->seconds_fit = tt_clock_seconds() - t1;
    s->seconds = tt_clock_seconds() - t0;
    s->faces = out->face_count;
    s->points = out->point_count;
    return TT_OK;
}
