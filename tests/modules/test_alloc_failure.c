/* Allocation failures survived (extraction and modules floors, the
 * pipeline): the VTP readers, tt_prepare_for_surface, tt_subdivide,
 * tt_volume_read, tt_extract and tt_run run with their Nth allocation
 * through tt_allocator failing, N = 1, 2, ... (alloc_fixture.h): every run
 * ends TT_OK or TT_ERR_NOMEM, nothing leaks (the allocator counts blocks;
 * ASan/LSan see the rest under the sanitize preset), and a failed tt_run
 * leaves no output directory and no temporary one. */
#define _XOPEN_SOURCE 700
#include "alloc_fixture.h"

#include "tubetree/extraction.h"
#include "tubetree/modules.h"
#include "tubetree/pipeline.h"

#include <dirent.h>
#include <string.h>

static tt_tree *y_tree(tt_context *ctx)
{
    tt_tree *t = NULL;
    if (tt_swc_read(ctx, tt_test_src("tests/data/swc/y_bifurcation.swc"), &t))
        fprintf(stderr, "%s\n", tt_context_message(ctx));
    return t;
}

static tt_status op_vmtk_read(tt_context *ctx, void *user, int *bad)
{
    tt_tree *t = NULL;
    tt_status st = tt_vmtk_read(ctx, user, NULL, 0, &t);
    if (st != TT_OK && t)
        *bad = 1, fprintf(stderr, "a tree is returned on failure\n");
    tt_tree_destroy(t);
    return st;
}

TEST(alloc_failure_vtp_centerline_reader)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_tree *t = y_tree(ctx);
    CHECK(t);
    const char *path = tt_test_tmp("y.vtp");
    CHECK_OK(ctx, tt_vmtk_write(ctx, t, path));
    tt_tree_destroy(t);
    tt_context_destroy(ctx);
    CHECK(!alloc_failure_loop("tt_vmtk_read y.vtp", op_vmtk_read, (void *)path, 100000));
    return 0;
}

static tt_status op_import_mesh(tt_context *ctx, void *user, int *bad)
{
    tt_mesh m;
    tt_mesh_init(&m);
    char space[16];
    tt_status st = tt_import_mesh(ctx, user, &m, space);
    if (st == TT_OK && m.face_count == 0)
        *bad = 1, fprintf(stderr, "no faces\n");
    tt_mesh_free(&m);
    return st;
}

TEST(alloc_failure_mesh_vtp_reader)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_tree *t = y_tree(ctx);
    CHECK(t);
    tt_mesh m;
    tt_mesh_init(&m);
    CHECK_OK(ctx, tt_tile(ctx, t, NULL, &m, NULL));
    static const char *names[] = {"y.vtp", "y.stl", "y.obj"};
    for (size_t i = 0; i < 3; i++)
        CHECK_OK(ctx, tt_export_mesh(ctx, &m, tt_test_tmp(names[i]), NULL));
    tt_mesh_free(&m);
    tt_tree_destroy(t);
    tt_context_destroy(ctx);
    for (size_t i = 0; i < 3; i++) {
        char what[64];
        snprintf(what, sizeof what, "tt_import_mesh %s", names[i]);
        CHECK(!alloc_failure_loop(what, op_import_mesh, (void *)tt_test_tmp(names[i]), 100000));
    }
    return 0;
}

static tt_status op_prepare_for_surface(tt_context *ctx, void *user, int *bad)
{
    tt_subdivide_options so;
    tt_subdivide_options_default(&so);
    so.level = 1;
    tt_tree *out = NULL, *target = NULL;
    tt_status st = tt_prepare_for_surface(ctx, user, NULL, &so, &out, &target, NULL);
    if (st != TT_OK && (out || target))
        *bad = 1, fprintf(stderr, "trees returned on failure\n");
    tt_tree_destroy(out);
    tt_tree_destroy(target);
    return st;
}

TEST(alloc_failure_prepare_for_surface)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_tree *t = y_tree(ctx);
    CHECK(t);
    int r = alloc_failure_loop("tt_prepare_for_surface y_bifurcation.swc level 1",
                               op_prepare_for_surface, t, 300);
    tt_tree_destroy(t);
    tt_context_destroy(ctx);
    CHECK(!r);
    return 0;
}

typedef struct subdivide_in {
    const tt_mesh *base;
    const tt_tree *tree;
} subdivide_in;

static tt_status op_subdivide(tt_context *ctx, void *user, int *bad)
{
    const subdivide_in *in = user;
    tt_subdivide_options so;
    tt_subdivide_options_default(&so);
    so.level = 2;
    tt_mesh out;
    tt_mesh_init(&out);
    tt_status st = tt_subdivide(ctx, in->base, in->tree, &so, &out, NULL);
    if (st != TT_OK && out.face_count)
        *bad = 1, fprintf(stderr, "faces left on failure\n");
    tt_mesh_free(&out);
    return st;
}

TEST(alloc_failure_subdivide)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_tree *t = y_tree(ctx);
    CHECK(t);
    tt_mesh m;
    tt_mesh_init(&m);
    CHECK_OK(ctx, tt_tile(ctx, t, NULL, &m, NULL));
    subdivide_in in = {&m, t};
    int r = alloc_failure_loop("tt_subdivide level 2 + fit, Y base mesh", op_subdivide, &in, 300);
    tt_mesh_free(&m);
    tt_tree_destroy(t);
    tt_context_destroy(ctx);
    CHECK(!r);
    return 0;
}

/* ---- volumes: a small phantom ------------------------------------------- */

static void small_phantom_options(tt_phantom_options *po)
{
    tt_phantom_options_default(po);
    po->dim[0] = po->dim[1] = 40;
    po->dim[2] = 32;
    po->spacing[0] = po->spacing[1] = po->spacing[2] = 1.0;
    po->r_max = 3;
    po->r_min = 1.2;
    po->max_segments = 6;
    po->seed = 5;
}

/* The phantom's voxels, and its root (a seed inside the lumen). */
static int small_phantom(tt_context *ctx, tt_volume *v, double seed[3])
{
    tt_phantom_options po;
    small_phantom_options(&po);
    tt_tree *t = NULL;
    tt_volume_init(v);
    int r = tt_phantom_tree(ctx, &po, &t) || tt_phantom_volume(ctx, &po, t, v);
    if (!r)
        memcpy(seed, tt_tree_sections(t)[0].c, 3 * sizeof(double));
    tt_tree_destroy(t);
    if (r)
        fprintf(stderr, "phantom: %s\n", tt_context_message(ctx));
    return r;
}

typedef struct extract_in {
    tt_volume v;
    double seed[3];
} extract_in;

static tt_status op_extract(tt_context *ctx, void *user, int *bad)
{
    extract_in *in = user;
    tt_extract_options o;
    tt_extract_options_default(&o);
    o.has_seed = 1; /* the automatic seed's vesselness costs seconds per run */
    memcpy(o.seed, in->seed, sizeof o.seed);
    o.threads = 1;
    tt_tree *t = NULL;
    tt_status st = tt_extract(ctx, &in->v, &o, &t, NULL);
    if (st != TT_OK && t)
        *bad = 1, fprintf(stderr, "a tree is returned on failure\n");
    tt_tree_destroy(t);
    return st;
}

TEST(alloc_failure_extract)
{
    tt_context *ctx = tt_context_create(NULL);
    extract_in in;
    CHECK(!small_phantom(ctx, &in.v, in.seed));
    int r = alloc_failure_loop("tt_extract 40x40x32 phantom, seed at its root", op_extract, &in,
                               300);
    tt_volume_free(&in.v);
    tt_context_destroy(ctx);
    CHECK(!r);
    return 0;
}

static tt_status op_volume_read(tt_context *ctx, void *user, int *bad)
{
    tt_volume v;
    tt_volume_init(&v);
    tt_status st = tt_volume_read(ctx, user, NULL, &v);
    if (st != TT_OK && v.data)
        *bad = 1, fprintf(stderr, "voxels returned on failure\n");
    tt_volume_free(&v);
    return st;
}

/* The phantom as a DICOM series in dir (and as NIfTI at nii, if not NULL);
 * seed (may be NULL) receives its root. */
static int write_small_study(const char *dir, const char *nii, double seed[3])
{
    tt_context *ctx = tt_context_create(NULL);
    tt_volume v;
    double root[3];
    int r = small_phantom(ctx, &v, root);
    if (seed)
        memcpy(seed, root, sizeof root);
    tt_dicom_write_options o;
    tt_dicom_write_options_default(&o);
    o.reproducible = 1;
    o.uid_seed = 7;
    if (!r && tt_volume_write_dicom(ctx, &v, dir, &o, NULL))
        r = 1, fprintf(stderr, "%s\n", tt_context_message(ctx));
    if (!r && nii && tt_volume_write(ctx, &v, nii))
        r = 1, fprintf(stderr, "%s\n", tt_context_message(ctx));
    tt_volume_free(&v);
    tt_context_destroy(ctx);
    return r;
}

TEST(alloc_failure_volume_reader)
{
    const char *dir = tt_test_tmp("dicom"), *nii = tt_test_tmp("phantom.nii.gz");
    CHECK(!write_small_study(dir, nii, NULL));
    CHECK(!alloc_failure_loop("tt_volume_read 32-slice DICOM series", op_volume_read,
                              (void *)dir, 100000));
    CHECK(!alloc_failure_loop("tt_volume_read .nii.gz", op_volume_read, (void *)nii, 100000));
    return 0;
}

/* ---- the pipeline --------------------------------------------------------- */

typedef struct run_in {
    const char *input, *outdir;
    const char *seed; /* "x,y,z" or NULL */
} run_in;

/* 1 when the output directory's parent holds anything but the input. */
static int leftovers(const char *outdir, const char *keep)
{
    char parent[4096];
    snprintf(parent, sizeof parent, "%s", outdir);
    char *slash = strrchr(parent, '/');
    *slash = '\0';
    const char *base = slash + 1;
    DIR *d = opendir(parent);
    if (!d)
        return 1;
    int found = 0;
    struct dirent *e;
    while ((e = readdir(d)))
        if (!strncmp(e->d_name, base, strlen(base)) && strcmp(e->d_name, keep)) {
            fprintf(stderr, "left behind: %s/%s\n", parent, e->d_name);
            found = 1;
        }
    closedir(d);
    return found;
}

static tt_status op_run(tt_context *ctx, void *user, int *bad)
{
    const run_in *in = user;
    tt_params *p = NULL;
    tt_job *job = NULL;
    tt_status st = tt_params_create(ctx, &p);
    if (!st)
        st = tt_params_add_stages(ctx, p, NULL, NULL);
    if (!st)
        st = tt_params_set(ctx, p, "level", "1");
    if (!st)
        st = tt_params_set(ctx, p, "reproducible", "true");
    if (!st && in->seed) /* the automatic seed's vesselness costs seconds per run */
        st = tt_params_set(ctx, p, "seed", in->seed);
    if (!st)
        st = tt_job_create(ctx, &job);
    if (!st)
        st = tt_run(ctx, p, in->input, in->outdir, 0, job);
    tt_job_destroy(job);
    tt_params_destroy(p);
    if (st != TT_OK) {
        if (leftovers(in->outdir, ""))
            *bad = 1;
    } else { /* the next run starts from nothing */
        tt_test_run("rm -rf '%s'", in->outdir);
    }
    return st;
}

TEST(alloc_failure_run_swc)
{
    run_in in = {tt_test_src("tests/data/swc/y_bifurcation.swc"), tt_test_tmp("out"), NULL};
    CHECK(!alloc_failure_loop("tt_run y_bifurcation.swc level 1", op_run, &in, 300));
    return 0;
}

TEST(alloc_failure_run_phantom)
{
    const char *dir = tt_test_tmp("dicom");
    double seed[3];
    CHECK(!write_small_study(dir, NULL, seed));
    char text[128];
    snprintf(text, sizeof text, "%.17g,%.17g,%.17g", seed[0], seed[1], seed[2]);
    run_in in = {dir, tt_test_tmp("out"), text};
    CHECK(!alloc_failure_loop("tt_run 40x40x32 phantom DICOM level 1, seed at its root", op_run,
                              &in, 200));
    return 0;
}
