/* Corrupt DICOM files (issue 7): GDCM 3.0.21 aborts the process on some
 * malformed files (assertions in its meta header and data set readers), so
 * every file is checked before GDCM sees it.  A corrupt file in a series is
 * skipped with a warning naming it; a corrupt file asked for directly is an
 * error naming it.  These tests abort (and fail) without that check. */
#define _POSIX_C_SOURCE 200809L
#include "tt_test.h"
#include "tubetree/extraction.h"

#include <dirent.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static const char *path2(const char *a, const char *b)
{
    static char buf[4][4096];
    static int i;
    i = (i + 1) % 4;
    snprintf(buf[i], sizeof buf[i], "%.3900s/%.150s", a, b);
    return buf[i];
}

static int has_warning(const tt_context *ctx, const char *a, const char *b)
{
    for (size_t i = 0; i < tt_warning_count(ctx); ++i)
        if (strstr(tt_warning(ctx, i), a) && (!b || strstr(tt_warning(ctx, i), b)))
            return 1;
    return 0;
}

/* A 5-slice CT series of 24 x 20 pixels in dir. */
static int small_series(tt_context *ctx, const char *dir)
{
    tt_volume v;
    tt_volume_init(&v);
    size_t dim[3] = {24, 20, 5};
    double sp[3] = {0.75, 0.8, 1.5};
    CHECK_OK(ctx, tt_volume_alloc(ctx, &v, dim, NULL, sp, NULL));
    for (size_t i = 0; i < tt_volume_voxel_count(&v); ++i)
        v.data[i] = (float)(i % 97) * 10.0f - 200.0f;
    tt_dicom_write_options o;
    tt_dicom_write_options_default(&o);
    o.reproducible = 1;
    CHECK_OK(ctx, tt_volume_write_dicom(ctx, &v, dir, &o, NULL));
    tt_volume_free(&v);
    return 0;
}

static int long_vr(const unsigned char *vr)
{
    static const char longer[] = "OBODOFOLOVOWSQUCUNURUTSVUV";
    for (size_t k = 0; longer[k]; k += 2)
        if (vr[0] == (unsigned char)longer[k] && vr[1] == (unsigned char)longer[k + 1])
            return 1;
    return 0;
}

/* Offset of the first top-level data element after the meta group whose VR
 * has a 2-byte length (explicit VR little endian, as the writer writes). */
static size_t first_short_element(const unsigned char *b, size_t n)
{
    size_t p = 132;
    while (p + 12 <= n) {
        unsigned g = b[p] | b[p + 1] << 8;
        int lf = long_vr(b + p + 4);
        size_t len = lf ? (size_t)b[p + 8] | (size_t)b[p + 9] << 8 | (size_t)b[p + 10] << 16 |
                              (size_t)b[p + 11] << 24
                        : (size_t)b[p + 6] | (size_t)b[p + 7] << 8;
        if (g != 2 && !lf)
            return p;
        p += (lf ? 12 : 8) + len;
    }
    return 0;
}

TEST(read_corrupt_dicom_skipped_or_refused)
{
    tt_context *ctx = tt_context_create(NULL);
    char dir[4096];
    snprintf(dir, sizeof dir, "%.3900s/series", tt_test_tmpdir());
    if (small_series(ctx, dir))
        return 1;
    size_t n = 0;
    unsigned char *good = (unsigned char *)tt_test_read_file(path2(dir, "IM0002.dcm"), &n);
    CHECK(good != NULL && n > 1000);
    unsigned char *bad = malloc(n);
    CHECK(bad != NULL);
    tt_volume v;
    tt_volume_init(&v);

    /* one value length pointing past the end of the file (GDCM: the
     * ReadCompat assertion), in the middle slice of a series */
    size_t at = first_short_element(good, n);
    CHECK(at > 132);
    memcpy(bad, good, n);
    bad[at + 6] = 0x04;
    bad[at + 7] = 0x30;
    CHECK(tt_test_write_file(path2(dir, "IM0002.dcm"), bad, n));
    tt_clear_warnings(ctx);
    tt_read_options o;
    tt_read_options_default(&o);
    tt_status st = tt_volume_read(ctx, dir, &o, &v);
    CHECK_MSG(has_warning(ctx, "skipped corrupt DICOM file IM0002.dcm", "declares"), "status %d: %s",
              (int)st, tt_context_message(ctx));
    /* the other four slices: resampled across the missing one */
    CHECK_OK(ctx, st);
    CHECK(v.meta && v.meta->resampled);
    /* the same file asked for directly: an error naming it and the element */
    CHECK_EQ(tt_volume_read(ctx, path2(dir, "IM0002.dcm"), &o, &v), TT_ERR_PARSE);
    CHECK_MSG(strstr(tt_context_message(ctx), "IM0002.dcm") &&
                  strstr(tt_context_message(ctx), "declares 12292 bytes"),
              "%s", tt_context_message(ctx));

    /* undefined length on the (native) pixel data: not closed */
    memcpy(bad, good, n);
    for (size_t p = n - 24 * 20 * 2 - 12; p + 12 <= n; ++p)
        if (bad[p] == 0xE0 && bad[p + 1] == 0x7F && bad[p + 2] == 0x10 && bad[p + 3] == 0) {
            memset(bad + p + 8, 0xFF, 4);
            break;
        }
    CHECK(tt_test_write_file(path2(dir, "IM0002.dcm"), bad, n));
    CHECK_EQ(tt_volume_read(ctx, path2(dir, "IM0002.dcm"), &o, &v), TT_ERR_PARSE);
    CHECK_MSG(strstr(tt_context_message(ctx), "IM0002.dcm") &&
                  strstr(tt_context_message(ctx), "(7FE0,0010)"),
              "%s", tt_context_message(ctx));

    /* every truncation and every byte of the header set to 0xFF or 0x00, each
     * file alone in a directory: never an abort, never an unnamed error */
    char one[4096];
    snprintf(one, sizeof one, "%.3900s/one", tt_test_tmpdir());
    CHECK(mkdir(one, 0755) == 0);
    o.allow_single_slice = 1;
    o.any_modality = 1;
    size_t header = n - 24 * 20 * 2;
    size_t cases = 0, refused = 0;
    for (size_t k = 0; k < 3 * header; ++k) {
        size_t len = n;
        memcpy(bad, good, n);
        if (k < header)
            len = k; /* truncated after k bytes */
        else
            bad[k % header] = k < 2 * header ? 0xFF : 0x00;
        if (len == n && memcmp(bad, good, n) == 0)
            continue;
        CHECK(tt_test_write_file(path2(one, "IM0002.dcm"), bad, len));
        st = tt_volume_read(ctx, path2(one, "IM0002.dcm"), &o, &v);
        cases++;
        if (st != TT_OK) {
            refused++;
            CHECK_MSG(strstr(tt_context_message(ctx), "IM0002.dcm") ||
                          strstr(tt_context_message(ctx), one),
                      "case %zu: %s", k, tt_context_message(ctx));
        }
    }
    printf("%zu mutated files, %zu refused with a message naming the file\n", cases, refused);
    CHECK(refused > header); /* every truncation at least */
    free(good);
    free(bad);
    tt_volume_free(&v);
    tt_context_destroy(ctx);
    return 0;
}

/* The fuzz_dicom inputs that aborted GDCM (tests/fuzz/regressions/dicom):
 * each holds up to 4 files separated by "\n--TTF--" (see fuzz_dicom.c). */
static int split_into(const char *input, const char *dir, int *files)
{
    size_t n = 0;
    char *b = tt_test_read_file(input, &n);
    CHECK(b != NULL);
    CHECK(mkdir(dir, 0755) == 0);
    const char *p = b, *end = b + n;
    *files = 0;
    while (*files < 4) {
        const char *q = p;
        while (q + 8 <= end && memcmp(q, "\n--TTF--", 8) != 0)
            ++q;
        if (q + 8 > end)
            q = end;
        char name[32];
        snprintf(name, sizeof name, "IM%04d.dcm", ++*files);
        CHECK(tt_test_write_file(path2(dir, name), p, (size_t)(q - p)));
        if (q == end)
            break;
        p = q + 8;
    }
    free(b);
    return 0;
}

TEST(read_known_gdcm_crashers)
{
    static const char *const inputs[] = {"gdcm_assert_readcompat.bin", "gdcm_assert_readcompat_2.bin",
                                         "gdcm_assert_meta_element_truncated.bin",
                                         "gdcm_huge_alloc.bin", "gdcm_assert_attribute_vr.bin"};
    tt_context *ctx = tt_context_create(NULL);
    tt_volume v;
    tt_volume_init(&v);
    tt_read_options o;
    tt_read_options_default(&o);
    o.allow_single_slice = 1;
    o.any_modality = 1;
    for (size_t i = 0; i < sizeof inputs / sizeof inputs[0]; ++i) {
        char in[600], dir[4096];
        snprintf(in, sizeof in, "tests/fuzz/regressions/dicom/%s", inputs[i]);
        snprintf(dir, sizeof dir, "%.3900s/%zu", tt_test_tmpdir(), i);
        int files = 0;
        if (split_into(tt_test_src(in), dir, &files))
            return 1;
        tt_clear_warnings(ctx);
        tt_status st = tt_volume_read(ctx, dir, &o, &v);
        CHECK_MSG(has_warning(ctx, "skipped corrupt DICOM file", NULL) ||
                      has_warning(ctx, "not readable DICOM", NULL),
                  "%s: no file skipped (status %d: %s)", inputs[i], (int)st,
                  tt_context_message(ctx));
        for (int k = 1; k <= files; ++k) {
            char name[32];
            snprintf(name, sizeof name, "IM%04d.dcm", k);
            st = tt_volume_read(ctx, path2(dir, name), &o, &v);
            if (st != TT_OK)
                CHECK_MSG(strstr(tt_context_message(ctx), name), "%s %s: %s", inputs[i], name,
                          tt_context_message(ctx));
        }
    }
    /* the first one: its first file names the element and its length */
    char dir[4096];
    snprintf(dir, sizeof dir, "%.3900s/0", tt_test_tmpdir());
    CHECK_EQ(tt_volume_read(ctx, path2(dir, "IM0001.dcm"), &o, &v), TT_ERR_PARSE);
    CHECK_MSG(strstr(tt_context_message(ctx), "IM0001.dcm: not a DICOM image (element (0018,0060) "
                                              "VR DS at byte 696 declares 12292 bytes"),
              "%s", tt_context_message(ctx));
    /* the last one: Rescale Slope with VR AS (gdcm::Attribute asserted) */
    snprintf(dir, sizeof dir, "%.3900s/4", tt_test_tmpdir());
    CHECK_EQ(tt_volume_read(ctx, path2(dir, "IM0002.dcm"), &o, &v), TT_ERR_PARSE);
    CHECK_MSG(strstr(tt_context_message(ctx), "IM0002.dcm: not a DICOM image (element (0028,1053) "
                                              "at byte 1100 has VR AS, not DS)"),
              "%s", tt_context_message(ctx));
    tt_volume_free(&v);
    tt_context_destroy(ctx);
    return 0;
}
