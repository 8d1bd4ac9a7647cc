/* Hardening of the command line (issue 7): the resource caps end with
 * TT_ERR_LIMIT (exit 7) and a message, leaving no output; the same input and
 * options give byte-identical output files across runs and thread counts
 * with --reproducible (dates from SOURCE_DATE_EPOCH). */
#define _POSIX_C_SOURCE 200809L
#include "tt_test.h"

#include <stdlib.h>
#include <string.h>

static int small_phantom(const char *dir)
{
    char args[4608];
    snprintf(args, sizeof args,
             "phantom -o %s --size 64,64,48 --spacing 0.8,0.8,0.8 --root-radius 3 "
             "--min-radius 1 --max-segments 6 -q",
             dir);
    return tt_test_tubetree(args);
}

TEST(cli_limits_end_with_limit_error)
{
    char args[8192];
    CHECK(tt_test_write_text(tt_test_tmp("y.swc"), tt_test_y_swc));
    /* tree nodes */
    snprintf(args, sizeof args, "mesh %s -o %s --max-nodes 4 -q", tt_test_tmp("y.swc"), tt_test_tmp("y.ply"));
    CHECK_EQ(tt_test_tubetree(args), 7);
    CHECK(tt_test_stderr_has("y.swc") && tt_test_stderr_has("limit"));
    CHECK(!tt_test_file_exists(tt_test_tmp("y.ply")));
    snprintf(args, sizeof args, "mesh %s -o %s --max-nodes 10000 -q", tt_test_tmp("y.swc"), tt_test_tmp("y.ply"));
    CHECK_EQ(tt_test_tubetree(args), 0);
    /* faces: of the mesh produced, and of a mesh read by check */
    snprintf(args, sizeof args, "mesh %s -o %s --level 3 --max-faces 1000 -q", tt_test_tmp("y.swc"),
             tt_test_tmp("y3.ply"));
    CHECK_EQ(tt_test_tubetree(args), 7);
    CHECK(!tt_test_file_exists(tt_test_tmp("y3.ply")));
    snprintf(args, sizeof args, "check %s --max-faces 5", tt_test_tmp("y.ply"));
    CHECK_EQ(tt_test_tubetree(args), 7);
    CHECK(tt_test_stderr_has("y.ply"));
    /* output size: a level-6 surface is several MB */
    snprintf(args, sizeof args, "mesh %s -o %s --level 6 --max-output-mb 1 -q", tt_test_tmp("y.swc"),
             tt_test_tmp("y6.ply"));
    CHECK_EQ(tt_test_tubetree(args), 7);
    CHECK(tt_test_stderr_has("y6.ply"));
    CHECK(!tt_test_file_exists(tt_test_tmp("y6.ply")));
    /* voxels: refused before the pixels are read, no OUTDIR left */
    CHECK_EQ(small_phantom(tt_test_tmp("ph")), 0);
    snprintf(args, sizeof args, "run %s -o %s --max-voxels 100000 -q", tt_test_tmp("ph/dicom"),
             tt_test_tmp("out"));
    CHECK_EQ(tt_test_tubetree(args), 7);
    CHECK(tt_test_stderr_has("voxel"));
    CHECK(!tt_test_file_exists(tt_test_tmp("out")));
    /* a bad cap is a usage error naming the option */
    snprintf(args, sizeof args, "mesh %s -o %s --max-nodes 0", tt_test_tmp("y.swc"), tt_test_tmp("y.ply"));
    CHECK_EQ(tt_test_tubetree(args), 1);
    CHECK(tt_test_stderr_has("--max-nodes"));
    return 0;
}

static int same_file(const char *a, const char *b)
{
    size_t na = 0, nb = 0;
    char *x = tt_test_read_file(a, &na), *y = tt_test_read_file(b, &nb);
    int same = x && y && na == nb && !memcmp(x, y, na);
    free(x);
    free(y);
    return same;
}

TEST(cli_run_reproducible_byte_identical)
{
    static const char *const files[] = {"surface.vtp",   "surface.stl",    "centerlines.swc",
                                        "centerlines.vtp", "surface-seg.dcm", "preview.png"};
    char args[8192];
    CHECK_EQ(small_phantom(tt_test_tmp("ph")), 0);
    const char *runs[3][2] = {{"a", "1"}, {"b", "1"}, {"c", "2"}};
    for (int r = 0; r < 3; r++) {
        snprintf(args, sizeof args,
                 "run %s -o %s --reproducible --threads %s --level 1 -q", tt_test_tmp("ph/dicom"),
                 tt_test_tmp(runs[r][0]), runs[r][1]);
        CHECK_EQ(tt_test_run("SOURCE_DATE_EPOCH=1700000000 %s %s >%s 2>%s",
                             tt_test_bin("tubetree"), args, tt_test_tmp("stdout.txt"), tt_test_tmp("stderr.txt")),
                 0);
    }
    for (size_t f = 0; f < sizeof files / sizeof files[0]; f++) {
        char a[4608], b[4608];
        for (int r = 1; r < 3; r++) {
            snprintf(a, sizeof a, "%s/%s", tt_test_tmp("a"), files[f]);
            snprintf(b, sizeof b, "%s/%s", tt_test_tmp(runs[r][0]), files[f]);
            CHECK_MSG(tt_test_file_exists(a), "%s missing", a);
            CHECK_MSG(same_file(a, b), "%s differs between run a and run %s (threads %s)",
                      files[f], runs[r][0], runs[r][1]);
        }
    }
    /* without --reproducible the surface segmentation gets fresh UIDs */
    snprintf(args, sizeof args, "run %s -o %s --threads 1 --level 1 -q", tt_test_tmp("ph/dicom"), tt_test_tmp("d"));
    CHECK_EQ(tt_test_run("SOURCE_DATE_EPOCH=1700000000 %s %s >%s 2>%s", tt_test_bin("tubetree"),
                         args, tt_test_tmp("stdout.txt"), tt_test_tmp("stderr.txt")),
             0);
    CHECK(!same_file(tt_test_tmp("a/surface-seg.dcm"), tt_test_tmp("d/surface-seg.dcm")));
    CHECK(same_file(tt_test_tmp("a/surface.vtp"), tt_test_tmp("d/surface.vtp")));
    return 0;
}
