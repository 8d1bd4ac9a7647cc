/* tt_volume: allocation and limits, index <-> LPS, trilinear sampling, meta. */
#include "tt_test.h"
#include "tubetree/extraction.h"

#include <string.h>

TEST(volume_geometry)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_volume v;
    tt_volume_init(&v);
    size_t dim[3] = {7, 5, 4};
    double origin[3] = {-10, 20, 5}, sp[3] = {0.7, 0.9, 2.5}, dir[9];
    tt_phantom_oblique_direction(30, -20, 50, dir);
    CHECK_OK(ctx, tt_volume_alloc(ctx, &v, dim, origin, sp, dir));
    CHECK_EQ(tt_volume_voxel_count(&v), 140);
    /* voxel (i,j,k) = origin + D (spacing .* ijk) */
    double ijk[3] = {2, 3, 1}, p[3];
    tt_volume_index_to_lps(&v, ijk, p);
    for (int r = 0; r < 3; ++r)
        CHECK_NEAR(p[r], origin[r] + dir[3 * r] * 1.4 + dir[3 * r + 1] * 2.7 + dir[3 * r + 2] * 2.5,
                   1e-12);
    double back[3];
    CHECK(tt_volume_lps_to_index(&v, p, back));
    for (int a = 0; a < 3; ++a)
        CHECK_NEAR(back[a], ijk[a], 1e-12);
    /* trilinear sampling reproduces a linear function exactly */
    for (size_t k = 0; k < dim[2]; ++k)
        for (size_t j = 0; j < dim[1]; ++j)
            for (size_t i = 0; i < dim[0]; ++i)
                TT_VOXEL(&v, i, j, k) = (float)(3.0 * i - 2.0 * j + 5.0 * k + 1.0);
    double q[3] = {2.25, 1.5, 2.75};
    CHECK_NEAR(tt_volume_sample(&v, q, -1000), 3 * 2.25 - 2 * 1.5 + 5 * 2.75 + 1, 1e-4);
    double edge[3] = {6, 4, 3};
    CHECK_NEAR(tt_volume_sample(&v, edge, -1000), 18 - 8 + 15 + 1, 1e-4);
    double out[3] = {6.01, 0, 0};
    CHECK_NEAR(tt_volume_sample(&v, out, -1000), -1000, 0);
    double lps[3];
    tt_volume_index_to_lps(&v, q, lps);
    CHECK_NEAR(tt_volume_sample_lps(&v, lps, -1000), 3 * 2.25 - 2 * 1.5 + 5 * 2.75 + 1, 1e-3);
    /* copy is deep, meta included */
    CHECK_OK(ctx, tt_volume_meta_create(ctx, &v.meta));
    CHECK_OK(ctx, tt_volume_meta_note(v.meta, "first %d", 1));
    CHECK_OK(ctx, tt_volume_meta_note(v.meta, "second"));
    CHECK(strcmp(v.meta->notes, "first 1; second") == 0);
    tt_volume c;
    tt_volume_init(&c);
    CHECK_OK(ctx, tt_volume_copy(ctx, &v, &c));
    CHECK(c.data != v.data && c.meta != v.meta);
    CHECK(memcmp(c.data, v.data, 140 * sizeof(float)) == 0);
    CHECK(strcmp(c.meta->notes, v.meta->notes) == 0);
    tt_volume_free(&c);
    tt_volume_free(&v);
    tt_volume_free(&v); /* a freed volume is a zeroed one */
    tt_context_destroy(ctx);
    return 0;
}

TEST(volume_alloc_refuses)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_volume v;
    tt_volume_init(&v);
    double sp[3] = {1, 1, 1};
    size_t zero[3] = {4, 0, 4};
    CHECK_EQ(tt_volume_alloc(ctx, &v, zero, NULL, sp, NULL), TT_ERR_INVALID);
    size_t dim[3] = {10, 10, 10};
    double bad_sp[3] = {1, -1, 1};
    CHECK_EQ(tt_volume_alloc(ctx, &v, dim, NULL, bad_sp, NULL), TT_ERR_INVALID);
    double singular[9] = {1, 0, 0, 0, 1, 0, 0, 1, 0};
    CHECK_EQ(tt_volume_alloc(ctx, &v, dim, NULL, sp, singular), TT_ERR_INVALID);
    tt_context_set_limit(ctx, TT_LIMIT_VOXELS, 999);
    CHECK_EQ(tt_volume_alloc(ctx, &v, dim, NULL, sp, NULL), TT_ERR_LIMIT);
    CHECK(strstr(tt_context_message(ctx), "limit") != NULL);
    /* huge dimensions fail on the limit, before any allocation */
    tt_context_set_limit(ctx, TT_LIMIT_VOXELS, 2000000000ull);
    size_t huge[3] = {(size_t)1 << 40, (size_t)1 << 40, 16};
    CHECK_EQ(tt_volume_alloc(ctx, &v, huge, NULL, sp, NULL), TT_ERR_LIMIT);
    CHECK(v.data == NULL);
    tt_context_destroy(ctx);
    return 0;
}
