/* Twins agree (issue 14 item 6): the same voxels with geometry that differs
 * by a few ppm must give the same tree.  Prints, per case, the geometry
 * difference against the reference and the tree overlap both ways
 * (tt_tree_compare: OV of B against A and of A against B), segment counts and
 * the seed used, for the automatic seed and a given seed:
 *   - the chest CTA's NIfTI against its DICOM twin (../shared/data),
 *   - the NIfTI (or, without the shared data, the default phantom) with its
 *     slice step scaled by 1 +- 2 ppm, every spacing by 1 + 3 ppm, the origin
 *     moved by 3 um and the direction turned by 2 urad.
 *   bench_twins [DATA_DIR [CASE]]   (CASE: only the cases whose name contains it;
 *   TT_TWINS_VERBOSE=1 adds the extraction's counts of both sides) */
#include "tubetree/extraction.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#ifndef TT_SHARED_DATA_DEFAULT
#define TT_SHARED_DATA_DEFAULT "../shared/data"
#endif

typedef struct twin_ {
    const char *name;
    double sp_scale[3]; /* spacing factors           */
    double origin_um[3];
    double rot_urad;    /* about the S axis           */
} twin_;

static void perturb(tt_volume *v, const twin_ *t)
{
    for (int a = 0; a < 3; ++a) {
        v->spacing[a] *= t->sp_scale[a];
        v->origin[a] += 1e-3 * t->origin_um[a];
    }
    if (t->rot_urad != 0) {
        double c = cos(1e-6 * t->rot_urad), s = sin(1e-6 * t->rot_urad), d[9];
        memcpy(d, v->direction, sizeof d);
        for (int col = 0; col < 3; ++col) {
            v->direction[0 + col] = c * d[0 + col] - s * d[3 + col];
            v->direction[3 + col] = s * d[0 + col] + c * d[3 + col];
        }
    }
}

static double geometry_ppm(const tt_volume *a, const tt_volume *b, double *origin_um,
                           double *dir_max)
{
    double sp = 0, o = 0, dd = 0;
    for (int x = 0; x < 3; ++x) {
        sp = fmax(sp, 1e6 * fabs(b->spacing[x] - a->spacing[x]) / a->spacing[x]);
        o = fmax(o, 1e3 * fabs(b->origin[x] - a->origin[x]));
    }
    for (int x = 0; x < 9; ++x)
        dd = fmax(dd, fabs(b->direction[x] - a->direction[x]));
    *origin_um = o;
    *dir_max = dd;
    return sp;
}

static void compare(tt_context *ctx, const char *name, const tt_volume *a, const tt_volume *b,
                    const double *seed)
{
    double o_um, dmax, ppm = geometry_ppm(a, b, &o_um, &dmax);
    for (int seeded = 0; seeded < 2; ++seeded) {
        if (seeded && !seed)
            continue;
        tt_extract_options eo;
        tt_extract_options_default(&eo);
        if (seeded) {
            eo.has_seed = 1;
            memcpy(eo.seed, seed, sizeof eo.seed);
        }
        tt_tree *ta = NULL, *tb = NULL;
        tt_extract_stats sa, sb;
        if (tt_extract(ctx, a, &eo, &ta, &sa) || tt_extract(ctx, b, &eo, &tb, &sb)) {
            printf("%-28s %s seed: %s\n", name, seeded ? "given" : "auto ",
                   tt_context_message(ctx));
            tt_tree_destroy(ta);
            continue;
        }
        tt_compare_result ab, ba;
        if (tt_tree_compare(ctx, tb, ta, NULL, &ab) || tt_tree_compare(ctx, ta, tb, NULL, &ba)) {
            printf("%-28s compare: %s\n", name, tt_context_message(ctx));
        } else {
            double ds = 0;
            for (int x = 0; x < 3; ++x)
                ds += (sa.seed_used[x] - sb.seed_used[x]) * (sa.seed_used[x] - sb.seed_used[x]);
            printf("%-28s %s seed: spacing %6.2f ppm origin %6.3f um dir %.1e | OV %.4f / %.4f "
                   "AI %.4f mm | segments %zu / %zu | seed moved %.3f mm\n",
                   name, seeded ? "given" : "auto ", ppm, o_um, dmax, ab.ov, ba.ov, ab.ai_mm,
                   tt_tree_segment_count(ta), tt_tree_segment_count(tb), sqrt(ds));
        }
        if (getenv("TT_TWINS_VERBOSE"))
            for (int w = 0; w < 2; ++w) {
                const tt_extract_stats *x = w ? &sb : &sa;
                printf("   %s: lumen %zu skeleton %zu spurs %zu cycles %zu band %.3f..%.3f "
                       "widening %zu wide %zu outer %zu swallowed %zu roots %zu trees %zu\n",
                       w ? "B" : "A", x->lumen_voxels, x->skeleton_voxels, x->spurs_pruned,
                       x->cycles_broken, x->low_hu, x->high_hu, x->widening_pruned,
                       x->wide_removed, x->outer_wall_sections, x->leaves_swallowed,
                       x->roots_remeasured, x->trees);
            }
        tt_tree_destroy(ta);
        tt_tree_destroy(tb);
    }
}

int main(int argc, char **argv)
{
    const char *data = argc > 1 ? argv[1] : TT_SHARED_DATA_DEFAULT;
    char nii[4096], dcm[4096];
    snprintf(nii, sizeof nii, "%s/chest-cta/ct.nii.gz", data);
    snprintf(dcm, sizeof dcm, "%s/chest-cta/dicom", data);
    tt_context *ctx = tt_context_create(NULL);
    tt_volume ref;
    tt_volume_init(&ref);
    struct stat sb;
    const double chest_seed[3] = {4.9, -184.5, 698.6}; /* mid ascending aorta, LPS */
    const double *seed = NULL;
    if (stat(nii, &sb) == 0 && tt_volume_read(ctx, nii, NULL, &ref) == TT_OK) {
        seed = chest_seed;
        printf("reference: %s\n", nii);
        tt_volume twin;
        tt_volume_init(&twin);
        if (argc <= 2 && stat(dcm, &sb) == 0 && tt_volume_read(ctx, dcm, NULL, &twin) == TT_OK)
            compare(ctx, "DICOM twin", &ref, &twin, seed);
        tt_volume_free(&twin);
    } else {
        tt_phantom_options po;
        tt_phantom_options_default(&po);
        tt_tree *truth = NULL;
        if (tt_phantom_tree(ctx, &po, &truth) || tt_phantom_volume(ctx, &po, truth, &ref)) {
            fprintf(stderr, "phantom: %s\n", tt_context_message(ctx));
            return 1;
        }
        printf("reference: the default phantom (no %s)\n", nii);
        tt_tree_destroy(truth);
    }
    const twin_ twins[] = {
        {"slice step +2 ppm", {1, 1, 1 + 2e-6}, {0, 0, 0}, 0},
        {"slice step -2 ppm", {1, 1, 1 - 2e-6}, {0, 0, 0}, 0},
        {"every spacing +3 ppm", {1 + 3e-6, 1 + 3e-6, 1 + 3e-6}, {0, 0, 0}, 0},
        {"rows -2 ppm", {1, 1 - 2e-6, 1}, {0, 0, 0}, 0},
        {"origin +3 um", {1, 1, 1}, {3, -3, 3}, 0},
        {"direction 2 urad", {1, 1, 1}, {0, 0, 0}, 2},
    };
    const char *only = argc > 2 ? argv[2] : NULL; /* cases whose name contains it */
    for (size_t i = 0; i < sizeof twins / sizeof twins[0]; ++i) {
        if (only && !strstr(twins[i].name, only))
            continue;
        tt_volume v;
        tt_volume_init(&v);
        if (tt_volume_copy(ctx, &ref, &v))
            return 1;
        perturb(&v, &twins[i]);
        compare(ctx, twins[i].name, &ref, &v, seed);
        tt_volume_free(&v);
    }
    tt_volume_free(&ref);
    tt_context_destroy(ctx);
    return 0;
}
