/* DICOM Surface Segmentation: validity (dciodvfy), read-back of points,
 * triangles and UIDs, reproducible UIDs, no half-written files. */
#define _POSIX_C_SOURCE 200809L
#include "tt_test.h"
#include "tubetree/extraction.h"
#include "tt_tube_fixture.h"
#include "tubetree/modules.h"

#include <stdlib.h>
#include <string.h>


/* A tube along z (quads, CCW from outside) with normals, shifted in x. */
static void seg_ring(void *user, unsigned i, double c[3], double *r)
{
    c[0] = -12.25 + *(const double *)user, c[1] = 40.5, c[2] = 101.125 + 2.0 * i;
    *r = 3.1;
}

static int make_tube(tt_context *ctx, tt_mesh *m, unsigned n, unsigned rings, double shift)
{
    tt_tube_fixture t = {n, rings, seg_ring, &shift, 1, 0};
    return tt_tube_fixture_build(ctx, &t, m) ? -1 : 0;
}

/* A small fake CT identity: three slices. */
typedef struct fake_source {
    tt_volume_meta meta;
    char uids[3 * TT_UID_SIZE];
} fake_source;

static void make_source(fake_source *s)
{
    memset(s, 0, sizeof *s);
    tt_volume_meta *m = &s->meta;
    snprintf(m->modality, sizeof m->modality, "CT");
    snprintf(m->patient_name, sizeof m->patient_name, "Phantom^Tube");
    snprintf(m->patient_id, sizeof m->patient_id, "TT-0001");
    snprintf(m->patient_birth_date, sizeof m->patient_birth_date, "19700101");
    snprintf(m->patient_sex, sizeof m->patient_sex, "O");
    snprintf(m->study_uid, sizeof m->study_uid, "2.25.1111111111111111111111");
    snprintf(m->series_uid, sizeof m->series_uid, "2.25.2222222222222222222222");
    snprintf(m->frame_of_reference_uid, sizeof m->frame_of_reference_uid, "2.25.3333333333333");
    snprintf(m->study_date, sizeof m->study_date, "20240102");
    snprintf(m->study_time, sizeof m->study_time, "101500");
    snprintf(m->study_id, sizeof m->study_id, "42");
    snprintf(m->study_description, sizeof m->study_description, "CTA chest");
    snprintf(m->sop_class_uid, sizeof m->sop_class_uid, "1.2.840.10008.5.1.4.1.1.2");
    for (int i = 0; i < 3; i++)
        snprintf(s->uids + TT_UID_SIZE * i, TT_UID_SIZE, "2.25.44444444444444444%d", i);
    m->sop_instance_uids = s->uids;
    m->instance_count = 3;
}

/* dciodvfy's verdict: 0 = no "Error" line and no "Warning" line except those
 * containing `allowed` (NULL: none allowed), 1 = otherwise (lines printed),
 * 77 = dciodvfy absent. */
static int dciodvfy_ok(const char *path, const char *allowed)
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
        if (strncmp(line, "Error", 5) == 0 ||
            (strncmp(line, "Warning", 7) == 0 && !(allowed && strstr(line, allowed)))) {
            fprintf(stderr, "dciodvfy: %s\n", line);
            bad++;
        }
    free(text);
    return bad ? 1 : 0;
}

TEST(surface_seg_roundtrip_and_dciodvfy)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_mesh tube, back;
    CHECK(ctx && make_tube(ctx, &tube, 16, 9, 0.0) == 0);
    tt_mesh_init(&back);
    fake_source src;
    make_source(&src);
    const char *path = tt_test_tmp("surface-seg.dcm");
    CHECK_OK(ctx, tt_write_surface_segmentation(ctx, &tube, &src.meta, NULL, path));
    CHECK_EQ(tt_warning_count(ctx), 0);

    int v = dciodvfy_ok(path, NULL);
    if (v == 77)
        fprintf(stderr, "note: dciodvfy (Debian dicom3tools) not installed: validation skipped\n");
    else
        CHECK_MSG(v == 0, "dciodvfy reports errors or warnings for %s", path);

    tt_seg_info info;
    CHECK_OK(ctx, tt_read_surface_segmentation(ctx, path, &back, &info));
    CHECK(strcmp(info.sop_class_uid, "1.2.840.10008.5.1.4.1.1.66.5") == 0);
    CHECK(strcmp(info.transfer_syntax, "1.2.840.10008.1.2.1") == 0);
    CHECK(strcmp(info.study_uid, src.meta.study_uid) == 0);
    CHECK(strcmp(info.frame_of_reference_uid, src.meta.frame_of_reference_uid) == 0);
    CHECK(strcmp(info.referenced_series_uid, src.meta.series_uid) == 0);
    CHECK_EQ(info.referenced_instances, 3);
    CHECK(strcmp(info.label, "Vessels") == 0);
    CHECK(strncmp(info.series_uid, "2.25.", 5) == 0 && strlen(info.series_uid) <= 64);
    CHECK(strcmp(info.series_uid, src.meta.series_uid) != 0);
    CHECK(strcmp(info.series_uid, info.sop_instance_uid) != 0);

    /* points as stored (32-bit floats of the surface's), triangles = 2 per quad,
     * each triangle's vertices are those of its quad */
    CHECK_EQ(back.point_count, tube.point_count);
    for (size_t i = 0; i < 3 * tube.point_count; i++)
        CHECK_MSG(back.points[i] == (double)(float)tube.points[i], "coordinate %zu: %.9g vs %.9g",
                  i, back.points[i], tube.points[i]);
    CHECK_EQ(back.face_size, 3);
    CHECK_EQ(back.face_count, 2 * tube.face_count);
    for (size_t t = 0; t < back.face_count; t++) {
        const uint32_t *q = tube.faces + 4 * (t / 2), *tri = back.faces + 3 * t;
        for (int k = 0; k < 3; k++)
            CHECK(tri[k] == q[0] || tri[k] == q[1] || tri[k] == q[2] || tri[k] == q[3]);
    }
    tt_mesh_free(&back);
    tt_mesh_free(&tube);
    tt_context_destroy(ctx);
    return 0;
}

/* Without a source: a valid object in a new Study and Frame of Reference,
 * with a warning; triangle meshes pass through unchanged; without normals. */
TEST(surface_seg_without_source)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_mesh tube, tri, back;
    CHECK(ctx && make_tube(ctx, &tube, 12, 5, 0.0) == 0);
    tt_mesh_init(&tri);
    tt_mesh_init(&back);
    CHECK_OK(ctx, tt_mesh_triangulate(ctx, &tube, &tri));
    tt_free(ctx, tri.normals); /* no normals: the empty Type 2 sequence must be there */
    tri.normals = NULL;
    const char *path = tt_test_tmp("nosource.dcm");
    CHECK_OK(ctx, tt_write_surface_segmentation(ctx, &tri, NULL, NULL, path));
    CHECK_EQ(tt_warning_count(ctx), 1);
    CHECK(strstr(tt_warning(ctx, 0), "new Study") != NULL);
    /* an unknown patient has no Patient ID: dciodvfy notes it for DICOMDIRs */
    int v = dciodvfy_ok(path, "needed to build DICOMDIR");
    CHECK_MSG(v == 0 || v == 77, "dciodvfy reports errors for %s", path);
    tt_seg_info info;
    CHECK_OK(ctx, tt_read_surface_segmentation(ctx, path, &back, &info));
    CHECK(strncmp(info.study_uid, "2.25.", 5) == 0);
    CHECK(strncmp(info.frame_of_reference_uid, "2.25.", 5) == 0);
    CHECK(strcmp(info.study_uid, info.frame_of_reference_uid) != 0);
    CHECK_EQ(info.referenced_instances, 0);
    CHECK_EQ(back.face_count, tri.face_count);
    CHECK(memcmp(back.faces, tri.faces, 3 * tri.face_count * sizeof(uint32_t)) == 0);
    tt_mesh_free(&back);
    tt_mesh_free(&tri);
    tt_mesh_free(&tube);
    tt_context_destroy(ctx);
    return 0;
}

/* reproducible_uids: the same input gives the same UIDs, another surface others. */
TEST(surface_seg_reproducible_uids)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_mesh a, b, back;
    CHECK(ctx && make_tube(ctx, &a, 12, 5, 0.0) == 0 && make_tube(ctx, &b, 12, 5, 0.5) == 0);
    tt_mesh_init(&back);
    fake_source src;
    make_source(&src);
    tt_seg_options opt;
    tt_seg_options_default(&opt);
    opt.reproducible_uids = 1;
    tt_seg_info i1, i2, i3, i4;
    CHECK_OK(ctx, tt_write_surface_segmentation(ctx, &a, &src.meta, &opt, tt_test_tmp("a1.dcm")));
    CHECK_OK(ctx, tt_write_surface_segmentation(ctx, &a, &src.meta, &opt, tt_test_tmp("a2.dcm")));
    CHECK_OK(ctx, tt_write_surface_segmentation(ctx, &b, &src.meta, &opt, tt_test_tmp("b.dcm")));
    opt.reproducible_uids = 0;
    CHECK_OK(ctx, tt_write_surface_segmentation(ctx, &a, &src.meta, &opt, tt_test_tmp("r.dcm")));
    CHECK_OK(ctx, tt_read_surface_segmentation(ctx, tt_test_tmp("a1.dcm"), &back, &i1));
    CHECK_OK(ctx, tt_read_surface_segmentation(ctx, tt_test_tmp("a2.dcm"), &back, &i2));
    CHECK_OK(ctx, tt_read_surface_segmentation(ctx, tt_test_tmp("b.dcm"), &back, &i3));
    CHECK_OK(ctx, tt_read_surface_segmentation(ctx, tt_test_tmp("r.dcm"), &back, &i4));
    CHECK(strcmp(i1.series_uid, i2.series_uid) == 0);
    CHECK(strcmp(i1.sop_instance_uid, i2.sop_instance_uid) == 0);
    CHECK(strcmp(i1.series_uid, i3.series_uid) != 0);
    CHECK(strcmp(i1.sop_instance_uid, i3.sop_instance_uid) != 0);
    CHECK(strcmp(i1.series_uid, i4.series_uid) != 0);
    tt_mesh_free(&back);
    tt_mesh_free(&a);
    tt_mesh_free(&b);
    tt_context_destroy(ctx);
    return 0;
}

/* Bad input and unwritable places fail with a message and leave no file. */
TEST(surface_seg_errors_leave_no_file)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_mesh tube, back;
    CHECK(ctx && make_tube(ctx, &tube, 8, 3, 0.0) == 0);
    tt_mesh_init(&back);
    const char *path = tt_test_tmp("bad.dcm");
    tube.faces[6] = (uint32_t)tube.point_count;
    CHECK(tt_write_surface_segmentation(ctx, &tube, NULL, NULL, path) == TT_ERR_INVALID);
    CHECK(strstr(tt_context_message(ctx), "bad.dcm") != NULL);
    CHECK(!tt_test_file_exists(path));
    tube.faces[6] = 0;
    const char *nodir = tt_test_tmp("missing/dir/x.dcm");
    CHECK(tt_write_surface_segmentation(ctx, &tube, NULL, NULL, nodir) == TT_ERR_IO);
    CHECK(!tt_test_file_exists(nodir));
    /* a file that is not a Surface Segmentation is refused by the reader */
    CHECK(tt_test_write_text(path, "not dicom"));
    CHECK(tt_read_surface_segmentation(ctx, path, &back, NULL) == TT_ERR_PARSE);
    CHECK(strstr(tt_context_message(ctx), "bad.dcm") != NULL);
    tt_mesh_free(&back);
    tt_mesh_free(&tube);
    tt_context_destroy(ctx);
    return 0;
}

/* With isolation on (as the command line reads), GDCM reads the Surface
 * Segmentation in a child like the other third-party readers: the mesh and
 * its identity come back unchanged, and a reader that crashes there
 * (TUBETREE_TEST_READER_FAULT, honoured in the child only) is TT_ERR_PARSE
 * naming the file, the caller's mesh untouched. */
TEST(surface_seg_read_in_the_isolated_child)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_mesh tube, here, there;
    CHECK(ctx && make_tube(ctx, &tube, 12, 5, 0.0) == 0);
    tt_mesh_init(&here);
    tt_mesh_init(&there);
    const char *path = tt_test_tmp("iso-seg.dcm");
    CHECK_OK(ctx, tt_write_surface_segmentation(ctx, &tube, NULL, NULL, path));
    tt_seg_info a, b;
    CHECK_OK(ctx, tt_read_surface_segmentation(ctx, path, &here, &a));
    tt_isolation saved, iso = {1, 60.0, 0};
    tt_isolation_get(&saved);
    tt_isolation_set(&iso);
    CHECK(tt_isolated_enabled_());
    tt_status st = tt_read_surface_segmentation(ctx, path, &there, &b);
    setenv("TUBETREE_TEST_READER_FAULT", "abort", 1);
    tt_mesh untouched;
    tt_mesh_init(&untouched);
    tt_status faulted = tt_read_surface_segmentation(ctx, path, &untouched, NULL);
    char msg[1024];
    snprintf(msg, sizeof msg, "%s", tt_context_message(ctx));
    unsetenv("TUBETREE_TEST_READER_FAULT");
    tt_isolation_set(&saved);
    CHECK_OK(ctx, st);
    CHECK_EQ(there.point_count, here.point_count);
    CHECK_EQ(there.face_count, here.face_count);
    CHECK(memcmp(there.points, here.points, 3 * here.point_count * sizeof(double)) == 0);
    CHECK(memcmp(there.faces, here.faces, 3 * here.face_count * sizeof(uint32_t)) == 0);
    CHECK(memcmp(&a, &b, sizeof a) == 0);
    CHECK_MSG(faulted == TT_ERR_PARSE, "status %d: %s", (int)faulted, msg);
    CHECK_MSG(strstr(msg, "iso-seg.dcm: the DICOM (GDCM) reader crashed on this file") != NULL,
              "%s", msg);
    CHECK_EQ(untouched.point_count, 0);
    tt_mesh_free(&untouched);
    tt_mesh_free(&here);
    tt_mesh_free(&there);
    tt_mesh_free(&tube);
    tt_context_destroy(ctx);
    return 0;
}

/* The real series: the object joins the CT's Study and Frame of Reference and
 * references all its instances (chest-cta, 164 slices). */
TEST(surface_seg_on_real_ct_series)
{
    const char *dir = tt_test_shared("chest-cta/dicom");
    if (!dir)
        SKIP("../shared/data/chest-cta/dicom not found");
    tt_context *ctx = tt_context_create(NULL);
    tt_volume vol;
    tt_volume_init(&vol);
    CHECK_OK(ctx, tt_volume_read(ctx, dir, NULL, &vol));
    CHECK(vol.meta && vol.meta->instance_count > 0);
    /* a tube at the volume's centre, in its patient coordinates */
    tt_mesh tube, back;
    CHECK(make_tube(ctx, &tube, 16, 9, 0.0) == 0);
    tt_mesh_init(&back);
    double ijk[3] = {vol.dim[0] / 2.0, vol.dim[1] / 2.0, vol.dim[2] / 2.0}, c[3];
    tt_volume_index_to_lps(&vol, ijk, c);
    for (size_t i = 0; i < tube.point_count; i++)
        for (int k = 0; k < 3; k++)
            tube.points[3 * i + k] += c[k] - (k == 0 ? -12.25 : k == 1 ? 40.5 : 109.125);
    const char *path = tt_test_tmp("chest-seg.dcm");
    CHECK_OK(ctx, tt_write_surface_segmentation(ctx, &tube, vol.meta, NULL, path));
    int v = dciodvfy_ok(path, NULL);
    CHECK_MSG(v == 0 || v == 77, "dciodvfy reports errors or warnings for %s", path);
    tt_seg_info info;
    CHECK_OK(ctx, tt_read_surface_segmentation(ctx, path, &back, &info));
    CHECK(strcmp(info.study_uid, vol.meta->study_uid) == 0);
    CHECK(strcmp(info.frame_of_reference_uid, vol.meta->frame_of_reference_uid) == 0);
    CHECK(strcmp(info.referenced_series_uid, vol.meta->series_uid) == 0);
    CHECK_EQ(info.referenced_instances, vol.meta->instance_count);
    CHECK_EQ(back.point_count, tube.point_count);
    for (size_t i = 0; i < 3 * tube.point_count; i++)
        CHECK(back.points[i] == (double)(float)tube.points[i]);
    tt_mesh_free(&back);
    tt_mesh_free(&tube);
    tt_volume_free(&vol);
    tt_context_destroy(ctx);
    return 0;
}
