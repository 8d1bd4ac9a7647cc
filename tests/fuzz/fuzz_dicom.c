/* A DICOM directory of mutated files -> tt_volume_read.  The input is one
 * or more files separated by the 8 bytes "\n--TTF--" (at most 4 files): the
 * seeds are a small valid series (3 slices of 8x8) with that separator, so
 * mutations hit the headers, the pixel data and the series as a whole. */
#include "fuzz_util.h"
#include "tubetree/extraction.h"

#define SEP "\n--TTF--"
#define SEP_LEN 8

static const uint8_t *find_sep(const uint8_t *p, const uint8_t *end)
{
    for (; p + SEP_LEN <= end; p++)
        if (*p == '\n' && !memcmp(p, SEP, SEP_LEN))
            return p;
    return end;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char dir[600];
    static int serial;
    snprintf(dir, sizeof dir, "%s/series-%d", fuzz_dir(), serial++);
    char cmd[700];
    snprintf(cmd, sizeof cmd, "mkdir -p '%s'", dir);
    if (system(cmd))
        abort();
    const uint8_t *p = data, *end = data + size;
    char names[4][700];
    int files = 0;
    while (files < 4) {
        const uint8_t *q = find_sep(p, end);
        snprintf(names[files], sizeof names[files], "%s/IM%04d.dcm", dir, files + 1);
        FILE *f = fopen(names[files], "wb");
        if (!f || (q > p && fwrite(p, 1, (size_t)(q - p), f) != (size_t)(q - p)))
            abort();
        fclose(f);
        files++;
        if (q == end)
            break;
        p = q + SEP_LEN;
    }
    tt_context *ctx = tt_context_create(NULL);
    tt_context_set_limit(ctx, TT_LIMIT_VOXELS, 1u << 22);
    tt_read_options o;
    tt_read_options_default(&o);
    o.allow_single_slice = 1;
    o.any_modality = 1;
    tt_volume v;
    tt_volume_init(&v);
    tt_status st = tt_volume_read(ctx, dir, &o, &v);
    if (st == TT_OK) {
        FUZZ_ASSERT(v.data && tt_volume_voxel_count(&v) > 0, "TT_OK without voxels");
        FUZZ_ASSERT(tt_volume_voxel_count(&v) <= (1u << 22), "voxel limit");
    } else {
        FUZZ_ASSERT(tt_context_message(ctx)[0], "error %d without a message", (int)st);
    }
    tt_volume_free(&v);
    tt_context_destroy(ctx);
    for (int k = 0; k < files; k++)
        remove(names[k]);
    rmdir(dir);
    return 0;
}
