/* From DICOM files to one regular CT volume: group the files into series,
 * choose one, order its slices along the slice normal, check that they form
 * a regular grid, and resample in physical space when they do not (gantry
 * tilt = a sheared stack, uneven steps, missing or duplicate slices).  GDCM
 * only reads headers and pixels (itk_io.cxx); every decision is here. */
#define _POSIX_C_SOURCE 200809L
#include "dicom_series.h"

#include "dicom_precheck.h"
#include "itk_io.h"

#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#define KEY_MAX 640
/* The gap rule, against the series' own typical step (the median step along
 * the normal): a gap of up to GAP_FACTOR typical steps — one missing slice
 * (2 steps) with room for uneven steps — is resampled; a wider one means
 * slices are missing and is refused rather than invented. */
#define GAP_FACTOR 2.5

typedef struct group {
    uint64_t hash; /* of its key (group_key of its first file) */
    size_t count;
    size_t first;  /* index of its first file */
} group;

typedef struct slice {
    size_t file; /* index into the header array (paths are sorted: file order = name order) */
    double d;    /* position along the slice normal, mm */
    long inst;   /* Instance Number */
} slice;

static const char *base_name(const char *p)
{
    const char *s = strrchr(p, '/');
    return s ? s + 1 : p;
}

static int is_image(const tt_itk_dicom_header *h) { return h->parsed && h->rows > 0 && h->cols > 0; }

static int same_text_ci(const char *a, const char *b)
{
    for (; *a && *b; ++a, ++b)
        if (tolower((unsigned char)*a) != tolower((unsigned char)*b))
            return 0;
    return *a == *b;
}

/* The series a file belongs to: its SeriesInstanceUID, or when that is
 * blank, the other keys that tell series apart. */
static void group_key(const tt_itk_dicom_header *h, char *key)
{
    if (h->series_uid[0])
        snprintf(key, KEY_MAX, "%s", h->series_uid);
    else
        snprintf(key, KEY_MAX, "(blank)|%s|%s|%s|%s|%s|%ux%u|%.3f %.3f %.3f %.3f %.3f %.3f",
                 h->study_uid, h->frame_uid, h->modality, h->series_number,
                 h->series_description, h->cols, h->rows, h->iop[0], h->iop[1], h->iop[2],
                 h->iop[3], h->iop[4], h->iop[5]);
}

static uint64_t key_hash(const char *k)
{
    uint64_t h = 1469598103934665603ull; /* FNV-1a */
    for (; *k; ++k)
        h = (h ^ (unsigned char)*k) * 1099511628211ull;
    return h;
}

static const char *series_label(const tt_itk_dicom_header *h)
{
    return h->series_uid[0] ? h->series_uid : "(blank SeriesInstanceUID)";
}

static double dot3(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

static int normalize3(double a[3])
{
    double n = sqrt(dot3(a, a));
    if (!(n > 1e-9))
        return 0;
    a[0] /= n;
    a[1] /= n;
    a[2] /= n;
    return 1;
}

static int slice_cmp(const void *pa, const void *pb)
{
    const slice *a = pa, *b = pb;
    if (a->d != b->d)
        return a->d < b->d ? -1 : 1;
    if (a->inst != b->inst)
        return a->inst < b->inst ? -1 : 1;
    return a->file < b->file ? -1 : a->file > b->file;
}

static int double_cmp(const void *pa, const void *pb)
{
    double a = *(const double *)pa, b = *(const double *)pb;
    return a < b ? -1 : a > b;
}

/* Why a file could not be used, for messages (into buf[REASON_MAX]). */
#define REASON_MAX 320
static const char *unparsed_reason(const char *path, char *buf)
{
    if (tt_dicom_precheck_(path, buf, REASON_MAX) != TT_DICOM_SOUND)
        return buf;
    return "not a DICOM file GDCM can parse (truncated header or other format)";
}

/* Bilinear sample of a rows x cols slice at (x, y) pixels; 0 outside. */
static int bilinear(const float *img, size_t cols, size_t rows, double x, double y, float *out)
{
    if (!(x >= -1e-6 && y >= -1e-6 && x <= (double)(cols - 1) + 1e-6 &&
          y <= (double)(rows - 1) + 1e-6))
        return 0;
    double fx = floor(x), fy = floor(y);
    if (fx < 0)
        fx = 0;
    if (fy < 0)
        fy = 0;
    if (cols > 1 && fx > (double)(cols - 2))
        fx = (double)(cols - 2);
    if (rows > 1 && fy > (double)(rows - 2))
        fy = (double)(rows - 2);
    size_t i = (size_t)fx, j = (size_t)fy;
    double tx = x - fx, ty = y - fy;
    size_t sx = cols > 1 ? 1 : 0, sy = rows > 1 ? cols : 0;
    const float *p = img + i + cols * j;
    double a = p[0] + tx * (p[sx] - p[0]);
    double b = p[sy] + tx * (p[sy + sx] - p[sy]);
    *out = (float)(a + ty * (b - a));
    return 1;
}

typedef struct stack_geom {
    size_t cols, rows, n;
    double sx, sy;              /* mm between columns, rows */
    double row[3], col[3], nrm[3];
    double ipp0[3];
    const double *d, *u, *v;    /* per slice: along the normal, in-plane offsets (mm) */
} stack_geom;

/* Resample the stack onto the orthogonal grid (row, col, normal) that covers
 * every slice, step `step` along the normal; linear between the two
 * enclosing slice planes, bilinear in each. */
static tt_status resample(tt_context *ctx, const char *label, const float *stack,
                          const stack_geom *g, double step, float pad, tt_volume *out)
{
    double umin = 0, umax = 0, vmin = 0, vmax = 0;
    for (size_t k = 0; k < g->n; ++k) {
        if (k == 0 || g->u[k] < umin)
            umin = g->u[k];
        if (k == 0 || g->u[k] > umax)
            umax = g->u[k];
        if (k == 0 || g->v[k] < vmin)
            vmin = g->v[k];
        if (k == 0 || g->v[k] > vmax)
            vmax = g->v[k];
    }
    umax += (double)(g->cols - 1) * g->sx;
    vmax += (double)(g->rows - 1) * g->sy;
    double depth = g->d[g->n - 1] - g->d[0];
    double extent[3] = {(umax - umin) / g->sx, (vmax - vmin) / g->sy, depth / step};
    for (int x = 0; x < 3; ++x)
        if (!(extent[x] < 1e8))
            return tt_error(ctx, TT_ERR_LIMIT, "%s: the slices span %g voxels on axis %d; that is "
                                               "beyond the voxel limit", label, extent[x], x);
    size_t dim[3] = {(size_t)llround((umax - umin) / g->sx) + 1,
                     (size_t)llround((vmax - vmin) / g->sy) + 1,
                     (size_t)llround(depth / step) + 1};
    if (dim[2] < 2)
        dim[2] = 2;
    double sp[3] = {g->sx, g->sy, depth / (double)(dim[2] - 1)};
    double origin[3], dir[9];
    for (int r = 0; r < 3; ++r) {
        origin[r] = g->ipp0[r] + umin * g->row[r] + vmin * g->col[r];
        dir[3 * r] = g->row[r];
        dir[3 * r + 1] = g->col[r];
        dir[3 * r + 2] = g->nrm[r];
    }
    tt_status st = tt_volume_alloc(ctx, out, dim, origin, sp, dir);
    if (st) {
        if (st == TT_ERR_LIMIT)
            return tt_error(ctx, st, "%s: the resampled grid of %zu x %zu x %zu voxels exceeds the "
                                     "voxel limit %llu", label, dim[0], dim[1], dim[2],
                            (unsigned long long)tt_context_limit(ctx, TT_LIMIT_VOXELS));
        return st;
    }
    size_t plane = g->cols * g->rows;
    size_t a = 0;
    for (size_t k = 0; k < dim[2]; ++k) {
        double dk = g->d[0] + (double)k * sp[2];
        while (a + 2 < g->n && g->d[a + 1] < dk)
            ++a;
        double w = (dk - g->d[a]) / (g->d[a + 1] - g->d[a]);
        w = w < 0 ? 0 : w > 1 ? 1 : w;
        const float *A = stack + a * plane, *B = stack + (a + 1) * plane;
        for (size_t j = 0; j < dim[1]; ++j) {
            double vv = vmin + (double)j * sp[1];
            for (size_t i = 0; i < dim[0]; ++i) {
                double uu = umin + (double)i * sp[0];
                float va = 0, vb = 0;
                int ina = bilinear(A, g->cols, g->rows, (uu - g->u[a]) / g->sx,
                                   (vv - g->v[a]) / g->sy, &va);
                int inb = bilinear(B, g->cols, g->rows, (uu - g->u[a + 1]) / g->sx,
                                   (vv - g->v[a + 1]) / g->sy, &vb);
                float val = pad;
                if (ina && inb)
                    val = (float)((1 - w) * va + w * vb);
                else if (ina)
                    val = va;
                else if (inb)
                    val = vb;
                TT_VOXEL(out, i, j, k) = val;
            }
        }
    }
    return TT_OK;
}

static void copy_str(char *dst, size_t cap, const char *src) { snprintf(dst, cap, "%s", src); }

static tt_status fill_meta(tt_context *ctx, const char *label, const tt_itk_dicom_header *h,
                           const tt_itk_dicom_header *hdr, const slice *sl, size_t n,
                           tt_volume_meta **out)
{
    tt_volume_meta *m = NULL;
    tt_status st = tt_volume_meta_create(ctx, &m);
    if (st)
        return st;
    copy_str(m->modality, sizeof m->modality, h->modality);
    copy_str(m->patient_name, sizeof m->patient_name, h->patient_name);
    copy_str(m->patient_id, sizeof m->patient_id, h->patient_id);
    copy_str(m->patient_birth_date, sizeof m->patient_birth_date, h->patient_birth_date);
    copy_str(m->patient_sex, sizeof m->patient_sex, h->patient_sex);
    copy_str(m->study_uid, sizeof m->study_uid, h->study_uid);
    copy_str(m->series_uid, sizeof m->series_uid, h->series_uid);
    copy_str(m->frame_of_reference_uid, sizeof m->frame_of_reference_uid, h->frame_uid);
    copy_str(m->study_date, sizeof m->study_date, h->study_date);
    copy_str(m->study_time, sizeof m->study_time, h->study_time);
    copy_str(m->study_description, sizeof m->study_description, h->study_description);
    copy_str(m->study_id, sizeof m->study_id, h->study_id);
    copy_str(m->series_description, sizeof m->series_description, h->series_description);
    copy_str(m->series_number, sizeof m->series_number, h->series_number);
    copy_str(m->manufacturer, sizeof m->manufacturer, h->manufacturer);
    copy_str(m->sop_class_uid, sizeof m->sop_class_uid, h->sop_class_uid);
    m->rescale_slope = h->slope;
    m->rescale_intercept = h->intercept;
    m->gantry_tilt_deg = h->gantry_tilt;
    m->source_slices = n;
    size_t len = strlen(label) + 1;
    m->source_path = tt_alloc(ctx, len);
    m->sop_instance_uids = tt_calloc(ctx, n, TT_UID_SIZE);
    if (!m->source_path || !m->sop_instance_uids) {
        tt_volume_meta_free(m);
        return tt_error(ctx, TT_ERR_NOMEM, "%s: out of memory", label);
    }
    memcpy(m->source_path, label, len);
    m->instance_count = n;
    for (size_t k = 0; k < n; ++k) {
        const tt_itk_dicom_header *s = &hdr[sl[k].file];
        copy_str(m->sop_instance_uids + TT_UID_SIZE * k, TT_UID_SIZE, s->sop_instance_uid);
        if (s->slope != h->slope || s->intercept != h->intercept)
            m->rescale_varies = 1;
    }
    *out = m;
    return TT_OK;
}

/* Choose the group to read; *chosen receives its index. */
static tt_status choose_group(tt_context *ctx, const char *label, const char *const *paths,
                              const tt_itk_dicom_header *hdr, const group *groups, size_t ng,
                              const size_t *file_group, size_t nfiles, const char *only_file,
                              const tt_read_options *opt, size_t *chosen)
{
    if (only_file) {
        for (size_t i = 0; i < nfiles; ++i)
            if (strcmp(paths[i], only_file) == 0 && is_image(&hdr[i])) {
                *chosen = file_group[i];
                return TT_OK;
            }
    {
        char why[REASON_MAX];
        return tt_error(ctx, TT_ERR_PARSE, "%s: not a DICOM image (%s)", only_file,
                        unparsed_reason(only_file, why));
    }
    }
    if (opt->series_uid && opt->series_uid[0]) {
        for (size_t g = 0; g < ng; ++g)
            if (strcmp(hdr[groups[g].first].series_uid, opt->series_uid) == 0) {
                *chosen = g;
                return TT_OK;
            }
        char list[512] = "";
        for (size_t g = 0; g < ng && strlen(list) < 400; ++g) {
            char one[128];
            snprintf(one, sizeof one, "%s%s (%s, %zu files)", g ? ", " : "",
                     series_label(&hdr[groups[g].first]), hdr[groups[g].first].modality,
                     groups[g].count);
            strncat(list, one, sizeof list - strlen(list) - 1);
        }
        return tt_error(ctx, TT_ERR_NOT_FOUND, "%s: no series with SeriesInstanceUID %s (found: %s)",
                        label, opt->series_uid, ng ? list : "none");
    }
    size_t best = ng;
    for (size_t g = 0; g < ng; ++g) {
        const tt_itk_dicom_header *h = &hdr[groups[g].first];
        if (!opt->any_modality && !same_text_ci(h->modality, "CT"))
            continue;
        if (best == ng || groups[g].count > groups[best].count)
            best = g;
    }
    if (best == ng) {
        if (ng == 0)
            return TT_ERR_NOT_FOUND; /* the caller names the files */
        const tt_itk_dicom_header *h = &hdr[groups[0].first];
        return tt_error(ctx, TT_ERR_UNSUPPORTED,
                        "%s: no CT series here (found %zu series, e.g. %s with modality '%s', %zu "
                        "files); pass modality 'any' (--modality any) to read non-CT images",
                        label, ng, series_label(h), h->modality, groups[0].count);
    }
    *chosen = best;
    return TT_OK;
}

/* The headers of the files that pass tt_dicom_precheck_ (GDCM aborts the
 * process on some malformed files): the others stay unparsed, and each
 * corrupt DICOM file is named in a warning (the one file asked for gets the
 * error instead, from choose_group). */
static tt_status scan_sound_files(tt_context *ctx, const char *label, const char *const *paths,
                                  size_t n, const char *only_file, tt_itk_dicom_header *hdr,
                                  unsigned char *named)
{
    const char **sound = tt_calloc(ctx, n, sizeof *sound);
    size_t *index = tt_calloc(ctx, n, sizeof *index);
    tt_itk_dicom_header *h = tt_calloc(ctx, n, sizeof *h);
    tt_status st = TT_OK;
    if (!sound || !index || !h) {
        st = tt_error(ctx, TT_ERR_NOMEM, "%s: out of memory", label);
        goto done;
    }
    size_t ns = 0, corrupt = 0;
    for (size_t i = 0; i < n; ++i) {
        char why[REASON_MAX];
        tt_dicom_verdict v = tt_dicom_precheck_(paths[i], why, sizeof why);
        if (v == TT_DICOM_SOUND) {
            sound[ns] = paths[i];
            index[ns++] = i;
        } else if (v == TT_DICOM_CORRUPT && !(only_file && strcmp(paths[i], only_file) == 0)) {
            named[i] = 1;
            if (++corrupt <= 10)
                tt_warn(ctx, "%s: skipped corrupt DICOM file %s: %s", label, base_name(paths[i]),
                        why);
        }
    }
    if (corrupt > 10)
        tt_warn(ctx, "%s: skipped %zu more corrupt DICOM files", label, corrupt - 10);
    char err[512] = "";
    int rc = ns ? tt_itk_dicom_scan(sound, ns, h, err, sizeof err) : 0;
    if (rc != 0) {
        st = tt_error(ctx, rc == TT_ADAPTER_NOMEM ? TT_ERR_NOMEM : TT_ERR_IO,
                      "%s: cannot scan the DICOM headers: %s", label, err);
        goto done;
    }
    for (size_t k = 0; k < ns; ++k)
        hdr[index[k]] = h[k];
done:
    tt_free(ctx, sound);
    tt_free(ctx, index);
    tt_free(ctx, h);
    return st;
}

/* Files that GDCM could not use, and those not named in a warning yet. */
typedef struct file_tally {
    size_t unparsed, nonimage, first_unparsed, unnamed, first_unnamed;
} file_tally;

/* Group the image files by series key (a hash table: linear in the number of
 * files, however many series); *ng = the number of groups. */
static void group_files(const tt_itk_dicom_header *hdr, size_t n, const unsigned char *named,
                        group *groups, size_t *table, size_t table_size, size_t *file_group,
                        size_t *ng_out, file_tally *t)
{
    size_t ng = 0;
    /* unparsed: all files GDCM cannot use; unnamed: those not named yet */
    size_t unparsed = 0, nonimage = 0, first_unparsed = n, unnamed = 0, first_unnamed = n;
    for (size_t i = 0; i < n; ++i) {
        if (!hdr[i].parsed) {
            if (unparsed++ == 0)
                first_unparsed = i;
            if (!named[i] && unnamed++ == 0)
                first_unnamed = i;
            continue;
        }
        if (!is_image(&hdr[i])) {
            ++nonimage;
            continue;
        }
        /* hash table of groups: linear in the number of files, however many series */
        char key[KEY_MAX], other[KEY_MAX];
        group_key(&hdr[i], key);
        uint64_t hk = key_hash(key);
        size_t slot = (size_t)hk & (table_size - 1), g = 0;
        for (;; slot = (slot + 1) & (table_size - 1)) {
            if (table[slot] == 0) {
                g = ng++;
                groups[g].hash = hk;
                groups[g].first = i;
                table[slot] = g + 1;
                break;
            }
            g = table[slot] - 1;
            if (groups[g].hash == hk) {
                group_key(&hdr[groups[g].first], other);
                if (strcmp(key, other) == 0)
                    break;
            }
        }
        groups[g].count++;
        file_group[i] = g;
    }
    *ng_out = ng;
    *t = (file_tally){unparsed, nonimage, first_unparsed, unnamed, first_unnamed};
}

/* One geometry and one pixel format for all slices of the series. */
static tt_status check_slices(tt_context *ctx, const char *const *paths,
                              const tt_itk_dicom_header *hdr, const slice *sl, size_t ns)
{
    const tt_itk_dicom_header *h0 = &hdr[sl[0].file];
    tt_status st = TT_OK;
    for (size_t k = 0; k < ns; ++k) {
        const tt_itk_dicom_header *h = &hdr[sl[k].file];
        const char *f = paths[sl[k].file];
        if (h->frames > 1) {
            st = tt_error(ctx, TT_ERR_UNSUPPORTED, "%s: multi-frame DICOM (%u frames) is not "
                                                   "supported; export the series as single-frame "
                                                   "slices", f, h->frames);
            return st;
        }
        if (h->samples != 1) {
            st = tt_error(ctx, TT_ERR_UNSUPPORTED, "%s: %u samples per pixel (colour) is not a CT "
                                                   "image", f, h->samples);
            return st;
        }
        if (h->rows != h0->rows || h->cols != h0->cols) {
            st = tt_error(ctx, TT_ERR_INVALID,
                          "%s: mixed series: %u x %u pixels, but %s has %u x %u", f, h->cols,
                          h->rows, base_name(paths[sl[0].file]), h0->cols, h0->rows);
            return st;
        }
        int bad_iop = h->has_iop != h0->has_iop;
        for (int c = 0; c < 6 && !bad_iop && h->has_iop; ++c)
            bad_iop = fabs(h->iop[c] - h0->iop[c]) > 1e-4;
        if (bad_iop) {
            st = tt_error(ctx, TT_ERR_INVALID,
                          "%s: mixed series: its Image Orientation differs from %s's", f,
                          base_name(paths[sl[0].file]));
            return st;
        }
        int bad_sp = h->has_spacing != h0->has_spacing;
        for (int c = 0; c < 2 && !bad_sp && h->has_spacing; ++c)
            bad_sp = fabs(h->pixel_spacing[c] - h0->pixel_spacing[c]) >
                     1e-4 * fabs(h0->pixel_spacing[c]);
        if (bad_sp) {
            st = tt_error(ctx, TT_ERR_INVALID,
                          "%s: mixed series: its Pixel Spacing differs from %s's", f,
                          base_name(paths[sl[0].file]));
            return st;
        }
        if (h->frame_uid[0] && h0->frame_uid[0] && strcmp(h->frame_uid, h0->frame_uid) != 0) {
            st = tt_error(ctx, TT_ERR_INVALID,
                          "%s: mixed series: its Frame of Reference differs from %s's", f,
                          base_name(paths[sl[0].file]));
            return st;
        }
        int finite = 1;
        for (int c = 0; c < 3; ++c)
            finite &= !h->has_ipp || isfinite(h->ipp[c]);
        for (int c = 0; c < 6; ++c)
            finite &= !h->has_iop || isfinite(h->iop[c]);
        for (int c = 0; c < 2; ++c)
            finite &= !h->has_spacing || (isfinite(h->pixel_spacing[c]) && h->pixel_spacing[c] > 0);
        finite &= isfinite(h->slope) && isfinite(h->intercept) && h->slope != 0;
        if (!finite) {
            st = tt_error(ctx, TT_ERR_INVALID,
                          "%s: invalid Image Position/Orientation, Pixel Spacing or Rescale values",
                          f);
            return st;
        }
        if (ns > 1 && (!h->has_ipp || !h->has_iop)) {
            st = tt_error(ctx, TT_ERR_INVALID,
                          "%s: no Image Position/Orientation (Patient): the slices cannot be "
                          "placed in space", f);
            return st;
        }
    }
    return st;
}

/* Duplicate positions: identical copies are dropped (*dropped of them, the
 * first *first_drop), different ones refused. */
static tt_status drop_duplicates(tt_context *ctx, const char *label, const char *const *paths,
                                 slice *sl, size_t *ns_io, float *stack, size_t plane,
                                 double tol_dup, size_t *dropped_out, size_t *first_drop_out)
{
    tt_status st = TT_OK;
    size_t ns = *ns_io, dropped = 0, first_drop = 0;
    {
        size_t w = 1;
        for (size_t k = 1; k < ns; ++k) {
            if (fabs(sl[k].d - sl[w - 1].d) < tol_dup) {
                const float *a = stack + (w - 1) * plane, *b = stack + k * plane;
                if (memcmp(a, b, plane * sizeof(float)) != 0) {
                    st = tt_error(ctx, TT_ERR_INVALID,
                                  "%s: %s and %s are at the same position (%.3f mm along the "
                                  "slice normal) with different pixels: the series holds more "
                                  "than one volume (phases, echoes or a repeated acquisition); "
                                  "split it or choose another series",
                                  label, base_name(paths[sl[w - 1].file]),
                                  base_name(paths[sl[k].file]), sl[k].d);
                    return st;
                }
                if (dropped++ == 0)
                    first_drop = sl[k].file;
                continue;
            }
            if (w != k) {
                sl[w] = sl[k];
                memcpy(stack + w * plane, stack + k * plane, plane * sizeof(float));
            }
            ++w;
        }
        ns = w;
    }
    *ns_io = ns;
    *dropped_out = dropped;
    *first_drop_out = first_drop;
    return st;
}

/* The slices in space: their steps along the normal and in-plane shifts; the
 * gap rule; a regular stack becomes the volume as it is (*stack taken),
 * gantry tilt and uneven steps are resampled (with a warning, noted in
 * meta) unless opt refuses irregular series. */
static tt_status place_on_grid(tt_context *ctx, const char *label, const char *const *paths,
                               const tt_itk_dicom_header *hdr, const slice *sl, size_t ns,
                               const tt_itk_dicom_header *h0, const double row[3],
                               const double col[3], const double nrm[3], double sx, double sy,
                               float **stack, float vmin, const tt_read_options *opt,
                               tt_volume_meta *meta, tt_volume *vol)
{
    tt_status st = TT_OK;
    /* geometry: steps along the normal and in-plane shifts of each slice */
    double *geo = tt_calloc(ctx, 4 * ns, sizeof *geo);
    if (!geo) {
        st = tt_error(ctx, TT_ERR_NOMEM, "%s: out of memory", label);
        goto done;
    }
    double *d = geo, *u = geo + ns, *v = geo + 2 * ns, *steps = geo + 3 * ns;
    const double *ipp0 = hdr[sl[0].file].ipp;
    double max_shift = 0;
    for (size_t k = 0; k < ns; ++k) {
        const double *p = hdr[sl[k].file].ipp;
        double off[3] = {p[0] - ipp0[0], p[1] - ipp0[1], p[2] - ipp0[2]};
        d[k] = sl[k].d;
        u[k] = dot3(off, row);
        v[k] = dot3(off, col);
        double sh = sqrt(u[k] * u[k] + v[k] * v[k]);
        if (sh > max_shift)
            max_shift = sh;
    }
    int sheared = max_shift > 0.01 * (sx < sy ? sx : sy);
    int uneven = 0;
    double step = 0, smin = 0, smax = 0;
    if (ns > 1) {
        for (size_t k = 0; k + 1 < ns; ++k)
            steps[k] = d[k + 1] - d[k];
        qsort(steps, ns - 1, sizeof *steps, double_cmp);
        smin = steps[0];
        smax = steps[ns - 2];
        step = steps[(ns - 1) / 2];
        uneven = smax - smin > fmax(1e-3, 0.01 * step);
        /* a gap of several missing slices would be invented anatomy, not resampling */
        if (smax > GAP_FACTOR * step) {
            size_t k = 0;
            while (k + 1 < ns && d[k + 1] - d[k] < smax)
                ++k;
            st = tt_error(ctx, TT_ERR_INVALID,
                          "%s: a gap of %.2f mm between %s and %s (%.1f times the usual step "
                          "of %.2f mm; up to %.1f is resampled): slices are missing; refusing "
                          "to interpolate across it",
                          label, smax, base_name(paths[sl[k].file]),
                          base_name(paths[sl[k + 1 < ns ? k + 1 : k].file]), smax / step, step,
                          GAP_FACTOR);
            goto done;
        }
    } else {
        step = h0->slice_thickness > 0 ? h0->slice_thickness : (sx < sy ? sx : sy);
    }
    if (!sheared && !uneven) {
        size_t dim[3] = {h0->cols, h0->rows, ns};
        double sp[3] = {sx, sy, ns > 1 ? (d[ns - 1] - d[0]) / (double)(ns - 1) : step};
        double dir[9];
        for (int r = 0; r < 3; ++r) {
            dir[3 * r] = row[r];
            dir[3 * r + 1] = col[r];
            dir[3 * r + 2] = nrm[r];
        }
        /* the stack is the volume: no second copy */
        for (int a = 0; a < 3; ++a) {
            vol->dim[a] = dim[a];
            vol->origin[a] = ipp0[a];
            vol->spacing[a] = sp[a];
        }
        memcpy(vol->direction, dir, sizeof dir);
        vol->data = *stack;
        vol->ctx_ = ctx;
        *stack = NULL;
    } else {
        char why[384];
        int len = 0;
        if (sheared)
            len += snprintf(why + len, sizeof why - (size_t)len,
                            "the slice positions shear the grid by up to %.2f mm in-plane "
                            "(gantry tilt %.1f deg)",
                            max_shift, h0->gantry_tilt);
        if (uneven)
            snprintf(why + len, sizeof why - (size_t)len,
                     "%suneven slice steps %.3f-%.3f mm (missing slices?)", sheared ? " and " : "",
                     smin, smax);
        if (opt->refuse_irregular) {
            st = tt_error(ctx, TT_ERR_UNSUPPORTED,
                          "%s: series %s is not a regular grid: %s; resampling was refused",
                          label, series_label(h0), why);
            goto done;
        }
        stack_geom g = {h0->cols, h0->rows, ns, sx, sy, {row[0], row[1], row[2]},
                        {col[0], col[1], col[2]}, {nrm[0], nrm[1], nrm[2]},
                        {ipp0[0], ipp0[1], ipp0[2]}, d, u, v};
        float pad = vmin;
        if (same_text_ci(h0->modality, "CT") && pad < -1024.0f)
            pad = -1024.0f;
        if ((st = resample(ctx, label, *stack, &g, step, pad, vol)) != TT_OK)
            goto done;
        char note[640];
        snprintf(note, sizeof note,
                 "%s: %s: resampled in physical space onto a regular %zu x %zu x %zu grid "
                 "(%.3f x %.3f x %.3f mm, axes orthogonal to the slices)",
                 label, why, vol->dim[0], vol->dim[1], vol->dim[2], vol->spacing[0], vol->spacing[1],
                 vol->spacing[2]);
        tt_warn(ctx, "%s", note);
        tt_volume_meta_note(meta, "%s", note);
        meta->resampled = 1;
    }
done:
    tt_free(ctx, geo);
    return st;
}

/* The slice axes (row, column, normal) and pixel spacing of the series (from
 * its first slice), and the slices sorted along the normal. */
static tt_status slice_axes(tt_context *ctx, const char *const *paths,
                            const tt_itk_dicom_header *hdr, slice *sl, size_t ns, double row[3],
                            double col[3], double nrm[3], double *sx, double *sy)
{
    const tt_itk_dicom_header *h0 = &hdr[sl[0].file];
    tt_status st = TT_OK;
    if (h0->has_iop) {
        memcpy(row, h0->iop, 3 * sizeof *row);
        memcpy(col, h0->iop + 3, 3 * sizeof *col);
        if (!normalize3(row) || !normalize3(col) || fabs(dot3(row, col)) > 1e-3) {
            st = tt_error(ctx, TT_ERR_INVALID,
                          "%s: Image Orientation (Patient) is not two orthogonal unit vectors",
                          paths[sl[0].file]);
            return st;
        }
        nrm[0] = row[1] * col[2] - row[2] * col[1];
        nrm[1] = row[2] * col[0] - row[0] * col[2];
        nrm[2] = row[0] * col[1] - row[1] * col[0];
        normalize3(nrm);
    } else {
        tt_warn(ctx, "%s: no Image Orientation (Patient): assuming axial", paths[sl[0].file]);
    }
    *sx = 1.0, *sy = 1.0;
    if (h0->has_spacing && h0->pixel_spacing[0] > 0 && h0->pixel_spacing[1] > 0) {
        *sx = h0->pixel_spacing[1];
        *sy = h0->pixel_spacing[0];
    } else {
        tt_warn(ctx, "%s: no valid Pixel Spacing: assuming 1 mm", paths[sl[0].file]);
    }
    for (size_t k = 0; k < ns; ++k) {
        sl[k].d = hdr[sl[k].file].has_ipp ? dot3(hdr[sl[k].file].ipp, nrm) : 0.0;
        sl[k].inst = hdr[sl[k].file].instance_number;
    }
    qsort(sl, ns, sizeof *sl, slice_cmp);
    return st;
}

/* Read the pixels in slice order into *stack_out (HU: per-slice rescale),
 * after checking the voxel limit; *vmin_out = the lowest value. */
static tt_status read_stack(tt_context *ctx, const char *label, const char *const *paths,
                            const tt_itk_dicom_header *hdr, const slice *sl, size_t ns,
                            size_t plane, float **stack_out, float *vmin_out)
{
    const tt_itk_dicom_header *h0 = &hdr[sl[0].file];
    tt_status st = TT_OK;
    char err[512] = "";
    uint64_t limit = tt_context_limit(ctx, TT_LIMIT_VOXELS);
    if ((uint64_t)h0->cols * h0->rows > limit || (uint64_t)plane * ns > limit) {
        st = tt_error(ctx, TT_ERR_LIMIT,
                      "%s: %u x %u x %zu voxels exceed the voxel limit %llu", label, h0->cols,
                      h0->rows, ns, (unsigned long long)limit);
        return st;
    }
    float *stack = tt_alloc(ctx, plane * ns * sizeof(float)); /* every voxel is written below */
    if (!stack) {
        st = tt_error(ctx, TT_ERR_NOMEM, "%s: out of memory for %u x %u x %zu voxels", label,
                      h0->cols, h0->rows, ns);
        return st;
    }
    float vmin = INFINITY;
    *stack_out = stack; /* freed by the caller, also on failure */
    for (size_t k = 0; k < ns; ++k) {
        const tt_itk_dicom_header *h = &hdr[sl[k].file];
        float *dst = stack + k * plane;
        int rc = tt_itk_dicom_read_pixels(paths[sl[k].file], h->cols, h->rows, dst, err, sizeof err);
        if (rc) {
            st = tt_error(ctx, rc == TT_ADAPTER_NOMEM ? TT_ERR_NOMEM : TT_ERR_PARSE, "%s: %s",
                          paths[sl[k].file], err);
            return st;
        }
        for (size_t p = 0; p < plane; ++p) {
            dst[p] = (float)(dst[p] * h->slope + h->intercept);
            if (dst[p] < vmin)
                vmin = dst[p];
        }
    }
    *vmin_out = vmin;
    return st;
}

/* The working state of one series read (tt_dicom_read_ and its steps). */
typedef struct series_read {
    const char *label;
    const char *const *paths;
    size_t n;
    const char *only_file;
    const tt_read_options *opt;
    tt_itk_dicom_header *hdr;  /* per file                                   */
    size_t *file_group;        /* per file: its group                        */
    group *groups;
    size_t *table, table_size; /* the grouping's hash table                  */
    unsigned char *named;      /* corrupt files already named in a warning   */
    size_t ng, chosen;         /* groups; the chosen one                     */
    slice *sl;                 /* the chosen series' slices, in order        */
    size_t ns;
    const tt_itk_dicom_header *h0; /* its first slice                        */
    float *stack, vmin;        /* the pixels in slice order; their minimum   */
    size_t dropped, first_drop; /* duplicate slices dropped                   */
} series_read;

static tt_status alloc_tables(tt_context *ctx, series_read *r)
{
    r->hdr = tt_calloc(ctx, r->n, sizeof *r->hdr);
    r->file_group = tt_calloc(ctx, r->n, sizeof *r->file_group);
    r->groups = tt_calloc(ctx, r->n, sizeof *r->groups);
    r->table_size = 16;
    while (r->table_size < 2 * r->n)
        r->table_size *= 2;
    r->table = tt_calloc(ctx, r->table_size, sizeof *r->table);
    r->named = tt_calloc(ctx, r->n, 1);
    if (!r->hdr || !r->file_group || !r->groups || !r->table || !r->named)
        return tt_error(ctx, TT_ERR_NOMEM, "%s: out of memory", r->label);
    return TT_OK;
}

/* Scan the files, group the images by series, choose one (a CT series
 * unless any modality is allowed). */
static tt_status scan_and_choose(tt_context *ctx, series_read *r)
{
    const char *label = r->label, *const *paths = r->paths;
    tt_status st = scan_sound_files(ctx, label, paths, r->n, r->only_file, r->hdr, r->named);
    if (st)
        return st;
    file_tally t;
    group_files(r->hdr, r->n, r->named, r->groups, r->table, r->table_size, r->file_group, &r->ng,
                &t);
    char reason[REASON_MAX];
    if (t.unnamed && !r->only_file)
        tt_warn(ctx, "%s: skipped %zu file%s that are not readable DICOM (e.g. %s: %s)", label,
                t.unnamed, t.unnamed > 1 ? "s" : "", base_name(paths[t.first_unnamed]),
                unparsed_reason(paths[t.first_unnamed], reason));
    st = choose_group(ctx, label, paths, r->hdr, r->groups, r->ng, r->file_group, r->n,
                      r->only_file, r->opt, &r->chosen);
    if (st == TT_ERR_NOT_FOUND && r->ng == 0) {
        if (t.unparsed)
            return tt_error(ctx, TT_ERR_PARSE,
                            "%s: no DICOM images: %zu file%s unreadable (e.g. %s: %s)", label,
                            t.unparsed, t.unparsed > 1 ? "s" : "",
                            base_name(paths[t.first_unparsed]),
                            unparsed_reason(paths[t.first_unparsed], reason));
        return tt_error(ctx, TT_ERR_NOT_FOUND,
                        "%s: no DICOM images (%zu DICOM files without pixels)", label,
                        t.nonimage);
    }
    if (st)
        return st;
    const tt_itk_dicom_header *h0 = &r->hdr[r->groups[r->chosen].first];
    if (!r->opt->any_modality && !same_text_ci(h0->modality, "CT"))
        return tt_error(ctx, TT_ERR_UNSUPPORTED,
                        "%s: series %s has modality '%s', not CT; pass modality 'any' "
                        "(--modality any) to read it anyway",
                        label, series_label(h0), h0->modality);
    r->h0 = h0;
    return TT_OK;
}

/* The chosen series' slices, localizers dropped; one geometry and one pixel
 * format for all; at least two unless a single slice is allowed. */
static tt_status series_slices(tt_context *ctx, series_read *r)
{
    const group *g = &r->groups[r->chosen];
    r->sl = tt_calloc(ctx, g->count, sizeof *r->sl);
    if (!r->sl)
        return tt_error(ctx, TT_ERR_NOMEM, "%s: out of memory", r->label);
    size_t localizers = 0;
    r->ns = 0;
    for (size_t i = 0; i < r->n; ++i) {
        if (!is_image(&r->hdr[i]) || r->file_group[i] != r->chosen)
            continue;
        if (strstr(r->hdr[i].image_type, "LOCALIZER") && g->count > 1) {
            ++localizers;
            continue;
        }
        r->sl[r->ns++].file = i;
    }
    if (r->ns == 0)
        return tt_error(ctx, TT_ERR_NOT_FOUND, "%s: series %s holds only localizer images",
                        r->label, series_label(r->h0));
    if (localizers)
        tt_warn(ctx, "%s: dropped %zu localizer image%s from series %s", r->label, localizers,
                localizers > 1 ? "s" : "", series_label(r->h0));
    r->h0 = &r->hdr[r->sl[0].file];
    tt_status st = check_slices(ctx, r->paths, r->hdr, r->sl, r->ns);
    if (st)
        return st;
    if (r->ns == 1 && !r->opt->allow_single_slice)
        return tt_error(ctx, TT_ERR_INVALID,
                        "%s: series %s has a single slice (%s); a volume needs at least 2 slices",
                        r->label, series_label(r->h0), base_name(r->paths[r->sl[0].file]));
    return TT_OK;
}

/* The pixels in slice order, identical copies at one position dropped
 * (different ones refused); still at least two positions. */
static tt_status pixels_of_slices(tt_context *ctx, series_read *r, double sx, double sy)
{
    size_t plane = (size_t)r->h0->cols * r->h0->rows;
    tt_status st = read_stack(ctx, r->label, r->paths, r->hdr, r->sl, r->ns, plane, &r->stack,
                              &r->vmin);
    if (st)
        return st;
    double tol_dup = 0.05 * (sx < sy ? sx : sy);
    st = drop_duplicates(ctx, r->label, r->paths, r->sl, &r->ns, r->stack, plane, tol_dup,
                         &r->dropped, &r->first_drop);
    if (st)
        return st;
    if (r->dropped)
        tt_warn(ctx, "%s: dropped %zu duplicate slice%s (identical pixels at the same position, "
                     "e.g. %s)", r->label, r->dropped, r->dropped > 1 ? "s" : "",
                base_name(r->paths[r->first_drop]));
    if (r->ns == 1 && !r->opt->allow_single_slice)
        return tt_error(ctx, TT_ERR_INVALID,
                        "%s: series %s has a single distinct slice position; a volume needs at "
                        "least 2", r->label, series_label(r->h0));
    return TT_OK;
}

/* The series' identity, with notes on the series chosen and the slices
 * dropped. */
static tt_status describe(tt_context *ctx, const series_read *r, tt_volume_meta **meta)
{
    tt_status st = fill_meta(ctx, r->label, r->h0, r->hdr, r->sl, r->ns, meta);
    if (st)
        return st;
    if (r->ng > 1 && !r->only_file) {
        char note[512];
        snprintf(note, sizeof note, "%s holds %zu series; took %s (%s, %zu slices, the %s)",
                 r->label, r->ng, series_label(r->h0), r->h0->modality, r->ns,
                 r->opt->series_uid && r->opt->series_uid[0] ? "one asked for"
                                                             : "CT series with the most slices");
        tt_warn(ctx, "%s", note);
        tt_volume_meta_note(*meta, "%s", note);
    }
    if (r->dropped)
        tt_volume_meta_note(*meta, "dropped %zu duplicate slices", r->dropped);
    return TT_OK;
}

tt_status tt_dicom_read_(tt_context *ctx, const char *label, const char *const *paths, size_t n,
                         const char *only_file, const tt_read_options *opt, tt_volume *out)
{
    if (n == 0)
        return tt_error(ctx, TT_ERR_NOT_FOUND, "%s: no files", label);
    series_read r;
    memset(&r, 0, sizeof r);
    r.label = label;
    r.paths = paths;
    r.n = n;
    r.only_file = only_file;
    r.opt = opt;
    r.vmin = INFINITY;
    tt_volume vol;
    tt_volume_init(&vol);
    tt_volume_meta *meta = NULL;
    double row[3] = {1, 0, 0}, col[3] = {0, 1, 0}, nrm[3] = {0, 0, 1}, sx = 1.0, sy = 1.0;
    tt_status st = alloc_tables(ctx, &r);
    if (!st)
        st = scan_and_choose(ctx, &r);
    if (!st)
        st = series_slices(ctx, &r);
    if (!st)
        st = slice_axes(ctx, paths, r.hdr, r.sl, r.ns, row, col, nrm, &sx, &sy);
    if (!st)
        st = pixels_of_slices(ctx, &r, sx, sy);
    if (!st)
        st = describe(ctx, &r, &meta);
    if (!st)
        st = place_on_grid(ctx, label, paths, r.hdr, r.sl, r.ns, r.h0, row, col, nrm, sx, sy,
                           &r.stack, r.vmin, opt, meta, &vol);
    if (!st) {
        vol.meta = meta;
        meta = NULL;
        tt_volume_free(out);
        *out = vol;
        tt_volume_init(&vol);
    }
    tt_volume_free(&vol);
    tt_volume_meta_free(meta);
    tt_free(ctx, r.stack);
    tt_free(ctx, r.sl);
    tt_free(ctx, r.groups);
    tt_free(ctx, r.table);
    tt_free(ctx, r.file_group);
    tt_free(ctx, r.hdr);
    tt_free(ctx, r.named);
    return st;
}
