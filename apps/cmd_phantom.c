/* tubetree phantom -o DIR: a CTA-like DICOM series of a known vessel tree
 * (DIR/dicom/) and the true tree (DIR/truth.swc), the embedded default of
 * `tubetree demo` and the basis of the accuracy tests. */
#define _POSIX_C_SOURCE 200809L
#include "cli.h"
#include "commands.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static const tt_param_def own[] = {
    {"random-seed", TT_PARAM_INT, "1", 0, 2147483647, NULL, "shape and noise of the phantom",
     "Random seed", 0, 0, NULL, NULL},
    {"size", TT_PARAM_POINT, "160,160,128", 0, 0, NULL, "voxels NX,NY,NZ", "Size", 0, 0, NULL, NULL},
    {"spacing", TT_PARAM_POINT, "0.8,0.8,0.8", 0, 0, NULL, "voxel spacing SX,SY,SZ in mm",
     "Spacing", 0, 0, NULL, NULL},
    {"oblique", TT_PARAM_POINT, NULL, 0, 0, NULL,
     "rotate the slices: angles about L,P,S in degrees (an oblique acquisition)", "Oblique", 0, 0, NULL, NULL},
    {"noise", TT_PARAM_DOUBLE, "20", 0, 500, NULL, "noise sigma, HU", "Noise", 0, 0, NULL, NULL},
    {"bone", TT_PARAM_BOOL, "true", 0, 0, NULL, "add a bright non-tubular distractor (bone)",
     "Bone", 0, 0, NULL, NULL},
    {"root-radius", TT_PARAM_DOUBLE, "8", 0.2, 100, NULL, "radius of the root vessel, mm",
     "Root radius", 0, 0, NULL, NULL},
    {"min-radius", TT_PARAM_DOUBLE, "0.5", 0.05, 100, NULL, "smallest vessel radius, mm",
     "Smallest radius", 0, 0, NULL, NULL},
    {"max-segments", TT_PARAM_INT, "80", 1, 100000, NULL, "cap on vessel segments",
     "Segments", 0, 0, NULL, NULL},
    {"kind", TT_PARAM_ENUM, "cta", 0, 0, "cta|ct-plain|mr|split",
     "cta: contrast CT; ct-plain: CT without contrast (vessels 40 HU in tissue 55); mr: MR "
     "angiogram in arbitrary units (lumen 900 in tissue 200, a smooth bias field, bright fat, "
     "written as an MR series); split: contrast CT whose tree is cut into three unconnected trees "
     "(two of the root's children occluded by a 4 mm tissue gap)", "Kind", 0, 0, NULL, NULL},
    {"vein", TT_PARAM_BOOL, "false", 0, 0, NULL,
     "add a vein of the root's radius and nearly the vessel's value touching the root vessel "
     "along its length (not in truth.swc: the lumen must not leak into it)", "Vein", 0, 0, NULL,
     NULL},
    {NULL, 0, NULL, 0, 0, NULL, NULL, NULL, 0, 0, NULL, NULL},
};

static const cli_spec spec = {
    "phantom", "-o DIR [options]",
    "Writes a CTA-like DICOM series of a known liver-like portal vessel tree (bifurcations\n"
    "and a trifurcation, radii 0.5-8 mm, vessels ~350 HU in tissue ~60 HU, noise, blur and a\n"
    "bone distractor) into DIR/dicom/, and the true tree as DIR/truth.swc.",
    NULL, NULL, {cli_opt_output_dir, own, NULL}, 0, 0, NULL,
};

/* Options from the parsed parameters (phantom table names). */
static tt_status phantom_options(tt_context *ctx, const tt_params *p, tt_phantom_options *o)
{
    tt_phantom_options_default(o);
    double v[3];
    o->seed = (uint64_t)tt_params_int(p, "random-seed");
    tt_params_point(p, "size", v);
    for (int k = 0; k < 3; k++) {
        if (v[k] != floor(v[k]) || v[k] < 8 || v[k] > 4096)
            return tt_error(ctx, TT_ERR_USAGE, "--size: %g is not a whole number in 8..4096", v[k]);
        o->dim[k] = (size_t)v[k];
    }
    tt_params_point(p, "spacing", v);
    for (int k = 0; k < 3; k++) {
        if (!(v[k] >= 0.05 && v[k] <= 20))
            return tt_error(ctx, TT_ERR_USAGE, "--spacing: %g mm is out of range [0.05, 20]", v[k]);
        o->spacing[k] = v[k];
    }
    if (tt_params_point(p, "oblique", v))
        tt_phantom_oblique_direction(v[0], v[1], v[2], o->direction);
    o->noise_sigma = tt_params_double(p, "noise");
    o->bone = tt_params_bool(p, "bone");
    o->vein = tt_params_bool(p, "vein");
    o->max_segments = (size_t)tt_params_int(p, "max-segments");
    o->r_max = tt_params_double(p, "root-radius");
    o->r_min = tt_params_double(p, "min-radius");
    int kind = tt_params_enum(p, "kind");
    tt_phantom_options_kind(o, kind == 1   ? TT_PHANTOM_CT_PLAIN
                               : kind == 2 ? TT_PHANTOM_MR
                               : kind == 3 ? TT_PHANTOM_SPLIT
                                           : TT_PHANTOM_CTA);
    if (o->r_min > o->r_max)
        return tt_error(ctx, TT_ERR_USAGE, "--min-radius (%g) is above --root-radius (%g)", o->r_min,
                        o->r_max);
    return TT_OK;
}

tt_status cli_write_phantom(cli *c, const tt_phantom_options *o, const char *dir, char *series,
                            size_t size)
{
    tt_context *ctx = c->ctx;
    tt_tree *tree = NULL;
    tt_volume vol;
    tt_volume_init(&vol);
    char path[4096];
    tt_status st = tt_phantom_tree(ctx, o, &tree);
    if (!st)
        st = tt_phantom_volume(ctx, o, tree, &vol);
    if (!st)
        st = cli_join(ctx, series, size, dir, "dicom");
    if (!st) {
        tt_dicom_write_options w;
        tt_dicom_write_options_default(&w);
        w.series_description = "tubetree phantom (portal tree)";
        w.reproducible = 1;
        w.uid_seed = o->seed;
        if (o->kind == TT_PHANTOM_MR)
            w.modality = "MR";
        st = tt_volume_write_dicom(ctx, &vol, series, &w, NULL);
    }
    if (!st)
        st = cli_join(ctx, path, sizeof path, dir, "truth.swc");
    if (!st)
        st = tt_swc_write(ctx, tree, path, "tubetree phantom: the true vessel tree; space LPS; units mm");
    tt_volume_free(&vol);
    tt_tree_destroy(tree);
    return st;
}

int cmd_phantom(int argc, char **argv)
{
    cli c;
    int rc = cli_begin(&c, &spec, argc, argv);
    if (rc >= 0)
        return rc;
    const char *dir = tt_params_string(c.params, "output");
    tt_phantom_options o;
    tt_status st = dir ? TT_OK : tt_error(c.ctx, TT_ERR_USAGE, "-o/--output DIR is required");
    if (!st)
        st = phantom_options(c.ctx, c.params, &o);
    char tmp[4096], series[4096];
    struct stat sb;
    if (!st && stat(dir, &sb) == 0 && !tt_params_bool(c.params, "force"))
        st = tt_error(c.ctx, TT_ERR_EXISTS, "%s: exists (use --force to replace it)", dir);
    if (!st)
        tt_remove_stale_temps(dir); /* what a killed run left beside it */
    if (!st && (size_t)snprintf(tmp, sizeof tmp, "%s.tmp-%ld-XXXXXX", dir, (long)getpid()) >=
                   sizeof tmp)
        st = tt_error(c.ctx, TT_ERR_USAGE, "%s: path too long", dir);
    int made = 0;
    if (!st) {
        made = mkdtemp(tmp) != NULL;
        if (!made)
            st = tt_error(c.ctx, TT_ERR_IO, "%s: cannot create a temporary directory beside it: %s",
                          dir, strerror(errno));
    }
    if (!st) {
        if (!c.quiet)
            fprintf(stderr, "tubetree phantom: %zu x %zu x %zu voxels ...\n", o.dim[0], o.dim[1],
                    o.dim[2]);
        st = cli_write_phantom(&c, &o, tmp, series, sizeof series);
    }
    if (!st)
        st = tt_replace_dir(c.ctx, tmp, dir);
    if (st && made)
        cli_remove_tree(tmp);
    if (!st)
        printf("tubetree phantom: wrote %s/dicom/ (%zu slices) and %s/truth.swc\n", dir, o.dim[2],
               dir);
    rc = cli_fail(&c, st);
    cli_end(&c);
    return rc;
}
