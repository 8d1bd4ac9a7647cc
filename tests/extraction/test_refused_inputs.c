/* Files that are not what their name says, and headers without their data:
 * refused with a message naming the file and the problem in plain words (no
 * library source paths, no addresses), before anything is allocated. */
#include "tt_test.h"

#include "tubetree/extraction.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

static const unsigned char png[] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n', 0, 0, 0, 13,
                                    'I', 'H', 'D', 'R', 0, 0, 0, 4, 0, 0, 0, 4, 8, 0, 0, 0, 0};

/* Read path: the status must be `want` and the message must name the file,
 * hold `has` (may be NULL) and no source path or address. */
static int refused(const char *path, tt_status want, const char *has)
{
    tt_context *ctx = tt_context_create(NULL);
    tt_volume v;
    tt_volume_init(&v);
    tt_status st = tt_volume_read(ctx, path, NULL, &v);
    const char *m = tt_context_message(ctx);
    int bad = 0;
    if (st != want)
        fprintf(stderr, "%s: status %s, not %s: %s\n", path, tt_status_name(st),
                tt_status_name(want), m), bad = 1;
    else if (!strstr(m, path))
        fprintf(stderr, "the message does not name the file: %s\n", m), bad = 1;
    else if (strstr(m, "/usr/") || strstr(m, "0x") || strstr(m, ".cxx"))
        fprintf(stderr, "a library source path or address in: %s\n", m), bad = 1;
    else if (has && !strstr(m, has))
        fprintf(stderr, "'%s' not in: %s\n", has, m), bad = 1;
    else
        printf("%s -> %s: %s\n", path, tt_status_name(st), m);
    if (v.data)
        fprintf(stderr, "voxels returned\n"), bad = 1;
    tt_volume_free(&v);
    tt_context_destroy(ctx);
    return bad;
}

TEST(volume_file_not_what_its_name_says)
{
    const char *a = tt_test_tmp("scan.nii.gz"), *b = tt_test_tmp("scan.nii"),
               *c = tt_test_tmp("scan.nrrd"), *d = tt_test_tmp("scan.mha");
    CHECK(tt_test_write_file(a, png, sizeof png));
    CHECK(tt_test_write_file(b, png, sizeof png));
    CHECK(tt_test_write_text(c, "this is not a NRRD header\n"));
    CHECK(tt_test_write_file(d, png, sizeof png));
    CHECK(!refused(a, TT_ERR_PARSE, "it is a PNG image"));
    CHECK(!refused(b, TT_ERR_PARSE, "it is a PNG image"));
    CHECK(!refused(c, TT_ERR_PARSE, "not a NRRD file"));
    CHECK(!refused(d, TT_ERR_PARSE, "not a MetaImage file"));
    /* each lists the formats that are read */
    CHECK(!refused(a, TT_ERR_PARSE, "NRRD (.nrrd, .nhdr)"));
    return 0;
}

TEST(volume_header_without_data_refused_before_allocation)
{
    /* 4000^3 voxels and no data: the voxel limit, from the header */
    const char *huge = tt_test_tmp("huge.mha");
    CHECK(tt_test_write_text(huge, "ObjectType = Image\nNDims = 3\nDimSize = 4000 4000 4000\n"
                                   "ElementType = MET_SHORT\nElementDataFile = LOCAL\n"));
    CHECK(!refused(huge, TT_ERR_LIMIT, "voxel limit"));
    /* within the limit but no data: refused from the header, not read as zeros */
    const char *none = tt_test_tmp("nodata.mha");
    CHECK(tt_test_write_text(none, "ObjectType = Image\nNDims = 3\nDimSize = 100 100 50\n"
                                   "ElementType = MET_SHORT\nElementDataFile = LOCAL\n"));
    CHECK(!refused(none, TT_ERR_PARSE, "declares 1000000 bytes of voxel data"));
    const char *mhd = tt_test_tmp("detached.mhd");
    CHECK(tt_test_write_text(mhd, "ObjectType = Image\nNDims = 3\nDimSize = 10 10 10\n"
                                  "ElementType = MET_SHORT\nElementDataFile = gone.raw\n"));
    CHECK(!refused(mhd, TT_ERR_IO, "gone.raw"));
    /* an NRRD header that contradicts itself */
    const char *nrrd = tt_test_tmp("bad.nrrd");
    CHECK(tt_test_write_text(nrrd, "NRRD0004\ntype: short\ndimension: 3\nsizes: 10 10\n"
                                   "encoding: raw\n\n"));
    CHECK(!refused(nrrd, TT_ERR_PARSE, "dimension is 3"));
    /* a truncated NIfTI, plain and compressed */
    tt_context *ctx = tt_context_create(NULL);
    tt_volume v;
    tt_volume_init(&v);
    size_t dim[3] = {64, 64, 32};
    double o[3] = {0, 0, 0}, sp[3] = {1, 1, 1}, dir[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    CHECK_OK(ctx, tt_volume_alloc(ctx, &v, dim, o, sp, dir));
    for (size_t i = 0; i < 64 * 64 * 32; i++)
        v.data[i] = (float)(i * 2654435761u % 1000u);
    const char *nii = tt_test_tmp("full.nii"), *gz = tt_test_tmp("full.nii.gz");
    CHECK_OK(ctx, tt_volume_write(ctx, &v, nii));
    CHECK_OK(ctx, tt_volume_write(ctx, &v, gz));
    tt_volume_free(&v);
    tt_context_destroy(ctx);
    size_t n = 0, ngz = 0;
    char *all = tt_test_read_file(nii, &n), *allgz = tt_test_read_file(gz, &ngz);
    CHECK(all && allgz && n > 1000 && ngz > 400);
    const char *cut = tt_test_tmp("cut.nii"), *cutgz = tt_test_tmp("cut.nii.gz");
    CHECK(tt_test_write_file(cut, all, n / 2));
    CHECK(tt_test_write_file(cutgz, allgz, 200));
    const char *cutgz2 = tt_test_tmp("cut2.nii.gz"); /* passes the ratio bound: inflated */
    CHECK(tt_test_write_file(cutgz2, allgz, ngz * 2 / 3));
    free(all);
    free(allgz);
    CHECK(!refused(cut, TT_ERR_PARSE, "only"));
    CHECK(!refused(cutgz, TT_ERR_PARSE, NULL));
    CHECK(!refused(cutgz2, TT_ERR_PARSE, "inflates to only"));
    return 0;
}
