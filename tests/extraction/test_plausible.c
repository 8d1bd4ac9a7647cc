/* Plausibility warnings of an extraction (extraction/src/plausible.c, issue
 * 14 item 5): each warning fires on the result it is for and not on a
 * plausible one. */
#include "../../extraction/src/extract_internal.h"
#include "tt_test.h"

#include <string.h>

/* A straight tube along z, len mm in 1 mm steps, radius r. */
static tt_tree *tube(tt_context *ctx, double len, double r)
{
    tt_tree *t = NULL;
    if (tt_tree_create(ctx, &t) != TT_OK)
        return NULL;
    tt_section s[512];
    size_t n = 0;
    for (double z = 0; z <= len + 1e-9 && n < 512; z += 1.0)
        s[n++] = (tt_section){{0, 0, z}, r};
    int32_t idx = -1;
    if (tt_tree_add_segment(ctx, t, -1, n, s, &idx) != TT_OK) {
        tt_tree_destroy(t);
        return NULL;
    }
    return t;
}

/* Warnings of the tube (len, r) with a lumen of lumen_share x its tube
 * volume and the given bone shell, in a 100^3 box of 1 mm voxels; *warned
 * gets whether a warning holds `what`. */
static size_t warnings_st(double len, double r, double lumen_share, double bone, int has_seed,
                          const char *what, int *warned, tt_status *status)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_tree *t = tube(ctx, len, r);
    tt_grid_ g;
    memset(&g, 0, sizeof g);
    for (int a = 0; a < 3; ++a) {
        g.dim[a] = 100;
        g.spacing[a] = 1.0;
        g.direction[4 * a] = 1.0;
    }
    tt_extract_options o;
    tt_extract_options_default(&o);
    o.has_seed = has_seed;
    tt_extract_stats st;
    memset(&st, 0, sizeof st);
    st.lumen_voxels = (size_t)(lumen_share * M_PI * r * r * len);
    st.bone_shell = bone;
    *status = tt_extract_plausibility_(ctx, &g, t, &o, 1e6, &st);
    *warned = 0;
    for (size_t i = 0; i < tt_warning_count(ctx); ++i) {
        fprintf(stderr, "  warning: %s\n", tt_warning(ctx, i));
        *warned |= what && strstr(tt_warning(ctx, i), what) != NULL;
    }
    size_t n = st.warnings;
    tt_tree_destroy(t);
    tt_context_destroy(ctx);
    return n;
}

static size_t warnings(double len, double r, double lumen_share, double bone, const char *what,
                       int *warned)
{
    tt_status status = TT_OK;
    size_t n = warnings_st(len, r, lumen_share, bone, 0, what, warned, &status);
    CHECK_EQ(status, TT_OK);
    return n;
}

TEST(plausibility_warnings_each_for_its_case)
{
    int w = 0;
    /* a plausible tube: 60 mm at 3 mm, its lumen its own volume, no bone */
    CHECK_EQ(warnings(60, 3, 1.0, 0.0, NULL, &w), (size_t)0);
    /* radii below half a voxel (0.4 mm), short enough not to be a wire */
    CHECK_EQ(warnings(30, 0.4, 1.0, 0.0, "below half a voxel", &w), (size_t)1);
    CHECK(w);
    /* a long thin wire: 80 mm at 0.8 mm (above half a voxel and --radius-min) */
    CHECK_EQ(warnings(80, 0.8, 1.0, 0.0, "long thin wire", &w), (size_t)1);
    CHECK(w);
    /* mostly in bone */
    CHECK_EQ(warnings(60, 3, 1.0, 0.5, "next to bone", &w), (size_t)1);
    CHECK(w);
    /* a main vessel lost: the tree holds a tenth of the lumen */
    CHECK_EQ(warnings(60, 3, 10.0, 0.0, "lost between the skeleton and the tree", &w), (size_t)1);
    CHECK(w);
    /* a lumen of 20 % of the volume (and so also mostly not in the tree) */
    CHECK(warnings(60, 3, 0.2e6 / (M_PI * 9 * 60), 0.0, "of the volume", &w) >= 1);
    CHECK(w);
    return 0;
}

/* No vessel tree at all: unresolved wires (0.4 mm in 1 mm voxels) whose
 * tubes hold a tenth of the lumen.  The automatic search refuses it (a sheet
 * or bone edge, e.g. a non-contrast CT's skull rim); a given seed is
 * honoured with the warnings. */
TEST(plausibility_refuses_an_automatic_tree_of_wires_in_a_sheet)
{
    int w = 0;
    tt_status status = TT_OK;
    warnings_st(30, 0.4, 10.0, 0.0, 0, "below half a voxel", &w, &status);
    CHECK_EQ(status, TT_ERR_NOT_FOUND);
    warnings_st(30, 0.4, 10.0, 0.0, 1, "below half a voxel", &w, &status);
    CHECK_EQ(status, TT_OK);
    CHECK(w);
    /* wires alone (the lumen is their own) or a lost vessel alone: warnings only */
    warnings_st(30, 0.4, 1.0, 0.0, 0, NULL, &w, &status);
    CHECK_EQ(status, TT_OK);
    warnings_st(60, 3, 10.0, 0.0, 0, NULL, &w, &status);
    CHECK_EQ(status, TT_OK);
    return 0;
}
