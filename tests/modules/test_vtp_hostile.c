/* VTK XML PolyData files whose declared sizes do not fit the file (issue 7):
 * vtkXMLPolyDataReader allocates from the Piece counts before it reads any
 * data (a mutated NumberOfPoints asked for 4.3 GB in fuzz_vtp_read), and a
 * Points array without NumberOfComponents="3" makes it leak.  The adapters
 * refuse both before VTK reads (vtp_precheck.c), with an error naming the
 * file.  Without the check these tests fail on the message, on the memory
 * (the allocation), or under LeakSanitizer. */
#define _POSIX_C_SOURCE 200809L
#include "tt_test.h"
#include "tubetree/modules.h"

#include <stdlib.h>
#include <string.h>

/* src with the first `from` replaced by `to`, written to dst. */
static int rewrite(const char *src, const char *dst, const char *from, const char *to)
{
    size_t n = 0;
    char *b = tt_test_read_file(src, &n);
    if (!b)
        return -1;
    char *at = strstr(b, from);
    FILE *f = at ? fopen(dst, "wb") : NULL;
    int ok = f && fwrite(b, 1, (size_t)(at - b), f) == (size_t)(at - b) && fputs(to, f) >= 0 &&
             fwrite(at + strlen(from), 1, n - (size_t)(at - b) - strlen(from), f) ==
                 n - (size_t)(at - b) - strlen(from);
    if (f && fclose(f) != 0)
        ok = 0;
    free(b);
    return ok ? 0 : -1;
}

static tt_status read_tree(tt_context *ctx, const char *path)
{
    tt_tree *t = NULL;
    tt_status st = tt_vmtk_read(ctx, path, NULL, 0, &t);
    if (st == TT_OK && !t)
        return TT_ERR_INTERNAL;
    tt_tree_destroy(t);
    return st;
}

TEST(vmtk_read_refuses_declared_sizes_beyond_the_file)
{
    tt_context *ctx = tt_context_create(NULL);
    char a[4096], z[4096]; /* tt_test_src returns a static buffer */
    snprintf(a, sizeof a, "%s", tt_test_src("tests/fuzz/corpus/vtp_read/y_ascii.vtp"));
    snprintf(z, sizeof z, "%s", tt_test_src("tests/fuzz/corpus/vtp_read/y_bifurcation.vtp"));
    /* the sound seeds read */
    CHECK_OK(ctx, read_tree(ctx, a));
    CHECK_OK(ctx, read_tree(ctx, z));

    /* the fuzz finding: Points without NumberOfComponents (VTK leaks) */
    CHECK_EQ(read_tree(ctx, tt_test_src("tests/fuzz/regressions/vtp_read/"
                                        "vtk_reader_leak_bad_points.vtp")),
             TT_ERR_PARSE);
    CHECK_MSG(strstr(tt_context_message(ctx), "vtk_reader_leak_bad_points.vtp: the Points "
                                              "DataArray does not declare NumberOfComponents"),
              "%s", tt_context_message(ctx));

    /* fuzz_vtp_read: one array's offset moved into another's data: VTK read
     * garbage as its compression header and allocated 13 GB */
    CHECK_EQ(read_tree(ctx, tt_test_src("tests/fuzz/regressions/vtp_read/"
                                        "vtk_reader_huge_alloc_bad_offset.vtp")),
             TT_ERR_PARSE);
    CHECK_MSG(strstr(tt_context_message(ctx), "vtk_reader_huge_alloc_bad_offset.vtp: appended "
                                              "DataArray 5 (offset 144) declares"),
              "%s", tt_context_message(ctx));

    /* fuzz_vtp_read: a compression header of 0 blocks of 0 bytes (VTK
     * divided by the block size: SIGFPE), under an encoding VTK reads as base64 */
    CHECK_EQ(read_tree(ctx, tt_test_src("tests/fuzz/regressions/vtp_read/"
                                        "vtk_reader_fpe_zero_block_size.vtp")),
             TT_ERR_PARSE);
    CHECK_MSG(strstr(tt_context_message(ctx), "vtk_reader_fpe_zero_block_size.vtp: appended "
                                              "DataArray 4 (offset 376) has a corrupt "
                                              "compression header (0 blocks of 0 bytes"),
              "%s", tt_context_message(ctx));

    /* ascii: 40 million points cannot be in 1.5 kB (under the node limit) */
    CHECK(rewrite(a, tt_test_tmp("a.vtp"), "NumberOfPoints=\"7\"", "NumberOfPoints=\"40000000\"") == 0);
    CHECK_EQ(read_tree(ctx, tt_test_tmp("a.vtp")), TT_ERR_PARSE);
    CHECK_MSG(strstr(tt_context_message(ctx), "a.vtp: declares 40000000 points") &&
                  strstr(tt_context_message(ctx), "the file has"),
              "%s", tt_context_message(ctx));
    /* a mutated cell count */
    CHECK(rewrite(a, tt_test_tmp("c.vtp"), "NumberOfLines=\"2\"", "NumberOfLines=\"2000000\"") == 0);
    CHECK_EQ(read_tree(ctx, tt_test_tmp("c.vtp")), TT_ERR_PARSE);
    CHECK_MSG(strstr(tt_context_message(ctx), "c.vtp: declares"), "%s", tt_context_message(ctx));
    /* not a count */
    CHECK(rewrite(a, tt_test_tmp("n.vtp"), "NumberOfPoints=\"7\"", "NumberOfPoints=\"-7\"") == 0);
    CHECK_EQ(read_tree(ctx, tt_test_tmp("n.vtp")), TT_ERR_PARSE);
    CHECK(strstr(tt_context_message(ctx), "n.vtp: Piece attribute NumberOfPoints is not a count"));

    /* zlib-compressed: 12 million Float64 points (288 MB) from 2.7 kB is
     * beyond zlib's largest ratio (~1032:1) */
    CHECK(rewrite(z, tt_test_tmp("z.vtp"), "NumberOfPoints=\"12\"", "NumberOfPoints=\"12000000\"") == 0);
    CHECK_EQ(read_tree(ctx, tt_test_tmp("z.vtp")), TT_ERR_PARSE);
    CHECK_MSG(strstr(tt_context_message(ctx), "z.vtp: declares 12000000 points") &&
                  strstr(tt_context_message(ctx), "before compression"),
              "%s", tt_context_message(ctx));
    /* counts above the node limit end on the limit (exit 7 in the CLI) */
    CHECK(rewrite(z, tt_test_tmp("l.vtp"), "NumberOfPoints=\"12\"", "NumberOfPoints=\"1200000000\"") == 0);
    CHECK_EQ(read_tree(ctx, tt_test_tmp("l.vtp")), TT_ERR_LIMIT);
    CHECK(strstr(tt_context_message(ctx), "l.vtp: declares 1200000000 points, more than the limit"));
    tt_context_set_limit(ctx, TT_LIMIT_TREE_NODES, 5);
    CHECK_EQ(read_tree(ctx, a), TT_ERR_LIMIT);
    CHECK(strstr(tt_context_message(ctx), "--max-nodes"));
    tt_context_destroy(ctx);
    return 0;
}

/* The compression headers VTK trusts (issue 16): each read through
 * tt_vmtk_read (the in-process library call) must end on TT_ERR_PARSE with
 * the file and the array named.  Without the header checks the first two
 * crash the test (SIGSEGV: 0 blocks with a partial last block make VTK read
 * block 0 of an empty size table, in ReadCompressedData/ReadBlock) and the
 * other two ask VTK for 2-12 GB. */
TEST(vmtk_read_refuses_corrupt_compression_headers)
{
    static const struct {
        const char *file, *msg;
    } cases[] = {
        {"vtk_reader_segv_zero_blocks_partial_last.vtp",
         "appended DataArray 0 (offset 0) has a corrupt compression header (0 blocks of 32768 "
         "bytes, the last of 50 bytes)"},
        /* the fixed-seed CI run's finding: no format attribute, VTK reads
         * the array from its offset as appended */
        {"vtk_reader_segv_zero_blocks_no_format.vtp",
         "appended DataArray 0 (offset 0) has a corrupt compression header (0 blocks"},
        {"vtk_reader_segv_inline_zero_blocks.vtp",
         "binary DataArray 0 (at byte 525) has a corrupt compression header (0 blocks"},
        {"vtk_reader_huge_alloc_inline_block_count.vtp",
         "binary DataArray 0 (at byte 525) declares 1540000000 compressed blocks, more than its "
         "data holds"},
        {"vtk_reader_huge_block_size.vtp",
         "appended DataArray 0 (offset 0): compressed block 0 of 46 bytes declares 2147483632 "
         "bytes inflated"},
    };
    tt_context *ctx = tt_context_create(NULL);
    /* the sound inline zlib seed reads */
    CHECK_OK(ctx, read_tree(ctx, tt_test_src("tests/fuzz/corpus/vtp_read/y_inline_binary_zlib.vtp")));
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; ++i) {
        char path[4096], want[512];
        snprintf(path, sizeof path, "%s",
                 tt_test_src("tests/fuzz/regressions/vtp_read/"));
        snprintf(path + strlen(path), sizeof path - strlen(path), "%s", cases[i].file);
        snprintf(want, sizeof want, "%s: %s", cases[i].file, cases[i].msg);
        CHECK_EQ(read_tree(ctx, path), TT_ERR_PARSE);
        CHECK_MSG(strstr(tt_context_message(ctx), want), "%s", tt_context_message(ctx));
    }
    tt_context_destroy(ctx);
    return 0;
}
