/* Writing a volume as a CT DICOM series: rescale to int16, slice positions
 * and orientation from the geometry, UIDs (reproducible from a seed), one
 * file per slice written under a hidden temporary name and renamed.  GDCM
 * writes each file (itk_io.cxx). */
#define _POSIX_C_SOURCE 200809L
#include "tubetree/extraction.h"

#include "itk_io.h"

#include <dirent.h>
#include <stdatomic.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#define CT_IMAGE_STORAGE "1.2.840.10008.5.1.4.1.1.2"

void tt_dicom_write_options_default(tt_dicom_write_options *opt)
{
    memset(opt, 0, sizeof *opt);
}

static uint64_t mix64(uint64_t z)
{
    z += 0x9E3779B97F4A7C15ull;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

void tt_dicom_uid(uint64_t seed, const char *what, uint64_t index, char uid[TT_UID_SIZE])
{
    uint64_t h = 1469598103934665603ull; /* FNV-1a of `what` */
    for (const char *p = what ? what : ""; *p; ++p)
        h = (h ^ (unsigned char)*p) * 1099511628211ull;
    uint64_t hi = mix64(seed ^ mix64(h)) >> 1; /* < 2^63 */
    uint64_t lo = mix64(hi ^ mix64(index + 0x5555ull) ^ h);
    /* "2.25." + the decimal of hi * 2^64 + lo (at most 39 digits) */
    char digits[48];
    int n = 0;
    uint64_t q[2] = {hi, lo};
    do {
        /* divide the 128-bit number q by 10 */
        uint64_t rem = 0, out[2];
        for (int w = 0; w < 2; ++w) {
            uint64_t part_hi = (rem << 32) | (q[w] >> 32);
            uint64_t d_hi = part_hi / 10;
            rem = part_hi % 10;
            uint64_t part_lo = (rem << 32) | (q[w] & 0xFFFFFFFFull);
            uint64_t d_lo = part_lo / 10;
            rem = part_lo % 10;
            out[w] = (d_hi << 32) | d_lo;
        }
        digits[n++] = (char)('0' + rem);
        q[0] = out[0];
        q[1] = out[1];
    } while (q[0] || q[1]);
    int k = snprintf(uid, TT_UID_SIZE, "2.25.");
    while (n > 0 && k < TT_UID_SIZE - 1)
        uid[k++] = digits[--n];
    uid[k] = 0;
}

uint64_t tt_dicom_uid_seed_random(void)
{
    static atomic_uint counter; /* distinct seeds for calls in the same nanosecond */
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    uint64_t s = mix64((uint64_t)ts.tv_sec * 1000000007ull + (uint64_t)ts.tv_nsec);
    unsigned c = atomic_fetch_add(&counter, 1u) + 1u;
    s = mix64(s ^ (uint64_t)getpid() ^ ((uint64_t)c << 40));
    return s ^ (uint64_t)(uintptr_t)&ts;
}

static int is_our_file(const char *name)
{
    if (strncmp(name, "IM", 2) != 0)
        return 0;
    const char *p = name + 2;
    if (!*p)
        return 0;
    while (*p >= '0' && *p <= '9')
        ++p;
    return p > name + 2 && strcmp(p, ".dcm") == 0;
}

/* Make sure dir exists and may receive our files. */
static tt_status prepare_dir(tt_context *ctx, const char *dir, int overwrite)
{
    struct stat sb;
    if (stat(dir, &sb) != 0) {
        if (mkdir(dir, 0777) != 0)
            return tt_error(ctx, TT_ERR_IO, "%s: cannot create the directory: %s", dir,
                            strerror(errno));
        return TT_OK;
    }
    if (!S_ISDIR(sb.st_mode))
        return tt_error(ctx, TT_ERR_EXISTS, "%s: exists and is not a directory", dir);
    DIR *dp = opendir(dir);
    if (!dp)
        return tt_error(ctx, TT_ERR_IO, "%s: cannot open the directory: %s", dir, strerror(errno));
    struct dirent *e;
    tt_status st = TT_OK;
    size_t ours = 0;
    while ((e = readdir(dp)) != NULL && !st) {
        if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0)
            continue;
        if (!is_our_file(e->d_name))
            st = tt_error(ctx, TT_ERR_EXISTS,
                          "%s: the directory is not empty (%s); a DICOM series needs a directory "
                          "of its own",
                          dir, e->d_name);
        else
            ++ours;
    }
    closedir(dp);
    if (st)
        return st;
    if (ours && !overwrite)
        return tt_error(ctx, TT_ERR_EXISTS,
                        "%s: holds %zu IM*.dcm files of an earlier series (allow overwriting to "
                        "replace them)",
                        dir, ours);
    if (!ours)
        return TT_OK;
    dp = opendir(dir);
    if (!dp)
        return tt_error(ctx, TT_ERR_IO, "%s: cannot open the directory: %s", dir, strerror(errno));
    char path[4096];
    while ((e = readdir(dp)) != NULL && !st) {
        if (!is_our_file(e->d_name))
            continue;
        snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
        if (remove(path) != 0)
            st = tt_error(ctx, TT_ERR_IO, "%s: cannot remove: %s", path, strerror(errno));
    }
    closedir(dp);
    return st;
}

tt_status tt_volume_write_dicom(tt_context *ctx, const tt_volume *vol, const char *dir,
                                const tt_dicom_write_options *opt, tt_volume_meta **written)
{
    tt_dicom_write_options defaults;
    if (!opt) {
        tt_dicom_write_options_default(&defaults);
        opt = &defaults;
    }
    if (written)
        *written = NULL;
    if (!vol || !vol->data || !dir)
        return tt_error(ctx, TT_ERR_USAGE, "tt_volume_write_dicom: empty volume or NULL dir");
    if (vol->dim[0] > 65535 || vol->dim[1] > 65535)
        return tt_error(ctx, TT_ERR_INVALID, "%s: %zu x %zu pixels do not fit a DICOM image", dir,
                        vol->dim[0], vol->dim[1]);
    size_t nvox = tt_volume_voxel_count(vol);
    if ((uint64_t)nvox * 2 > tt_context_limit(ctx, TT_LIMIT_OUTPUT_BYTES))
        return tt_error(ctx, TT_ERR_LIMIT, "%s: the series would exceed the output limit", dir);
    /* axes: pixel rows/columns must be orthonormal for IOP */
    double ax[3][3];
    for (int c = 0; c < 3; ++c) {
        double n = 0;
        for (int r = 0; r < 3; ++r) {
            ax[c][r] = vol->direction[3 * r + c];
            n += ax[c][r] * ax[c][r];
        }
        n = sqrt(n);
        if (!(n > 1e-9))
            return tt_error(ctx, TT_ERR_INVALID, "%s: direction column %d is zero", dir, c);
        for (int r = 0; r < 3; ++r)
            ax[c][r] /= n;
    }
    if (fabs(ax[0][0] * ax[1][0] + ax[0][1] * ax[1][1] + ax[0][2] * ax[1][2]) > 1e-6)
        return tt_error(ctx, TT_ERR_INVALID,
                        "%s: the volume's first two axes are not orthogonal; DICOM cannot store "
                        "them", dir);
    /* rescale: integer HU when the range fits int16, else a linear map */
    double vmin = INFINITY, vmax = -INFINITY;
    for (size_t i = 0; i < nvox; ++i) {
        double x = vol->data[i];
        if (!isfinite(x))
            return tt_error(ctx, TT_ERR_INVALID, "%s: voxel %zu is not finite", dir, i);
        if (x < vmin)
            vmin = x;
        if (x > vmax)
            vmax = x;
    }
    double slope = 1.0, intercept = 0.0;
    if (vmin < -32768.0 || vmax > 32767.0) {
        slope = (vmax - vmin) / 65535.0;
        intercept = vmin + 32768.0 * slope;
    }
    tt_status st = prepare_dir(ctx, dir, opt->overwrite);
    if (st)
        return st;

    uint64_t seed = opt->reproducible ? opt->uid_seed : tt_dicom_uid_seed_random();
    tt_volume_meta *m = NULL;
    if ((st = tt_volume_meta_create(ctx, &m)) != TT_OK)
        return st;
    tt_dicom_uid(seed, "study", 0, m->study_uid);
    tt_dicom_uid(seed, "series", 0, m->series_uid);
    tt_dicom_uid(seed, "frame-of-reference", 0, m->frame_of_reference_uid);
    snprintf(m->sop_class_uid, sizeof m->sop_class_uid, "%s", CT_IMAGE_STORAGE);
    snprintf(m->modality, sizeof m->modality, "%s", opt->modality ? opt->modality : "CT");
    snprintf(m->patient_name, sizeof m->patient_name, "%s",
             opt->patient_name ? opt->patient_name : "Phantom^TubeTree");
    snprintf(m->patient_id, sizeof m->patient_id, "%s",
             opt->patient_id ? opt->patient_id : "TT-PHANTOM");
    snprintf(m->series_description, sizeof m->series_description, "%s",
             opt->series_description ? opt->series_description : "tubetree volume");
    snprintf(m->manufacturer, sizeof m->manufacturer, "tubetree");
    snprintf(m->series_number, sizeof m->series_number, "1");
    snprintf(m->study_id, sizeof m->study_id, "1");
    if (opt->reproducible) {
        snprintf(m->study_date, sizeof m->study_date, "20000101");
        snprintf(m->study_time, sizeof m->study_time, "000000");
    } else {
        time_t now = time(NULL);
        struct tm tmv;
        gmtime_r(&now, &tmv);
        strftime(m->study_date, sizeof m->study_date, "%Y%m%d", &tmv);
        strftime(m->study_time, sizeof m->study_time, "%H%M%S", &tmv);
    }
    m->rescale_slope = slope;
    m->rescale_intercept = intercept;
    m->instance_count = vol->dim[2];
    m->source_slices = vol->dim[2];
    m->sop_instance_uids = tt_calloc(ctx, vol->dim[2], TT_UID_SIZE);
    size_t plane = vol->dim[0] * vol->dim[1];
    int16_t *pix = tt_alloc(ctx, plane * sizeof *pix);
    size_t dlen = strlen(dir);
    m->source_path = tt_alloc(ctx, dlen + 1);
    char *path = tt_alloc(ctx, dlen + 64), *tmp = tt_alloc(ctx, dlen + 96);
    if (!m->sop_instance_uids || !pix || !path || !tmp || !m->source_path) {
        st = tt_error(ctx, TT_ERR_NOMEM, "%s: out of memory", dir);
        goto done;
    }
    memcpy(m->source_path, dir, dlen + 1);
    double nrm[3] = {ax[0][1] * ax[1][2] - ax[0][2] * ax[1][1],
                     ax[0][2] * ax[1][0] - ax[0][0] * ax[1][2],
                     ax[0][0] * ax[1][1] - ax[0][1] * ax[1][0]};
    for (size_t k = 0; k < vol->dim[2]; ++k) {
        char *uid = m->sop_instance_uids + TT_UID_SIZE * k;
        tt_dicom_uid(seed, "instance", k, uid);
        const float *src = vol->data + k * plane;
        for (size_t i = 0; i < plane; ++i) {
            double q = nearbyint((src[i] - intercept) / slope);
            pix[i] = (int16_t)(q < -32768 ? -32768 : q > 32767 ? 32767 : q);
        }
        double ijk[3] = {0, 0, (double)k}, ipp[3];
        tt_volume_index_to_lps(vol, ijk, ipp);
        tt_itk_dicom_slice s;
        memset(&s, 0, sizeof s);
        s.cols = (unsigned)vol->dim[0];
        s.rows = (unsigned)vol->dim[1];
        s.pixels = pix;
        memcpy(s.ipp, ipp, sizeof s.ipp);
        memcpy(s.iop, ax[0], 3 * sizeof(double));
        memcpy(s.iop + 3, ax[1], 3 * sizeof(double));
        s.pixel_spacing[0] = vol->spacing[1];
        s.pixel_spacing[1] = vol->spacing[0];
        s.slice_thickness = vol->spacing[2];
        s.slice_location = ipp[0] * nrm[0] + ipp[1] * nrm[1] + ipp[2] * nrm[2];
        s.slope = slope;
        s.intercept = intercept;
        s.instance_number = (long)k + 1;
        s.sop_class_uid = m->sop_class_uid;
        s.sop_instance_uid = uid;
        s.study_uid = m->study_uid;
        s.series_uid = m->series_uid;
        s.frame_uid = m->frame_of_reference_uid;
        s.modality = m->modality;
        s.patient_name = m->patient_name;
        s.patient_id = m->patient_id;
        s.study_date = m->study_date;
        s.study_time = m->study_time;
        s.study_id = m->study_id;
        s.series_description = m->series_description;
        s.series_number = m->series_number;
        s.manufacturer = m->manufacturer;
        snprintf(path, dlen + 64, "%s/IM%04zu.dcm", dir, k + 1);
        snprintf(tmp, dlen + 96, "%s/.IM%04zu.dcm.tmp-%ld", dir, k + 1, (long)getpid());
        char err[512] = "";
        int rc = tt_itk_dicom_write_slice(tmp, &s, err, sizeof err);
        if (rc) {
            remove(tmp);
            st = tt_error(ctx, rc == TT_ADAPTER_NOMEM ? TT_ERR_NOMEM : TT_ERR_IO, "%s: %s", path,
                          err);
            goto done;
        }
        if ((st = tt_rename_into_place(ctx, tmp, path)) != TT_OK)
            goto done;
    }
done:
    tt_free(ctx, pix);
    tt_free(ctx, path);
    tt_free(ctx, tmp);
    if (st == TT_OK && written)
        *written = m;
    else
        tt_volume_meta_free(m);
    return st;
}
