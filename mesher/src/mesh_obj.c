/* Wavefront OBJ meshes: v / vn / f, written in large buffered blocks and read
 * line by line with every index checked as it is met (messages name the line). */
#define _POSIX_C_SOURCE 200809L
#include "line_reader.h"
#include "mesh_io_internal.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

/* ---- writing ---------------------------------------------------------------- */

static void header_comment(void *user, const char *text, size_t len)
{
    tt_wbuf *w = user;
    tt_wbuf_str_(w, "# ");
    tt_wbuf_put_(w, text, len);
    tt_wbuf_str_(w, "\n");
}

static size_t put_floats(unsigned char *p, const char *tag, const float *v)
{
    size_t n = strlen(tag);
    memcpy(p, tag, n);
    for (int k = 0; k < 3; k++) {
        p[n++] = ' ';
        n += (size_t)tt_format_float_((char *)p + n, v[k]);
    }
    p[n++] = '\n';
    return n;
}

tt_status tt_obj_write_(tt_context *ctx, const tt_mesh *m, const char *path,
                        const tt_write_options *opt)
{
    tt_wbuf w;
    tt_status st = tt_wbuf_open_(ctx, path, &w);
    if (st)
        return st;
    tt_mesh_comments_(opt, header_comment, &w);
    for (size_t i = 0; i < m->point_count && !w.st; i++) {
        unsigned char *p = tt_wbuf_room_(&w, 2 * 4 * 32);
        if (!p)
            break;
        float v[3] = {(float)m->points[3 * i], (float)m->points[3 * i + 1],
                      (float)m->points[3 * i + 2]};
        w.len += put_floats(p, "v", v);
    }
    for (size_t i = 0; m->normals && i < m->point_count && !w.st; i++) {
        unsigned char *p = tt_wbuf_room_(&w, 2 * 4 * 32);
        if (!p)
            break;
        w.len += put_floats(p, "vn", &m->normals[3 * i]);
    }
    const unsigned fs = m->face_size;
    for (size_t f = 0; f < m->face_count && !w.st; f++) {
        unsigned char *p = tt_wbuf_room_(&w, 4 + 4 * 48);
        if (!p)
            break;
        size_t n = 0;
        p[n++] = 'f';
        for (unsigned k = 0; k < fs; k++) {
            char num[24];
            int len = tt_format_uint_(num, (uint64_t)m->faces[(size_t)fs * f + k] + 1);
            p[n++] = ' ';
            memcpy(p + n, num, (size_t)len);
            n += (size_t)len;
            if (m->normals) {
                p[n++] = '/';
                p[n++] = '/';
                memcpy(p + n, num, (size_t)len);
                n += (size_t)len;
            }
        }
        p[n++] = '\n';
        w.len += n;
    }
    return tt_wbuf_finish_(&w);
}

/* ---- reading ---------------------------------------------------------------- */

typedef struct obj {
    tt_context *ctx;
    const char *path;
    tt_lines lr;
    tt_mesh_builder mb;
    float *vn;
    size_t nvn, cap_vn;
    int normals_aligned; /* every corner's normal index equals its vertex index */
    uint32_t *poly;
    size_t cap_poly;
    uint64_t unknown, unknown_line;
    char unknown_tok[48];
} obj;

#define OBJ_ERR(code, ...) \
    do { \
        char m_[512]; \
        snprintf(m_, sizeof m_, __VA_ARGS__); \
        return tt_error(o->ctx, code, "%s:%llu: %s", o->path, (unsigned long long)o->lr.lineno, m_); \
    } while (0)

/* n numbers after the keyword into v (at least need, at most n). */
static tt_status numbers(obj *o, char **s, double *v, int need, int max, const char *kw)
{
    char shown[48];
    int k = 0;
    char *tok;
    while ((tok = tt_next_token_(s))) {
        if (k == max)
            OBJ_ERR(TT_ERR_PARSE, "unexpected '%s' after %d numbers of '%s'",
                    tt_token_display_(tok, shown), max, kw);
        double x;
        if (!tt_parse_double_(tok, &x))
            OBJ_ERR(TT_ERR_PARSE, "'%s' in '%s' is not a number", tt_token_display_(tok, shown), kw);
        v[k++] = x;
    }
    if (k < need)
        OBJ_ERR(TT_ERR_PARSE, "'%s' needs %d numbers, found %d", kw, need, k);
    return TT_OK;
}

/* One index of a face corner: 1-based, or negative = relative to the end. */
static tt_status resolve(obj *o, const char *text, size_t count, const char *what, int64_t *out)
{
    char shown[48];
    int64_t v;
    int range;
    if (!tt_parse_int64_(text, &v, &range))
        OBJ_ERR(TT_ERR_PARSE, "%s index '%s' is not an integer", what, tt_token_display_(text, shown));
    if (v == 0)
        OBJ_ERR(TT_ERR_PARSE, "%s index 0 (OBJ indices start at 1)", what);
    int64_t i = v > 0 ? v - 1 : (int64_t)count + v;
    if (i < 0 || (uint64_t)i >= count)
        OBJ_ERR(TT_ERR_INVALID, "%s index %lld is beyond the %zu %s defined so far", what,
                (long long)v, count, strcmp(what, "vertex") ? "normals" : "vertices");
    *out = i;
    return TT_OK;
}

static tt_status face(obj *o, char *s)
{
    size_t n = 0;
    char *tok;
    tt_status st;
    while ((tok = tt_next_token_(&s))) {
        char *slash1 = strchr(tok, '/'), *slash2 = NULL;
        if (slash1) {
            *slash1 = '\0';
            slash2 = strchr(slash1 + 1, '/');
            if (slash2) {
                *slash2 = '\0';
                if (strchr(slash2 + 1, '/'))
                    OBJ_ERR(TT_ERR_PARSE, "a face corner has more than three parts");
            }
        }
        int64_t v, vn;
        if ((st = resolve(o, tok, o->mb.npoints, "vertex", &v)))
            return st;
        if (slash1 && slash1[1]) { /* texture index: syntax only */
            int64_t t;
            int range;
            char shown[48];
            if (!tt_parse_int64_(slash1 + 1, &t, &range))
                OBJ_ERR(TT_ERR_PARSE, "texture index '%s' is not an integer",
                        tt_token_display_(slash1 + 1, shown));
        }
        if (slash2 && slash2[1]) {
            if ((st = resolve(o, slash2 + 1, o->nvn, "normal", &vn)))
                return st;
            if (vn != v)
                o->normals_aligned = 0;
        } else {
            o->normals_aligned = 0;
        }
        if (n == o->cap_poly) {
            size_t cap = o->cap_poly ? 2 * o->cap_poly : 16;
            uint32_t *p = tt_realloc(o->ctx, o->poly, cap * sizeof *p);
            if (!p)
                OBJ_ERR(TT_ERR_NOMEM, "out of memory");
            o->poly = p;
            o->cap_poly = cap;
        }
        o->poly[n++] = (uint32_t)v;
    }
    return tt_builder_polygon_(&o->mb, o->poly, n, "line", o->lr.lineno);
}

static tt_status statement(obj *o, char *s)
{
    char *hash = strchr(s, '#');
    if (hash)
        *hash = '\0';
    char *kw = tt_next_token_(&s);
    if (!kw)
        return TT_OK;
    double v[7];
    tt_status st;
    if (!strcmp(kw, "v")) {
        /* x y z, optionally w or a colour r g b */
        if ((st = numbers(o, &s, v, 3, 7, "v")))
            return st;
        return tt_builder_point_(&o->mb, v, NULL, "line", o->lr.lineno);
    }
    if (!strcmp(kw, "vn")) {
        if ((st = numbers(o, &s, v, 3, 3, "vn")))
            return st;
        if (o->nvn == o->cap_vn) {
            size_t cap = o->cap_vn ? 2 * o->cap_vn : 256;
            if (cap > SIZE_MAX / (3 * sizeof(float)))
                OBJ_ERR(TT_ERR_NOMEM, "out of memory");
            float *p = tt_realloc(o->ctx, o->vn, cap * 3 * sizeof(float));
            if (!p)
                OBJ_ERR(TT_ERR_NOMEM, "out of memory for %zu normals", o->nvn);
            o->vn = p;
            o->cap_vn = cap;
        }
        for (int k = 0; k < 3; k++)
            o->vn[3 * o->nvn + (size_t)k] = (float)v[k];
        o->nvn++;
        return TT_OK;
    }
    if (!strcmp(kw, "f"))
        return face(o, s);
    static const char *const ignored[] = {"vt", "vp", "o", "g", "s", "usemtl", "mtllib"};
    for (size_t i = 0; i < sizeof ignored / sizeof ignored[0]; i++)
        if (!strcmp(kw, ignored[i]))
            return TT_OK;
    if (!o->unknown++) {
        o->unknown_line = o->lr.lineno;
        tt_token_display_(kw, o->unknown_tok);
    }
    return TT_OK;
}

tt_status tt_obj_read_(tt_context *ctx, const char *path, tt_mesh *mesh)
{
    obj *o = tt_calloc(ctx, 1, sizeof *o);
    if (!o)
        return tt_error(ctx, TT_ERR_NOMEM, "%s: out of memory", path);
    o->ctx = ctx;
    o->path = path;
    o->normals_aligned = 1;
    tt_builder_init_(&o->mb, ctx, path);
    tt_status st = TT_OK;
    FILE *f = fopen(path, "rb");
    if (!f) {
        st = tt_error(ctx, TT_ERR_IO, "%s: cannot open: %s", path, strerror(errno));
        goto done;
    }
    struct stat sb;
    if (fstat(fileno(f), &sb) == 0 && S_ISDIR(sb.st_mode)) {
        st = tt_error(ctx, TT_ERR_IO, "%s: is a directory, not an OBJ file", path);
        goto done;
    }
    tt_lines_init_file_(&o->lr, ctx, path, f);
    char *line;
    size_t len;
    int got;
    while ((got = tt_lines_next_(&o->lr, &line, &len, &st)) > 0)
        if ((st = statement(o, line)))
            break;
    if (st)
        goto done;
    if (o->mb.npoints == 0 && o->lr.lineno == 0) {
        st = tt_error(ctx, TT_ERR_PARSE, "%s: empty file", path);
        goto done;
    }
    if (o->unknown)
        tt_warn(ctx, "%s: %llu line%s with unsupported statements ignored (the first: '%s' on line %llu)",
                path, (unsigned long long)o->unknown, o->unknown == 1 ? "" : "s", o->unknown_tok,
                (unsigned long long)o->unknown_line);
    if (o->nvn && o->nvn == o->mb.npoints && o->normals_aligned && o->mb.npoly) {
        o->mb.has_normals = 1; /* one normal per vertex: keep them */
        o->mb.normals = o->vn;
        o->mb.cap_normals = o->cap_vn;
        o->vn = NULL;
    }
    st = tt_builder_finish_(&o->mb, mesh);
done:
    if (f)
        fclose(f);
    tt_lines_free_(&o->lr);
    tt_builder_free_(&o->mb);
    tt_free(ctx, o->vn);
    tt_free(ctx, o->poly);
    tt_free(ctx, o);
    if (st)
        tt_mesh_free(mesh);
    return st;
}
