/* Catmull–Clark of a triangle base (tt_subdivide accepts any consistently
 * oriented quad or triangle mesh): level L has 3·4^(L-1) quads per triangle,
 * every child carries its own triangle's face_segment (tt_subdivide derives
 * it from the adapter's parent-major face order), orientation is kept. */
#include "tt_test.h"
#include "tt_tube_fixture.h"
#include "tubetree/modules.h"

#include <stdlib.h>

static void ring(void *user, unsigned i, double c[3], double *r)
{
    (void)user;
    c[0] = 0.1 * i, c[1] = 0, c[2] = 1.2 * i;
    *r = 1.0 + 0.1 * i;
}

static void centroid(const tt_mesh *m, size_t f, double c[3])
{
    c[0] = c[1] = c[2] = 0;
    for (unsigned k = 0; k < m->face_size; k++)
        for (int j = 0; j < 3; j++)
            c[j] += m->points[3 * m->faces[m->face_size * f + k] + j] / m->face_size;
}

/* Vector area direction: cross of two edges (triangle) or of the diagonals. */
static void face_normal(const tt_mesh *m, size_t f, double n[3])
{
    const uint32_t *q = &m->faces[m->face_size * f];
    const double *a = &m->points[3 * q[0]], *b = &m->points[3 * q[1]], *c = &m->points[3 * q[2]];
    double e[3], g[3];
    for (int j = 0; j < 3; j++) {
        e[j] = m->face_size == 4 ? c[j] - a[j] : b[j] - a[j];
        g[j] = m->face_size == 4 ? m->points[3 * q[3] + j] - b[j] : c[j] - a[j];
    }
    n[0] = e[1] * g[2] - e[2] * g[1], n[1] = e[2] * g[0] - e[0] * g[2], n[2] = e[0] * g[1] - e[1] * g[0];
}

/* Smallest barycentric coordinate of p projected onto triangle t's plane. */
static double min_barycentric(const tt_mesh *m, size_t t, const double p[3])
{
    const uint32_t *q = &m->faces[3 * t];
    const double *a = &m->points[3 * q[0]], *b = &m->points[3 * q[1]], *c = &m->points[3 * q[2]];
    double e0[3], e1[3], d[3];
    for (int j = 0; j < 3; j++)
        e0[j] = b[j] - a[j], e1[j] = c[j] - a[j], d[j] = p[j] - a[j];
    double d00 = 0, d01 = 0, d11 = 0, d20 = 0, d21 = 0;
    for (int j = 0; j < 3; j++)
        d00 += e0[j] * e0[j], d01 += e0[j] * e1[j], d11 += e1[j] * e1[j], d20 += d[j] * e0[j],
            d21 += d[j] * e1[j];
    double den = d00 * d11 - d01 * d01, v = (d11 * d20 - d01 * d21) / den,
           w = (d00 * d21 - d01 * d20) / den, u = 1 - v - w;
    return fmin(u, fmin(v, w));
}

TEST(subdivide_triangle_base_provenance)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_mesh quads, tri, out;
    tt_mesh_init(&tri);
    tt_mesh_init(&out);
    tt_tube_fixture fx = {6, 5, ring, NULL, 0, 1};
    CHECK_OK(ctx, tt_tube_fixture_build(ctx, &fx, &quads));
    CHECK_OK(ctx, tt_mesh_triangulate(ctx, &quads, &tri));
    CHECK(tri.face_size == 3 && tri.face_segment != NULL);
    for (size_t t = 0; t < tri.face_count; t++)
        tri.face_segment[t] = (int32_t)t; /* one id per triangle */
    double *tc = malloc(3 * tri.face_count * sizeof *tc), *tn = malloc(3 * tri.face_count * sizeof *tn);
    for (size_t t = 0; t < tri.face_count; t++)
        centroid(&tri, t, &tc[3 * t]), face_normal(&tri, t, &tn[3 * t]);
    tt_subdivide_options opt;
    tt_subdivide_options_default(&opt);
    opt.fit = TT_FIT_NONE;
    for (int level = 1; level <= 3; level++) {
        opt.level = level;
        CHECK_OK(ctx, tt_subdivide(ctx, &tri, NULL, &opt, &out, NULL));
        size_t per = (size_t)3 << (2 * (level - 1));
        CHECK_EQ(out.face_size, 4);
        CHECK_EQ(out.face_count, per * tri.face_count);
        CHECK(out.face_segment != NULL && out.normals != NULL);
        size_t *cnt = calloc(tri.face_count, sizeof *cnt);
        double *mean = calloc(3 * tri.face_count, sizeof *mean);
        for (size_t f = 0; f < out.face_count; f++) {
            int32_t s = out.face_segment[f];
            CHECK(s >= 0 && (size_t)s < tri.face_count);
            cnt[s]++;
            /* the child lies on its own triangle: its centroid, projected
             * onto the triangle's plane, is not far outside it (smoothing
             * moves points along the surface; measured >= -0.04 at level 3) */
            double c[3], n[3];
            centroid(&out, f, c);
            double w = min_barycentric(&tri, (size_t)s, c);
            CHECK_MSG(w > -0.25, "level %d face %zu: outside its triangle %d (%g)", level, f, (int)s, w);
            for (int j = 0; j < 3; j++)
                mean[3 * s + j] += c[j] / (double)per;
            face_normal(&out, f, n);
            CHECK_MSG(n[0] * tn[3 * s] + n[1] * tn[3 * s + 1] + n[2] * tn[3 * s + 2] > 0,
                      "level %d face %zu turned against its triangle", level, f);
        }
        for (size_t t = 0; t < tri.face_count; t++)
            CHECK_EQ(cnt[t], per);
        /* the children's mean centroid is nearest to their own triangle's */
        for (size_t t = 0; t < tri.face_count; t++) {
            size_t best = 0;
            double bd = INFINITY;
            for (size_t u = 0; u < tri.face_count; u++) {
                double d = 0;
                for (int j = 0; j < 3; j++)
                    d += (tc[3 * u + j] - mean[3 * t + j]) * (tc[3 * u + j] - mean[3 * t + j]);
                if (d < bd)
                    bd = d, best = u;
            }
            CHECK_MSG(best == t, "level %d: the children of triangle %zu lie on triangle %zu", level,
                      t, best);
        }
        free(cnt);
        free(mean);
    }
    free(tc);
    free(tn);
    tt_mesh_free(&out);
    tt_mesh_free(&tri);
    tt_mesh_free(&quads);
    tt_context_destroy(ctx);
    return 0;
}
