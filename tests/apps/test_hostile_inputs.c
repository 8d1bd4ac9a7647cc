/* The fuzz findings in third-party readers as command-line runs (issue 7):
 * each ends with a clear error naming the file, a non-zero exit status and
 * no output file, instead of an abort (GDCM's assertions), a multi-GB
 * allocation (GDCM, VTK's XML reader) or a leak (VTK). */
#define _POSIX_C_SOURCE 200809L
#include "tt_test.h"

#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

/* The first file of a fuzz_dicom input (files separated by "\n--TTF--"). */
static int first_file(const char *input, const char *out)
{
    size_t n = 0;
    char *b = tt_test_read_file(tt_test_src(input), &n);
    if (!b)
        return 0;
    char *sep = NULL;
    for (size_t i = 0; i + 8 <= n && !sep; ++i)
        if (!memcmp(b + i, "\n--TTF--", 8))
            sep = b + i;
    size_t len = sep ? (size_t)(sep - b) : n;
    FILE *f = fopen(out, "wb");
    int ok = f && fwrite(b, 1, len, f) == len;
    if (f && fclose(f) != 0)
        ok = 0;
    free(b);
    return ok;
}

/* src with the first `from` replaced by `to`, written to dst. */
static int rewrite(const char *src, const char *dst, const char *from, const char *to)
{
    char *b = tt_test_read_file(src, NULL);
    char *at = b ? strstr(b, from) : NULL;
    FILE *f = at ? fopen(dst, "w") : NULL;
    int ok = f && fprintf(f, "%.*s%s%s", (int)(at - b), b, to, at + strlen(from)) > 0;
    if (f && fclose(f) != 0)
        ok = 0;
    free(b);
    return ok;
}

TEST(cli_hostile_third_party_inputs)
{
    char args[8192];
    /* a DICOM slice whose KVP length runs 12 kB past the end of the file:
     * GDCM 3.0.21 aborted in FileMetaInformation::ReadCompat */
    CHECK(mkdir(tt_test_tmp("dcm"), 0755) == 0);
    CHECK(first_file("tests/fuzz/regressions/dicom/gdcm_assert_readcompat.bin", tt_test_tmp("dcm/IM0001.dcm")));
    snprintf(args, sizeof args, "extract %s -o %s", tt_test_tmp("dcm/IM0001.dcm"), tt_test_tmp("t.swc"));
    CHECK_EQ(tt_test_tubetree(args), 3);
    CHECK(tt_test_stderr_has("IM0001.dcm: not a DICOM image (element (0018,0060) VR DS at byte 696 "
                     "declares 12292 bytes"));
    CHECK(!tt_test_file_exists(tt_test_tmp("t.swc")));
    /* the same as the only file of a study folder given to run */
    snprintf(args, sizeof args, "run %s -o %s", tt_test_tmp("dcm"), tt_test_tmp("out"));
    CHECK(tt_test_tubetree(args) != 0);
    CHECK(tt_test_stderr_has("IM0001.dcm"));
    CHECK(!tt_test_file_exists(tt_test_tmp("out")));

    /* VTK XML: Points without NumberOfComponents (VTK leaked), a mutated
     * point count (VTK allocated 4.3 GB) */
    const char *leak = "tests/fuzz/regressions/vtp_read/vtk_reader_leak_bad_points.vtp";
    snprintf(args, sizeof args, "prepare %s -o %s", tt_test_src(leak), tt_test_tmp("p.swc"));
    CHECK_EQ(tt_test_tubetree(args), 3);
    CHECK(tt_test_stderr_has("vtk_reader_leak_bad_points.vtp: the Points DataArray does not declare"));
    CHECK(!tt_test_file_exists(tt_test_tmp("p.swc")));
    CHECK(rewrite(tt_test_src("tests/fuzz/corpus/vtp_read/y_bifurcation.vtp"), tt_test_tmp("big.vtp"),
                  "NumberOfPoints=\"12\"", "NumberOfPoints=\"178956970\""));
    snprintf(args, sizeof args, "mesh %s -o %s", tt_test_tmp("big.vtp"), tt_test_tmp("m.ply"));
    CHECK_EQ(tt_test_tubetree(args), 7);
    CHECK(tt_test_stderr_has("big.vtp: declares 178956970 points, more than the limit") &&
          tt_test_stderr_has("--max-nodes"));
    CHECK(!tt_test_file_exists(tt_test_tmp("m.ply")));
    snprintf(args, sizeof args, "mesh %s -o %s --max-nodes 200000000", tt_test_tmp("big.vtp"),
             tt_test_tmp("m.ply"));
    CHECK_EQ(tt_test_tubetree(args), 3);
    CHECK(tt_test_stderr_has("big.vtp: declares 178956970 points") && tt_test_stderr_has("the file has"));
    CHECK(!tt_test_file_exists(tt_test_tmp("m.ply")));

    /* a mesh .vtp read by check, its polygon count mutated */
    CHECK(rewrite(tt_test_src("tests/fuzz/corpus/vtp_read/y_ascii.vtp"), tt_test_tmp("y.vtp"), "", ""));
    snprintf(args, sizeof args, "mesh %s -o %s -q", tt_test_tmp("y.vtp"), tt_test_tmp("s.vtp"));
    CHECK_EQ(tt_test_tubetree(args), 0);
    char *s = tt_test_read_file(tt_test_tmp("s.vtp"), NULL);
    CHECK(s != NULL);
    char *at = strstr(s, "NumberOfPolys=\"");
    CHECK(at != NULL);
    char from[64];
    snprintf(from, sizeof from, "%.*s", (int)(strchr(at + 15, '"') - at + 1), at);
    free(s);
    CHECK(rewrite(tt_test_tmp("s.vtp"), tt_test_tmp("bad.vtp"), from, "NumberOfPolys=\"300000000\""));
    /* (a cap above the count declared: the default is sized to the machine) */
    snprintf(args, sizeof args, "check %s --max-faces 400000000", tt_test_tmp("bad.vtp"));
    CHECK_EQ(tt_test_tubetree(args), 3);
    CHECK(tt_test_stderr_has("bad.vtp: declares"));
    return 0;
}
