/* DICOM Surface Segmentation: everything but the data-set plumbing, which is
 * GDCM's (gdcm_seg.cxx).  Here: checks, triangles and 1-based indices, float
 * points, UIDs (random or derived from the input), dates, the identity taken
 * from the source CT, the temporary file and the rename. */
#define _POSIX_C_SOURCE 200809L
#include "tubetree/modules.h"

#include "tubetree/extraction.h"

#include "gdcm_seg.h"
#include "seg_identity.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

void tt_seg_options_default(tt_seg_options *opt)
{
    memset(opt, 0, sizeof *opt);
    opt->label = "Vessels";
    opt->series_description = "tubetree vessel surface";
    opt->algorithm_name = "tubetree";
    opt->algorithm_version = TT_VERSION_STRING;
    opt->type_code = "59820001";
    opt->type_scheme = "SCT";
    opt->type_meaning = "Blood vessel";
    opt->color[0] = 216;
    opt->color[1] = 101;
    opt->color[2] = 79;
    opt->opacity = 1.0;
    opt->series_number = 9001;
}

static const char *or_default(const char *s, const char *d) { return s && *s ? s : d; }

#define FNV_OFFSET 0xcbf29ce484222325ULL

/* FNV-1a 64 over bytes, continuing from h (the reproducible UIDs' seed). */
static uint64_t fnv1a(uint64_t h, const void *data, size_t size)
{
    const unsigned char *p = data;
    for (size_t i = 0; i < size; i++)
        h = (h ^ p[i]) * 0x100000001b3ULL;
    return h;
}

static int has_high_bytes(const char *s)
{
    for (; s && *s; s++)
        if ((unsigned char)*s >= 0x80)
            return 1;
    return 0;
}

/* Content Label is CS: upper-case letters, digits, space and '_', <= 16. */
static void content_label(const char *label, char out[17])
{
    size_t n = 0;
    for (const char *p = label; *p && n < 16; p++) {
        char c = *p;
        if (c >= 'a' && c <= 'z')
            c = (char)(c - 'a' + 'A');
        if (!((c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9')))
            c = '_';
        out[n++] = c;
    }
    out[n] = '\0';
    if (n == 0)
        snprintf(out, 17, "SURFACE");
}

/* Content date and time in UTC: now, or SOURCE_DATE_EPOCH when set (for
 * byte-identical reproducible files). */
static void content_datetime(char date[9], char tm_out[7])
{
    time_t t = time(NULL);
    const char *sde = getenv("SOURCE_DATE_EPOCH");
    if (sde && *sde) {
        char *end = NULL;
        long long v = strtoll(sde, &end, 10);
        if (end && *end == '\0' && v >= 0)
            t = (time_t)v;
    }
    struct tm g;
    if (!gmtime_r(&t, &g))
        memset(&g, 0, sizeof g);
    unsigned y = (unsigned)(g.tm_year + 1900) % 10000u, mo = (unsigned)(g.tm_mon + 1) % 100u;
    unsigned d = (unsigned)g.tm_mday % 100u, h = (unsigned)g.tm_hour % 100u;
    unsigned mi = (unsigned)g.tm_min % 100u, s = (unsigned)g.tm_sec % 100u;
    snprintf(date, 9, "%04u%02u%02u", y, mo, d);
    snprintf(tm_out, 7, "%02u%02u%02u", h, mi, s);
}

static tt_status check_surface(tt_context *ctx, const tt_mesh *m, const char *path)
{
    if (!m || m->point_count == 0 || m->face_count == 0)
        return tt_error(ctx, TT_ERR_USAGE, "%s: no surface to write (no points or faces)", path);
    if (m->face_size != 3 && m->face_size != 4)
        return tt_error(ctx, TT_ERR_INVALID, "%s: faces of %u vertices (want 3 or 4)", path,
                        m->face_size);
    if (m->point_count > UINT32_MAX - 1)
        return tt_error(ctx, TT_ERR_LIMIT, "%s: %zu points do not fit 32-bit DICOM indices", path,
                        m->point_count);
    for (size_t i = 0; i < 3 * m->point_count; i++)
        if (!isfinite(m->points[i]) || fabs(m->points[i]) > 3.0e38)
            return tt_error(ctx, TT_ERR_INVALID, "%s: point %zu is not a finite float", path, i / 3);
    for (size_t f = 0; f < m->face_count * m->face_size; f++)
        if (m->faces[f] >= m->point_count)
            return tt_error(ctx, TT_ERR_INVALID, "%s: face %zu refers to point %u of %zu", path,
                            f / m->face_size, m->faces[f], m->point_count);
    return TT_OK;
}

/* Does the source carry a DICOM identity we can join? */
static int usable_source(const tt_volume_meta *s)
{
    return s && s->study_uid[0] && s->frame_of_reference_uid[0];
}

int tt_seg_identity_fill_(tt_context *ctx, const tt_volume_meta *source, const tt_seg_options *opt,
                          const char *kind, const tt_seg_digest_part_ *parts, size_t nparts,
                          const char *series_description, const char *path,
                          tt_seg_identity_ *id, tt_gdcm_seg_input *in)
{
    /* identity: the source's, or a new Study and Frame of Reference */
    int joined = usable_source(source);
    if (!joined)
        tt_warn(ctx, "%s: %s; the %s gets a new Study and Frame of Reference, so viewers "
                     "will not overlay it on the CT",
                path, source ? "the source volume has no DICOM Study/Frame of Reference UID"
                             : "no source DICOM series given", kind);
    const char *label = or_default(opt->label, "Vessels");
    /* UIDs from one seed (tt_dicom_uid): random, or a digest of what makes
     * this object this object, so the same input gives the same UIDs */
    uint64_t seed = tt_dicom_uid_seed_random();
    char what[64];
    if (opt->reproducible_uids) {
        snprintf(what, sizeof what, "tubetree %s segmentation", kind);
        seed = fnv1a(FNV_OFFSET, what, strlen(what) + 1);
        const char *sid = joined ? source->series_uid : "";
        seed = fnv1a(seed, sid, strlen(sid) + 1);
        seed = fnv1a(seed, label, strlen(label) + 1);
        for (size_t i = 0; i < nparts; i++)
            seed = fnv1a(seed, parts[i].data, parts[i].size);
    }
    snprintf(what, sizeof what, "%s series", kind);
    tt_dicom_uid(seed, what, 0, id->series_uid);
    snprintf(what, sizeof what, "%s instance", kind);
    tt_dicom_uid(seed, what, 0, id->sop_uid);
    tt_dicom_uid(seed, "study", 0, id->study_uid);
    tt_dicom_uid(seed, "frame-of-reference", 0, id->for_uid);
    snprintf(what, sizeof what, "%s dimension organization", kind);
    tt_dicom_uid(seed, what, 0, id->dimension_uid);
    content_datetime(id->date, id->time);
    content_label(label, id->content_label);

    in->patient_name = joined ? source->patient_name : "";
    in->patient_id = joined ? source->patient_id : "";
    in->patient_birth_date = joined ? source->patient_birth_date : "";
    in->patient_sex = joined ? source->patient_sex : "";
    in->study_uid = joined ? source->study_uid : id->study_uid;
    in->study_date = joined ? source->study_date : id->date;
    in->study_time = joined ? source->study_time : id->time;
    in->study_id = joined ? source->study_id : "";
    in->study_description = joined ? source->study_description : "";
    in->frame_of_reference_uid = joined ? source->frame_of_reference_uid : id->for_uid;
    in->series_uid = id->series_uid;
    in->sop_instance_uid = id->sop_uid;
    in->series_description = or_default(opt->series_description, series_description);
    in->series_number = opt->series_number > 0 ? opt->series_number : 9001;
    in->content_date = id->date;
    in->content_time = id->time;
    in->manufacturer = "tubetree";
    in->model_name = "tubetree";
    in->device_serial = "1";
    in->software_version = TT_VERSION_STRING;
    in->source_series_uid = joined ? source->series_uid : "";
    in->source_sop_class_uid =
        joined ? or_default(source->sop_class_uid, "1.2.840.10008.5.1.4.1.1.2") : "";
    in->source_instance_uids = joined ? source->sop_instance_uids : NULL;
    in->source_instance_count =
        joined && source->sop_instance_uids && source->series_uid[0] ? source->instance_count : 0;
    in->content_label = id->content_label;
    in->label = label;
    in->description = opt->description;
    in->algorithm_name = or_default(opt->algorithm_name, "tubetree");
    in->algorithm_version = or_default(opt->algorithm_version, TT_VERSION_STRING);
    in->type_code = or_default(opt->type_code, "59820001");
    in->type_scheme = or_default(opt->type_scheme, "SCT");
    in->type_meaning = or_default(opt->type_meaning, "Blood vessel");
    memcpy(in->color, opt->color, 3);
    in->opacity = opt->opacity >= 0 && opt->opacity <= 1 ? opt->opacity : 1.0;
    const char *texts[] = {in->patient_name, in->study_description, in->series_description,
                           in->label, in->description, in->algorithm_name, in->type_meaning};
    in->charset = "";
    for (size_t i = 0; i < sizeof texts / sizeof texts[0]; i++)
        if (has_high_bytes(texts[i]))
            in->charset = "ISO_IR 192"; /* UTF-8 */
    if (joined && source->instance_count == 0)
        tt_warn(ctx, "%s: the source lists no instances; the Referenced Series Sequence is "
                     "left out", path);
    return joined;
}

tt_status tt_write_surface_segmentation(tt_context *ctx, const tt_mesh *surface,
                                        const tt_volume_meta *source,
                                        const tt_seg_options *opt, const char *path)
{
    tt_seg_options def;
    if (!opt) {
        tt_seg_options_default(&def);
        opt = &def;
    }
    if (!path || !*path)
        return tt_error(ctx, TT_ERR_USAGE, "surface segmentation: no output path");
    tt_status st = check_surface(ctx, surface, path);
    if (st)
        return st;
    uint64_t bytes = (uint64_t)surface->point_count * 12 * (surface->normals ? 2 : 1) +
                     (uint64_t)surface->face_count * 12 * (surface->face_size == 4 ? 2 : 1);
    if (bytes > tt_context_limit(ctx, TT_LIMIT_OUTPUT_BYTES))
        return tt_error(ctx, TT_ERR_LIMIT, "%s: about %llu bytes exceed the output limit", path,
                        (unsigned long long)bytes);

    /* triangles, 1-based 32-bit; float points and normals */
    tt_mesh tri;
    tt_mesh_init(&tri);
    const tt_mesh *t = surface;
    if (surface->face_size == 4) {
        st = tt_mesh_triangulate(ctx, surface, &tri);
        if (st)
            return st;
        t = &tri;
    }
    size_t np = t->point_count, nt = t->face_count;
    float *pts = tt_calloc(ctx, 3 * np, sizeof(float));
    float *nrm = t->normals ? tt_calloc(ctx, 3 * np, sizeof(float)) : NULL;
    uint32_t *idx = tt_calloc(ctx, 3 * nt, sizeof(uint32_t));
    char *tmp = NULL;
    if (!pts || !idx || (t->normals && !nrm)) {
        st = tt_error(ctx, TT_ERR_NOMEM, "%s: out of memory for %zu points", path, np);
        goto done;
    }
    for (size_t i = 0; i < 3 * np; i++)
        pts[i] = (float)t->points[i];
    if (nrm)
        memcpy(nrm, t->normals, 3 * np * sizeof(float));
    for (size_t i = 0; i < 3 * nt; i++)
        idx[i] = t->faces[i] + 1;

    tt_gdcm_seg_input in;
    memset(&in, 0, sizeof in);
    in.points = pts;
    in.point_count = np;
    in.normals = nrm;
    in.triangles = idx;
    in.triangle_count = nt;
    tt_seg_identity_ id;
    const tt_seg_digest_part_ parts[] = {{pts, 3 * np * sizeof(float)},
                                         {idx, 3 * nt * sizeof(uint32_t)}};
    tt_seg_identity_fill_(ctx, source, opt, "surface", parts, 2, "tubetree vessel surface", path,
                          &id, &in);
    /* Finite Volume and Manifold from the mesh checker, on the surface as
     * given (splitting quads changes neither); no self-intersection test:
     * that is the report's job and too slow to repeat here */
    tt_mesh_report rep;
    tt_check_options chk = {0};
    if (tt_mesh_check(ctx, surface, &chk, &rep) == TT_OK) {
        in.finite_volume = rep.closed ? 1 : 0;
        in.manifold = rep.manifold ? 1 : 0;
    } else {
        tt_clear_error(ctx);
        in.finite_volume = in.manifold = -1;
    }

    st = tt_temp_path(ctx, path, &tmp);
    if (st)
        goto done;
    char err[512] = "";
    int rc = tt_gdcm_write_surface_seg(&in, tmp, err, sizeof err);
    if (rc != 0) {
        remove(tmp);
        st = tt_error(ctx, rc == TT_ADAPTER_NOMEM ? TT_ERR_NOMEM : TT_ERR_IO, "%s: %s", path,
                      err[0] ? err : "GDCM failed");
        goto done;
    }
    st = tt_rename_into_place(ctx, tmp, path);
done:
    tt_free(ctx, tmp);
    tt_free(ctx, pts);
    tt_free(ctx, nrm);
    tt_free(ctx, idx);
    tt_mesh_free(&tri);
    return st;
}

static tt_status read_here(tt_context *ctx, const char *path, tt_mesh *out, tt_seg_info *info)
{
    tt_gdcm_seg_read r;
    char err[512] = "";
    int rc = tt_gdcm_read_surface_seg(ctx, path, &r, err, sizeof err);
    if (rc != 0)
        return tt_error(ctx, rc == TT_ADAPTER_NOMEM ? TT_ERR_NOMEM : TT_ERR_PARSE, "%s: %s", path,
                        err);
    tt_status st = TT_OK;
    for (size_t i = 0; i < 3 * r.triangle_count; i++)
        if (r.triangles[i] < 1 || r.triangles[i] > r.point_count) {
            st = tt_error(ctx, TT_ERR_PARSE,
                          "%s: triangle %zu refers to point %u of %zu (indices are 1-based)",
                          path, i / 3, r.triangles[i], r.point_count);
            goto done;
        }
    tt_mesh_free(out);
    st = tt_mesh_reserve(ctx, out, r.point_count, r.triangle_count, 3, 0, 0);
    if (st)
        goto done;
    for (size_t i = 0; i < 3 * r.point_count; i++)
        out->points[i] = r.points[i];
    for (size_t i = 0; i < 3 * r.triangle_count; i++)
        out->faces[i] = r.triangles[i] - 1;
    out->point_count = r.point_count;
    out->face_count = r.triangle_count;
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
done:
    tt_free(ctx, r.points);
    tt_free(ctx, r.triangles);
    return st;
}

/* With isolation enabled (extraction.h) GDCM reads in a child, like the
 * other third-party readers: its mesh (points, triangles) and info come back
 * through isolate.c, and a crash, abort, hang or memory blow-up in GDCM is
 * TT_ERR_PARSE naming the file. */
typedef struct seg_job {
    const char *path;
    tt_mesh *out;
    tt_seg_info *info;
} seg_job;

static tt_status seg_child(tt_context *ctx, void *arg, int fd)
{
    seg_job *j = arg;
    tt_mesh m;
    tt_mesh_init(&m);
    tt_seg_info info;
    memset(&info, 0, sizeof info);
    tt_status st = read_here(ctx, j->path, &m, &info);
    if (!st && !(st = tt_fd_write_(ctx, fd, &info, sizeof info)))
        st = tt_fd_write_mesh_(ctx, fd, &m);
    tt_mesh_free(&m); /* the child exits, but leak checkers (valgrind) follow it */
    return st;
}

static tt_status seg_load(tt_context *ctx, void *arg, int fd)
{
    seg_job *j = arg;
    tt_seg_info info;
    tt_status st = tt_fd_read_(ctx, fd, &info, sizeof info);
    if (!st)
        st = tt_fd_read_mesh_(ctx, fd, j->path, j->out);
    if (!st && j->info)
        *j->info = info;
    return st;
}

tt_status tt_read_surface_segmentation(tt_context *ctx, const char *path, tt_mesh *out,
                                       tt_seg_info *info)
{
    if (!path || !out)
        return tt_error(ctx, TT_ERR_USAGE, "tt_read_surface_segmentation: no path or mesh");
    if (!tt_isolated_enabled_())
        return read_here(ctx, path, out, info);
    seg_job j = {path, out, info};
    return tt_isolated_(ctx, path, "DICOM (GDCM)", "DICOM Surface Segmentation", seg_child,
                        seg_load, &j);
}
