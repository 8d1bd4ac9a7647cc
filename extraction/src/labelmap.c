/* Segmentations in: what a volume holds (an image, or a label image), and
 * the binary mask of a segmentation (a label of a label image, or the inside
 * of a level set).  extraction.h, "Segmentations". */
#include "tubetree/extraction.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

/* Insert x into the ascending set v[*n] (capacity cap); returns 0 when the
 * set would grow past cap. */
static int set_add(double *v, size_t *n, size_t cap, double x)
{
    size_t lo = 0, hi = *n;
    while (lo < hi) {
        size_t mid = (lo + hi) / 2;
        if (v[mid] < x)
            lo = mid + 1;
        else
            hi = mid;
    }
    if (lo < *n && v[lo] == x)
        return 1;
    if (*n == cap)
        return 0;
    memmove(v + lo + 1, v + lo, (*n - lo) * sizeof *v);
    v[lo] = x;
    (*n)++;
    return 1;
}

tt_input_kind tt_volume_guess_kind(const tt_volume *vol, double *labels, size_t cap,
                                   size_t *count)
{
    double seen[TT_LABELMAP_MAX_VALUES + 1];
    size_t n = 0, total = vol && vol->data ? tt_volume_voxel_count(vol) : 0;
    if (count)
        *count = 0;
    for (size_t i = 0; i < total; i++) {
        float x = vol->data[i];
        if (!isfinite(x) || x != floorf(x) || !set_add(seen, &n, TT_LABELMAP_MAX_VALUES, x))
            return TT_INPUT_IMAGE;
    }
    /* a label image has a background (0) and at least one label */
    size_t zero = n;
    for (size_t k = 0; k < n; k++)
        if (seen[k] == 0.0)
            zero = k;
    if (n < 2 || zero == n)
        return TT_INPUT_IMAGE;
    size_t out = 0;
    for (size_t k = 0; k < n; k++)
        if (k != zero) {
            if (labels && out < cap)
                labels[out] = seen[k];
            out++;
        }
    if (count)
        *count = out;
    return TT_INPUT_LABELMAP;
}

const char *tt_input_kind_name(tt_input_kind kind)
{
    switch (kind) {
    case TT_INPUT_IMAGE: return "image";
    case TT_INPUT_LABELMAP: return "labelmap";
    case TT_INPUT_LEVELSET: return "levelset";
    default: return "auto";
    }
}

tt_status tt_volume_mask(tt_context *ctx, const tt_volume *vol, tt_input_kind kind, int label,
                         uint8_t **mask, size_t *inside)
{
    *mask = NULL;
    if (inside)
        *inside = 0;
    const char *src = vol && vol->meta && vol->meta->source_path ? vol->meta->source_path : "volume";
    if (!vol || !vol->data)
        return tt_error(ctx, TT_ERR_USAGE, "tt_volume_mask: no voxels");
    if (kind != TT_INPUT_LABELMAP && kind != TT_INPUT_LEVELSET)
        return tt_error(ctx, TT_ERR_USAGE, "tt_volume_mask: kind %s is not a segmentation",
                        tt_input_kind_name(kind));
    if (label < 0)
        return tt_error(ctx, TT_ERR_USAGE, "%s: label %d is negative", src, label);
    size_t n = tt_volume_voxel_count(vol), in = 0;
    uint8_t *m = tt_alloc(ctx, n ? n : 1);
    if (!m)
        return tt_error(ctx, TT_ERR_NOMEM, "%s: out of memory for a mask of %zu voxels", src, n);
    for (size_t i = 0; i < n; i++) {
        float x = vol->data[i];
        int v = kind == TT_INPUT_LEVELSET ? x < 0.0f : label ? x == (float)label : x != 0.0f && isfinite(x);
        m[i] = (uint8_t)v;
        in += (size_t)v;
    }
    if (in == 0) {
        tt_free(ctx, m);
        if (kind == TT_INPUT_LEVELSET)
            return tt_error(ctx, TT_ERR_NOT_FOUND,
                            "%s: the level set has no voxel inside (no negative value)", src);
        double labels[8];
        size_t count = 0;
        char list[160] = "";
        if (tt_volume_guess_kind(vol, labels, 8, &count) == TT_INPUT_LABELMAP) {
            size_t used = 0;
            for (size_t k = 0; k < count && k < 8 && used + 16 < sizeof list; k++)
                used += (size_t)snprintf(list + used, sizeof list - used, "%s%g", k ? ", " : "",
                                         labels[k]);
            if (count > 8 && used + 8 < sizeof list)
                snprintf(list + used, sizeof list - used, ", ...");
        }
        if (label)
            return tt_error(ctx, TT_ERR_NOT_FOUND, "%s: no voxel has label %d (labels present: %s)",
                            src, label, list[0] ? list : "none");
        return tt_error(ctx, TT_ERR_NOT_FOUND, "%s: the segmentation is empty (every voxel is 0)",
                        src);
    }
    *mask = m;
    if (inside)
        *inside = in;
    return TT_OK;
}
