/* 3D Slicer markups files (.mrk.json, Slicer's markups schema v1.0.3) with
 * cJSON: the centerline tree as curves, and seed points read from a file. */
#include "tubetree/modules.h"

#include <cjson/cJSON.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MARKUPS_SCHEMA                                                                         \
    "https://raw.githubusercontent.com/slicer/slicer/master/Modules/Loadable/Markups/"         \
    "Resources/Schema/markups-schema-v1.0.3.json#"

static cJSON *triple(double a, double b, double c)
{
    double v[3] = {a, b, c};
    return cJSON_CreateDoubleArray(v, 3);
}

/* One curve: the segment's cross-sections, its radii as "Radius". */
static cJSON *curve(const tt_tree *tree, size_t i, int ras)
{
    const tt_segment *g = &tt_tree_segments(tree)[i];
    const tt_section *s = tt_tree_sections(tree) + g->first;
    cJSON *m = cJSON_CreateObject();
    char name[64];
    snprintf(name, sizeof name, "Branch %zu", i);
    cJSON_AddStringToObject(m, "type", "Curve");
    cJSON_AddStringToObject(m, "name", name);
    cJSON_AddStringToObject(m, "coordinateSystem", ras ? "RAS" : "LPS");
    cJSON_AddStringToObject(m, "coordinateUnits", "mm");
    cJSON_AddBoolToObject(m, "locked", 1);
    cJSON_AddStringToObject(m, "labelFormat", "%N-%d");
    cJSON *cps = cJSON_AddArrayToObject(m, "controlPoints");
    cJSON *radii = cJSON_CreateArray();
    double sum = 0;
    for (uint32_t j = 0; j < g->count; j++) {
        cJSON *p = cJSON_CreateObject();
        char id[32];
        snprintf(id, sizeof id, "%u", j + 1);
        cJSON_AddStringToObject(p, "id", id);
        snprintf(name, sizeof name, "B%zu-%u", i, j + 1);
        cJSON_AddStringToObject(p, "label", name);
        double f = ras ? -1 : 1;
        cJSON_AddItemToObject(p, "position", triple(f * s[j].c[0], f * s[j].c[1], s[j].c[2]));
        cJSON_AddBoolToObject(p, "selected", 1);
        cJSON_AddBoolToObject(p, "locked", 1);
        cJSON_AddBoolToObject(p, "visibility", 1);
        cJSON_AddStringToObject(p, "positionStatus", "defined");
        cJSON_AddItemToArray(cps, p);
        cJSON_AddItemToArray(radii, cJSON_CreateNumber(s[j].r));
        sum += s[j].r;
    }
    cJSON *ms = cJSON_AddArrayToObject(m, "measurements");
    cJSON *r = cJSON_CreateObject();
    cJSON_AddStringToObject(r, "name", "Radius");
    cJSON_AddBoolToObject(r, "enabled", 1);
    cJSON_AddNumberToObject(r, "value", g->count ? sum / g->count : 0);
    cJSON_AddStringToObject(r, "units", "mm");
    cJSON_AddStringToObject(r, "description",
                            "vessel radius at each control point (value: the branch's mean)");
    cJSON_AddStringToObject(r, "printFormat", "%5.2f %s");
    cJSON_AddItemToObject(r, "controlPointValues", radii);
    cJSON_AddItemToArray(ms, r);
    cJSON *d = cJSON_AddObjectToObject(m, "display");
    cJSON_AddBoolToObject(d, "visibility", 1);
    cJSON_AddItemToObject(d, "color", triple(1.0, 0.85, 0.2));
    cJSON_AddBoolToObject(d, "pointLabelsVisibility", 0);
    return m;
}

tt_status tt_markups_write_curves(tt_context *ctx, const tt_tree *tree, const char *path,
                                  const char *space)
{
    int ras = space && !strcmp(space, "RAS");
    cJSON *root = cJSON_CreateObject();
    if (!root)
        return tt_error(ctx, TT_ERR_NOMEM, "%s: out of memory", path);
    cJSON_AddStringToObject(root, "@schema", MARKUPS_SCHEMA);
    cJSON *list = cJSON_AddArrayToObject(root, "markups");
    for (size_t i = 0; list && i < tt_tree_segment_count(tree); i++)
        cJSON_AddItemToArray(list, curve(tree, i, ras));
    char *text = cJSON_Print(root);
    cJSON_Delete(root);
    if (!text)
        return tt_error(ctx, TT_ERR_NOMEM, "%s: out of memory", path);
    tt_output out;
    tt_status st = tt_output_open(ctx, path, &out);
    if (!st) {
        fputs(text, (FILE *)out.file);
        fputc('\n', (FILE *)out.file);
        st = tt_output_commit(&out);
    }
    cJSON_free(text);
    return st;
}

static char *slurp(tt_context *ctx, const char *path, tt_status *st)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        *st = tt_error(ctx, TT_ERR_IO, "%s: cannot open the markups file: %s", path, strerror(errno));
        return NULL;
    }
    size_t cap = 4096, n = 0;
    char *buf = tt_alloc(ctx, cap);
    while (buf) {
        size_t k = fread(buf + n, 1, cap - n - 1, f);
        n += k;
        if (k == 0)
            break;
        if (n + 1 == cap) {
            if (cap >= ((size_t)64 << 20)) {
                tt_free(ctx, buf);
                fclose(f);
                *st = tt_error(ctx, TT_ERR_LIMIT, "%s: a markups file larger than 64 MB", path);
                return NULL;
            }
            char *nb = tt_realloc(ctx, buf, cap * 2);
            if (!nb) {
                tt_free(ctx, buf);
                buf = NULL;
                break;
            }
            buf = nb;
            cap *= 2;
        }
    }
    fclose(f);
    if (!buf) {
        *st = tt_error(ctx, TT_ERR_NOMEM, "%s: out of memory", path);
        return NULL;
    }
    buf[n] = 0;
    *st = TT_OK;
    return buf;
}

/* The control points of one markup, appended to xyz (LPS). */
static tt_status markup_points(tt_context *ctx, const char *path, const cJSON *m, double **xyz,
                               size_t *n, size_t *cap)
{
    const cJSON *cs = cJSON_GetObjectItemCaseSensitive(m, "coordinateSystem");
    int ras = 0;
    if (cJSON_IsString(cs)) {
        if (!strcmp(cs->valuestring, "RAS"))
            ras = 1;
        else if (strcmp(cs->valuestring, "LPS"))
            return tt_error(ctx, TT_ERR_PARSE, "%s: coordinateSystem \"%s\" is neither RAS nor LPS",
                            path, cs->valuestring);
    }
    const cJSON *units = cJSON_GetObjectItemCaseSensitive(m, "coordinateUnits");
    double scale = cJSON_IsString(units) && !strcmp(units->valuestring, "um") ? 1e-3 : 1;
    const cJSON *p;
    cJSON_ArrayForEach(p, cJSON_GetObjectItemCaseSensitive(m, "controlPoints"))
    {
        const cJSON *status = cJSON_GetObjectItemCaseSensitive(p, "positionStatus");
        if (cJSON_IsString(status) && strcmp(status->valuestring, "defined"))
            continue; /* a point not placed yet */
        const cJSON *pos = cJSON_GetObjectItemCaseSensitive(p, "position");
        double v[3];
        int ok = cJSON_IsArray(pos) && cJSON_GetArraySize(pos) == 3;
        for (int k = 0; ok && k < 3; k++) {
            const cJSON *c = cJSON_GetArrayItem(pos, k);
            ok = cJSON_IsNumber(c) && isfinite(c->valuedouble);
            v[k] = ok ? c->valuedouble * scale : 0;
        }
        if (!ok)
            return tt_error(ctx, TT_ERR_PARSE,
                            "%s: a control point's position is not three finite numbers", path);
        if (*n == *cap) {
            size_t nc = *cap ? 2 * *cap : 8;
            double *nx = tt_realloc(ctx, *xyz, 3 * nc * sizeof *nx);
            if (!nx)
                return tt_error(ctx, TT_ERR_NOMEM, "%s: out of memory", path);
            *xyz = nx;
            *cap = nc;
        }
        double *q = *xyz + 3 * (*n)++;
        q[0] = ras ? -v[0] : v[0];
        q[1] = ras ? -v[1] : v[1];
        q[2] = v[2];
    }
    return TT_OK;
}

tt_status tt_markups_read_points(tt_context *ctx, const char *path, double **xyz, size_t *n)
{
    *xyz = NULL;
    *n = 0;
    tt_status st;
    char *text = slurp(ctx, path, &st);
    if (!text)
        return st;
    cJSON *root = cJSON_Parse(text);
    tt_free(ctx, text);
    if (!root)
        return tt_error(ctx, TT_ERR_PARSE, "%s: not a JSON file (a Slicer markups .mrk.json)", path);
    const cJSON *list = cJSON_GetObjectItemCaseSensitive(root, "markups");
    size_t cap = 0;
    st = cJSON_IsArray(list)
             ? TT_OK
             : tt_error(ctx, TT_ERR_PARSE, "%s: no \"markups\" list (not a Slicer markups file)", path);
    const cJSON *m;
    cJSON_ArrayForEach(m, list)
    {
        if (st)
            break;
        st = markup_points(ctx, path, m, xyz, n, &cap);
    }
    cJSON_Delete(root);
    if (!st && *n == 0)
        st = tt_error(ctx, TT_ERR_NOT_FOUND, "%s: the markups file has no placed control point", path);
    if (st) {
        tt_free(ctx, *xyz);
        *xyz = NULL;
        *n = 0;
    }
    return st;
}
