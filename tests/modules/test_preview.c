/* preview.png: layout, projection in physical space, surface placement, PNG. */
#include "tt_test.h"
#include "tt_tube_fixture.h"
#include "tubetree/modules.h"

#include <spng.h>
#include <stdlib.h>
#include <string.h>

#define PI 3.14159265358979323846

/* A straight tube along z: n points per ring, rings from z0 to z1, quads
 * counter-clockwise seen from outside. */
typedef struct { double cx, cy, r, z0, z1; unsigned rings; } preview_tube;

static void preview_ring(void *user, unsigned i, double c[3], double *r)
{
    const preview_tube *t = user;
    c[0] = t->cx, c[1] = t->cy, c[2] = t->z0 + (t->z1 - t->z0) * i / (t->rings - 1);
    *r = t->r;
}

static int make_tube(tt_context *ctx, tt_mesh *m, double cx, double cy, double r, double z0,
                     double z1, unsigned n, unsigned rings)
{
    preview_tube p = {cx, cy, r, z0, z1, rings};
    tt_tube_fixture t = {n, rings, preview_ring, &p, 0, 0};
    return tt_tube_fixture_build(ctx, &t, m) ? -1 : 0;
}

/* A volume with direction = rotation by `angle_deg` about axis (0 = x, 2 = z),
 * filled by PHYSICAL position: 400 HU inside the cylinder of radius r around
 * the line x = cx, y = cy (parallel to z), -100 elsewhere. */
static float *make_volume(tt_volume *v, int axis, double angle_deg, double cx, double cy, double r)
{
    memset(v, 0, sizeof *v);
    v->dim[0] = 64;
    v->dim[1] = 56;
    v->dim[2] = 40;
    v->spacing[0] = 1.0;
    v->spacing[1] = 1.0;
    v->spacing[2] = 2.0;
    v->origin[0] = -32;
    v->origin[1] = -28;
    v->origin[2] = -40;
    double a = angle_deg * PI / 180, c = cos(a), s = sin(a);
    double R[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    if (axis == 2) { /* about z: x,y plane rotates */
        R[0] = c; R[1] = -s; R[3] = s; R[4] = c;
    } else if (axis == 0) { /* about x: y,z plane rotates (gantry-like tilt) */
        R[4] = c; R[5] = -s; R[7] = s; R[8] = c;
    }
    memcpy(v->direction, R, sizeof R);
    size_t n = v->dim[0] * v->dim[1] * v->dim[2];
    float *d = malloc(n * sizeof(float));
    if (!d)
        return NULL;
    for (size_t k = 0; k < v->dim[2]; k++)
        for (size_t j = 0; j < v->dim[1]; j++)
            for (size_t i = 0; i < v->dim[0]; i++) {
                double idx[3] = {(double)i * v->spacing[0], (double)j * v->spacing[1],
                                 (double)k * v->spacing[2]};
                double p[3];
                for (int row = 0; row < 3; row++)
                    p[row] = v->origin[row] + R[3 * row] * idx[0] + R[3 * row + 1] * idx[1] +
                             R[3 * row + 2] * idx[2];
                double dx = p[0] - cx, dy = p[1] - cy;
                d[i + v->dim[0] * (j + v->dim[1] * k)] = dx * dx + dy * dy < r * r ? 400.f : -100.f;
            }
    v->data = d;
    return d;
}

/* The pixel of the panel starting at picture column x_off over LPS (x, z). */
static const unsigned char *px_in(const unsigned char *rgb, const tt_preview_layout *L,
                                  unsigned x_off, double x, double z)
{
    long col = (long)floor((x - L->x0) / L->mm_per_pixel);
    long row = (long)floor((L->z0 - z) / L->mm_per_pixel);
    if (col < 0) col = 0;
    if (row < 0) row = 0;
    if (col >= (long)L->width) col = L->width - 1;
    if (row >= (long)L->height) row = L->height - 1;
    return rgb + 3 * ((size_t)row * L->picture_width + x_off + (size_t)col);
}

/* ... of the panel with the surface (the only one without a surface). */
static const unsigned char *px(const unsigned char *rgb, const tt_preview_layout *L, double x,
                               double z)
{
    return px_in(rgb, L, L->overlay_x, x, z);
}

static int is_gray(const unsigned char *p) { return p[0] == p[1] && p[1] == p[2]; }

/* The projection runs along the patient's A-P axis, whatever the volume's
 * direction cosines: the bright cylinder shows at its physical x. */
static int check_projection(int axis, double angle)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_volume v;
    float *d = make_volume(&v, axis, angle, 6.0, 3.0, 3.0);
    CHECK(ctx && d);
    tt_preview_options opt;
    tt_preview_options_default(&opt);
    unsigned char *rgb = NULL;
    tt_preview_layout L;
    CHECK_OK(ctx, tt_render_preview_rgb(ctx, &v, NULL, &opt, &rgb, &L));
    /* cylinder centre column bright, 10 mm beside it dark, over the middle rows */
    for (double z = -20; z <= 0; z += 5) {
        const unsigned char *in = px(rgb, &L, 6.0, z), *out = px(rgb, &L, -4.0, z);
        CHECK_MSG(is_gray(in) && in[0] > 110, "axis %d angle %g: (6,%g) = %d, want bright", axis,
                  angle, z, in[0]);
        CHECK_MSG(out[0] < 50, "axis %d angle %g: (-4,%g) = %d, want dark", axis, angle, z, out[0]);
    }
    /* the bright band is about the cylinder's width (6 mm; 4..8 at this threshold) */
    size_t bright = 0;
    for (double x = -30; x <= 30; x += 0.25)
        bright += px(rgb, &L, x, -10)[0] > 80;
    CHECK_MSG(bright >= 4 * 4 && bright <= 4 * 8, "axis %d angle %g: band %zu quarter-mm", axis,
              angle, bright);
    tt_free(ctx, rgb);
    free(d);
    tt_context_destroy(ctx);
    return 0;
}

TEST(preview_projection_physical_space)
{
    if (check_projection(-1, 0)) /* identity */
        return 1;
    if (check_projection(2, 30)) /* rotated in the axial plane */
        return 1;
    if (check_projection(0, 20)) /* tilted: the sheared (shear-warp) path */
        return 1;
    return 0;
}

TEST(preview_layout_aspect)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_volume v;
    float *d = make_volume(&v, -1, 0, 0, 0, 1);
    CHECK(ctx && d);
    tt_preview_layout L;
    CHECK_OK(ctx, tt_preview_layout_for(ctx, &v, NULL, NULL, &L));
    /* 64 x 1 mm wide, 40 x 2 mm tall: square pixels, the longer side
     * enlarged to 512 pixels, the picture centred on the volume */
    CHECK_NEAR(L.mm_per_pixel, 80.0 / 512, 1e-12);
    CHECK_EQ(L.height, 512);
    CHECK_EQ(L.width, 410);
    CHECK_NEAR(L.x0, -0.5 - 205 * L.mm_per_pixel, 1e-9);
    CHECK_NEAR(L.z0, -1.0 + 256 * L.mm_per_pixel, 1e-9);
    tt_preview_options opt;
    tt_preview_options_default(&opt);
    opt.max_size = 40; /* the longer side (80 mm) fits 40 pixels */
    CHECK_OK(ctx, tt_preview_layout_for(ctx, &v, NULL, &opt, &L));
    CHECK_EQ(L.height, 40);
    CHECK_EQ(L.width, 32);
    CHECK_NEAR(L.mm_per_pixel, 2.0, 1e-9);
    CHECK_EQ(L.picture_width, L.width); /* no surface: one panel */
    CHECK(tt_preview_layout_for(ctx, NULL, NULL, NULL, &L) == TT_ERR_USAGE);
    free(d);
    tt_context_destroy(ctx);
    return 0;
}

/* The surface is drawn where its geometry projects: a tube of radius 4 at
 * x = 6 covers 6 +- 4 mm and nothing beyond, between its end planes. */
TEST(preview_surface_placement)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_volume v;
    float *d = make_volume(&v, -1, 0, 6.0, 3.0, 3.0);
    tt_mesh tube;
    CHECK(ctx && d && make_tube(ctx, &tube, 6.0, 3.0, 4.0, -30, 10, 48, 21) == 0);
    tt_preview_options opt;
    tt_preview_options_default(&opt);
    unsigned char *rgb = NULL;
    tt_preview_layout L;
    CHECK_OK(ctx, tt_render_preview_rgb(ctx, &v, &tube, &opt, &rgb, &L));
    for (double z = -25; z <= 5; z += 5) {
        const unsigned char *c = px(rgb, &L, 6.0, z);
        CHECK_MSG(c[0] > c[1] + 30 && c[0] > c[2] + 30, "(6,%g) not surface-coloured: %d %d %d", z,
                  c[0], c[1], c[2]);
        CHECK_MSG(!is_gray(px(rgb, &L, 6.0 - 3.4, z)) && !is_gray(px(rgb, &L, 6.0 + 3.4, z)),
                  "tube edge at z=%g not drawn", z);
        CHECK_MSG(is_gray(px(rgb, &L, 6.0 - 5.0, z)) && is_gray(px(rgb, &L, 6.0 + 5.0, z)),
                  "drawn beyond the tube at z=%g", z);
    }
    CHECK_MSG(is_gray(px(rgb, &L, 6.0, 12.0)) && is_gray(px(rgb, &L, 6.0, -32.0)),
              "drawn beyond the tube's ends");
    /* side by side: the left panel is the projection alone, bright at the tube;
     * the lateral panel last */
    CHECK_EQ(L.overlay_x, L.width + 4);
    CHECK(L.lateral_width > 0);
    CHECK_EQ(L.lateral_x, 2 * L.width + 8);
    CHECK_EQ(L.picture_width, 2 * L.width + 8 + L.lateral_width);
    const unsigned char *mip = px_in(rgb, &L, 0, 6.0, -10.0);
    CHECK_MSG(is_gray(mip) && mip[0] > 110, "left panel at the tube: %d %d %d", mip[0], mip[1],
              mip[2]);
    tt_free(ctx, rgb);
    /* one panel when asked */
    opt.side_by_side = 0;
    CHECK_OK(ctx, tt_render_preview_rgb(ctx, &v, &tube, &opt, &rgb, &L));
    CHECK_EQ(L.overlay_x, 0);
    CHECK_EQ(L.lateral_x, 0);
    CHECK_EQ(L.picture_width, L.width);
    CHECK(!is_gray(px(rgb, &L, 6.0, -10.0)));
    tt_free(ctx, rgb);
    opt.side_by_side = 1;

    /* surface only: coloured on a dark background, the tube fills the picture
     * but for the margin */
    CHECK_OK(ctx, tt_render_preview_rgb(ctx, NULL, &tube, &opt, &rgb, &L));
    CHECK_NEAR(L.x0, 6.0 - 4.0 - 10.0 - (L.width * L.mm_per_pixel - 28.0) / 2, 1e-6);
    const unsigned char *c = px(rgb, &L, 6.0, -10.0), *b = px(rgb, &L, 6.0 - 7.0, -10.0);
    CHECK(c[0] > 100 && c[0] > c[2] + 50);
    CHECK(b[0] < 40 && b[1] < 40 && b[2] < 40);
    tt_free(ctx, rgb);

    /* a face that refers to a missing point is an error, not a crash */
    tube.faces[5] = (uint32_t)tube.point_count;
    CHECK(tt_render_preview_rgb(ctx, &v, &tube, &opt, &rgb, &L) == TT_ERR_INVALID);
    CHECK(rgb == NULL);
    tt_mesh_free(&tube);
    free(d);
    tt_context_destroy(ctx);
    return 0;
}

/* The file is a valid PNG holding exactly the rendered picture. */
TEST(preview_png_roundtrip)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_volume v;
    float *d = make_volume(&v, 0, 10, 6.0, 3.0, 3.0);
    tt_mesh tube;
    CHECK(ctx && d && make_tube(ctx, &tube, 6.0, 3.0, 4.0, -30, 10, 32, 11) == 0);
    char path[4096];
    snprintf(path, sizeof path, "%s/preview.png", tt_test_tmpdir());
    CHECK_OK(ctx, tt_render_preview(ctx, &v, &tube, NULL, path));
    unsigned char *rgb = NULL;
    tt_preview_layout L;
    CHECK_OK(ctx, tt_render_preview_rgb(ctx, &v, &tube, NULL, &rgb, &L));

    size_t size = 0;
    char *png = tt_test_read_file(path, &size);
    CHECK(png && size > 8);
    spng_ctx *dec = spng_ctx_new(0);
    CHECK(dec);
    CHECK_EQ(spng_set_png_buffer(dec, png, size), 0);
    struct spng_ihdr ihdr;
    CHECK_EQ(spng_get_ihdr(dec, &ihdr), 0);
    CHECK_EQ(ihdr.width, L.picture_width);
    CHECK_EQ(ihdr.height, L.height);
    CHECK_EQ(ihdr.color_type, SPNG_COLOR_TYPE_TRUECOLOR);
    size_t out_size = 0;
    CHECK_EQ(spng_decoded_image_size(dec, SPNG_FMT_RGB8, &out_size), 0);
    CHECK_EQ(out_size, 3 * (size_t)L.picture_width * L.height);
    unsigned char *img = malloc(out_size);
    CHECK(img);
    CHECK_EQ(spng_decode_image(dec, img, out_size, SPNG_FMT_RGB8, 0), 0);
    CHECK(memcmp(img, rgb, out_size) == 0);
    spng_ctx_free(dec);
    free(img);
    free(png);
    tt_free(ctx, rgb);

    /* nothing is left beside it, and a failed write leaves nothing */
    char bad[4096];
    snprintf(bad, sizeof bad, "%s/no-such-dir/preview.png", tt_test_tmpdir());
    CHECK(tt_render_preview(ctx, &v, &tube, NULL, bad) == TT_ERR_IO);
    CHECK(!tt_test_file_exists(bad));
    tt_mesh_free(&tube);
    free(d);
    tt_context_destroy(ctx);
    return 0;
}

/* A 64 x 56 x 40 volume (1 x 1 x 2 mm, identity direction, origin -32,-28,-40)
 * filled by a function of the physical position. */
typedef float (*fill_fn)(const double p[3]);

static float *make_filled(tt_volume *v, fill_fn f)
{
    memset(v, 0, sizeof *v);
    v->dim[0] = 64;
    v->dim[1] = 56;
    v->dim[2] = 40;
    v->spacing[0] = v->spacing[1] = 1.0;
    v->spacing[2] = 2.0;
    v->origin[0] = -32;
    v->origin[1] = -28;
    v->origin[2] = -40;
    v->direction[0] = v->direction[4] = v->direction[8] = 1.0;
    float *d = malloc(v->dim[0] * v->dim[1] * v->dim[2] * sizeof(float));
    if (!d)
        return NULL;
    for (size_t k = 0; k < v->dim[2]; k++)
        for (size_t j = 0; j < v->dim[1]; j++)
            for (size_t i = 0; i < v->dim[0]; i++) {
                double p[3] = {v->origin[0] + (double)i, v->origin[1] + (double)j,
                               v->origin[2] + 2.0 * (double)k};
                d[i + v->dim[0] * (j + v->dim[1] * k)] = f(p);
            }
    v->data = d;
    return d;
}

static int in_tube(const double p[3]) /* the vessel: r 3 around x = 6, y = 3 */
{
    double dx = p[0] - 6.0, dy = p[1] - 3.0;
    return dx * dx + dy * dy < 9.0;
}

/* MR-like: arbitrary units, no air, a lumen at 1800 over tissue at 200. */
static float mr_fill(const double p[3]) { return in_tube(p) ? 1800.f : 200.f; }

/* CT: air outside a body, soft tissue 40 HU, the vessel 400 HU, and a
 * 1500 HU bone plate behind the vessel (posterior, y 15..20) over z -30..-20. */
static float ct_fill(const double p[3])
{
    if (fabs(p[0]) > 28 || p[1] < -24)
        return -1000.f;
    if (in_tube(p))
        return 400.f;
    if (p[1] > 15 && p[1] < 20 && p[2] > -30 && p[2] < -20 && fabs(p[0]) < 20)
        return 1500.f;
    return 40.f;
}

/* The window comes from the vessel the surface models: a bright MR lumen is
 * shown bright but not saturated, its surroundings dark (a fixed CT window
 * showed the whole 0..2600 study white or flat). */
TEST(preview_window_from_the_vessel)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_volume v;
    float *d = make_filled(&v, mr_fill);
    tt_mesh tube;
    CHECK(ctx && d && make_tube(ctx, &tube, 6.0, 3.0, 3.2, -30, 10, 32, 21) == 0);
    unsigned char *rgb = NULL;
    tt_preview_layout L;
    CHECK_OK(ctx, tt_render_preview_rgb(ctx, &v, &tube, NULL, &rgb, &L));
    const unsigned char *in = px_in(rgb, &L, 0, 6.0, -10.0), *out = px_in(rgb, &L, 0, -15.0, -10.0);
    CHECK_MSG(in[0] >= 150 && in[0] <= 245, "vessel shown at %d (want bright, unsaturated)", in[0]);
    CHECK_MSG(out[0] <= 60, "tissue shown at %d (want dark)", out[0]);
    tt_free(ctx, rgb);
    /* a window given is a window kept */
    tt_preview_options opt;
    tt_preview_options_default(&opt);
    opt.window_center = 350;
    opt.window_width = 1000;
    CHECK_OK(ctx, tt_render_preview_rgb(ctx, &v, &tube, &opt, &rgb, &L));
    CHECK_EQ(px_in(rgb, &L, 0, 6.0, -10.0)[0], 255);
    tt_free(ctx, rgb);
    tt_mesh_free(&tube);
    free(d);
    tt_context_destroy(ctx);
    return 0;
}

/* On CT, bone far brighter than the vessel is left out of the projection: the
 * vessel reads the same in front of the bone plate as elsewhere, and the plate
 * beside it does not flood the picture. */
TEST(preview_bone_does_not_flood_the_projection)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_volume v;
    float *d = make_filled(&v, ct_fill);
    tt_mesh tube;
    CHECK(ctx && d && make_tube(ctx, &tube, 6.0, 3.0, 3.2, -38, 0, 32, 21) == 0);
    unsigned char *rgb = NULL;
    tt_preview_layout L;
    CHECK_OK(ctx, tt_render_preview_rgb(ctx, &v, &tube, NULL, &rgb, &L));
    int over_bone = px_in(rgb, &L, 0, 6.0, -25.0)[0], clear = px_in(rgb, &L, 0, 6.0, -10.0)[0];
    int plate = px_in(rgb, &L, 0, -10.0, -25.0)[0];
    CHECK_MSG(abs(over_bone - clear) <= 10, "vessel over bone %d, elsewhere %d", over_bone, clear);
    CHECK_MSG(clear >= 150, "vessel shown at %d", clear);
    CHECK_MSG(plate < clear - 60, "bone plate shown at %d, the vessel at %d", plate, clear);
    tt_free(ctx, rgb);
    /* switched off, the plate is the brightest thing in the picture */
    tt_preview_options opt;
    tt_preview_options_default(&opt);
    opt.suppress_bone = 0;
    CHECK_OK(ctx, tt_render_preview_rgb(ctx, &v, &tube, &opt, &rgb, &L));
    CHECK(px_in(rgb, &L, 0, -10.0, -25.0)[0] > px_in(rgb, &L, 0, 6.0, -10.0)[0]);
    tt_free(ctx, rgb);
    tt_mesh_free(&tube);
    free(d);
    tt_context_destroy(ctx);
    return 0;
}

/* The lateral panel (seen from the patient's left, anterior on the left)
 * shows the surface at its y: a tube at y = 3 covers 3 +- 3.2 mm there. */
TEST(preview_lateral_view)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_volume v;
    float *d = make_filled(&v, ct_fill);
    tt_mesh tube;
    CHECK(ctx && d && make_tube(ctx, &tube, 6.0, 3.0, 3.2, -30, 10, 32, 21) == 0);
    unsigned char *rgb = NULL;
    tt_preview_layout L;
    CHECK_OK(ctx, tt_render_preview_rgb(ctx, &v, &tube, NULL, &rgb, &L));
    CHECK(L.lateral_x > 0 && L.lateral_width > 0);
    CHECK_NEAR(L.y0 + 0.5 * L.lateral_width * L.mm_per_pixel, -0.5, 1e-6); /* volume y centre */
    for (double z = -25; z <= 5; z += 10) {
        long row = (long)floor((L.z0 - z) / L.mm_per_pixel);
        long col_in = (long)floor((3.0 - L.y0) / L.mm_per_pixel);
        long col_out = (long)floor((3.0 + 6.0 - L.y0) / L.mm_per_pixel);
        const unsigned char *c = rgb + 3 * ((size_t)row * L.picture_width + L.lateral_x + (size_t)col_in);
        const unsigned char *b = rgb + 3 * ((size_t)row * L.picture_width + L.lateral_x + (size_t)col_out);
        CHECK_MSG(c[0] > c[2] + 30, "lateral (y 3, z %g) not surface-coloured: %d %d %d", z, c[0],
                  c[1], c[2]);
        CHECK_MSG(is_gray(b), "lateral drawn beyond the tube at z %g", z);
    }
    tt_free(ctx, rgb);
    tt_mesh_free(&tube);
    free(d);
    tt_context_destroy(ctx);
    return 0;
}
