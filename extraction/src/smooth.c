/* Small separable Gaussian (FIR, radius ceil(3 sigma) per axis) for the
 * light noise smoothing before region growing (extract_internal.h).  Own C
 * rather than ITK's recursive Gaussian: for sigma of half a voxel a 3- or
 * 5-tap kernel does the job at memory speed (ITK's took 24 s on 78 M voxels). */
#include "extract_internal.h"

#include <math.h>
#include <string.h>

tt_status tt_smooth_(tt_context *ctx, const tt_grid_ *g, float *f, double sigma_mm)
{
    const size_t nx = g->dim[0], ny = g->dim[1], nz = g->dim[2];
    size_t longest = nx > ny ? (nx > nz ? nx : nz) : (ny > nz ? ny : nz);
    float *line = tt_alloc(ctx, (longest + 64) * sizeof *line);
    if (!line)
        return tt_error(ctx, TT_ERR_NOMEM, "centerline smoothing: out of memory");
    for (int a = 0; a < 3; ++a) {
        double s = sigma_mm / g->spacing[a];
        if (s < 0.2 || g->dim[a] < 2)
            continue;
        int r = (int)tt_ceil_tol_(3.0 * s);
        if (r > 31)
            r = 31;
        float w[63];
        double sum = 0;
        for (int k = -r; k <= r; ++k)
            sum += w[k + r] = (float)exp(-0.5 * k * k / (s * s));
        for (int k = 0; k <= 2 * r; ++k)
            w[k] = (float)(w[k] / sum);
        size_t len = g->dim[a];
        size_t stride = a == 0 ? 1 : a == 1 ? nx : nx * ny;
        size_t lines = tt_grid_count_(g) / len;
        for (size_t l = 0; l < lines; ++l) {
            size_t base;
            if (a == 0)
                base = l * nx;
            else if (a == 1)
                base = (l % nx) + (l / nx) * nx * ny;
            else
                base = l;
            float *p = f + base;
            for (size_t i = 0; i < len; ++i)
                line[i] = p[i * stride];
            for (size_t i = 0; i < len; ++i) {
                double acc = 0;
                for (int k = -r; k <= r; ++k) {
                    long j = (long)i + k;
                    if (j < 0)
                        j = 0; /* replicate the border */
                    else if (j >= (long)len)
                        j = (long)len - 1;
                    acc += w[k + r] * line[j];
                }
                p[i * stride] = (float)acc;
            }
        }
    }
    tt_free(ctx, line);
    return TT_OK;
}
