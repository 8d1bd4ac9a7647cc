/* No leaks (issue 14 item 3): a vein of the root's radius and nearly the
 * vessel's value touching the phantom's root vessel along its length
 * (tt_phantom_options.vein) must not become part of the tree; the cut is
 * reported (stats.necks_cut, a "lumen leak cut" warning), and the phantom's
 * own tree is still found. */
#include "tt_test.h"
#include "tubetree/extraction.h"

#include <math.h>
#include <string.h>

/* The vein's axis as phantom_kinds.c lays it: beside the root segment (ends
 * a, b) by r_a + r_v along the index axis least along it. */
typedef struct vein_ {
    double a[3], u[3], e[3], len, r;
} vein_;

static void vein_of(const tt_tree *truth, vein_ *v)
{
    const tt_segment *s = tt_tree_segments(truth);
    const tt_section *a = tt_tree_sections(truth) + s[0].first, *b = a + s[0].count - 1;
    v->len = 0;
    for (int k = 0; k < 3; ++k) {
        v->u[k] = b->c[k] - a->c[k];
        v->len += v->u[k] * v->u[k];
    }
    v->len = sqrt(v->len);
    for (int k = 0; k < 3; ++k)
        v->u[k] /= v->len;
    int ax = fabs(v->u[0]) <= fabs(v->u[1]) && fabs(v->u[0]) <= fabs(v->u[2]) ? 0
             : fabs(v->u[1]) <= fabs(v->u[2])                               ? 1
                                                                            : 2;
    double el = 0;
    for (int k = 0; k < 3; ++k) {
        v->e[k] = (k == ax) - v->u[ax] * v->u[k];
        el += v->e[k] * v->e[k];
    }
    v->r = a->r;
    for (int k = 0; k < 3; ++k)
        v->a[k] = a->c[k] + 2.0 * a->r * v->e[k] / sqrt(el);
}

/* Sections of tree whose centre lies in the vein's core (within 0.7 of its
 * radius of the axis) and away from the root vessel. */
static size_t in_vein(const tt_tree *tree, const vein_ *v)
{
    size_t in = 0;
    for (size_t i = 0; i < tt_tree_section_count(tree); ++i) {
        const double *c = tt_tree_sections(tree)[i].c;
        double q[3], t = 0, d2 = 0;
        for (int k = 0; k < 3; ++k) {
            q[k] = c[k] - v->a[k];
            t += q[k] * v->u[k];
        }
        if (t < -0.5 * v->len || t > 1.5 * v->len)
            continue;
        for (int k = 0; k < 3; ++k)
            d2 += (q[k] - t * v->u[k]) * (q[k] - t * v->u[k]);
        in += sqrt(d2) < 0.7 * v->r;
    }
    return in;
}

static int run_kind(int kind)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_phantom_options o;
    tt_phantom_options_default(&o);
    tt_phantom_options_kind(&o, kind);
    o.vein = 1;
    tt_tree *truth = NULL;
    tt_volume vol;
    tt_volume_init(&vol);
    CHECK_OK(ctx, tt_phantom_tree(ctx, &o, &truth));
    CHECK_OK(ctx, tt_phantom_volume(ctx, &o, truth, &vol));
    vein_ v;
    vein_of(truth, &v);
    /* the vein is there: its axis reads nearly the vessel's value */
    double mid[3];
    for (int k = 0; k < 3; ++k)
        mid[k] = v.a[k] + 1.2 * v.len * v.u[k];
    float at = tt_volume_sample_lps(&vol, mid, NAN);
    CHECK_MSG(at > 0.8 * o.vessel_hu, "the vein reads %.0f", (double)at);
    /* cut: the tree as without the vein; not cut: the vein is traced */
    for (int cut = 1; cut >= 0; --cut)
        for (int seeded = 1; seeded >= 0; --seeded) {
            tt_extract_options eo;
            tt_extract_options_default(&eo);
            eo.outer_wall = 0; /* on a CT the outer wall keeps touching channels */
            eo.cut_necks = cut;
            eo.has_seed = seeded;
            memcpy(eo.seed, tt_tree_sections(truth)[0].c, sizeof eo.seed);
            tt_tree *got = NULL;
            tt_extract_stats st;
            size_t w0 = tt_warning_count(ctx);
            CHECK_OK(ctx, tt_extract(ctx, &vol, &eo, &got, &st));
            tt_compare_options co;
            tt_compare_options_default(&co);
            co.branch_min_radius_mm = 1.5 * o.spacing[0];
            tt_compare_result r;
            CHECK_OK(ctx, tt_tree_compare(ctx, got, truth, &co, &r));
            size_t vin = in_vein(got, &v);
            fprintf(stderr, "%s phantom with a vein (%s, neck cut %s): %zu necks cut (%zu "
                    "voxels), %zu sections in the vein, OV %.3f, branches %zu of %zu\n",
                    kind == TT_PHANTOM_MR ? "MR" : "CT", seeded ? "root seed" : "automatic",
                    cut ? "on" : "off", st.necks_cut, st.neck_voxels_cut, vin, r.ov,
                    r.ref_branches_found, r.ref_branches);
            if (cut) {
                CHECK_MSG(vin == 0, "%zu sections in the vein: leaked", vin);
                CHECK(st.necks_cut >= 1);
                int said = 0;
                for (size_t w = w0; w < tt_warning_count(ctx); ++w)
                    said |= strstr(tt_warning(ctx, w), "lumen leak cut") != NULL;
                CHECK(said);
                CHECK_MSG(r.ov >= 0.95, "OV %.3f < 0.95", r.ov);
                CHECK_MSG(r.ref_branches_found == r.ref_branches, "found %zu of %zu branches",
                          r.ref_branches_found, r.ref_branches);
            } else {
                CHECK_MSG(vin > 0, "without the cut the vein should be traced (the test would "
                          "see no leak)");
            }
            tt_tree_destroy(got);
        }
    tt_tree_destroy(truth);
    tt_volume_free(&vol);
    tt_context_destroy(ctx);
    return 0;
}

TEST(extract_no_leak_into_a_touching_vein_ct)
{
    return run_kind(TT_PHANTOM_CTA);
}

TEST(extract_no_leak_into_a_touching_vein_mr)
{
    return run_kind(TT_PHANTOM_MR);
}
