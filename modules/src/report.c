/* report.json: what a run read, did, measured and wrote (cJSON).
 *
 * Stable for the programs that read it: "schema_version" counts changes of
 * its layout (a key renamed or removed, a meaning changed; new keys do not
 * count), every key is snake_case (parameter names and fact keys "a-b" are
 * written "a_b"), and each warning is written twice: its text in "warnings"
 * and an object {code, message, stage} in "warning_details", code a stable
 * snake_case name of its kind. */
#include "tubetree/pipeline.h"

#include <cjson/cJSON.h>
#include <ctype.h>
#include <stdio.h>
#include <string.h>

#define TT_REPORT_SCHEMA_VERSION 2 /* 2: snake_case keys, schema_version, warning_details */

/* A key in snake_case: '-' and ' ' become '_', upper case lower case. */
static const char *snake(const char *key, char *buf, size_t size)
{
    size_t i = 0;
    for (; key[i] && i + 1 < size; i++) {
        char c = key[i];
        buf[i] = c == '-' || c == ' ' ? '_' : (char)tolower((unsigned char)c);
    }
    buf[i] = 0;
    return buf;
}

/* The kind of a warning, from its text: the words that every message of that
 * kind carries (the messages are made in many places; their codes are kept
 * here, in one table, so a reader can rely on them). */
static const char *warning_code(const char *text)
{
    static const struct { const char *words, *code; } kinds[] = {
        {"skipped corrupt DICOM", "dicom_file_corrupt"},
        {"more corrupt DICOM", "dicom_file_corrupt"},
        {"not readable DICOM", "dicom_file_unreadable"},
        {"localizer image", "dicom_localizer_dropped"},
        {"duplicate slice", "dicom_duplicate_slice"},
        {"no Image Orientation", "dicom_orientation_assumed"},
        {"no valid Pixel Spacing", "dicom_spacing_assumed"},
        {"resampl", "volume_resampled"},
        {"several series", "series_chosen"},
        {"series", "series_chosen"},
        {"radius 0", "radius_zero_repaired"},
        {"re-rooted", "tree_rerooted"},
        {"not a tube here", "tre_parent_missing"},
        {"unsupported statements", "file_statements_ignored"},
        {"fan-triangulated", "polygons_triangulated"},
        {"removed the branch", "branch_removed"},
        {"shorter than its joint", "root_segment_short"},
        {"intersecting face pairs", "fit_self_intersections"},
        {"self-intersecting face pairs", "self_intersections"},
        {"consistently oriented 2-manifold", "not_manifold"},
        {"fit skipped", "fit_skipped"},
        {"glTF has its own frame", "space_not_applied"},
        {"Frame of Reference", "seg_new_frame_of_reference"},
        {"no instances", "seg_no_referenced_instances"},
        {"duplicate points removed", "duplicate_points_removed"},
        {"prepare:", "prepare_repair"},
        {"unknown units", "units_unknown"},
        {"lumen leak cut", "lumen_leak_cut"},
    };
    for (size_t i = 0; i < sizeof kinds / sizeof kinds[0]; i++)
        if (strstr(text, kinds[i].words))
            return kinds[i].code;
    return "warning";
}

static cJSON *numbers(const double *v, int n)
{
    cJSON *a = cJSON_CreateArray();
    for (int i = 0; a && i < n; i++)
        cJSON_AddItemToArray(a, cJSON_CreateNumber(v[i]));
    return a;
}

static void add_size(cJSON *o, const char *key, size_t v) { cJSON_AddNumberToObject(o, key, (double)v); }

static cJSON *input_json(const tt_job *job)
{
    cJSON *in = cJSON_CreateObject();
    const char *path = tt_job_input(job);
    cJSON_AddStringToObject(in, "path", path ? path : "");
    tt_volume *vol = tt_job_volume((tt_job *)job);
    if (vol->data) {
        const tt_volume_meta *m = vol->meta;
        cJSON_AddStringToObject(in, "kind", m && m->instance_count ? "dicom" : "volume");
        double dim[3] = {(double)vol->dim[0], (double)vol->dim[1], (double)vol->dim[2]};
        cJSON_AddItemToObject(in, "size", numbers(dim, 3));
        cJSON_AddItemToObject(in, "spacing", numbers(vol->spacing, 3));
        cJSON_AddItemToObject(in, "origin", numbers(vol->origin, 3));
        cJSON_AddItemToObject(in, "orientation", numbers(vol->direction, 9));
        cJSON_AddStringToObject(in, "space", "LPS");
        if (m) {
            cJSON_AddStringToObject(in, "modality", m->modality);
            cJSON_AddStringToObject(in, "series_uid", m->series_uid);
            cJSON_AddStringToObject(in, "study_uid", m->study_uid);
            cJSON_AddStringToObject(in, "frame_of_reference_uid", m->frame_of_reference_uid);
            cJSON_AddStringToObject(in, "series_description", m->series_description);
            add_size(in, "slices", m->source_slices);
            cJSON_AddBoolToObject(in, "resampled", m->resampled);
            cJSON_AddNumberToObject(in, "gantry_tilt_deg", m->gantry_tilt_deg);
            cJSON_AddStringToObject(in, "notes", m->notes ? m->notes : "");
        }
    } else if (path && tt_is_tree_path(path)) {
        cJSON_AddStringToObject(in, "kind", "centerlines");
    } else {
        cJSON_AddStringToObject(in, "kind", path ? "unknown" : "none");
    }
    return in;
}

static cJSON *params_json(const tt_params *params)
{
    cJSON *o = cJSON_CreateObject();
    for (size_t i = 0; i < tt_params_count(params); i++) {
        const tt_param_def *d = tt_params_def(params, i);
        const char *text = tt_params_text(params, d->name);
        char kb[128];
        const char *key = snake(d->name, kb, sizeof kb);
        if (!text) {
            cJSON_AddNullToObject(o, key);
            continue;
        }
        switch (d->type) {
        case TT_PARAM_BOOL: cJSON_AddBoolToObject(o, key, tt_params_bool(params, d->name)); break;
        case TT_PARAM_INT: cJSON_AddNumberToObject(o, key, (double)tt_params_int(params, d->name)); break;
        case TT_PARAM_DOUBLE: cJSON_AddNumberToObject(o, key, tt_params_double(params, d->name)); break;
        case TT_PARAM_POINT: {
            double p[3];
            tt_params_point(params, d->name, p);
            cJSON_AddItemToObject(o, key, numbers(p, 3));
            break;
        }
        default: cJSON_AddStringToObject(o, key, text); break;
        }
    }
    return o;
}

static cJSON *tree_json(const tt_tree *t)
{
    if (!t)
        return cJSON_CreateNull();
    cJSON *o = cJSON_CreateObject();
    add_size(o, "components", tt_tree_component_count(t));
    add_size(o, "segments", tt_tree_segment_count(t));
    add_size(o, "cross_sections", tt_tree_section_count(t));
    add_size(o, "slabs", tt_tree_slab_count(t));
    return o;
}

/* The tile statistics, with the keys of `tubetree mesh --stats`. */
static void add_tile_stats(cJSON *o, const tt_tile_stats *s)
{
    add_size(o, "components", s->components);
    add_size(o, "segments", s->segments);
    add_size(o, "joints", s->joints);
    add_size(o, "branches", s->branches);
    add_size(o, "backward", s->backward);
    add_size(o, "leaves", s->leaves);
    add_size(o, "cross_sections", s->cross_sections);
    add_size(o, "slabs", s->slabs);
    add_size(o, "vertices", s->vertices);
    add_size(o, "quads", s->quads);
    add_size(o, "tilejoint_visits", s->tilejoint_visits);
    cJSON_AddNumberToObject(o, "max_twist_deg", s->max_twist_deg);
    cJSON_AddNumberToObject(o, "seconds", s->seconds);
}

static cJSON *check_json(const tt_mesh_report *r)
{
    cJSON *o = cJSON_CreateObject();
    add_size(o, "vertices", r->vertices);
    add_size(o, "faces", r->faces);
    add_size(o, "edges", r->edges);
    add_size(o, "unused_vertices", r->unused_vertices);
    add_size(o, "degenerate_faces", r->degenerate_faces);
    add_size(o, "boundary_edges", r->boundary_edges);
    add_size(o, "nonmanifold_edges", r->nonmanifold_edges);
    add_size(o, "misoriented_edges", r->misoriented_edges);
    add_size(o, "nonmanifold_vertices", r->nonmanifold_vertices);
    add_size(o, "boundary_loops", r->boundary_loops);
    add_size(o, "components", r->components);
    cJSON_AddNumberToObject(o, "euler", (double)r->euler);
    if (r->self_intersections_checked)
        add_size(o, "self_intersections", r->self_intersections);
    else
        cJSON_AddNullToObject(o, "self_intersections");
    add_size(o, "folds", r->folds);
    cJSON_AddBoolToObject(o, "manifold", r->manifold);
    cJSON_AddBoolToObject(o, "oriented", r->oriented);
    cJSON_AddBoolToObject(o, "closed", r->closed);
    return o;
}

static cJSON *report(const tt_job *job, const tt_params *params)
{
    cJSON *root = cJSON_CreateObject();
    cJSON_AddNumberToObject(root, "schema_version", TT_REPORT_SCHEMA_VERSION);
    cJSON *tool = cJSON_AddObjectToObject(root, "tubetree");
    cJSON_AddStringToObject(tool, "version", TT_VERSION_STRING);
    cJSON_AddItemToObject(root, "input", input_json(job));
    cJSON_AddItemToObject(root, "parameters", params_json(params));

    cJSON *stages = cJSON_AddArrayToObject(root, "stages");
    double total = 0;
    for (size_t i = 0; i < tt_job_record_count(job); i++) {
        const tt_stage_record *r = tt_job_record(job, i);
        cJSON *s = cJSON_CreateObject();
        cJSON_AddStringToObject(s, "name", r->stage);
        cJSON_AddStringToObject(s, "status", tt_status_name(r->status));
        cJSON_AddNumberToObject(s, "seconds", r->seconds);
        cJSON_AddNumberToObject(s, "cpu_seconds", r->cpu_seconds);
        cJSON_AddNumberToObject(s, "peak_rss_mb", r->peak_rss_mb);
        cJSON_AddNumberToObject(s, "rss_mb", r->rss_mb);
        add_size(s, "warnings", r->warnings);
        cJSON_AddItemToArray(stages, s);
        total += r->seconds;
    }
    cJSON_AddNumberToObject(root, "seconds", total);

    cJSON *tree = cJSON_AddObjectToObject(root, "tree");
    cJSON_AddItemToObject(tree, "raw", tree_json(tt_job_raw_tree(job)));
    const tt_tree *prepared = tt_job_tree(job);
    cJSON_AddItemToObject(tree, "prepared",
                          prepared != tt_job_raw_tree(job) ? tree_json(prepared) : cJSON_CreateNull());

    cJSON *mesh = cJSON_AddObjectToObject(root, "mesh");
    const tt_tile_stats *ts = tt_job_tile_stats(job);
    if (ts) {
        cJSON *b = cJSON_AddObjectToObject(mesh, "base");
        add_tile_stats(b, ts);
    }
    const tt_mesh *fin = tt_job_final_mesh(job);
    if (fin) {
        cJSON *f = cJSON_AddObjectToObject(mesh, "surface");
        add_size(f, "vertices", fin->point_count);
        add_size(f, fin->face_size == 4 ? "quads" : "triangles", fin->face_count);
    }
    const tt_mesh_report *chk = tt_job_check(job);
    cJSON_AddItemToObject(root, "checks", chk ? check_json(chk) : cJSON_CreateNull());

    cJSON *facts = cJSON_AddObjectToObject(root, "facts");
    for (size_t i = 0; i < tt_job_fact_count(job); i++) {
        const char *stage, *key, *text;
        double value;
        tt_job_fact_get(job, i, &stage, &key, &value, &text);
        char kb[128];
        key = snake(key, kb, sizeof kb);
        cJSON *g = cJSON_GetObjectItemCaseSensitive(facts, stage);
        if (!g)
            g = cJSON_AddObjectToObject(facts, stage);
        cJSON_DeleteItemFromObjectCaseSensitive(g, key); /* last value wins */
        if (text)
            cJSON_AddStringToObject(g, key, text);
        else
            cJSON_AddNumberToObject(g, key, value);
    }
    cJSON *w = cJSON_AddArrayToObject(root, "warnings");
    cJSON *wd = cJSON_AddArrayToObject(root, "warning_details");
    for (size_t i = 0; i < tt_job_warning_count(job); i++) {
        const char *text = tt_job_warning(job, i), *stage = NULL;
        cJSON_AddItemToArray(w, cJSON_CreateString(text));
        for (size_t k = 0; k < tt_job_record_count(job) && !stage; k++) {
            const tt_stage_record *r = tt_job_record(job, k);
            if (i >= r->first_warning && i < r->first_warning + r->warnings)
                stage = r->stage;
        }
        cJSON *o = cJSON_CreateObject();
        cJSON_AddStringToObject(o, "code", warning_code(text));
        cJSON_AddStringToObject(o, "message", text);
        if (stage)
            cJSON_AddStringToObject(o, "stage", stage);
        else
            cJSON_AddNullToObject(o, "stage");
        cJSON_AddItemToArray(wd, o);
    }
    cJSON *files = cJSON_AddArrayToObject(root, "files");
    for (size_t i = 0; i < tt_job_file_count(job); i++) {
        const char *f = tt_job_file(job, i), *slash = strrchr(f, '/');
        cJSON_AddItemToArray(files, cJSON_CreateString(slash ? slash + 1 : f));
    }
    return root;
}

tt_status tt_report_json(tt_context *ctx, const tt_job *job, const tt_params *params, char **json)
{
    *json = NULL;
    cJSON *root = report(job, params);
    char *text = root ? cJSON_Print(root) : NULL;
    cJSON_Delete(root);
    if (!text)
        return tt_error(ctx, TT_ERR_NOMEM, "report.json: out of memory");
    size_t n = strlen(text) + 1;
    *json = tt_alloc(ctx, n + 1);
    if (*json) {
        memcpy(*json, text, n - 1);
        (*json)[n - 1] = '\n';
        (*json)[n] = 0;
    }
    cJSON_free(text);
    return *json ? TT_OK : tt_error(ctx, TT_ERR_NOMEM, "report.json: out of memory");
}

tt_status tt_write_report(tt_context *ctx, const tt_job *job, const tt_params *params,
                          const char *path)
{
    char *json;
    tt_status st = tt_report_json(ctx, job, params, &json);
    if (st)
        return st;
    tt_output out;
    st = tt_output_open(ctx, path, &out);
    if (!st) {
        fputs(json, (FILE *)out.file);
        st = tt_output_commit(&out);
    }
    tt_free(ctx, json);
    return st;
}
