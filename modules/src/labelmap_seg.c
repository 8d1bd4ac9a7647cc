/* The labelmap DICOM Segmentation (SOP class 1.2.840.10008.5.1.4.1.1.66.4,
 * BINARY): a mask on a volume's grid as one frame per slice, in the CT's
 * Study and Frame of Reference, each frame derived from its CT slice.
 * Here: checks, geometry per frame, bit packing, identity (seg_identity.h),
 * the temporary file and the rename; GDCM writes it (gdcm_seg.cxx). */
#include "tubetree/modules.h"

#include "gdcm_seg.h"
#include "seg_identity.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

/* Unit column c of the grid's direction matrix into u[3]; 0 if zero length. */
static int axis(const tt_volume *g, int c, double u[3])
{
    double n = 0;
    for (int r = 0; r < 3; r++)
        n += g->direction[3 * r + c] * g->direction[3 * r + c];
    n = sqrt(n);
    if (!(n > 0))
        return 0;
    for (int r = 0; r < 3; r++)
        u[r] = g->direction[3 * r + c] / n;
    return 1;
}

/* The source's slices as frame sources: only when slice k of the grid is
 * the source's instance k (not resampled, one instance per slice). */
static const char *frame_sources(const tt_volume *grid, const tt_volume_meta *s)
{
    if (!s || !s->study_uid[0] || !s->frame_of_reference_uid[0] || !s->sop_instance_uids ||
        s->resampled || s->instance_count != grid->dim[2])
        return NULL;
    return s->sop_instance_uids;
}

tt_status tt_write_labelmap_segmentation(tt_context *ctx, const tt_volume *grid,
                                         const uint8_t *mask, const tt_volume_meta *source,
                                         const tt_seg_options *opt, const char *path)
{
    tt_seg_options def;
    if (!opt) {
        tt_seg_options_default(&def);
        def.series_description = "tubetree vessel labelmap";
        opt = &def;
    }
    if (!path || !*path || !grid || !mask || tt_volume_voxel_count(grid) == 0)
        return tt_error(ctx, TT_ERR_USAGE, "labelmap segmentation: no path, grid or mask");
    const size_t cols = grid->dim[0], rows = grid->dim[1], frames = grid->dim[2];
    if (rows > 65535 || cols > 65535)
        return tt_error(ctx, TT_ERR_LIMIT, "%s: %zu x %zu pixels per slice do not fit DICOM's "
                        "16-bit rows and columns", path, cols, rows);
    double u[3][3];
    for (int c = 0; c < 3; c++)
        if (!axis(grid, c, u[c]))
            return tt_error(ctx, TT_ERR_INVALID, "%s: the grid's direction matrix is singular", path);
    const size_t n = rows * cols * frames, bytes = (n + 7) / 8;
    if ((uint64_t)bytes > tt_context_limit(ctx, TT_LIMIT_OUTPUT_BYTES))
        return tt_error(ctx, TT_ERR_LIMIT, "%s: %zu bytes exceed the output limit", path, bytes);
    uint8_t *bits = tt_calloc(ctx, bytes, 1);
    double *pos = tt_calloc(ctx, 3 * frames, sizeof *pos);
    char *tmp = NULL;
    tt_status st = TT_OK;
    if (!bits || !pos) {
        st = tt_error(ctx, TT_ERR_NOMEM, "%s: out of memory for %zu voxels", path, n);
        goto done;
    }
    /* frame k = slice k; pixel (row j, column i) = voxel (i, j, k): the
     * voxel order, so bit v of the stream is voxel v */
    for (size_t v = 0; v < n; v++)
        if (mask[v])
            bits[v >> 3] |= (uint8_t)(1u << (v & 7));
    for (size_t k = 0; k < frames; k++) {
        double ijk[3] = {0, 0, (double)k};
        tt_volume_index_to_lps(grid, ijk, pos + 3 * k);
    }
    tt_gdcm_seg_input id_in;
    memset(&id_in, 0, sizeof id_in);
    tt_seg_identity_ id;
    const tt_seg_digest_part_ parts[] = {{bits, bytes}, {grid->dim, sizeof grid->dim},
                                         {grid->origin, sizeof grid->origin},
                                         {grid->spacing, sizeof grid->spacing},
                                         {grid->direction, sizeof grid->direction}};
    tt_seg_identity_fill_(ctx, source, opt, "labelmap", parts, 5, "tubetree vessel labelmap", path,
                          &id, &id_in);
    tt_gdcm_labelseg_input in;
    memset(&in, 0, sizeof in);
    in.id = &id_in;
    in.bits = bits;
    in.rows = rows;
    in.columns = cols;
    in.frames = frames;
    in.pixel_spacing[0] = grid->spacing[1]; /* between rows: along index axis j */
    in.pixel_spacing[1] = grid->spacing[0];
    in.slice_thickness = grid->spacing[2];
    for (int r = 0; r < 3; r++) {
        in.orientation[r] = u[0][r];     /* along a row: index i */
        in.orientation[3 + r] = u[1][r]; /* down a column: index j */
    }
    in.positions = pos;
    in.dimension_uid = id.dimension_uid;
    in.frame_sources = id_in.source_instance_count ? frame_sources(grid, source) : NULL;
    if ((st = tt_temp_path(ctx, path, &tmp)))
        goto done;
    char err[512] = "";
    if (tt_gdcm_write_labelmap_seg(&in, tmp, err, sizeof err) != 0) {
        remove(tmp);
        st = tt_error(ctx, TT_ERR_IO, "%s: %s", path, err[0] ? err : "GDCM failed");
        goto done;
    }
    st = tt_rename_into_place(ctx, tmp, path);
done:
    tt_free(ctx, tmp);
    tt_free(ctx, bits);
    tt_free(ctx, pos);
    return st;
}

/* Frame f's slice index on grid g, or -1 when the frame is not one of its
 * planes (orientation and in-plane origin must agree within 1e-3 voxel). */
static long frame_slice(const tt_volume *g, const tt_gdcm_labelseg_read *r, size_t f)
{
    double ijk[3];
    if (!tt_volume_lps_to_index(g, r->positions + 3 * f, ijk))
        return -1;
    double k = floor(ijk[2] + 0.5);
    if (fabs(ijk[0]) > 1e-3 || fabs(ijk[1]) > 1e-3 || fabs(ijk[2] - k) > 1e-3 || k < 0 ||
        k >= (double)g->dim[2])
        return -1;
    return (long)k;
}

tt_status tt_read_labelmap_segmentation(tt_context *ctx, const char *path, const tt_volume *grid,
                                        uint8_t **mask, tt_seg_info *info)
{
    *mask = NULL;
    if (!path || !grid || tt_volume_voxel_count(grid) == 0)
        return tt_error(ctx, TT_ERR_USAGE, "tt_read_labelmap_segmentation: no path or grid");
    tt_gdcm_labelseg_read r;
    char err[512] = "";
    if (tt_gdcm_read_labelmap_seg(ctx, path, &r, err, sizeof err) != 0)
        return tt_error(ctx, TT_ERR_PARSE, "%s: %s", path, err);
    tt_status st = TT_OK;
    const size_t plane = r.rows * r.columns;
    uint8_t *m = NULL;
    double u[2][3];
    if (strcmp(r.segmentation_type, "BINARY") != 0 || r.bits_allocated != 1) {
        st = tt_error(ctx, TT_ERR_UNSUPPORTED, "%s: a %s segmentation with %u bits per pixel "
                      "(only BINARY, 1 bit, is read)", path, r.segmentation_type, r.bits_allocated);
        goto done;
    }
    if (r.columns != grid->dim[0] || r.rows != grid->dim[1] ||
        r.bytes < (plane * r.frames + 7) / 8 || !axis(grid, 0, u[0]) || !axis(grid, 1, u[1])) {
        st = tt_error(ctx, TT_ERR_INVALID, "%s: %zu x %zu frames do not match the grid's "
                      "%zu x %zu slices", path, r.columns, r.rows, grid->dim[0], grid->dim[1]);
        goto done;
    }
    for (int a = 0; a < 2; a++)
        for (int c = 0; c < 3; c++)
            if (fabs(r.orientation[3 * a + c] - u[a][c]) > 1e-4) {
                st = tt_error(ctx, TT_ERR_INVALID, "%s: the frames' orientation is not the grid's",
                              path);
                goto done;
            }
    if (!(m = tt_calloc(ctx, plane * grid->dim[2], 1))) {
        st = tt_error(ctx, TT_ERR_NOMEM, "%s: out of memory", path);
        goto done;
    }
    for (size_t f = 0; f < r.frames; f++) {
        long k = frame_slice(grid, &r, f);
        if (k < 0) {
            st = tt_error(ctx, TT_ERR_INVALID, "%s: frame %zu does not lie on a slice of the grid",
                          path, f + 1);
            goto done;
        }
        for (size_t p = 0, b = f * plane; p < plane; p++, b++)
            if (r.bits[b >> 3] >> (b & 7) & 1u)
                m[(size_t)k * plane + p] = 1; /* several segments: their union */
    }
    if (info) {
        memset(info, 0, sizeof *info);
        memcpy(info->sop_class_uid, r.sop_class_uid, 65);
        memcpy(info->sop_instance_uid, r.sop_instance_uid, 65);
        memcpy(info->series_uid, r.series_uid, 65);
        memcpy(info->study_uid, r.study_uid, 65);
        memcpy(info->frame_of_reference_uid, r.frame_of_reference_uid, 65);
        memcpy(info->referenced_series_uid, r.referenced_series_uid, 65);
        info->referenced_instances = r.referenced_instances;
        memcpy(info->label, r.label, 65);
        memcpy(info->transfer_syntax, r.transfer_syntax, 65);
    }
    *mask = m;
    m = NULL;
done:
    tt_free(ctx, m);
    tt_free(ctx, r.bits);
    tt_free(ctx, r.positions);
    return st;
}
