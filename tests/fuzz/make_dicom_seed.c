/* Writes the DICOM seed of fuzz_dicom: a valid 8x8x3 CT series (the DICOM
 * writer, reproducible UIDs) as one file, slices separated by fuzz_dicom's
 * separator.  Usage: make_dicom_seed OUT [MODALITY]   (run once; the seed is
 * committed in tests/fuzz/corpus/dicom). */
#define _XOPEN_SOURCE 700
#include "tubetree/extraction.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

int main(int argc, char **argv)
{
    if (argc < 2)
        return 1;
    tt_context *ctx = tt_context_create(NULL);
    tt_volume v;
    tt_volume_init(&v);
    size_t dim[3] = {8, 8, 3};
    double origin[3] = {-10, 20, -5}, sp[3] = {0.7, 0.7, 1.25};
    if (tt_volume_alloc(ctx, &v, dim, origin, sp, NULL))
        return 1;
    for (size_t i = 0; i < tt_volume_voxel_count(&v); i++)
        v.data[i] = (float)((i * 37) % 900) - 200;
    char dir[] = "/tmp/tt-dicom-seed-XXXXXX";
    if (!mkdtemp(dir))
        return 1;
    char sub[64];
    snprintf(sub, sizeof sub, "%s/s", dir);
    tt_dicom_write_options o;
    tt_dicom_write_options_default(&o);
    o.reproducible = 1;
    o.uid_seed = 7;
    o.modality = argc > 2 ? argv[2] : "CT";
    if (tt_volume_write_dicom(ctx, &v, sub, &o, NULL)) {
        fprintf(stderr, "%s\n", tt_context_message(ctx));
        return 1;
    }
    FILE *out = fopen(argv[1], "wb");
    for (int k = 1; out && k <= 3; k++) {
        char p[128];
        snprintf(p, sizeof p, "%s/IM%04d.dcm", sub, k);
        FILE *f = fopen(p, "rb");
        if (!f)
            return 1;
        char buf[65536];
        size_t n = fread(buf, 1, sizeof buf, f);
        fclose(f);
        if (k > 1)
            fwrite("\n--TTF--", 1, 8, out);
        fwrite(buf, 1, n, out);
        remove(p);
    }
    rmdir(sub);
    rmdir(dir);
    if (!out || fclose(out))
        return 1;
    tt_volume_free(&v);
    tt_context_destroy(ctx);
    return 0;
}
