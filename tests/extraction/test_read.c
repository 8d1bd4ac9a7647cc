/* Reading CT: DICOM series (selection, geometry, tilt, JPEG 2000, hostile
 * files), NIfTI/NRRD/MHA, and the DICOM writer's round trip. */
#define _POSIX_C_SOURCE 200809L
#include "tt_test.h"
#include "tubetree/extraction.h"

#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static int copy_file(const char *src, const char *dst, size_t max_bytes)
{
    size_t n = 0;
    char *buf = tt_test_read_file(src, &n);
    if (!buf)
        return -1;
    if (max_bytes < n)
        n = max_bytes;
    FILE *f = fopen(dst, "wb");
    if (!f) {
        free(buf);
        return -1;
    }
    int ok = fwrite(buf, 1, n, f) == n;
    fclose(f);
    free(buf);
    return ok ? 0 : -1;
}

static const char *path2(const char *a, const char *b)
{
    static char buf[4][4096];
    static int i;
    i = (i + 1) % 4;
    snprintf(buf[i], sizeof buf[i], "%.3900s/%.150s", a, b);
    return buf[i];
}

static int has_warning(const tt_context *ctx, const char *word)
{
    for (size_t i = 0; i < tt_warning_count(ctx); ++i)
        if (strstr(tt_warning(ctx, i), word))
            return 1;
    return 0;
}

/* A small volume with a linear pattern (interpolation reproduces it). */
static int pattern_volume(tt_context *ctx, tt_volume *v, size_t nz, float offset)
{
    size_t dim[3] = {24, 20, nz};
    double origin[3] = {-12.5, 30.25, -7}, sp[3] = {0.75, 0.8, 1.5}, dir[9];
    tt_phantom_oblique_direction(10, 0, 25, dir);
    CHECK_OK(ctx, tt_volume_alloc(ctx, v, dim, origin, sp, dir));
    for (size_t k = 0; k < dim[2]; ++k)
        for (size_t j = 0; j < dim[1]; ++j)
            for (size_t i = 0; i < dim[0]; ++i)
                TT_VOXEL(v, i, j, k) =
                    (float)(10.0 * (double)i - 7.0 * (double)j + 40.0 * (double)k - 500) + offset;
    return 0;
}

static int write_series(tt_context *ctx, const tt_volume *v, const char *dir, uint64_t seed,
                        const char *modality)
{
    tt_dicom_write_options o;
    tt_dicom_write_options_default(&o);
    o.reproducible = 1;
    o.uid_seed = seed;
    o.modality = modality;
    CHECK_OK(ctx, tt_volume_write_dicom(ctx, v, dir, &o, NULL));
    return 0;
}

/* Same geometry within tol mm and the same voxels (compared in LPS). */
static int same_volume(const tt_volume *a, const tt_volume *b, double tol_mm, double tol_val)
{
    for (int x = 0; x < 3; ++x)
        CHECK_EQ(a->dim[x], b->dim[x]);
    for (int x = 0; x < 3; ++x) {
        CHECK_NEAR(a->origin[x], b->origin[x], tol_mm);
        CHECK_NEAR(a->spacing[x], b->spacing[x], tol_mm);
    }
    for (int x = 0; x < 9; ++x)
        CHECK_NEAR(a->direction[x], b->direction[x], 1e-5);
    double worst = 0;
    for (size_t i = 0; i < tt_volume_voxel_count(a); ++i) {
        double d = fabs((double)a->data[i] - (double)b->data[i]);
        if (d > worst)
            worst = d;
    }
    CHECK_MSG(worst <= tol_val, "voxels differ by up to %g", worst);
    return 0;
}

TEST(read_chest_cta_dicom_equals_nifti)
{
    const char *dcm = tt_test_shared("chest-cta/dicom");
    if (!dcm)
        SKIP("../shared/data/chest-cta/dicom not present");
    char dcm_path[4096];
    snprintf(dcm_path, sizeof dcm_path, "%s", dcm);
    const char *nii = tt_test_shared("chest-cta/ct.nii.gz");
    if (!nii)
        SKIP("../shared/data/chest-cta/ct.nii.gz not present");
    tt_context *ctx = tt_context_create(NULL);
    tt_volume a, b;
    tt_volume_init(&a);
    tt_volume_init(&b);
    CHECK_OK(ctx, tt_volume_read(ctx, dcm_path, NULL, &a));
    CHECK_OK(ctx, tt_volume_read(ctx, nii, NULL, &b));
    CHECK_EQ(a.dim[0], 120);
    CHECK_EQ(a.dim[1], 126);
    CHECK_EQ(a.dim[2], 164);
    CHECK(a.meta && !a.meta->resampled);
    CHECK_EQ(a.meta->instance_count, 164);
    CHECK(strcmp(a.meta->modality, "CT") == 0);
    CHECK(a.meta->series_uid[0] && a.meta->frame_of_reference_uid[0]);
    CHECK(a.meta->sop_instance_uids[0] != 0);
    if (same_volume(&a, &b, 1e-3, 0.0))
        return 1;
    /* physical, not only index, agreement: a voxel's LPS maps to the same voxel */
    double ijk[3] = {17, 90, 121}, p[3], q[3];
    tt_volume_index_to_lps(&a, ijk, p);
    CHECK(tt_volume_lps_to_index(&b, p, q));
    for (int x = 0; x < 3; ++x)
        CHECK_NEAR(q[x], ijk[x], 1e-3);
    /* one DICOM file stands for its series */
    tt_volume c;
    tt_volume_init(&c);
    CHECK_OK(ctx, tt_volume_read(ctx, path2(dcm_path, "IM0050.dcm"), NULL, &c));
    CHECK_EQ(c.dim[2], 164);
    tt_volume_free(&a);
    tt_volume_free(&b);
    tt_volume_free(&c);
    tt_context_destroy(ctx);
    return 0;
}

TEST(read_series_selection)
{
    tt_context *ctx = tt_context_create(NULL);
    const char *tmp = tt_test_tmpdir();
    char mixed[4096];
    snprintf(mixed, sizeof mixed, "%.3900s/mixed", tmp);
    CHECK(mkdir(mixed, 0777) == 0);
    struct {
        const char *name, *modality;
        size_t nz;
        uint64_t seed;
    } s[3] = {{"a", "CT", 12, 11}, {"b", "CT", 8, 22}, {"c", "MR", 20, 33}};
    char uid_b[TT_UID_SIZE];
    tt_dicom_uid(22, "series", 0, uid_b);
    for (int i = 0; i < 3; ++i) {
        tt_volume v;
        tt_volume_init(&v);
        if (pattern_volume(ctx, &v, s[i].nz, (float)(100 * i)))
            return 1;
        const char *d = path2(tmp, s[i].name);
        char dir[4096];
        snprintf(dir, sizeof dir, "%s", d);
        if (write_series(ctx, &v, dir, s[i].seed, s[i].modality))
            return 1;
        for (size_t k = 1; k <= s[i].nz; ++k) {
            char src[4200], dst[4200];
            snprintf(src, sizeof src, "%.3900s/IM%04zu.dcm", dir, k);
            snprintf(dst, sizeof dst, "%.3900s/%.8s%04zu.dcm", mixed, s[i].name, k);
            CHECK(rename(src, dst) == 0);
        }
        tt_volume_free(&v);
    }
    tt_volume v;
    tt_volume_init(&v);
    /* default: the CT series with the most slices, and it says so */
    CHECK_OK(ctx, tt_volume_read(ctx, mixed, NULL, &v));
    CHECK_EQ(v.dim[2], 12);
    CHECK(has_warning(ctx, "3 series"));
    CHECK(strstr(v.meta->notes, "most slices") != NULL);
    /* a named series */
    tt_read_options o;
    tt_read_options_default(&o);
    o.series_uid = uid_b;
    CHECK_OK(ctx, tt_volume_read(ctx, mixed, &o, &v));
    CHECK_EQ(v.dim[2], 8);
    CHECK(strcmp(v.meta->series_uid, uid_b) == 0);
    CHECK_NEAR(v.data[0], -500 + 100, 0.5);
    o.series_uid = "1.2.3.4";
    CHECK_EQ(tt_volume_read(ctx, mixed, &o, &v), TT_ERR_NOT_FOUND);
    CHECK(strstr(tt_context_message(ctx), "1.2.3.4") != NULL);
    /* any modality: the MR series has the most slices */
    tt_read_options_default(&o);
    o.any_modality = 1;
    CHECK_OK(ctx, tt_volume_read(ctx, mixed, &o, &v));
    CHECK_EQ(v.dim[2], 20);
    CHECK(strcmp(v.meta->modality, "MR") == 0);
    /* a study folder with one folder per series (and a link loop) */
    char study[4096];
    snprintf(study, sizeof study, "%.3900s/study", tmp);
    CHECK(mkdir(study, 0777) == 0);
    CHECK(symlink(study, path2(study, "loop")) == 0);
    for (int i = 0; i < 2; ++i) {
        tt_volume w;
        tt_volume_init(&w);
        if (pattern_volume(ctx, &w, i ? 9 : 6, 0) ||
            write_series(ctx, &w, path2(study, i ? "SE2" : "SE1"), 70 + (uint64_t)i, "CT"))
            return 1;
        tt_volume_free(&w);
    }
    tt_clear_warnings(ctx);
    CHECK_OK(ctx, tt_volume_read(ctx, study, NULL, &v));
    CHECK_EQ(v.dim[2], 9);
    CHECK(has_warning(ctx, "2 series"));
    tt_volume_free(&v);
    tt_context_destroy(ctx);
    return 0;
}

TEST(read_gantry_tilt_resampled)
{
    const char *src = tt_test_shared("ct-gantry-tilt");
    if (!src)
        SKIP("../shared/data/ct-gantry-tilt not present");
    char dir[4096];
    snprintf(dir, sizeof dir, "%s", src);
    tt_context *ctx = tt_context_create(NULL);
    tt_volume v;
    tt_volume_init(&v);
    CHECK_OK(ctx, tt_volume_read(ctx, dir, NULL, &v));
    CHECK(v.meta->resampled);
    CHECK(has_warning(ctx, "shear the grid"));
    CHECK(has_warning(ctx, "gantry tilt 18.5"));
    CHECK(has_warning(ctx, "uneven slice steps"));
    CHECK_NEAR(v.meta->gantry_tilt_deg, 18.5, 1e-6);
    /* an orthonormal grid (no shear left) */
    for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) {
            double d = 0;
            for (int r = 0; r < 3; ++r)
                d += v.direction[3 * r + a] * v.direction[3 * r + b];
            CHECK_NEAR(d, a == b, 1e-9);
        }
    /* the first and the last slice, each read alone with its own IPP, are
     * where the resampled volume puts them; the unsheared (naive) placement
     * is far off */
    const char *ends[2] = {"01.dcm", "28.dcm"};
    double first_ipp[3] = {0, 0, 0};
    for (int e = 0; e < 2; ++e) {
        char onedir[4096];
        snprintf(onedir, sizeof onedir, "%.3900s/only%d", tt_test_tmpdir(), e);
        CHECK(mkdir(onedir, 0777) == 0);
        CHECK(copy_file(path2(dir, ends[e]), path2(onedir, ends[e]), (size_t)-1) == 0);
        tt_read_options o;
        tt_read_options_default(&o);
        o.allow_single_slice = 1;
        tt_volume s;
        tt_volume_init(&s);
        CHECK_OK(ctx, tt_volume_read(ctx, onedir, &o, &s));
        CHECK_EQ(s.dim[2], 1);
        /* in-plane shift of this slice against the first, for the naive placement */
        if (e == 0)
            memcpy(first_ipp, s.origin, sizeof first_ipp);
        double off[3] = {s.origin[0] - first_ipp[0], s.origin[1] - first_ipp[1],
                         s.origin[2] - first_ipp[2]};
        double nrm[3] = {v.direction[2], v.direction[5], v.direction[8]};
        double along = off[0] * nrm[0] + off[1] * nrm[1] + off[2] * nrm[2];
        double shift[3] = {off[0] - along * nrm[0], off[1] - along * nrm[1],
                           off[2] - along * nrm[2]};
        double err_true = 0, err_naive = 0;
        size_t n = 0;
        for (size_t j = 100; j < 412; j += 3)
            for (size_t i = 100; i < 412; i += 3) {
                double ijk[3] = {(double)i, (double)j, 0}, p[3];
                tt_volume_index_to_lps(&s, ijk, p);
                float ref = TT_VOXEL(&s, i, j, 0);
                float got = tt_volume_sample_lps(&v, p, NAN);
                double pn[3] = {p[0] - shift[0], p[1] - shift[1], p[2] - shift[2]};
                float naive = tt_volume_sample_lps(&v, pn, NAN);
                if (isnan(got) || isnan(naive))
                    continue;
                err_true += fabs(got - ref);
                err_naive += fabs(naive - ref);
                ++n;
            }
        CHECK(n > 5000);
        err_true /= n;
        err_naive /= n;
        if (e == 1)
            CHECK_MSG(sqrt(shift[0] * shift[0] + shift[1] * shift[1] + shift[2] * shift[2]) > 20,
                      "the last slice should be shifted by the tilt");
        CHECK_MSG(err_true < 15.0, "slice %s: mean |resampled - slice| = %g HU", ends[e], err_true);
        if (e == 1)
            CHECK_MSG(err_naive > 4 * err_true, "naive %g vs true %g", err_naive, err_true);
        tt_volume_free(&s);
    }
    /* refusing instead is an error that says why */
    tt_read_options o;
    tt_read_options_default(&o);
    o.refuse_irregular = 1;
    CHECK_EQ(tt_volume_read(ctx, dir, &o, &v), TT_ERR_UNSUPPORTED);
    CHECK(strstr(tt_context_message(ctx), "gantry tilt 18.5") != NULL);
    tt_volume_free(&v);
    tt_context_destroy(ctx);
    return 0;
}

TEST(read_jpeg2000_blank_uids)
{
    const char *src = tt_test_shared("ct-jpeg2000");
    if (!src)
        SKIP("../shared/data/ct-jpeg2000 not present");
    char dir[4096];
    snprintf(dir, sizeof dir, "%s", src);
    tt_context *ctx = tt_context_create(NULL);
    tt_volume v;
    tt_volume_init(&v);
    CHECK_OK(ctx, tt_volume_read(ctx, dir, NULL, &v));
    CHECK_EQ(v.dim[0], 512);
    CHECK_EQ(v.dim[1], 512);
    CHECK_EQ(v.meta->source_slices, 20);
    CHECK(v.meta->series_uid[0] == 0);
    CHECK(strcmp(v.meta->modality, "CT") == 0);
    /* decoded to HU: air, soft tissue and bone are there */
    size_t air = 0, soft = 0, bone = 0, n = tt_volume_voxel_count(&v);
    for (size_t i = 0; i < n; ++i) {
        float x = v.data[i];
        air += x < -900;
        soft += x > 0 && x < 100;
        bone += x > 400;
    }
    CHECK(air > n / 20);
    CHECK(soft > n / 50);
    CHECK(bone > n / 1000);
    tt_volume_free(&v);
    tt_context_destroy(ctx);
    return 0;
}

/* A fresh copy of a regular 12-slice series in tmp/<name>. */
static int fresh_series(tt_context *ctx, const char *name, uint64_t seed, float offset,
                        char *dir, size_t cap)
{
    snprintf(dir, cap, "%.3900s/%.150s", tt_test_tmpdir(), name);
    tt_volume v;
    tt_volume_init(&v);
    if (pattern_volume(ctx, &v, 12, offset) || write_series(ctx, &v, dir, seed, "CT"))
        return 1;
    tt_volume_free(&v);
    return 0;
}

TEST(read_hostile_dicom)
{
    tt_context *ctx = tt_context_create(NULL);
    char dir[4096], other[4096];
    tt_volume v;
    tt_volume_init(&v);

    /* a zero-byte file and a text file beside the series: skipped, named */
    if (fresh_series(ctx, "junk", 5, 0, dir, sizeof dir))
        return 1;
    CHECK(copy_file(path2(dir, "IM0001.dcm"), path2(dir, "zero.dcm"), 0) == 0);
    FILE *f = fopen(path2(dir, "notes.txt"), "w");
    CHECK(f != NULL);
    fputs("not dicom at all, but long enough to have a preamble ..........................."
          "..................................................................\n", f);
    fclose(f);
    tt_clear_warnings(ctx);
    CHECK_OK(ctx, tt_volume_read(ctx, dir, NULL, &v));
    CHECK_EQ(v.dim[2], 12);
    CHECK(has_warning(ctx, "skipped 2 files"));
    CHECK(has_warning(ctx, "notes.txt") || has_warning(ctx, "zero.dcm"));
    /* the empty file on its own */
    CHECK_EQ(tt_volume_read(ctx, path2(dir, "zero.dcm"), NULL, &v), TT_ERR_PARSE);
    CHECK(strstr(tt_context_message(ctx), "zero.dcm") && strstr(tt_context_message(ctx), "empty"));

    /* a truncated slice: skipped with a warning naming it (the gap it leaves
     * is resampled like a missing slice) */
    if (fresh_series(ctx, "trunc", 5, 0, dir, sizeof dir))
        return 1;
    {
        size_t n = 0;
        char *buf = tt_test_read_file(path2(dir, "IM0006.dcm"), &n);
        CHECK(buf != NULL);
        free(buf);
        CHECK(copy_file(path2(dir, "IM0006.dcm"), path2(tt_test_tmpdir(), "t.dcm"), n - 300) == 0);
        CHECK(rename(path2(tt_test_tmpdir(), "t.dcm"), path2(dir, "IM0006.dcm")) == 0);
    }
    tt_clear_warnings(ctx);
    CHECK_OK(ctx, tt_volume_read(ctx, dir, NULL, &v));
    CHECK(has_warning(ctx, "skipped corrupt DICOM file IM0006.dcm"));
    CHECK(v.meta->resampled);
    /* the truncated file on its own: an error naming it */
    CHECK_EQ(tt_volume_read(ctx, path2(dir, "IM0006.dcm"), NULL, &v), TT_ERR_PARSE);
    CHECK_MSG(strstr(tt_context_message(ctx), "IM0006.dcm") && strstr(tt_context_message(ctx), "truncated"),
              "%s", tt_context_message(ctx));

    /* file names in the reverse order of the slices: ordered by position */
    if (fresh_series(ctx, "shuffled", 5, 0, dir, sizeof dir))
        return 1;
    for (int k = 1; k <= 12; ++k) {
        char a[32], b[32];
        snprintf(a, sizeof a, "IM%04d.dcm", k);
        snprintf(b, sizeof b, "slice-%02d", 13 - k);
        CHECK(rename(path2(dir, a), path2(dir, b)) == 0);
    }
    CHECK_OK(ctx, tt_volume_read(ctx, dir, NULL, &v));
    CHECK(!v.meta->resampled);
    for (size_t k = 0; k < 12; ++k)
        CHECK_NEAR(TT_VOXEL(&v, 5, 2, k), 10 * 5 - 7 * 2 + 40 * (double)k - 500, 0.51);

    /* a missing slice: resampled (the pattern is linear, so exactly) with a warning */
    if (fresh_series(ctx, "gap", 5, 0, dir, sizeof dir))
        return 1;
    CHECK(remove(path2(dir, "IM0005.dcm")) == 0);
    tt_clear_warnings(ctx);
    CHECK_OK(ctx, tt_volume_read(ctx, dir, NULL, &v));
    CHECK(v.meta->resampled);
    CHECK(has_warning(ctx, "uneven"));
    CHECK_EQ(v.dim[2], 12);
    CHECK_NEAR(v.spacing[2], 1.5, 1e-6);
    for (size_t k = 0; k < 12; ++k)
        CHECK_NEAR(TT_VOXEL(&v, 3, 4, k), 10 * 3 - 7 * 4 + 40 * (double)k - 500, 0.51);

    /* a gap of five missing slices (9 mm for 1.5 mm steps): refused, not invented */
    if (fresh_series(ctx, "bigGap", 5, 0, dir, sizeof dir))
        return 1;
    for (int k = 4; k <= 8; ++k) {
        char name[32];
        snprintf(name, sizeof name, "IM%04d.dcm", k);
        CHECK(remove(path2(dir, name)) == 0);
    }
    CHECK_EQ(tt_volume_read(ctx, dir, NULL, &v), TT_ERR_INVALID);
    CHECK_MSG(strstr(tt_context_message(ctx), "gap of 9.00 mm between IM0003.dcm and IM0009.dcm"),
              "%s", tt_context_message(ctx));

    /* a duplicate file (same position, same pixels): dropped with a warning */
    if (fresh_series(ctx, "dup", 5, 0, dir, sizeof dir))
        return 1;
    CHECK(copy_file(path2(dir, "IM0003.dcm"), path2(dir, "IM0003-copy.dcm"), (size_t)-1) == 0);
    tt_clear_warnings(ctx);
    CHECK_OK(ctx, tt_volume_read(ctx, dir, NULL, &v));
    CHECK_EQ(v.dim[2], 12);
    CHECK(!v.meta->resampled);
    CHECK(has_warning(ctx, "duplicate"));
    /* same position, different pixels (same UIDs from the same seed): refused */
    if (fresh_series(ctx, "dup-other", 5, 1000, other, sizeof other))
        return 1;
    CHECK(copy_file(path2(other, "IM0007.dcm"), path2(dir, "IM0007-other.dcm"), (size_t)-1) == 0);
    CHECK_EQ(tt_volume_read(ctx, dir, NULL, &v), TT_ERR_INVALID);
    CHECK_MSG(strstr(tt_context_message(ctx), "same position") != NULL, "%s",
              tt_context_message(ctx));

    /* mixed series: a slice of another size under the same series UID */
    if (fresh_series(ctx, "mixed", 5, 0, dir, sizeof dir))
        return 1;
    {
        tt_volume w;
        tt_volume_init(&w);
        size_t dim[3] = {16, 16, 3};
        double sp[3] = {0.75, 0.8, 1.5};
        CHECK_OK(ctx, tt_volume_alloc(ctx, &w, dim, NULL, sp, NULL));
        snprintf(other, sizeof other, "%.3900s/small", tt_test_tmpdir());
        if (write_series(ctx, &w, other, 5, "CT"))
            return 1;
        CHECK(copy_file(path2(other, "IM0002.dcm"), path2(dir, "IM0099.dcm"), (size_t)-1) == 0);
        tt_volume_free(&w);
    }
    CHECK_EQ(tt_volume_read(ctx, dir, NULL, &v), TT_ERR_INVALID);
    CHECK_MSG(strstr(tt_context_message(ctx), "mixed series") != NULL, "%s",
              tt_context_message(ctx));

    /* non-CT: refused unless any modality */
    snprintf(dir, sizeof dir, "%.3900s/mr", tt_test_tmpdir());
    {
        tt_volume w;
        tt_volume_init(&w);
        if (pattern_volume(ctx, &w, 4, 0) || write_series(ctx, &w, dir, 9, "MR"))
            return 1;
        tt_volume_free(&w);
    }
    CHECK_EQ(tt_volume_read(ctx, dir, NULL, &v), TT_ERR_UNSUPPORTED);
    CHECK(strstr(tt_context_message(ctx), "modality") != NULL);
    tt_read_options o;
    tt_read_options_default(&o);
    o.any_modality = 1;
    CHECK_OK(ctx, tt_volume_read(ctx, dir, &o, &v));

    /* a single slice: refused unless allowed */
    if (fresh_series(ctx, "single", 5, 0, dir, sizeof dir))
        return 1;
    for (int k = 2; k <= 12; ++k) {
        char name[32];
        snprintf(name, sizeof name, "IM%04d.dcm", k);
        CHECK(remove(path2(dir, name)) == 0);
    }
    CHECK_EQ(tt_volume_read(ctx, dir, NULL, &v), TT_ERR_INVALID);
    CHECK(strstr(tt_context_message(ctx), "single slice") != NULL);
    tt_read_options_default(&o);
    o.allow_single_slice = 1;
    CHECK_OK(ctx, tt_volume_read(ctx, dir, &o, &v));
    CHECK_EQ(v.dim[2], 1);

    /* the voxel limit holds before the pixels are read */
    if (fresh_series(ctx, "limit", 5, 0, dir, sizeof dir))
        return 1;
    tt_context_set_limit(ctx, TT_LIMIT_VOXELS, 24 * 20 * 11);
    CHECK_EQ(tt_volume_read(ctx, dir, NULL, &v), TT_ERR_LIMIT);
    tt_context_set_limit(ctx, TT_LIMIT_VOXELS, 2000000000ull);

    /* huge declared dimensions: Rows and Columns patched to 65535 in every file */
    if (fresh_series(ctx, "huge", 5, 0, dir, sizeof dir))
        return 1;
    for (int k = 1; k <= 12; ++k) {
        char name[32];
        snprintf(name, sizeof name, "IM%04d.dcm", k);
        size_t n = 0;
        unsigned char *buf = (unsigned char *)tt_test_read_file(path2(dir, name), &n);
        CHECK(buf != NULL);
        int patched = 0;
        for (size_t i = 0; i + 10 <= n; ++i)
            if (buf[i] == 0x28 && buf[i + 1] == 0 && (buf[i + 2] == 0x10 || buf[i + 2] == 0x11) &&
                buf[i + 3] == 0 && buf[i + 4] == 'U' && buf[i + 5] == 'S' && buf[i + 6] == 2 &&
                buf[i + 7] == 0) {
                buf[i + 8] = buf[i + 9] = 0xFF;
                ++patched;
            }
        CHECK_EQ(patched, 2);
        FILE *hf = fopen(path2(dir, name), "wb");
        CHECK(hf != NULL);
        CHECK(fwrite(buf, 1, n, hf) == n);
        fclose(hf);
        free(buf);
    }
    CHECK_EQ(tt_volume_read(ctx, dir, NULL, &v), TT_ERR_LIMIT);
    CHECK_MSG(strstr(tt_context_message(ctx), "65535 x 65535") != NULL, "%s",
              tt_context_message(ctx));

    /* nothing there */
    CHECK_EQ(tt_volume_read(ctx, path2(tt_test_tmpdir(), "does-not-exist"), NULL, &v), TT_ERR_IO);
    snprintf(dir, sizeof dir, "%.3900s/empty", tt_test_tmpdir());
    CHECK(mkdir(dir, 0777) == 0);
    CHECK_EQ(tt_volume_read(ctx, dir, NULL, &v), TT_ERR_NOT_FOUND);
    tt_volume_free(&v);
    tt_context_destroy(ctx);
    return 0;
}

TEST(read_huge_nifti_header)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_volume v;
    tt_volume_init(&v);
    size_t dim[3] = {4, 4, 4};
    double sp[3] = {1, 1, 1};
    CHECK_OK(ctx, tt_volume_alloc(ctx, &v, dim, NULL, sp, NULL));
    const char *p = path2(tt_test_tmpdir(), "huge.nii");
    CHECK_OK(ctx, tt_volume_write(ctx, &v, p));
    /* NIfTI-1: short dim[8] at byte 40; claim 30000^3 voxels */
    FILE *f = fopen(p, "r+b");
    CHECK(f != NULL);
    short d[4] = {3, 30000, 30000, 30000};
    CHECK(fseek(f, 40, SEEK_SET) == 0);
    CHECK(fwrite(d, sizeof d, 1, f) == 1);
    fclose(f);
    CHECK_EQ(tt_volume_read(ctx, p, NULL, &v), TT_ERR_LIMIT);
    CHECK(strstr(tt_context_message(ctx), "huge.nii") != NULL);
    CHECK(v.data != NULL); /* the old content is untouched */
    /* empty and garbage volume files */
    const char *e = path2(tt_test_tmpdir(), "empty.nii.gz");
    f = fopen(e, "wb");
    CHECK(f != NULL);
    fclose(f);
    CHECK_EQ(tt_volume_read(ctx, e, NULL, &v), TT_ERR_PARSE);
    const char *g = path2(tt_test_tmpdir(), "garbage.nrrd");
    f = fopen(g, "wb");
    CHECK(f != NULL);
    fputs("NRRD0004\ntype: float\ndimension: 3\nsizes: 100 100 100\nencoding: raw\n\nxx", f);
    fclose(f);
    CHECK(tt_volume_read(ctx, g, NULL, &v) != TT_OK);
    CHECK(strstr(tt_context_message(ctx), "garbage.nrrd") != NULL);
    tt_volume_free(&v);
    tt_context_destroy(ctx);
    return 0;
}

TEST(volume_file_round_trip)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_volume v, r;
    tt_volume_init(&v);
    tt_volume_init(&r);
    if (pattern_volume(ctx, &v, 9, 0.25f))
        return 1;
    const char *names[4] = {"v.nii.gz", "v.nii", "v.nrrd", "v.mha"};
    for (int i = 0; i < 4; ++i) {
        const char *p = path2(tt_test_tmpdir(), names[i]);
        CHECK_OK(ctx, tt_volume_write(ctx, &v, p));
        CHECK_OK(ctx, tt_volume_read(ctx, p, NULL, &r));
        if (same_volume(&v, &r, 1e-4, 0.0))
            return 1;
    }
    tt_volume_free(&v);
    tt_volume_free(&r);
    tt_context_destroy(ctx);
    return 0;
}

TEST(phantom_dicom_round_trip)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_phantom_options po;
    tt_phantom_options_default(&po);
    po.dim[0] = 120;
    po.dim[1] = 110;
    po.dim[2] = 50;
    po.spacing[0] = 0.7;
    po.spacing[1] = 0.8;
    po.spacing[2] = 1.9;
    po.r_max = 5;
    po.seed = 3;
    tt_phantom_oblique_direction(15, 25, -35, po.direction);
    tt_tree *t = NULL;
    tt_volume v, r;
    tt_volume_init(&v);
    tt_volume_init(&r);
    CHECK_OK(ctx, tt_phantom_tree(ctx, &po, &t));
    CHECK_OK(ctx, tt_phantom_volume(ctx, &po, t, &v));
    char a[4096], b[4096];
    snprintf(a, sizeof a, "%.3900s/a", tt_test_tmpdir());
    snprintf(b, sizeof b, "%.3900s/b", tt_test_tmpdir());
    tt_dicom_write_options o;
    tt_dicom_write_options_default(&o);
    o.reproducible = 1;
    o.uid_seed = 42;
    tt_volume_meta *w = NULL;
    CHECK_OK(ctx, tt_volume_write_dicom(ctx, &v, a, &o, &w));
    CHECK_EQ(w->instance_count, 50);
    CHECK_OK(ctx, tt_volume_read(ctx, a, NULL, &r));
    if (same_volume(&v, &r, 1e-3, 0.5 + 1e-3))
        return 1;
    CHECK(!r.meta->resampled);
    CHECK(strcmp(r.meta->series_uid, w->series_uid) == 0);
    CHECK(strcmp(r.meta->frame_of_reference_uid, w->frame_of_reference_uid) == 0);
    CHECK(strcmp(r.meta->sop_instance_uids + 7 * TT_UID_SIZE,
                 w->sop_instance_uids + 7 * TT_UID_SIZE) == 0);
    /* reproducible: the same seed writes the same bytes */
    CHECK_OK(ctx, tt_volume_write_dicom(ctx, &v, b, &o, NULL));
    size_t na = 0, nb = 0;
    char *fa = tt_test_read_file(path2(a, "IM0031.dcm"), &na);
    char *fb = tt_test_read_file(path2(b, "IM0031.dcm"), &nb);
    CHECK(fa && fb && na == nb && memcmp(fa, fb, na) == 0);
    free(fa);
    free(fb);
    /* an existing series is not overwritten unless asked */
    CHECK_EQ(tt_volume_write_dicom(ctx, &v, a, &o, NULL), TT_ERR_EXISTS);
    o.overwrite = 1;
    CHECK_OK(ctx, tt_volume_write_dicom(ctx, &v, a, &o, NULL));
    /* without reproducible, two writes get different UIDs */
    char c1[4096], c2[4096];
    snprintf(c1, sizeof c1, "%.3900s/c1", tt_test_tmpdir());
    snprintf(c2, sizeof c2, "%.3900s/c2", tt_test_tmpdir());
    tt_dicom_write_options_default(&o);
    tt_volume_meta *m1 = NULL, *m2 = NULL;
    CHECK_OK(ctx, tt_volume_write_dicom(ctx, &v, c1, &o, &m1));
    CHECK_OK(ctx, tt_volume_write_dicom(ctx, &v, c2, &o, &m2));
    CHECK(strcmp(m1->series_uid, m2->series_uid) != 0);
    CHECK(strcmp(m1->study_uid, m2->study_uid) != 0);
    tt_volume_meta_free(m1);
    tt_volume_meta_free(m2);
    /* UIDs are valid DICOM UIDs */
    char uid[TT_UID_SIZE];
    tt_dicom_uid(UINT64_MAX, "series", UINT64_MAX, uid);
    CHECK(strncmp(uid, "2.25.", 5) == 0 && strlen(uid) <= 64 && uid[5] != '0');
    for (const char *c = uid + 5; *c; ++c)
        CHECK(*c >= '0' && *c <= '9');
    tt_volume_meta_free(w);
    tt_volume_free(&v);
    tt_volume_free(&r);
    tt_tree_destroy(t);
    tt_context_destroy(ctx);
    return 0;
}

/* A series keeping slices `keep` (1-based file numbers) of a regular 48-slice
 * 1.5 mm series in tmp/<name>, and a duplicate of the first. */
static int sparse_series(tt_context *ctx, const char *name, const int *keep, size_t nkeep,
                         char *dir, size_t cap)
{
    snprintf(dir, cap, "%.3900s/%.150s", tt_test_tmpdir(), name);
    tt_volume v;
    tt_volume_init(&v);
    if (pattern_volume(ctx, &v, 48, 0) || write_series(ctx, &v, dir, 9, "CT"))
        return 1;
    tt_volume_free(&v);
    for (int k = 1; k <= 48; ++k) {
        int kept = 0;
        for (size_t i = 0; i < nkeep; ++i)
            kept |= keep[i] == k;
        char file[32];
        snprintf(file, sizeof file, "IM%04d.dcm", k);
        if (!kept && remove(path2(dir, file)) != 0)
            return 1;
    }
    char first[32];
    snprintf(first, sizeof first, "IM%04d.dcm", keep[0]);
    return copy_file(path2(dir, first), path2(dir, "copy.dcm"), (size_t)-1) != 0;
}

/* The gap rule against the series' own typical (median) step: a gap of up
 * to 2.5 typical steps (one missing slice) is resampled, a wider one is
 * refused naming the gap and the files around it.  The shape of the study
 * that was interpolated before: few slices far apart (the median step itself
 * large), gaps of 3 of those steps, a duplicate dropped. */
TEST(read_sparse_series_gap_rule)
{
    tt_context *ctx = tt_context_create(NULL);
    char dir[4096];
    tt_volume v;
    tt_volume_init(&v);
    /* steps 4.5 mm (every third slice), gaps of 13.5 mm = 3 typical steps
     * (two missing slices; the study in the issue: 115 mm gaps, 3.4 steps) */
    static const int wide[] = {1, 4, 7, 10, 19, 22, 25, 34, 37, 40};
    CHECK(!sparse_series(ctx, "wide", wide, 10, dir, sizeof dir));
    tt_status st = tt_volume_read(ctx, dir, NULL, &v);
    printf("%s\n", tt_context_message(ctx));
    CHECK_EQ(st, TT_ERR_INVALID);
    CHECK_MSG((strstr(tt_context_message(ctx), "gap of 13.50 mm between IM0010.dcm and IM0019.dcm") ||
               strstr(tt_context_message(ctx), "gap of 13.50 mm between IM0025.dcm and IM0034.dcm")) &&
                  strstr(tt_context_message(ctx), "3.0 times the usual step of 4.50 mm"),
              "%s", tt_context_message(ctx));
    CHECK(v.data == NULL);
    /* one missing slice at that step (a 9 mm gap = 2 typical steps): resampled */
    static const int one[] = {1, 4, 7, 10, 16, 19, 22, 25, 28, 31};
    CHECK(!sparse_series(ctx, "one", one, 10, dir, sizeof dir));
    tt_clear_warnings(ctx);
    CHECK_OK(ctx, tt_volume_read(ctx, dir, NULL, &v));
    CHECK(v.meta->resampled);
    CHECK(has_warning(ctx, "uneven"));
    CHECK_NEAR(v.spacing[2], 4.5, 1e-6);
    tt_volume_free(&v);
    tt_context_destroy(ctx);
    return 0;
}
