/* PLY meshes: writer (binary little-endian or ascii) and reader (ascii,
 * binary little- and big-endian, any scalar types, unknown elements skipped).
 *
 * The reader trusts nothing in the header: before anything is allocated, the
 * declared element counts are checked against the bytes the file holds after
 * the header (a binary record needs at least the sizes of its properties, an
 * ascii value at least two bytes), so a header that declares 10^12 vertices in
 * a 1 kB file is refused at once.  List lengths are checked the same way
 * before a polygon is read. */
#define _POSIX_C_SOURCE 200809L
#include "line_reader.h"
#include "mesh_io_internal.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

static int host_little(void)
{
    const uint16_t one = 1;
    unsigned char b;
    memcpy(&b, &one, 1);
    return b == 1;
}

static void swap_bytes(unsigned char *p, size_t n)
{
    for (size_t i = 0; i < n / 2; i++) {
        unsigned char t = p[i];
        p[i] = p[n - 1 - i];
        p[n - 1 - i] = t;
    }
}

/* ---- writing ---------------------------------------------------------------- */

static void header_comment(void *user, const char *text, size_t len)
{
    tt_wbuf *w = user;
    tt_wbuf_str_(w, "comment ");
    tt_wbuf_put_(w, text, len);
    tt_wbuf_str_(w, "\n");
}

tt_status tt_ply_write_(tt_context *ctx, const tt_mesh *m, const char *path,
                        const tt_write_options *opt)
{
    tt_wbuf w;
    tt_status st = tt_wbuf_open_(ctx, path, &w);
    if (st)
        return st;
    const int ascii = opt->ascii, normals = m->normals != NULL;
    const unsigned fs = m->face_size;
    const char *itype = m->point_count > INT32_MAX ? "uint" : "int";
    char line[160];
    tt_wbuf_str_(&w, ascii ? "ply\nformat ascii 1.0\n" : "ply\nformat binary_little_endian 1.0\n");
    tt_mesh_comments_(opt, header_comment, &w);
    snprintf(line, sizeof line, "element vertex %zu\n", m->point_count);
    tt_wbuf_str_(&w, line);
    tt_wbuf_str_(&w, "property float x\nproperty float y\nproperty float z\n");
    if (normals)
        tt_wbuf_str_(&w, "property float nx\nproperty float ny\nproperty float nz\n");
    snprintf(line, sizeof line, "element face %zu\nproperty list uchar %s vertex_indices\nend_header\n",
             m->face_count, itype);
    tt_wbuf_str_(&w, line);

    const int swap = !host_little();
    for (size_t i = 0; i < m->point_count && !w.st; i++) {
        float v[6];
        size_t nv = normals ? 6 : 3;
        for (int k = 0; k < 3; k++)
            v[k] = (float)m->points[3 * i + (size_t)k];
        if (normals)
            memcpy(v + 3, &m->normals[3 * i], 3 * sizeof(float));
        unsigned char *p = tt_wbuf_room_(&w, 6 * 32);
        if (!p)
            break;
        if (ascii) {
            size_t n = 0;
            for (size_t k = 0; k < nv; k++) {
                n += (size_t)tt_format_float_((char *)p + n, v[k]);
                p[n++] = k + 1 < nv ? ' ' : '\n';
            }
            w.len += n;
        } else {
            memcpy(p, v, nv * sizeof(float));
            if (swap)
                for (size_t k = 0; k < nv; k++)
                    swap_bytes(p + 4 * k, 4);
            w.len += nv * sizeof(float);
        }
    }
    for (size_t f = 0; f < m->face_count && !w.st; f++) {
        const uint32_t *q = &m->faces[(size_t)fs * f];
        unsigned char *p = tt_wbuf_room_(&w, 4 + 4 * 24);
        if (!p)
            break;
        if (ascii) {
            size_t n = 0;
            p[n++] = (unsigned char)('0' + fs);
            for (unsigned k = 0; k < fs; k++) {
                p[n++] = ' ';
                n += (size_t)tt_format_uint_((char *)p + n, q[k]);
            }
            p[n++] = '\n';
            w.len += n;
        } else {
            p[0] = (unsigned char)fs;
            memcpy(p + 1, q, fs * sizeof *q);
            if (swap)
                for (unsigned k = 0; k < fs; k++)
                    swap_bytes(p + 1 + 4 * k, 4);
            w.len += 1 + fs * sizeof *q;
        }
    }
    return tt_wbuf_finish_(&w);
}

/* ---- reading: the header ------------------------------------------------------- */

typedef enum ptype { T_NONE, T_I8, T_U8, T_I16, T_U16, T_I32, T_U32, T_F32, T_F64 } ptype;

static const struct {
    const char *name;
    ptype t;
} type_names[] = {
    {"char", T_I8},    {"int8", T_I8},     {"uchar", T_U8},  {"uint8", T_U8},
    {"short", T_I16},  {"int16", T_I16},   {"ushort", T_U16}, {"uint16", T_U16},
    {"int", T_I32},    {"int32", T_I32},   {"uint", T_U32},  {"uint32", T_U32},
    {"float", T_F32},  {"float32", T_F32}, {"double", T_F64}, {"float64", T_F64},
};

static const unsigned type_size[] = {0, 1, 1, 2, 2, 4, 4, 4, 8};

static ptype parse_type(const char *s)
{
    for (size_t i = 0; i < sizeof type_names / sizeof type_names[0]; i++)
        if (!strcmp(s, type_names[i].name))
            return type_names[i].t;
    return T_NONE;
}

static int is_int_type(ptype t) { return t >= T_I8 && t <= T_U32; }

enum { MAX_ELEMS = 32, MAX_PROPS = 32 };
enum { ROLE_OTHER = -1, ROLE_X = 0, ROLE_NX = 3, ROLE_INDICES = 6 };
enum { KIND_OTHER, KIND_VERTEX, KIND_FACE };
enum { FMT_ASCII, FMT_LE, FMT_BE };

typedef struct prop {
    int list, role;
    ptype count_t, t;
} prop;

typedef struct elem {
    char name[32];
    uint64_t count;
    int kind, nprops;
    prop props[MAX_PROPS];
} elem;

typedef struct ply {
    tt_context *ctx;
    const char *path;
    FILE *f;
    int format;
    elem el[MAX_ELEMS];
    int nel;
    uint64_t file_size, body;
    tt_lines lr;
} ply;

#define HDR_ERR(code, ...) \
    do { \
        char m_[512]; \
        snprintf(m_, sizeof m_, __VA_ARGS__); \
        return tt_error(ctx, code, "%s:%llu: %s", path, (unsigned long long)p->lr.lineno, m_); \
    } while (0)

static tt_status read_header(ply *p)
{
    tt_context *ctx = p->ctx;
    const char *path = p->path;
    char *line, *s, *tok;
    size_t len;
    tt_status st = TT_OK;
    char shown[48];
    int got = tt_lines_next_(&p->lr, &line, &len, &st);
    if (got < 0 && (st == TT_ERR_NOMEM || st == TT_ERR_IO))
        return st; /* out of memory or a read error, not a verdict on the file */
    if (got <= 0 || strcmp(line, "ply"))
        return tt_error(ctx, TT_ERR_PARSE, "%s: not a PLY file (it does not start with \"ply\")", path);
    int have_format = 0;
    for (;;) {
        got = tt_lines_next_(&p->lr, &line, &len, &st);
        if (got < 0)
            return st;
        if (got == 0)
            return tt_error(ctx, TT_ERR_PARSE, "%s: the header has no end_header line", path);
        s = line;
        tok = tt_next_token_(&s);
        if (!tok || !strcmp(tok, "comment") || !strcmp(tok, "obj_info"))
            continue;
        if (!strcmp(tok, "end_header"))
            break;
        if (!strcmp(tok, "format")) {
            const char *f = tt_next_token_(&s), *v = tt_next_token_(&s);
            if (!f || !v || strcmp(v, "1.0"))
                HDR_ERR(TT_ERR_PARSE, "expected 'format ascii|binary_little_endian|binary_big_endian 1.0'");
            if (!strcmp(f, "ascii"))
                p->format = FMT_ASCII;
            else if (!strcmp(f, "binary_little_endian"))
                p->format = FMT_LE;
            else if (!strcmp(f, "binary_big_endian"))
                p->format = FMT_BE;
            else
                HDR_ERR(TT_ERR_PARSE, "unknown format '%s'", tt_token_display_(f, shown));
            have_format = 1;
        } else if (!strcmp(tok, "element")) {
            const char *name = tt_next_token_(&s), *count = tt_next_token_(&s);
            int64_t n;
            int range;
            if (!name || !count || tt_next_token_(&s))
                HDR_ERR(TT_ERR_PARSE, "expected 'element NAME COUNT'");
            if (!tt_parse_int64_(count, &n, &range) || n < 0)
                HDR_ERR(TT_ERR_PARSE, "element count '%s' is not a non-negative integer",
                        tt_token_display_(count, shown));
            if (p->nel == MAX_ELEMS)
                HDR_ERR(TT_ERR_UNSUPPORTED, "more than %d elements", MAX_ELEMS);
            elem *e = &p->el[p->nel++];
            memset(e, 0, sizeof *e);
            snprintf(e->name, sizeof e->name, "%s", tt_token_display_(name, shown));
            e->count = (uint64_t)n;
            e->kind = !strcmp(name, "vertex") ? KIND_VERTEX : !strcmp(name, "face") ? KIND_FACE : KIND_OTHER;
            for (int k = 0; k < p->nel - 1; k++)
                if (p->el[k].kind == e->kind && e->kind != KIND_OTHER)
                    HDR_ERR(TT_ERR_PARSE, "a second '%s' element", e->name);
        } else if (!strcmp(tok, "property")) {
            if (!p->nel)
                HDR_ERR(TT_ERR_PARSE, "a property before any element");
            elem *e = &p->el[p->nel - 1];
            if (e->nprops == MAX_PROPS)
                HDR_ERR(TT_ERR_UNSUPPORTED, "more than %d properties in element '%s'", MAX_PROPS,
                        e->name);
            prop *q = &e->props[e->nprops];
            memset(q, 0, sizeof *q);
            const char *t1 = tt_next_token_(&s);
            if (t1 && !strcmp(t1, "list")) {
                const char *ct = tt_next_token_(&s), *it = tt_next_token_(&s);
                q->list = 1;
                q->count_t = ct ? parse_type(ct) : T_NONE;
                q->t = it ? parse_type(it) : T_NONE;
                if (!q->count_t || !q->t)
                    HDR_ERR(TT_ERR_PARSE, "expected 'property list COUNT_TYPE ITEM_TYPE NAME'");
                if (!is_int_type(q->count_t))
                    HDR_ERR(TT_ERR_PARSE, "a list count must have an integer type");
            } else {
                q->t = t1 ? parse_type(t1) : T_NONE;
                if (!q->t)
                    HDR_ERR(TT_ERR_PARSE, "unknown property type '%s'",
                            t1 ? tt_token_display_(t1, shown) : "");
            }
            const char *name = tt_next_token_(&s);
            if (!name || tt_next_token_(&s))
                HDR_ERR(TT_ERR_PARSE, "expected one property name");
            q->role = ROLE_OTHER;
            static const char *const vnames[6] = {"x", "y", "z", "nx", "ny", "nz"};
            if (e->kind == KIND_VERTEX && !q->list)
                for (int k = 0; k < 6; k++)
                    if (!strcmp(name, vnames[k]))
                        q->role = k;
            if (e->kind == KIND_FACE && q->list &&
                (!strcmp(name, "vertex_indices") || !strcmp(name, "vertex_index"))) {
                if (!is_int_type(q->t))
                    HDR_ERR(TT_ERR_PARSE, "vertex indices must have an integer type");
                q->role = ROLE_INDICES;
            }
            for (int k = 0; k < e->nprops; k++)
                if (q->role != ROLE_OTHER && e->props[k].role == q->role)
                    HDR_ERR(TT_ERR_PARSE, "property '%s' twice", tt_token_display_(name, shown));
            e->nprops++;
        } else {
            HDR_ERR(TT_ERR_PARSE, "unknown header keyword '%s'", tt_token_display_(tok, shown));
        }
    }
    if (!have_format)
        return tt_error(ctx, TT_ERR_PARSE, "%s: the header has no format line", path);
    p->body = p->lr.offset;
    return TT_OK;
}

/* The declared records must fit in the bytes after the header. */
static tt_status check_sizes(ply *p, const elem **vertex, const elem **face)
{
    tt_context *ctx = p->ctx;
    *vertex = *face = NULL;
    uint64_t avail = p->file_size > p->body ? p->file_size - p->body : 0;
    if (p->format == FMT_ASCII)
        avail += 1; /* the last value needs no separator */
    uint64_t left = avail;
    for (int i = 0; i < p->nel; i++) {
        const elem *e = &p->el[i];
        uint64_t rec = 0; /* least bytes per record */
        int have[7] = {0};
        for (int k = 0; k < e->nprops; k++) {
            const prop *q = &e->props[k];
            if (q->role >= 0)
                have[q->role] = 1;
            uint64_t items = q->role == ROLE_INDICES ? 3 : 0;
            if (p->format == FMT_ASCII)
                rec += 2 * (q->list ? 1 + items : 1);
            else
                rec += q->list ? type_size[q->count_t] + items * type_size[q->t] : type_size[q->t];
        }
        if (e->kind == KIND_VERTEX) {
            if (!have[ROLE_X] || !have[ROLE_X + 1] || !have[ROLE_X + 2])
                return tt_error(ctx, TT_ERR_PARSE, "%s: the vertex element lacks x, y or z", p->path);
            *vertex = e;
        }
        if (e->kind == KIND_FACE) {
            if (!have[ROLE_INDICES])
                return tt_error(ctx, TT_ERR_PARSE,
                                "%s: the face element has no list property vertex_indices", p->path);
            *face = e;
        }
        if (rec && e->count > left / rec)
            return tt_error(ctx, TT_ERR_PARSE,
                            "%s: the header declares %llu %s records (at least %llu bytes each), "
                            "but the file holds only %llu bytes after the header: truncated or "
                            "corrupt",
                            p->path, (unsigned long long)e->count, e->name, (unsigned long long)rec,
                            (unsigned long long)(avail - (p->format == FMT_ASCII)));
        left -= rec * e->count;
    }
    if (!*vertex)
        return tt_error(ctx, TT_ERR_PARSE, "%s: the header declares no vertex element", p->path);
    if ((*vertex)->count > UINT32_MAX)
        return tt_error(ctx, TT_ERR_LIMIT, "%s: %llu vertices exceed 32-bit indices", p->path,
                        (unsigned long long)(*vertex)->count);
    uint64_t flimit = tt_context_limit(ctx, TT_LIMIT_MESH_FACES);
    if (*face && (*face)->count > flimit)
        return tt_error(ctx, TT_ERR_LIMIT, "%s: %llu faces exceed the mesh-face limit of %llu",
                        p->path, (unsigned long long)(*face)->count, (unsigned long long)flimit);
    return TT_OK;
}

/* ---- reading: the body ------------------------------------------------------------ */

/* Values of the body, one at a time, from binary bytes or ascii tokens. */
typedef struct body {
    ply *p;
    /* binary */
    unsigned char *buf;
    size_t len, pos;
    uint64_t offset; /* file offset of buf[pos] */
    int swap;
    /* ascii */
    char *cur; /* rest of the current line */
} body;

#define BODY_CHUNK ((size_t)1 << 16)

static const unsigned char *bin_get(body *b, size_t n)
{
    if (b->len - b->pos < n) {
        size_t keep = b->len - b->pos;
        memmove(b->buf, b->buf + b->pos, keep);
        b->len = keep + fread(b->buf + keep, 1, BODY_CHUNK - keep, b->p->f);
        b->pos = 0;
        if (b->len < n)
            return NULL;
    }
    const unsigned char *r = b->buf + b->pos;
    b->pos += n;
    b->offset += n;
    return r;
}

/* Bytes (binary) or an upper bound of characters (ascii) not yet read. */
static uint64_t remaining(const body *b)
{
    uint64_t at = b->p->format == FMT_ASCII ? b->p->lr.offset : b->offset;
    uint64_t r = b->p->file_size > at ? b->p->file_size - at : 0;
    if (b->p->format == FMT_ASCII && b->cur)
        r += strlen(b->cur);
    return r;
}

/* One value as double; *iv also holds it exactly for integer types.
 * `what` names the record for messages. */
static tt_status get_value(body *b, ptype t, double *v, int64_t *iv, const char *what,
                           uint64_t num)
{
    ply *p = b->p;
    tt_context *ctx = p->ctx;
    if (p->format == FMT_ASCII) {
        char *tok;
        while (!b->cur || !(tok = tt_next_token_(&b->cur))) {
            char *line;
            size_t len;
            tt_status st;
            int got = tt_lines_next_(&p->lr, &line, &len, &st);
            if (got < 0)
                return st;
            if (got == 0)
                return tt_error(ctx, TT_ERR_PARSE, "%s: the file ends inside %s %llu", p->path, what,
                                (unsigned long long)num);
            b->cur = line;
        }
        char shown[48];
        if (is_int_type(t)) {
            int range;
            if (!tt_parse_int64_(tok, iv, &range))
                return tt_error(ctx, TT_ERR_PARSE, "%s:%llu: %s %llu: '%s' is not an integer", p->path,
                                (unsigned long long)p->lr.lineno, what, (unsigned long long)num,
                                tt_token_display_(tok, shown));
            *v = (double)*iv;
        } else if (!tt_parse_double_(tok, v)) {
            return tt_error(ctx, TT_ERR_PARSE, "%s:%llu: %s %llu: '%s' is not a number", p->path,
                            (unsigned long long)p->lr.lineno, what, (unsigned long long)num,
                            tt_token_display_(tok, shown));
        } else if (t == T_F32 && fabs(*v) <= 3.4e38) {
            *v = (float)*v; /* the declared precision, as a binary file would hold it */
        }
        return TT_OK;
    }
    unsigned n = type_size[t];
    const unsigned char *src = bin_get(b, n);
    if (!src)
        return tt_error(ctx, TT_ERR_PARSE, "%s: the file ends inside %s %llu (truncated)", p->path,
                        what, (unsigned long long)num);
    unsigned char x[8];
    memcpy(x, src, n);
    if (b->swap)
        swap_bytes(x, n);
    switch (t) {
    case T_I8: { int8_t y; memcpy(&y, x, 1); *iv = y; *v = y; break; }
    case T_U8: { uint8_t y; memcpy(&y, x, 1); *iv = y; *v = y; break; }
    case T_I16: { int16_t y; memcpy(&y, x, 2); *iv = y; *v = y; break; }
    case T_U16: { uint16_t y; memcpy(&y, x, 2); *iv = y; *v = y; break; }
    case T_I32: { int32_t y; memcpy(&y, x, 4); *iv = y; *v = y; break; }
    case T_U32: { uint32_t y; memcpy(&y, x, 4); *iv = y; *v = y; break; }
    case T_F32: { float y; memcpy(&y, x, 4); *v = y; *iv = 0; break; }
    case T_F64: { double y; memcpy(&y, x, 8); *v = y; *iv = 0; break; }
    default: return tt_error(ctx, TT_ERR_INTERNAL, "%s: bad property type", p->path);
    }
    return TT_OK;
}

static tt_status read_body(ply *p, tt_mesh_builder *mb)
{
    tt_context *ctx = p->ctx;
    body b = {0};
    b.p = p;
    b.offset = p->body;
    b.swap = (p->format == FMT_LE) != host_little();
    tt_status st = TT_OK;
    uint32_t *poly = NULL;
    size_t poly_cap = 0;
    if (p->format != FMT_ASCII) {
        if (fseek(p->f, (long)p->body, SEEK_SET) != 0)
            return tt_error(ctx, TT_ERR_IO, "%s: cannot seek to the data: %s", p->path, strerror(errno));
        b.buf = tt_alloc(ctx, BODY_CHUNK);
        if (!b.buf)
            return tt_error(ctx, TT_ERR_NOMEM, "%s: out of memory", p->path);
    }
    for (int i = 0; i < p->nel && !st; i++) {
        const elem *e = &p->el[i];
        const char *what = e->kind == KIND_VERTEX ? "vertex" : e->kind == KIND_FACE ? "face" : e->name;
        if (!e->nprops)
            continue;
        for (uint64_t r = 0; r < e->count && !st; r++) {
            double xyz[6] = {0};
            size_t npoly = 0;
            /* ascii messages name the line; binary ones the record */
            for (int k = 0; k < e->nprops && !st; k++) {
                const prop *q = &e->props[k];
                double v;
                int64_t iv;
                if (!q->list) {
                    if ((st = get_value(&b, q->t, &v, &iv, what, r)))
                        break;
                    if (q->role >= 0 && q->role < 6)
                        xyz[q->role] = v;
                    continue;
                }
                if ((st = get_value(&b, q->count_t, &v, &iv, what, r)))
                    break;
                if (iv < 0) {
                    st = tt_error(ctx, TT_ERR_PARSE, "%s: %s %llu: negative list length %lld", p->path,
                                  what, (unsigned long long)r, (long long)iv);
                    break;
                }
                uint64_t per = p->format == FMT_ASCII ? 2 : type_size[q->t];
                if ((uint64_t)iv > (remaining(&b) + 1) / per) {
                    st = tt_error(ctx, TT_ERR_PARSE,
                                  "%s: %s %llu declares a list of %lld values, more than the rest "
                                  "of the file holds",
                                  p->path, what, (unsigned long long)r, (long long)iv);
                    break;
                }
                if (q->role == ROLE_INDICES && (size_t)iv > poly_cap) {
                    size_t cap = (size_t)iv < 64 ? 64 : (size_t)iv;
                    uint32_t *np = tt_realloc(ctx, poly, cap * sizeof *poly);
                    if (!np) {
                        st = tt_error(ctx, TT_ERR_NOMEM, "%s: out of memory", p->path);
                        break;
                    }
                    poly = np;
                    poly_cap = cap;
                }
                for (int64_t j = 0; j < iv && !st; j++) {
                    int64_t idx;
                    if ((st = get_value(&b, q->t, &v, &idx, what, r)))
                        break;
                    if (q->role != ROLE_INDICES)
                        continue;
                    if (idx < 0 || idx > UINT32_MAX)
                        st = tt_error(ctx, TT_ERR_INVALID, "%s: face %llu: vertex index %lld is out of range",
                                      p->path, (unsigned long long)r, (long long)idx);
                    else
                        poly[j] = (uint32_t)idx;
                }
                if (q->role == ROLE_INDICES)
                    npoly = (size_t)iv;
            }
            if (st)
                break;
            const char *rw = p->format == FMT_ASCII ? "line" : what;
            uint64_t rn = p->format == FMT_ASCII ? p->lr.lineno : r;
            if (e->kind == KIND_VERTEX) {
                float nrm[3] = {(float)xyz[3], (float)xyz[4], (float)xyz[5]};
                st = tt_builder_point_(mb, xyz, mb->has_normals ? nrm : NULL, rw, rn);
            } else if (e->kind == KIND_FACE) {
                st = tt_builder_polygon_(mb, poly, npoly, rw, rn);
            }
        }
    }
    tt_free(ctx, b.buf);
    tt_free(ctx, poly);
    return st;
}

tt_status tt_ply_read_(tt_context *ctx, const char *path, tt_mesh *mesh)
{
    ply *p = tt_calloc(ctx, 1, sizeof *p);
    if (!p)
        return tt_error(ctx, TT_ERR_NOMEM, "%s: out of memory", path);
    p->ctx = ctx;
    p->path = path;
    tt_status st = TT_OK;
    tt_mesh_builder mb;
    tt_builder_init_(&mb, ctx, path);
    p->f = fopen(path, "rb");
    if (!p->f) {
        st = tt_error(ctx, TT_ERR_IO, "%s: cannot open: %s", path, strerror(errno));
        goto done;
    }
    struct stat sb;
    if (fstat(fileno(p->f), &sb) != 0 || !S_ISREG(sb.st_mode)) {
        st = tt_error(ctx, TT_ERR_IO, "%s: not a regular file", path);
        goto done;
    }
    p->file_size = (uint64_t)sb.st_size;
    tt_lines_init_file_(&p->lr, ctx, path, p->f);
    p->lr.max_line = 4096;
    if ((st = read_header(p)))
        goto done;
    const elem *ve, *fe;
    if ((st = check_sizes(p, &ve, &fe)))
        goto done;
    int nrm[3] = {0}; /* normals only when all of nx ny nz are there */
    for (int k = 0; k < ve->nprops; k++)
        if (ve->props[k].role >= ROLE_NX && ve->props[k].role < ROLE_NX + 3)
            nrm[ve->props[k].role - ROLE_NX] = 1;
    mb.has_normals = nrm[0] && nrm[1] && nrm[2];
    size_t nf = fe ? (size_t)fe->count : 0;
    if ((st = tt_builder_reserve_(&mb, (size_t)ve->count, 3 * nf, nf)))
        goto done;
    if ((st = read_body(p, &mb)))
        goto done;
    st = tt_builder_finish_(&mb, mesh);
done:
    tt_builder_free_(&mb);
    tt_lines_free_(&p->lr);
    if (p->f)
        fclose(p->f);
    tt_free(ctx, p);
    if (st)
        tt_mesh_free(mesh);
    return st;
}
