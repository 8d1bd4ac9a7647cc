/* The outer wall (extraction/src/outer_wall.c): a lumen inside a layer of
 * poorly enhanced blood (a false lumen) gets the layer's outer radius and
 * centre, bounded by fat or by soft tissue; without a layer it keeps the
 * lumen's. */
#include "tt_test.h"

#include "tubetree/extraction.h"

#include <math.h>
#include <string.h>

/* A straight tube along x: lumen (450 HU) of radius rl, centred off by
 * shift mm (along y) inside a layer (layer_hu) of radius ro centred on the
 * axis, in `outside` HU; one-voxel partial volume at each boundary. */
static void layered_tube(tt_volume *v, double rl, double shift, double ro, float layer_hu,
                         float outside)
{
    for (size_t k = 0; k < v->dim[2]; ++k)
        for (size_t j = 0; j < v->dim[1]; ++j)
            for (size_t i = 0; i < v->dim[0]; ++i) {
                double y = (double)j - 0.5 * (double)(v->dim[1] - 1),
                       z = (double)k - 0.5 * (double)(v->dim[2] - 1);
                double dl = rl - hypot(y - shift, z), dout = ro - hypot(y, z);
                double wl = fmin(1.0, fmax(0.0, dl + 0.5)), wo = fmin(1.0, fmax(0.0, dout + 0.5));
                double hu = outside + wo * (layer_hu - outside);
                TT_VOXEL(v, i, j, k) = (float)(hu + wl * (450.0 - hu));
            }
}

/* Median radius and median centre offset (y, mm) of the sections away
 * from the tube's ends; -1 when extraction failed. */
static double extract_radius(tt_context *ctx, const tt_volume *v, int outer, double *cy)
{
    tt_extract_options eo;
    tt_extract_options_default(&eo);
    eo.modality = TT_MODALITY_CT; /* HU without air: not recognisable from the values */
    eo.outer_wall = outer;
    eo.lumen_low_hu = 300; /* the lumen alone (an automatic level may take in a bright layer) */
    eo.has_seed = 1;
    double mid[3] = {0.5 * (double)(v->dim[0] - 1), 0.5 * (double)(v->dim[1] - 1),
                     0.5 * (double)(v->dim[2] - 1)};
    tt_volume_index_to_lps(v, mid, eo.seed);
    tt_tree *t = NULL;
    if (tt_extract(ctx, v, &eo, &t, NULL) != TT_OK)
        return -1;
    const tt_section *sc = tt_tree_sections(t);
    double r[512], y[512];
    size_t n = 0;
    for (size_t s = 0; s < tt_tree_section_count(t) && n < 512; ++s) {
        double ijk[3];
        tt_volume_lps_to_index(v, sc[s].c, ijk);
        if (ijk[0] < 12 || ijk[0] > (double)v->dim[0] - 13)
            continue;
        r[n] = sc[s].r;
        y[n++] = ijk[1] - mid[1];
    }
    tt_tree_destroy(t);
    if (!n)
        return -1;
    for (size_t a = 1; a < n; ++a) /* insertion sort, both arrays on their own */
        for (size_t b = a; b > 0 && r[b - 1] > r[b]; --b) {
            double tmp = r[b];
            r[b] = r[b - 1];
            r[b - 1] = tmp;
        }
    for (size_t a = 1; a < n; ++a)
        for (size_t b = a; b > 0 && y[b - 1] > y[b]; --b) {
            double tmp = y[b];
            y[b] = y[b - 1];
            y[b - 1] = tmp;
        }
    *cy = y[n / 2];
    return r[n / 2];
}

TEST(extract_outer_wall_of_a_layered_tube)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_volume v;
    tt_volume_init(&v);
    size_t dim[3] = {60, 48, 48};
    double sp[3] = {1, 1, 1};
    CHECK_OK(ctx, tt_volume_alloc(ctx, &v, dim, NULL, sp, NULL));
    double cy, r;
    /* a false lumen (150 HU) around an eccentric true lumen, in fat */
    layered_tube(&v, 6.0, 4.0, 12.0, 150.0f, -100.0f);
    r = extract_radius(ctx, &v, 1, &cy);
    fprintf(stderr, "layered tube in fat: radius %.2f mm (outer 12), centre %+.2f mm (0)\n", r, cy);
    CHECK_MSG(fabs(r - 12.0) <= 1.2, "outer radius %.2f mm, not 12", r);
    CHECK_MSG(fabs(cy) <= 1.0, "centre %+.2f mm off the outer contour's", cy);
    r = extract_radius(ctx, &v, 0, &cy);
    fprintf(stderr, "the same without the outer wall: radius %.2f mm (lumen 6), centre %+.2f (4)\n",
            r, cy);
    CHECK_MSG(fabs(r - 6.0) <= 0.6, "lumen radius %.2f mm, not 6", r);
    /* the same layer bounded by soft tissue (60 HU) */
    layered_tube(&v, 6.0, 4.0, 12.0, 150.0f, 60.0f);
    r = extract_radius(ctx, &v, 1, &cy);
    fprintf(stderr, "layered tube in soft tissue: radius %.2f mm (outer 12)\n", r);
    CHECK_MSG(fabs(r - 12.0) <= 1.2, "radius %.2f mm in soft tissue, not the outer 12", r);
    /* no layer: a lumen straight in fat, and one in soft tissue (the
     * phantoms), keep their radii */
    layered_tube(&v, 6.0, 0.0, 6.0, 150.0f, -100.0f);
    r = extract_radius(ctx, &v, 1, &cy);
    fprintf(stderr, "lumen in fat, no layer: radius %.2f mm (6)\n", r);
    CHECK_MSG(fabs(r - 6.0) <= 0.6, "radius %.2f mm without a layer, not 6", r);
    layered_tube(&v, 6.0, 0.0, 6.0, 150.0f, 60.0f);
    r = extract_radius(ctx, &v, 1, &cy);
    fprintf(stderr, "lumen in soft tissue, no layer: radius %.2f mm (6)\n", r);
    CHECK_MSG(fabs(r - 6.0) <= 0.6, "radius %.2f mm without a layer, not 6", r);
    tt_volume_free(&v);
    tt_context_destroy(ctx);
    return 0;
}
