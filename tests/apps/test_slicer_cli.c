/* tubetree called the way 3D Slicer calls a CLI module, and the files others
 * read: centerlines aligned with the surface in RAS, report.json's layout,
 * legacy .vtk 4.2 (issue 17). */
#include "slicer_xml_check.h"
#include "tt_test.h"
#include "tubetree/tubetree.h"

#include <cjson/cJSON.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Appends the arguments Slicer passes for one parameter left at its
 * default: a checkbox only when checked, text only when not empty, outputs
 * as file names, the image by index (collected separately). */
static void slicer_args(const sx_node *p, char *cmd, size_t size, const char *volume,
                        const char **index0)
{
    const char *lf = sx_kid_text(p, "longflag"), *def = sx_kid_text(p, "default");
    const char *ch = sx_kid_text(p, "channel"), *name = sx_kid_text(p, "name");
    size_t n = strlen(cmd);
    if (sx_kid(p, "index")) {
        *index0 = volume;
        return;
    }
    if (!strcmp(p->tag, "boolean")) {
        if (def && !strcmp(def, "true"))
            snprintf(cmd + n, size - n, " --%s", lf);
        return;
    }
    if (ch && !strcmp(ch, "output")) {
        const char *ext = sx_attr(p, "fileExtensions");
        char file[256];
        snprintf(file, sizeof file, "%s%s", name, ext ? ext : ".out");
        snprintf(cmd + n, size - n, " --%s %s", lf, tt_test_tmp(file));
        return;
    }
    if (!def || !*def)
        return; /* empty string, point or file without a value: not passed */
    snprintf(cmd + n, size - n, " --%s %s", lf, def);
}

TEST(cli_slicer_call_every_default)
{
    char args[8192];
    snprintf(args, sizeof args,
             "phantom -o %s --size 80,80,64 --spacing 0.9,0.9,0.9 --root-radius 4 --min-radius 1 "
             "--max-segments 12 -q",
             tt_test_tmp("ph"));
    CHECK_EQ(tt_test_tubetree(args), 0);
    /* Slicer hands a loaded volume over as a NRRD file */
    tt_context *ctx = tt_context_create(NULL);
    tt_volume vol;
    tt_volume_init(&vol);
    CHECK_OK(ctx, tt_volume_read(ctx, tt_test_tmp("ph/dicom"), NULL, &vol));
    /* A CT that Slicer hands over has air around the patient, which is how
     * tubetree tells HU from other units in a file without a modality (the
     * phantom has none: a 4-voxel rim of air in every slice gives it some) */
    for (size_t k = 0; k < vol.dim[2]; k++)
        for (size_t j = 0; j < vol.dim[1]; j++)
            for (size_t i = 0; i < vol.dim[0]; i++)
                if (i < 4 || j < 4 || i + 4 >= vol.dim[0] || j + 4 >= vol.dim[1])
                    TT_VOXEL(&vol, i, j, k) = -1000.0f;
    const char *nrrd = tt_test_tmp("volume.nrrd");
    CHECK_OK(ctx, tt_volume_write(ctx, &vol, nrrd));
    tt_volume_free(&vol);
    tt_context_destroy(ctx);

    CHECK_EQ(tt_test_tubetree("--xml"), 0);
    char *xml = tt_test_read_file(tt_test_tmp("stdout.txt"), NULL);
    CHECK(xml);
    const char *err;
    char msg[512];
    sx_node *root = sx_parse(xml, &err);
    free(xml);
    CHECK_MSG(root, "tubetree --xml is not XML: %s", err);
    const char *bad = sx_check(root, msg, sizeof msg);
    CHECK_MSG(!bad, "SlicerExecutionModel would refuse tubetree --xml: %s", bad);
    static char cmd[16384];
    cmd[0] = 0;
    const char *index0 = NULL;
    int passed = 0;
    for (int g = 0; g < root->nkid; g++)
        for (int k = 0; k < root->kid[g]->nkid; k++) {
            const sx_node *p = root->kid[g]->kid[k];
            if (sx_in(p->tag, sx_param_tags)) {
                slicer_args(p, cmd, sizeof cmd, nrrd, &index0);
                passed++;
            }
        }
    sx_free(root);
    CHECK(index0 && passed > 25);
    size_t n = strlen(cmd);
    snprintf(cmd + n, sizeof cmd - n, " %s", index0);
    CHECK_MSG(tt_test_tubetree(cmd) == 0, "tubetree%s failed", cmd);
    char *out = tt_test_read_file(tt_test_tmp("stdout.txt"), NULL);
    CHECK(out && strstr(out, "<filter-end>"));
    free(out);
    CHECK(tt_test_file_exists(tt_test_tmp("surface.vtp")));
    CHECK(tt_test_file_exists(tt_test_tmp("centerlines.vtp")));
    snprintf(args, sizeof args, "check %s", tt_test_tmp("surface.vtp"));
    CHECK_EQ(tt_test_tubetree(args), 0); /* closed by default, as the XML says */
    char *check = tt_test_read_file(tt_test_tmp("stdout.txt"), NULL);
    cJSON *cj = check ? cJSON_Parse(check) : NULL;
    free(check);
    CHECK(cj && cJSON_IsTrue(cJSON_GetObjectItem(cj, "closed")));
    cJSON_Delete(cj);
    char *curves = tt_test_read_file(tt_test_tmp("centerline_curves.mrk.json"), NULL);
    cJSON *c = curves ? cJSON_Parse(curves) : NULL;
    free(curves);
    CHECK(c && cJSON_GetArraySize(cJSON_GetObjectItem(c, "markups")) >= 3);
    cJSON_Delete(c);
    char *rep = tt_test_read_file(tt_test_tmp("report.json"), NULL);
    cJSON *r = rep ? cJSON_Parse(rep) : NULL;
    free(rep);
    CHECK(r && cJSON_GetObjectItem(r, "schema_version"));
    CHECK(cJSON_IsTrue(cJSON_GetObjectItem(cJSON_GetObjectItem(r, "parameters"), "caps")));
    cJSON_Delete(r);
    return 0;
}

/* Keys of an object tree all snake_case ([a-z0-9_]); the first offender. */
static const char *non_snake(const cJSON *o)
{
    const cJSON *k;
    cJSON_ArrayForEach(k, o)
    {
        if (k->string)
            for (const char *c = k->string; *c; c++)
                if (!((*c >= 'a' && *c <= 'z') || (*c >= '0' && *c <= '9') || *c == '_'))
                    return k->string;
        if (cJSON_IsObject(k) || cJSON_IsArray(k)) {
            const char *bad = non_snake(k);
            if (bad)
                return bad;
        }
    }
    return NULL;
}

static double nearest(const double *pts, size_t n, const double *q)
{
    double best = INFINITY;
    for (size_t i = 0; i < n; i++) {
        double dx = pts[3 * i] - q[0], dy = pts[3 * i + 1] - q[1], dz = pts[3 * i + 2] - q[2];
        double d = sqrt(dx * dx + dy * dy + dz * dz);
        best = d < best ? d : best;
    }
    return best;
}

TEST(cli_run_ras_outputs_align_and_report_layout)
{
    /* a Y tree away from the origin, one point twice (removed, with a warning) */
    CHECK(tt_test_write_text(tt_test_tmp("y.swc"),
                             "1 1 30 -20 0 2.0 -1\n2 1 30 -20 6 2.0 1\n3 1 30 -20 6 2.0 2\n"
                             "4 1 30 -20 12 2.0 3\n5 1 34 -20 18 1.4 4\n6 1 38 -20 24 1.4 5\n"
                             "7 1 26 -20 18 1.2 4\n8 1 22 -20 24 1.2 7\n"));
    char args[8192];
    snprintf(args, sizeof args, "run %s -o %s --space RAS --no-preview --no-seg -q",
             tt_test_tmp("y.swc"), tt_test_tmp("out"));
    CHECK_EQ(tt_test_tubetree(args), 0);
    tt_context *ctx = tt_context_create(NULL);
    tt_mesh m;
    memset(&m, 0, sizeof m);
    char space[8];
    CHECK_OK(ctx, tt_import_mesh(ctx, tt_test_tmp("out/surface.vtp"), &m, space));
    CHECK(!strcmp(space, "RAS"));
    double *cl = NULL, *r = NULL;
    size_t ncl = 0, nr = 0;
    char cspace[8];
    CHECK_OK(ctx, tt_vtp_read_array(ctx, tt_test_tmp("out/centerlines.vtp"), NULL, &cl, &ncl, cspace));
    CHECK_OK(ctx, tt_vtp_read_array(ctx, tt_test_tmp("out/centerlines.vtp"),
                                    "MaximumInscribedSphereRadius", &r, &nr, NULL));
    CHECK(!strcmp(cspace, "RAS") && ncl == nr && ncl > 0);
    CHECK(cl[0] < -20); /* RAS x of LPS 30 */
    /* every centerline point lies within about a radius of the RAS surface (an LPS
     * centerline would be ~70 mm away) */
    for (size_t i = 0; i < ncl; i++) {
        double d = nearest(m.points, m.point_count, &cl[3 * i]);
        CHECK_MSG(d < 2.0 * r[i] + 0.5, "centerline point %zu: %.2f mm from the "
                  "surface, radius %.2f", i, d, r[i]);
    }
    tt_free(ctx, cl);
    tt_free(ctx, r);
    tt_mesh_free(&m);
    tt_context_destroy(ctx);
    CHECK(tt_test_file_exists(tt_test_tmp("out/centerlines.mrk.json")));

    /* report.json: schema_version, snake_case keys, warnings as objects too */
    char *text = tt_test_read_file(tt_test_tmp("out/report.json"), NULL);
    cJSON *rep = text ? cJSON_Parse(text) : NULL;
    free(text);
    CHECK(rep);
    CHECK(cJSON_IsNumber(cJSON_GetObjectItem(rep, "schema_version")));
    const char *bad = non_snake(rep);
    CHECK_MSG(!bad, "report.json key '%s' is not snake_case", bad);
    CHECK(cJSON_GetObjectItem(cJSON_GetObjectItem(rep, "parameters"), "spacing_factor"));
    cJSON *w = cJSON_GetObjectItem(rep, "warnings"), *wd = cJSON_GetObjectItem(rep, "warning_details");
    CHECK(cJSON_GetArraySize(w) >= 1);
    CHECK_EQ(cJSON_GetArraySize(wd), cJSON_GetArraySize(w));
    int radius_code = 0;
    for (int i = 0; i < cJSON_GetArraySize(wd); i++) {
        cJSON *o = cJSON_GetArrayItem(wd, i);
        CHECK(cJSON_IsString(cJSON_GetObjectItem(o, "code")));
        CHECK(!strcmp(cJSON_GetObjectItem(o, "message")->valuestring,
                      cJSON_GetArrayItem(w, i)->valuestring));
        CHECK(cJSON_GetObjectItem(o, "stage"));
        radius_code |= !strcmp(cJSON_GetObjectItem(o, "code")->valuestring, "duplicate_points_removed");
    }
    CHECK(radius_code);
    cJSON_Delete(rep);
    return 0;
}

TEST(cli_legacy_vtk_version_42_unless_asked)
{
    CHECK(tt_test_write_text(tt_test_tmp("y.swc"), tt_test_y_swc));
    char args[8192];
    snprintf(args, sizeof args, "mesh %s -o %s --level 1", tt_test_tmp("y.swc"), tt_test_tmp("m.vtk"));
    CHECK_EQ(tt_test_tubetree(args), 0);
    char *t = tt_test_read_file(tt_test_tmp("m.vtk"), NULL);
    CHECK(t && !strncmp(t, "# vtk DataFile Version 4.2", 26));
    free(t);
    snprintf(args, sizeof args, "check %s", tt_test_tmp("m.vtk"));
    CHECK_EQ(tt_test_tubetree(args), 0);
    snprintf(args, sizeof args, "mesh %s -o %s --level 1 --vtk-version 5.1", tt_test_tmp("y.swc"),
             tt_test_tmp("m51.vtk"));
    CHECK_EQ(tt_test_tubetree(args), 0);
    t = tt_test_read_file(tt_test_tmp("m51.vtk"), NULL);
    CHECK(t && !strncmp(t, "# vtk DataFile Version 5.1", 26));
    free(t);
    return 0;
}
