/* Label maps: the surface voxelised on a grid (ray parity against an exact
 * inside test), written as a uint8 NIfTI and as a labelmap DICOM
 * Segmentation (dciodvfy, read back voxel for voxel, the CT's identity),
 * and what tt_run writes by default and leaves out on request. */
#include "tt_test.h"
#include "tubetree/pipeline.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* A box with half sizes h about centre c, axes the columns of R (LPS). */
typedef struct box {
    double c[3], h[3], R[9];
} box;

static void box_make(box *b)
{
    const double c[3] = {1.2, -3.4, 5.6}, h[3] = {7.3, 5.1, 9.7};
    memcpy(b->c, c, sizeof c);
    memcpy(b->h, h, sizeof h);
    tt_phantom_oblique_direction(-25, 10, 40, b->R);
}

/* Signed distance-like margin: > 0 inside, < 0 outside (mm). */
static double box_margin(const box *b, const double p[3])
{
    double m = INFINITY;
    for (int a = 0; a < 3; a++) {
        double q = 0;
        for (int r = 0; r < 3; r++)
            q += b->R[3 * r + a] * (p[r] - b->c[r]);
        m = fmin(m, b->h[a] - fabs(q));
    }
    return m;
}

/* Its surface: 8 corners, 6 quads (outward). */
static int box_mesh(tt_context *ctx, const box *b, tt_mesh *m)
{
    if (tt_mesh_reserve(ctx, m, 8, 6, 4, 0, 0))
        return -1;
    for (int v = 0; v < 8; v++) {
        double s[3] = {(v & 1) ? 1 : -1, (v & 2) ? 1 : -1, (v & 4) ? 1 : -1};
        for (int r = 0; r < 3; r++) {
            m->points[3 * v + r] = b->c[r];
            for (int a = 0; a < 3; a++)
                m->points[3 * v + r] += b->R[3 * r + a] * s[a] * b->h[a];
        }
    }
    static const uint32_t f[24] = {0, 2, 3, 1, 4, 5, 7, 6, 0, 1, 5, 4,
                                   2, 6, 7, 3, 0, 4, 6, 2, 1, 3, 7, 5};
    memcpy(m->faces, f, sizeof f);
    m->point_count = 8;
    m->face_count = 6;
    return 0;
}

/* An oblique, anisotropic grid around the box. */
static int box_grid(tt_context *ctx, tt_volume *g)
{
    const size_t dim[3] = {44, 40, 36};
    const double sp[3] = {0.7, 0.8, 1.1};
    double dir[9], org[3], centre[3] = {dim[0] / 2.0, dim[1] / 2.0, dim[2] / 2.0}, off[3];
    tt_phantom_oblique_direction(12, -20, 33, dir);
    for (int r = 0; r < 3; r++) {
        off[r] = 0;
        for (int c = 0; c < 3; c++)
            off[r] += dir[3 * r + c] * sp[c] * centre[c];
        org[r] = 1.2 - off[r];
    }
    return tt_volume_alloc(ctx, g, dim, org, sp, dir) ? -1 : 0;
}

TEST(labelmap_box_on_oblique_grid_exact)
{
    tt_context *ctx = tt_context_create(NULL);
    box b;
    box_make(&b);
    tt_mesh m;
    tt_mesh_init(&m);
    tt_volume g;
    tt_volume_init(&g);
    CHECK(box_mesh(ctx, &b, &m) == 0 && box_grid(ctx, &g) == 0);
    uint8_t *mask = NULL;
    size_t inside = 0;
    CHECK_OK(ctx, tt_surface_labelmap(ctx, &m, &g, &mask, &inside));
    size_t wrong = 0, truth = 0, n = tt_volume_voxel_count(&g);
    for (size_t v = 0; v < n; v++) {
        double ijk[3] = {(double)(v % g.dim[0]), (double)(v / g.dim[0] % g.dim[1]),
                         (double)(v / (g.dim[0] * g.dim[1]))}, p[3];
        tt_volume_index_to_lps(&g, ijk, p);
        double margin = box_margin(&b, p);
        truth += margin > 0;
        if (fabs(margin) > 1e-3 && mask[v] != (margin > 0))
            wrong++;
    }
    printf("box: %zu voxels inside (exact test %zu), %zu wrong\n", inside, truth, wrong);
    CHECK_EQ(wrong, 0);
    CHECK(inside > 4000); /* 2888 mm^3 / 0.616 mm^3 = 4689 */
    CHECK(fabs((double)inside * 0.7 * 0.8 * 1.1 - 8 * 7.3 * 5.1 * 9.7) < 0.02 * 8 * 7.3 * 5.1 * 9.7);
    tt_free(ctx, mask);
    /* the same surface as triangles gives the same voxels */
    tt_mesh tri;
    tt_mesh_init(&tri);
    uint8_t *mask2 = NULL;
    size_t inside2 = 0;
    CHECK_OK(ctx, tt_mesh_triangulate(ctx, &m, &tri));
    CHECK_OK(ctx, tt_surface_labelmap(ctx, &tri, &g, &mask2, &inside2));
    CHECK_EQ(inside2, inside);
    tt_free(ctx, mask2);
    /* bad input */
    m.faces[3] = 99;
    CHECK_EQ(tt_surface_labelmap(ctx, &m, &g, &mask2, NULL), TT_ERR_INVALID);
    CHECK(mask2 == NULL);
    tt_mesh_free(&tri);
    tt_mesh_free(&m);
    tt_volume_free(&g);
    tt_context_destroy(ctx);
    return 0;
}

/* dciodvfy: 0 = no "Error" line, 1 = errors (printed), 77 = not installed. */
static int dciodvfy_errors(const char *path)
{
    if (tt_test_run("command -v dciodvfy >/dev/null 2>&1") != 0)
        return 77;
    char log[4096];
    snprintf(log, sizeof log, "%s.dciodvfy.txt", path);
    tt_test_run("dciodvfy '%s' > '%s' 2>&1", path, log);
    char *text = tt_test_read_file(log, NULL);
    if (!text)
        return 1;
    int bad = 0;
    for (char *line = strtok(text, "\n"); line; line = strtok(NULL, "\n"))
        if (strncmp(line, "Error", 5) == 0 || strncmp(line, "Warning", 7) == 0) {
            fprintf(stderr, "dciodvfy: %s\n", line);
            bad += strncmp(line, "Error", 5) == 0;
        }
    free(text);
    return bad ? 1 : 0;
}

TEST(labelmap_seg_round_trip_and_dciodvfy)
{
    tt_context *ctx = tt_context_create(NULL);
    box b;
    box_make(&b);
    tt_mesh m;
    tt_mesh_init(&m);
    tt_volume g, ct, nii;
    tt_volume_init(&g);
    tt_volume_init(&ct);
    tt_volume_init(&nii);
    CHECK(box_mesh(ctx, &b, &m) == 0 && box_grid(ctx, &g) == 0);
    /* a CT series on the grid, read back: its identity and slice UIDs */
    for (size_t v = 0; v < tt_volume_voxel_count(&g); v++)
        g.data[v] = (float)(v % 97);
    tt_dicom_write_options dw;
    tt_dicom_write_options_default(&dw);
    const char *dir = tt_test_tmp("ct");
    CHECK_OK(ctx, tt_volume_write_dicom(ctx, &g, dir, &dw, NULL));
    CHECK_OK(ctx, tt_volume_read(ctx, dir, NULL, &ct));
    CHECK(ct.meta && ct.meta->instance_count == ct.dim[2]);
    uint8_t *mask = NULL, *back = NULL;
    size_t inside = 0;
    CHECK_OK(ctx, tt_surface_labelmap(ctx, &m, &ct, &mask, &inside));
    CHECK(inside > 0);

    const char *seg = tt_test_tmp("labelmap-seg.dcm");
    CHECK_OK(ctx, tt_write_labelmap_segmentation(ctx, &ct, mask, ct.meta, NULL, seg));
    CHECK_EQ(tt_warning_count(ctx), 0);
    int v = dciodvfy_errors(seg);
    if (v == 77)
        fprintf(stderr, "note: dciodvfy (Debian dicom3tools) not installed: validation skipped\n");
    else
        CHECK_MSG(v == 0, "dciodvfy reports errors for %s", seg);
    tt_seg_info info;
    CHECK_OK(ctx, tt_read_labelmap_segmentation(ctx, seg, &ct, &back, &info));
    size_t n = tt_volume_voxel_count(&ct), diff = 0;
    for (size_t i = 0; i < n; i++)
        diff += back[i] != mask[i];
    CHECK_EQ(diff, 0);
    CHECK(strcmp(info.sop_class_uid, "1.2.840.10008.5.1.4.1.1.66.4") == 0);
    CHECK(strcmp(info.transfer_syntax, "1.2.840.10008.1.2.1") == 0);
    CHECK(strcmp(info.study_uid, ct.meta->study_uid) == 0);
    CHECK(strcmp(info.frame_of_reference_uid, ct.meta->frame_of_reference_uid) == 0);
    CHECK(strcmp(info.referenced_series_uid, ct.meta->series_uid) == 0);
    CHECK_EQ(info.referenced_instances, ct.dim[2]);
    CHECK(strcmp(info.label, "Vessels") == 0);
    CHECK(strcmp(info.series_uid, ct.meta->series_uid) != 0);
    tt_free(ctx, back);
    back = NULL;

    /* the NIfTI label map: uint8 0/1 on the same grid */
    const char *lm = tt_test_tmp("labelmap.nii.gz");
    CHECK_OK(ctx, tt_labelmap_write(ctx, &ct, mask, lm));
    CHECK_OK(ctx, tt_volume_read(ctx, lm, NULL, &nii));
    CHECK(nii.dim[0] == ct.dim[0] && nii.dim[1] == ct.dim[1] && nii.dim[2] == ct.dim[2]);
    for (int a = 0; a < 3; a++)
        CHECK_NEAR(nii.origin[a], ct.origin[a], 1e-4);
    diff = 0;
    for (size_t i = 0; i < n; i++)
        diff += nii.data[i] != (float)mask[i];
    CHECK_EQ(diff, 0);
    CHECK(tt_test_run("gzip -dc '%s' | od -An -tu2 -j70 -N2 | grep -qw 2", lm) == 0); /* DT_UINT8 */

    /* a grid of another size is refused, naming the file */
    tt_volume small;
    tt_volume_init(&small);
    const size_t d2[3] = {10, 10, 10};
    CHECK_OK(ctx, tt_volume_alloc(ctx, &small, d2, ct.origin, ct.spacing, ct.direction));
    CHECK_EQ(tt_read_labelmap_segmentation(ctx, seg, &small, &back, NULL), TT_ERR_INVALID);
    CHECK(back == NULL && strstr(tt_context_message(ctx), "labelmap-seg.dcm"));
    /* without a source: valid, new Study, with a warning */
    tt_clear_warnings(ctx);
    const char *seg2 = tt_test_tmp("no-source.dcm");
    CHECK_OK(ctx, tt_write_labelmap_segmentation(ctx, &ct, mask, NULL, NULL, seg2));
    CHECK_EQ(tt_warning_count(ctx), 1);
    if (v != 77)
        CHECK_MSG(dciodvfy_errors(seg2) == 0, "dciodvfy reports errors for %s", seg2);
    CHECK_OK(ctx, tt_read_labelmap_segmentation(ctx, seg2, &ct, &back, &info));
    CHECK(strcmp(info.study_uid, ct.meta->study_uid) != 0);
    tt_free(ctx, back);
    tt_free(ctx, mask);
    tt_volume_free(&small);
    tt_volume_free(&nii);
    tt_volume_free(&ct);
    tt_volume_free(&g);
    tt_mesh_free(&m);
    tt_context_destroy(ctx);
    return 0;
}

TEST(run_writes_labelmaps_by_default)
{
    tt_context *ctx = tt_context_create(NULL);
    const char *ph = tt_test_tmp("phantom"), *out = tt_test_tmp("out");
    char cmd[8192];
    snprintf(cmd, sizeof cmd, "phantom -q --size 96,96,80 --spacing 1,1,1 -o '%s'", ph);
    CHECK(tt_test_tubetree(cmd) == 0);
    char dicom[4096], path[4096];
    snprintf(dicom, sizeof dicom, "%s/dicom", ph);
    tt_params *p = NULL;
    tt_job *job = NULL;
    CHECK_OK(ctx, tt_params_create(ctx, &p));
    CHECK_OK(ctx, tt_params_add_stages(ctx, p, NULL, NULL));
    CHECK_OK(ctx, tt_params_set(ctx, p, "level", "1"));
    CHECK_OK(ctx, tt_params_set(ctx, p, "preview", "false"));
    CHECK_OK(ctx, tt_job_create(ctx, &job));
    CHECK_OK(ctx, tt_run(ctx, p, dicom, out, 0, job));
    tt_volume lm;
    tt_volume_init(&lm);
    snprintf(path, sizeof path, "%s/%s", out, TT_OUT_LABELMAP);
    CHECK_OK(ctx, tt_volume_read(ctx, path, NULL, &lm));
    snprintf(path, sizeof path, "%s/%s", out, TT_OUT_LABELMAP_SEG);
    int v = dciodvfy_errors(path);
    CHECK(v == 0 || v == 77);
    uint8_t *back = NULL;
    tt_seg_info info;
    CHECK_OK(ctx, tt_read_labelmap_segmentation(ctx, path, &lm, &back, &info));
    const tt_volume *ct = tt_job_volume(job);
    CHECK(strcmp(info.study_uid, ct->meta->study_uid) == 0);
    CHECK(strcmp(info.frame_of_reference_uid, ct->meta->frame_of_reference_uid) == 0);
    size_t n = tt_volume_voxel_count(&lm), diff = 0, set = 0;
    for (size_t i = 0; i < n; i++) {
        diff += (float)back[i] != lm.data[i];
        set += back[i];
    }
    printf("labelmap: %zu voxels of %zu, %zu differ between the NIfTI and the SEG\n", set, n, diff);
    CHECK_EQ(diff, 0);
    CHECK(set > 1000);
    /* the vessels of the phantom are bright: most labelled voxels are */
    size_t bright = 0;
    for (size_t i = 0; i < n; i++)
        bright += back[i] && ct->data[i] > 200;
    CHECK_MSG(bright > set / 2, "only %zu of %zu labelled voxels are above 200 HU", bright, set);
    tt_free(ctx, back);
    tt_volume_free(&lm);
    tt_job_destroy(job);
    /* --no-labelmap --no-labelmap-seg: neither file */
    CHECK_OK(ctx, tt_params_set(ctx, p, "labelmap", "false"));
    CHECK_OK(ctx, tt_params_set(ctx, p, "labelmap-seg", "false"));
    CHECK_OK(ctx, tt_job_create(ctx, &job));
    CHECK_OK(ctx, tt_run(ctx, p, dicom, out, 1, job));
    snprintf(path, sizeof path, "%s/%s", out, TT_OUT_LABELMAP);
    CHECK(!tt_test_file_exists(path));
    snprintf(path, sizeof path, "%s/%s", out, TT_OUT_LABELMAP_SEG);
    CHECK(!tt_test_file_exists(path));
    tt_job_destroy(job);
    tt_params_destroy(p);
    tt_context_destroy(ctx);
    return 0;
}
