/* The phantom's kinds (extraction.h, tt_phantom_kind): a contrast CT (the
 * default), a CT without contrast, an MR angiogram in arbitrary units with a
 * smooth bias field and bright fat.  The volume carries the modality its
 * DICOM series would (CT or MR), as a scanner's study does. */
#include "tubetree/extraction.h"

#include <math.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif
#include <string.h>

void tt_phantom_options_kind(tt_phantom_options *o, int kind)
{
    o->kind = kind;
    if (kind == TT_PHANTOM_CT_PLAIN) {
        o->vessel_hu = 40.0; /* unenhanced blood below soft tissue */
        o->tissue_hu = 55.0;
        o->bone_hu = 1000.0;
    } else if (kind == TT_PHANTOM_MR) {
        double scale = (900.0 - 200.0) / (350.0 - 60.0);
        o->vessel_hu = 900.0;
        o->tissue_hu = 200.0;
        o->bone_hu = 50.0; /* cortical bone gives little signal */
        o->noise_sigma *= scale;
        o->fat_value = 700.0;
    } else {
        o->vessel_hu = 350.0;
        o->tissue_hu = 60.0;
        o->bone_hu = 1000.0;
    }
}

/* MR, before the noise: multiply by a smooth bias field across the volume
 * and put bright fat in a 3 mm shell 2 mm outside the ball that holds the
 * tree (like subcutaneous fat in TOF). */
void tt_phantom_kind_voxels_(const tt_phantom_options *o, tt_volume *v)
{
    if (o->kind != TT_PHANTOM_MR)
        return;
    double half[3], R = INFINITY;
    for (int a = 0; a < 3; ++a) {
        half[a] = 0.5 * (double)(v->dim[a] ? v->dim[a] - 1 : 0) * v->spacing[a];
        R = fmin(R, half[a]);
    }
    for (size_t z = 0; z < v->dim[2]; ++z)
        for (size_t y = 0; y < v->dim[1]; ++y)
            for (size_t x = 0; x < v->dim[0]; ++x) {
                double u[3] = {(double)x * v->spacing[0] - half[0],
                               (double)y * v->spacing[1] - half[1],
                               (double)z * v->spacing[2] - half[2]};
                double r = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
                float *q = &TT_VOXEL(v, x, y, z);
                if (o->fat_value > 0 && r > R + 2.0 && r < R + 5.0)
                    *q = (float)o->fat_value;
                double b = 1.0 + o->bias * (0.6 * sin(0.5 * M_PI * u[0] / fmax(half[0], 1e-9)) +
                                            0.4 * u[2] / fmax(half[2], 1e-9));
                *q *= (float)b;
            }
}

/* After the noise: MR magnitudes are not negative; the modality goes with
 * the volume. */
tt_status tt_phantom_kind_finish_(tt_context *ctx, const tt_phantom_options *o, tt_volume *v)
{
    size_t n = tt_volume_voxel_count(v);
    if (o->kind == TT_PHANTOM_MR)
        for (size_t i = 0; i < n; ++i)
            v->data[i] = fabsf(v->data[i]);
    tt_volume_meta *m = NULL;
    tt_status st = tt_volume_meta_create(ctx, &m);
    if (st)
        return st;
    strcpy(m->modality, o->kind == TT_PHANTOM_MR ? "MR" : "CT");
    tt_volume_meta_free(v->meta);
    v->meta = m;
    return TT_OK;
}
