/* The tubetree command line, run as a program: mesh + check, --stats keys,
 * option and input errors (exit codes, messages naming the option or file,
 * no output left behind), OUTDIR safety, --xml, run end to end. */
#define _POSIX_C_SOURCE 200809L
#include "tt_test.h"

#include <cjson/cJSON.h>
#include <dirent.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

static cJSON *read_json(const char *path)
{
    char *t = tt_test_read_file(path, NULL);
    cJSON *j = t ? cJSON_Parse(t) : NULL;
    free(t);
    return j;
}

/* Entries of tmpdir whose name contains part. */
static size_t entries_with(const char *part)
{
    DIR *d = opendir(tt_test_tmpdir());
    size_t n = 0;
    struct dirent *e;
    while (d && (e = readdir(d)))
        if (strstr(e->d_name, part))
            n++;
    if (d)
        closedir(d);
    return n;
}

TEST(cli_mesh_base_and_check)
{
    CHECK(tt_test_write_text(tt_test_tmp("y.swc"), tt_test_y_swc));
    char args[8192];
    snprintf(args, sizeof args, "mesh %s -o %s --level 0 --no-prepare --stats %s", tt_test_tmp("y.swc"),
             tt_test_tmp("y.obj"), tt_test_tmp("stats.json"));
    CHECK_EQ(tt_test_tubetree(args), 0);
    cJSON *s = read_json(tt_test_tmp("stats.json"));
    CHECK(s);
    static const char *const keys[] = {"segments", "joints", "branches", "backward", "leaves",
                                       "cross_sections", "slabs", "vertices", "quads",
                                       "tilejoint_visits", "max_twist_deg", "seconds"};
    for (size_t i = 0; i < sizeof keys / sizeof keys[0]; i++)
        CHECK_MSG(cJSON_IsNumber(cJSON_GetObjectItem(s, keys[i])), "stats key %s", keys[i]);
    double slabs = cJSON_GetObjectItem(s, "slabs")->valuedouble;
    double branches = cJSON_GetObjectItem(s, "branches")->valuedouble;
    CHECK_EQ(cJSON_GetObjectItem(s, "segments")->valuedouble, 3);
    CHECK_EQ(cJSON_GetObjectItem(s, "leaves")->valuedouble, 2);
    CHECK_EQ(slabs, 6);
    /* the paper's counting rules hold for the base mesh (level 0, --no-prepare) */
    CHECK_EQ(cJSON_GetObjectItem(s, "vertices")->valuedouble, 4 * slabs + 4);
    CHECK_EQ(cJSON_GetObjectItem(s, "quads")->valuedouble, 4 * slabs - branches);
    cJSON_Delete(s);

    snprintf(args, sizeof args, "check %s", tt_test_tmp("y.obj"));
    CHECK_EQ(tt_test_tubetree(args), 0);
    cJSON *c = read_json(tt_test_tmp("stdout.txt"));
    CHECK(c);
    CHECK(cJSON_IsTrue(cJSON_GetObjectItem(c, "manifold")));
    CHECK(cJSON_IsTrue(cJSON_GetObjectItem(c, "oriented")));
    CHECK_EQ(cJSON_GetObjectItem(c, "boundary_loops")->valuedouble, 3); /* root + 2 leaves */
    CHECK_EQ(cJSON_GetObjectItem(c, "euler")->valuedouble, 1 - 2);       /* 1 - L, open */
    CHECK(cJSON_IsNull(cJSON_GetObjectItem(c, "self_intersections")));
    cJSON_Delete(c);

    /* a mesh that is not an oriented 2-manifold: exit 1; with the JSON */
    CHECK(tt_test_write_text(tt_test_tmp("flip.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\n"
                                           "f 1 2 3\nf 2 3 4\n"));
    snprintf(args, sizeof args, "check %s --self-intersections", tt_test_tmp("flip.obj"));
    CHECK_EQ(tt_test_tubetree(args), 1);
    c = read_json(tt_test_tmp("stdout.txt"));
    CHECK(c && cJSON_IsFalse(cJSON_GetObjectItem(c, "oriented")));
    CHECK(cJSON_IsNumber(cJSON_GetObjectItem(c, "self_intersections")));
    cJSON_Delete(c);
    return 0;
}

TEST(cli_mesh_levels_and_caps)
{
    CHECK(tt_test_write_text(tt_test_tmp("y.swc"), tt_test_y_swc));
    char args[8192];
    snprintf(args, sizeof args, "mesh %s -o %s --level 0 --no-prepare --caps --stats %s -q",
             tt_test_tmp("y.swc"), tt_test_tmp("base.ply"), tt_test_tmp("s0.json"));
    CHECK_EQ(tt_test_tubetree(args), 0);
    snprintf(args, sizeof args, "mesh %s -o %s --level 1 --no-prepare --caps -q --fit none",
             tt_test_tmp("y.swc"), tt_test_tmp("l1.ply"));
    CHECK_EQ(tt_test_tubetree(args), 0);
    cJSON *s = read_json(tt_test_tmp("s0.json"));
    CHECK(s);
    double quads = cJSON_GetObjectItem(s, "quads")->valuedouble;
    cJSON_Delete(s);
    snprintf(args, sizeof args, "check %s", tt_test_tmp("l1.ply"));
    CHECK_EQ(tt_test_tubetree(args), 0);
    cJSON *c = read_json(tt_test_tmp("stdout.txt"));
    CHECK(c && cJSON_IsTrue(cJSON_GetObjectItem(c, "closed")));
    CHECK_EQ(cJSON_GetObjectItem(c, "euler")->valuedouble, 2);
    CHECK_EQ(cJSON_GetObjectItem(c, "faces")->valuedouble, 4 * quads); /* 4^1 x Q */
    cJSON_Delete(c);
    return 0;
}

TEST(cli_bad_options_name_the_option)
{
    CHECK(tt_test_write_text(tt_test_tmp("y.swc"), tt_test_y_swc));
    char args[8192];
    snprintf(args, sizeof args, "mesh %s -o %s --level 99", tt_test_tmp("y.swc"), tt_test_tmp("o.obj"));
    CHECK_EQ(tt_test_tubetree(args), 1);
    CHECK(tt_test_stderr_has("--level") && tt_test_stderr_has("range"));
    snprintf(args, sizeof args, "mesh %s -o %s --straightest longest", tt_test_tmp("y.swc"),
             tt_test_tmp("o.obj"));
    CHECK_EQ(tt_test_tubetree(args), 1);
    CHECK(tt_test_stderr_has("--straightest") && tt_test_stderr_has("direction|diameter|subtree"));
    snprintf(args, sizeof args, "mesh %s -o %s --bogus", tt_test_tmp("y.swc"), tt_test_tmp("o.obj"));
    CHECK_EQ(tt_test_tubetree(args), 1);
    CHECK(tt_test_stderr_has("--bogus"));
    snprintf(args, sizeof args, "mesh %s", tt_test_tmp("y.swc"));
    CHECK_EQ(tt_test_tubetree(args), 1);
    CHECK(tt_test_stderr_has("--output"));
    snprintf(args, sizeof args, "mesh -o %s", tt_test_tmp("o.obj"));
    CHECK_EQ(tt_test_tubetree(args), 1);
    CHECK_EQ(tt_test_tubetree("frobnicate"), 1);
    CHECK(tt_test_stderr_has("frobnicate"));
    CHECK_EQ(tt_test_tubetree("run --seed 1,2 x -o y"), 1);
    CHECK(tt_test_stderr_has("--seed"));
    CHECK(!tt_test_file_exists(tt_test_tmp("o.obj")));
    CHECK_EQ(tt_test_tubetree("mesh --help"), 0);
    char *help = tt_test_read_file(tt_test_tmp("stdout.txt"), NULL);
    CHECK(help && strstr(help, "--level") && strstr(help, "--no-prepare") &&
          strstr(help, "--straightest") && strstr(help, "--stats"));
    free(help);
    return 0;
}

TEST(cli_bad_input_names_the_file_leaves_nothing)
{
    char args[8192];
    snprintf(args, sizeof args, "mesh %s -o %s", tt_test_tmp("missing.swc"), tt_test_tmp("o.obj"));
    CHECK_EQ(tt_test_tubetree(args), 2); /* TT_ERR_IO */
    CHECK(tt_test_stderr_has("missing.swc"));
    CHECK(tt_test_write_text(tt_test_tmp("broken.swc"), "1 1 0 0 0 1 -1\n2 1 0 0 zz 1 1\n"));
    snprintf(args, sizeof args, "mesh %s -o %s --level 0", tt_test_tmp("broken.swc"),
             tt_test_tmp("o.obj"));
    CHECK_EQ(tt_test_tubetree(args), 3); /* TT_ERR_PARSE */
    CHECK(tt_test_stderr_has("broken.swc") && tt_test_stderr_has("2")); /* the line */
    CHECK(tt_test_write_text(tt_test_tmp("cycle.swc"), "1 1 0 0 0 1 2\n2 1 0 0 5 1 1\n"));
    snprintf(args, sizeof args, "mesh %s -o %s", tt_test_tmp("cycle.swc"), tt_test_tmp("o.obj"));
    CHECK_EQ(tt_test_tubetree(args), 5); /* TT_ERR_TOPOLOGY */
    CHECK(tt_test_stderr_has("cycle.swc"));
    /* an output directory that does not exist: the mesh cannot be written */
    CHECK(tt_test_write_text(tt_test_tmp("y.swc"), tt_test_y_swc));
    snprintf(args, sizeof args, "mesh %s -o %s --level 0 --no-prepare", tt_test_tmp("y.swc"),
             tt_test_tmp("nodir/o.obj"));
    CHECK_EQ(tt_test_tubetree(args), 2);
    CHECK(tt_test_stderr_has("nodir/o.obj"));
    CHECK(!tt_test_file_exists(tt_test_tmp("o.obj")));
    CHECK_EQ(entries_with(".tmp-"), 0);
    snprintf(args, sizeof args, "check %s", tt_test_tmp("missing.ply"));
    CHECK_EQ(tt_test_tubetree(args), 2);
    CHECK(tt_test_stderr_has("missing.ply"));
    return 0;
}

TEST(cli_run_outdir_safety)
{
    CHECK(tt_test_write_text(tt_test_tmp("y.swc"), tt_test_y_swc));
    CHECK(mkdir(tt_test_tmp("taken"), 0777) == 0);
    CHECK(tt_test_write_text(tt_test_tmp("taken/mine.txt"), "mine"));
    char args[8192];
    snprintf(args, sizeof args, "run %s -o %s", tt_test_tmp("y.swc"), tt_test_tmp("taken"));
    CHECK_EQ(tt_test_tubetree(args), 11); /* TT_ERR_EXISTS */
    CHECK(tt_test_stderr_has("taken") && tt_test_stderr_has("--force"));
    snprintf(args, sizeof args, "run %s -o %s --force", tt_test_tmp("y.swc"), tt_test_tmp("taken"));
    CHECK_EQ(tt_test_tubetree(args), 11); /* not an earlier tubetree output: never replaced */
    CHECK(tt_test_file_exists(tt_test_tmp("taken/mine.txt")));
    /* a failing run leaves no directory */
    CHECK(tt_test_write_text(tt_test_tmp("broken.swc"), "1 1 0 0 0 -1 -1\n2 1 0 0 5 1 1\n"));
    snprintf(args, sizeof args, "run %s -o %s", tt_test_tmp("broken.swc"), tt_test_tmp("out"));
    CHECK_EQ(tt_test_tubetree(args), 4); /* TT_ERR_INVALID: radius <= 0 */
    CHECK(!tt_test_file_exists(tt_test_tmp("out")));
    CHECK_EQ(entries_with(".tmp-"), 0);
    return 0;
}

TEST(cli_run_centerlines_end_to_end)
{
    CHECK(tt_test_write_text(tt_test_tmp("y.swc"), tt_test_y_swc));
    char args[8192];
    snprintf(args, sizeof args, "run %s -o %s --level 1 --quiet", tt_test_tmp("y.swc"),
             tt_test_tmp("out"));
    int rc = tt_test_tubetree(args);
    CHECK_EQ(rc, 0);
    static const char *const files[] = {"surface.vtp", "surface.stl", "centerlines.swc",
                                        "report.json", "surface-seg.dcm", "preview.png"};
    for (size_t i = 0; i < sizeof files / sizeof files[0]; i++) {
        char p[4096];
        snprintf(p, sizeof p, "out/%s", files[i]);
        CHECK_MSG(tt_test_file_exists(tt_test_tmp(p)), "missing %s", files[i]);
    }
    cJSON *r = read_json(tt_test_tmp("out/report.json"));
    CHECK(r);
    CHECK(cJSON_IsString(cJSON_GetObjectItem(cJSON_GetObjectItem(r, "tubetree"), "version")));
    CHECK(cJSON_IsObject(cJSON_GetObjectItem(r, "input")));
    cJSON *params = cJSON_GetObjectItem(r, "parameters");
    CHECK(params && cJSON_GetObjectItem(params, "level")->valuedouble == 1);
    cJSON *stages = cJSON_GetObjectItem(r, "stages");
    CHECK(cJSON_GetArraySize(stages) == 4); /* prepare tile subdivide export */
    cJSON *st;
    cJSON_ArrayForEach(st, stages)
    {
        CHECK(cJSON_IsNumber(cJSON_GetObjectItem(st, "seconds")));
        CHECK(cJSON_GetObjectItem(st, "peak_rss_mb")->valuedouble > 0);
    }
    cJSON *checks = cJSON_GetObjectItem(r, "checks");
    CHECK(cJSON_IsTrue(cJSON_GetObjectItem(checks, "oriented")));
    CHECK(cJSON_IsTrue(cJSON_GetObjectItem(checks, "closed"))); /* run caps the ends */
    CHECK(cJSON_IsNumber(cJSON_GetObjectItem(checks, "self_intersections")));
    CHECK(cJSON_GetObjectItem(cJSON_GetObjectItem(r, "mesh"), "base"));
    cJSON_Delete(r);
    char *out = tt_test_read_file(tt_test_tmp("stdout.txt"), NULL);
    CHECK(out && strstr(out, "surface.vtp") && strstr(out, "quads"));
    free(out);
    /* again: refused, then replaced with --force */
    CHECK_EQ(tt_test_tubetree(args), 11);
    snprintf(args, sizeof args, "run %s -o %s --level 0 --quiet --force", tt_test_tmp("y.swc"),
             tt_test_tmp("out"));
    CHECK_EQ(tt_test_tubetree(args), 0);
    r = read_json(tt_test_tmp("out/report.json"));
    CHECK(r && cJSON_GetObjectItem(cJSON_GetObjectItem(r, "parameters"), "level")->valuedouble == 0);
    cJSON_Delete(r);
    CHECK_EQ(entries_with(".tmp-") + entries_with(".old-"), 0);
    return 0;
}

TEST(cli_xml_for_slicer)
{
    CHECK_EQ(tt_test_tubetree("--xml"), 0);
    char *x = tt_test_read_file(tt_test_tmp("stdout.txt"), NULL);
    CHECK(x && !strncmp(x, "<?xml", 5));
    CHECK(strstr(x, "<executable>") && strstr(x, "</executable>"));
    CHECK(strstr(x, "coordinateSystem=\"lps\"") && strstr(x, "<longflag>seed</longflag>"));
    CHECK(strstr(x, "<geometry type=\"model\" fileExtensions=\".vtp\">"));
    CHECK(strstr(x, "<longflag>level</longflag>") && strstr(x, "<longflag>no_prepare</longflag>"));
    free(x);
    if (tt_test_run("command -v xmllint >/dev/null 2>&1") == 0) {
        char cmd[8192];
        snprintf(cmd, sizeof cmd, "xmllint --noout %s", tt_test_tmp("stdout.txt"));
        CHECK_EQ(tt_test_run("%s", cmd), 0);
    }
    return 0;
}

TEST(cli_phantom_extract_run_and_slicer)
{
    char args[8192];
    snprintf(args, sizeof args,
             "phantom -o %s --size 96,96,80 --spacing 0.8,0.8,0.8 --root-radius 4 --min-radius 0.8 "
             "--max-segments 20 -q",
             tt_test_tmp("ph"));
    CHECK_EQ(tt_test_tubetree(args), 0);
    CHECK(tt_test_file_exists(tt_test_tmp("ph/truth.swc")));
    CHECK(tt_test_file_exists(tt_test_tmp("ph/dicom")));
    CHECK_EQ(tt_test_tubetree(args), 11); /* exists */
    snprintf(args, sizeof args, "phantom -o %s --size 4,96,80", tt_test_tmp("ph2"));
    CHECK_EQ(tt_test_tubetree(args), 1);
    CHECK(tt_test_stderr_has("--size"));
    CHECK(!tt_test_file_exists(tt_test_tmp("ph2")));

    /* the pipeline stopped after extract: a tree in LPS naming its series */
    snprintf(args, sizeof args, "extract %s -o %s -q", tt_test_tmp("ph/dicom"), tt_test_tmp("tree.swc"));
    CHECK_EQ(tt_test_tubetree(args), 0);
    char *swc = tt_test_read_file(tt_test_tmp("tree.swc"), NULL);
    CHECK(swc && strstr(swc, "space LPS") && strstr(swc, "source series 2.25."));
    free(swc);
    snprintf(args, sizeof args, "extract %s -o %s -q", tt_test_tmp("ph/truth.swc"), tt_test_tmp("t2.swc"));
    CHECK(tt_test_tubetree(args) != 0); /* not a volume */
    CHECK(tt_test_stderr_has("truth.swc"));
    CHECK(!tt_test_file_exists(tt_test_tmp("t2.swc")));

    /* as 3D Slicer calls it: flags from --xml, the volume last, progress tags */
    snprintf(args, sizeof args, "--surface %s --centerlines %s --report %s --level 1 %s",
             tt_test_tmp("s.vtp"), tt_test_tmp("c.vtp"), tt_test_tmp("r.json"), tt_test_tmp("ph/dicom"));
    CHECK_EQ(tt_test_tubetree(args), 0);
    char *out = tt_test_read_file(tt_test_tmp("stdout.txt"), NULL);
    CHECK(out && strstr(out, "<filter-start>") && strstr(out, "<filter-progress>1.0000") &&
          strstr(out, "<filter-end>"));
    free(out);
    CHECK(tt_test_file_exists(tt_test_tmp("s.vtp")) && tt_test_file_exists(tt_test_tmp("c.vtp")));
    cJSON *r = read_json(tt_test_tmp("r.json"));
    CHECK(r);
    cJSON *in = cJSON_GetObjectItem(r, "input");
    CHECK(!strcmp(cJSON_GetObjectItem(in, "kind")->valuestring, "dicom"));
    CHECK(!strncmp(cJSON_GetObjectItem(in, "series_uid")->valuestring, "2.25.", 5));
    CHECK_EQ(cJSON_GetArraySize(cJSON_GetObjectItem(in, "size")), 3);
    CHECK_EQ(cJSON_GetArraySize(cJSON_GetObjectItem(r, "stages")), 6);
    cJSON_Delete(r);
    snprintf(args, sizeof args, "check %s", tt_test_tmp("s.vtp"));
    CHECK_EQ(tt_test_tubetree(args), 0);
    return 0;
}

/* A volume whose values are not HU and that has no modality (an MHA) is
 * "unknown units", said on stderr and in report.json's warnings; --modality
 * mr says what it is and the warning goes. */
TEST(cli_unknown_units_said)
{
    const char *src = tt_test_shared("carotid-mra/carotid.mha");
    if (!src)
        SKIP("../shared/data/carotid-mra is absent");
    char args[8192];
    for (int forced = 0; forced <= 1; ++forced) {
        const char *dir = tt_test_tmp(forced ? "u1" : "u0");
        snprintf(args, sizeof args, "run %s -o %s --level 1%s", src, dir,
                 forced ? " --modality mr" : "");
        CHECK_EQ(tt_test_tubetree(args), 0);
        CHECK_EQ(tt_test_stderr_has("unknown units"), !forced);
        char path[4096];
        snprintf(path, sizeof path, "%s/report.json", dir);
        cJSON *r = read_json(path);
        CHECK(r);
        cJSON *mod = cJSON_GetObjectItem(cJSON_GetObjectItem(cJSON_GetObjectItem(r, "facts"),
                                                              "extract"), "modality");
        CHECK(cJSON_IsString(mod) && !strcmp(mod->valuestring, forced ? "mr" : "unknown"));
        int coded = 0;
        cJSON *w;
        cJSON_ArrayForEach(w, cJSON_GetObjectItem(r, "warning_details"))
            coded += !strcmp(cJSON_GetObjectItem(w, "code")->valuestring, "units_unknown");
        CHECK_EQ(coded, !forced);
        cJSON_Delete(r);
    }
    return 0;
}
