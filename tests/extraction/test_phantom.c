/* The phantom: a known portal-like tree and its CTA-like voxelization. */
#include "tt_test.h"
#include "tubetree/extraction.h"

#include <stdlib.h>
#include <string.h>

static void small_options(tt_phantom_options *o)
{
    tt_phantom_options_default(o);
    o->dim[0] = o->dim[1] = o->dim[2] = 112;
    o->spacing[0] = o->spacing[1] = o->spacing[2] = 0.8;
    o->seed = 7;
}

/* Mean of the voxels within radius rad (mm) of LPS point p. */
static double mean_near(const tt_volume *v, const double p[3], double rad)
{
    double ijk[3];
    tt_volume_lps_to_index(v, p, ijk);
    double sum = 0;
    int n = 0;
    int r = (int)ceil(rad / v->spacing[0]) + 1;
    for (int dz = -r; dz <= r; ++dz)
        for (int dy = -r; dy <= r; ++dy)
            for (int dx = -r; dx <= r; ++dx) {
                long x = lround(ijk[0]) + dx, y = lround(ijk[1]) + dy, z = lround(ijk[2]) + dz;
                if (x < 0 || y < 0 || z < 0 || x >= (long)v->dim[0] || y >= (long)v->dim[1] ||
                    z >= (long)v->dim[2])
                    continue;
                double q[3] = {(double)x, (double)y, (double)z}, w[3];
                tt_volume_index_to_lps(v, q, w);
                double d = sqrt((w[0] - p[0]) * (w[0] - p[0]) + (w[1] - p[1]) * (w[1] - p[1]) +
                                (w[2] - p[2]) * (w[2] - p[2]));
                if (d <= rad) {
                    sum += TT_VOXEL(v, x, y, z);
                    ++n;
                }
            }
    return n ? sum / n : NAN;
}

TEST(phantom_tree_shape)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_phantom_options o;
    small_options(&o);
    tt_tree *t = NULL, *t2 = NULL;
    CHECK_OK(ctx, tt_phantom_tree(ctx, &o, &t));
    CHECK_OK(ctx, tt_phantom_tree(ctx, &o, &t2));
    size_t ns = tt_tree_segment_count(t);
    CHECK(ns >= 10);
    CHECK_EQ(tt_tree_component_count(t), 1);
    /* deterministic in the seed */
    CHECK_EQ(tt_tree_section_count(t), tt_tree_section_count(t2));
    CHECK(memcmp(tt_tree_sections(t), tt_tree_sections(t2),
                 tt_tree_section_count(t) * sizeof(tt_section)) == 0);
    const tt_segment *sg = tt_tree_segments(t);
    const tt_section *sc = tt_tree_sections(t);
    int tri = 0, bi = 0;
    for (size_t s = 0; s < ns; ++s) {
        int kids = 0;
        for (int32_t c = sg[s].first_child; c >= 0; c = sg[c].next_sibling)
            ++kids;
        tri += kids == 3;
        bi += kids == 2;
    }
    CHECK(tri >= 1);
    CHECK(bi >= 3);
    double rmin = 1e9, rmax = 0, R = 0.5 * 111 * 0.8;
    double bc[3], bh[3];
    CHECK(tt_phantom_bone_box(&o, bc, bh));
    for (size_t i = 0; i < tt_tree_section_count(t); ++i) {
        rmin = fmin(rmin, sc[i].r);
        rmax = fmax(rmax, sc[i].r);
        double d = sqrt(sc[i].c[0] * sc[i].c[0] + sc[i].c[1] * sc[i].c[1] + sc[i].c[2] * sc[i].c[2]);
        CHECK_MSG(d + sc[i].r <= R, "section %zu sticks out of the ball: %g + %g > %g", i, d,
                  sc[i].r, R);
        /* clear of the bone (its -P face) */
        CHECK(sc[i].c[1] + sc[i].r < bc[1] - bh[1]);
    }
    CHECK_NEAR(rmax, 8.0, 1e-9);
    CHECK(rmin <= 0.75);
    CHECK(rmin >= 0.5 - 1e-9);
    /* another seed, another tree */
    o.seed = 8;
    tt_tree *t3 = NULL;
    CHECK_OK(ctx, tt_phantom_tree(ctx, &o, &t3));
    CHECK(tt_tree_section_count(t3) != tt_tree_section_count(t) ||
          memcmp(tt_tree_sections(t3), sc, tt_tree_section_count(t) * sizeof(tt_section)) != 0);
    tt_tree_destroy(t);
    tt_tree_destroy(t2);
    tt_tree_destroy(t3);
    tt_context_destroy(ctx);
    return 0;
}

static int check_intensities(tt_context *ctx, const tt_phantom_options *o)
{
    tt_tree *t = NULL;
    tt_volume v;
    tt_volume_init(&v);
    CHECK_OK(ctx, tt_phantom_tree(ctx, o, &t));
    CHECK_OK(ctx, tt_phantom_volume(ctx, o, t, &v));
    CHECK_EQ(v.dim[0], o->dim[0]);
    CHECK_EQ(v.dim[2], o->dim[2]);
    /* centred on LPS 0 */
    double mid[3] = {0.5 * (double)(v.dim[0] - 1), 0.5 * (double)(v.dim[1] - 1),
                     0.5 * (double)(v.dim[2] - 1)}, c[3];
    tt_volume_index_to_lps(&v, mid, c);
    CHECK_NEAR(c[0], 0, 1e-9);
    CHECK_NEAR(c[2], 0, 1e-9);
    /* the trunk's centre is vessel-bright, wide sections too */
    const tt_section *sc = tt_tree_sections(t);
    CHECK_NEAR(mean_near(&v, sc[1].c, 3.0), o->vessel_hu, 15);
    size_t checked = 0;
    for (size_t i = 0; i < tt_tree_section_count(t); ++i)
        if (sc[i].r >= 3.0) {
            double m = mean_near(&v, sc[i].c, 2.0);
            CHECK_MSG(fabs(m - o->vessel_hu) < 30, "section %zu (r %g) not at vessel HU: %g", i,
                      sc[i].r, m);
            ++checked;
        }
    CHECK(checked >= 5);
    /* bone is bright, tissue away from everything is tissue with noise ~sigma */
    double bc[3], bh[3];
    CHECK(tt_phantom_bone_box(o, bc, bh));
    CHECK_NEAR(mean_near(&v, bc, 3.0), o->bone_hu, 15);
    double corner_idx[3] = {3, 3, 3}, corner[3];
    tt_volume_index_to_lps(&v, corner_idx, corner);
    double s = 0, s2 = 0;
    size_t n = 0;
    for (size_t z = 0; z < 6; ++z)
        for (size_t y = 0; y < 6; ++y)
            for (size_t x = 0; x < 6; ++x) {
                double q = TT_VOXEL(&v, x, y, z);
                s += q;
                s2 += q * q;
                ++n;
            }
    double mean = s / n, sd = sqrt(s2 / n - mean * mean);
    CHECK_NEAR(mean, o->tissue_hu, 5);
    CHECK_NEAR(sd, o->noise_sigma, 4);
    /* deterministic */
    tt_volume v2;
    tt_volume_init(&v2);
    CHECK_OK(ctx, tt_phantom_volume(ctx, o, t, &v2));
    CHECK(memcmp(v.data, v2.data, tt_volume_voxel_count(&v) * sizeof(float)) == 0);
    tt_volume_free(&v2);
    tt_volume_free(&v);
    tt_tree_destroy(t);
    return 0;
}

TEST(phantom_volume_axial)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_phantom_options o;
    small_options(&o);
    if (check_intensities(ctx, &o))
        return 1;
    tt_context_destroy(ctx);
    return 0;
}

TEST(phantom_volume_oblique_anisotropic)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_phantom_options o;
    small_options(&o);
    tt_phantom_oblique_direction(20, -15, 30, o.direction);
    /* a rotation: orthonormal columns */
    for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) {
            double d = 0;
            for (int r = 0; r < 3; ++r)
                d += o.direction[3 * r + a] * o.direction[3 * r + b];
            CHECK_NEAR(d, a == b, 1e-12);
        }
    o.spacing[2] = 1.6;
    o.dim[2] = 60;
    o.dim[0] = o.dim[1] = 128;
    if (check_intensities(ctx, &o))
        return 1;
    tt_context_destroy(ctx);
    return 0;
}

TEST(phantom_volume_limit)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_phantom_options o;
    small_options(&o);
    tt_tree *t = NULL;
    CHECK_OK(ctx, tt_phantom_tree(ctx, &o, &t));
    tt_context_set_limit(ctx, TT_LIMIT_VOXELS, 1000);
    tt_volume v;
    tt_volume_init(&v);
    CHECK_EQ(tt_phantom_volume(ctx, &o, t, &v), TT_ERR_LIMIT);
    CHECK(strstr(tt_context_message(ctx), "limit") != NULL);
    CHECK(v.data == NULL);
    /* a volume too small for the tree is refused, not squeezed */
    o.dim[0] = o.dim[1] = o.dim[2] = 20;
    tt_tree *t2 = NULL;
    CHECK_EQ(tt_phantom_tree(ctx, &o, &t2), TT_ERR_INVALID);
    CHECK(t2 == NULL);
    tt_tree_destroy(t);
    tt_context_destroy(ctx);
    return 0;
}
