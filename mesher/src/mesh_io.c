/* Mesh files: dispatch by extension, and what the OBJ and PLY code shares —
 * the buffered writer, number formatting and the polygon collector. */
#include "mesh_io_internal.h"
#include "grow_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define WBUF_CAP ((size_t)1 << 20) /* large blocks for fwrite */
#define WBUF_START ((size_t)1 << 16) /* small files stay cheap */

/* ---- dispatch -------------------------------------------------------------- */

static const char *extension(const char *path)
{
    const char *slash = strrchr(path, '/');
    const char *dot = strrchr(path, '.');
    return dot && (!slash || dot > slash) ? dot + 1 : "";
}

static int ext_is(const char *ext, const char *want)
{
    for (; *ext && *want; ext++, want++)
        if ((*ext | 0x20) != *want)
            return 0;
    return !*ext && !*want;
}

static tt_status check_mesh(tt_context *ctx, const tt_mesh *m, const char *path)
{
    if (m->face_size != 3 && m->face_size != 4)
        return tt_error(ctx, TT_ERR_USAGE, "%s: mesh face size %u is not 3 or 4", path, m->face_size);
    if ((m->point_count && !m->points) || (m->face_count && !m->faces))
        return tt_error(ctx, TT_ERR_USAGE, "%s: mesh arrays are missing", path);
    size_t n = m->face_count * m->face_size;
    for (size_t i = 0; i < n; i++)
        if (m->faces[i] >= m->point_count)
            return tt_error(ctx, TT_ERR_INVALID,
                            "%s: face %zu refers to point %u, but the mesh has %zu points", path,
                            i / m->face_size, m->faces[i], m->point_count);
    return TT_OK;
}

tt_status tt_mesh_write(tt_context *ctx, const tt_mesh *mesh, const char *path,
                        const tt_write_options *opt)
{
    tt_write_options def = {0};
    if (!opt)
        opt = &def;
    const char *ext = extension(path);
    int obj = ext_is(ext, "obj"), ply = ext_is(ext, "ply");
    if (!obj && !ply)
        return tt_error(ctx, TT_ERR_UNSUPPORTED,
                        "%s: unknown mesh file extension '%s' (use .obj or .ply)", path, ext);
    if (opt->space && strpbrk(opt->space, "\r\n"))
        return tt_error(ctx, TT_ERR_USAGE, "%s: the space name must be one line", path);
    tt_status st = check_mesh(ctx, mesh, path);
    if (st)
        return st;
    tt_mesh tri;
    tt_mesh_init(&tri);
    if (opt->triangles && mesh->face_size == 4) {
        if ((st = tt_mesh_triangulate(ctx, mesh, &tri)))
            return st;
        mesh = &tri;
    }
    st = obj ? tt_obj_write_(ctx, mesh, path, opt) : tt_ply_write_(ctx, mesh, path, opt);
    tt_mesh_free(&tri);
    return st;
}

tt_status tt_mesh_read(tt_context *ctx, const char *path, tt_mesh *mesh)
{
    const char *ext = extension(path);
    if (ext_is(ext, "obj"))
        return tt_obj_read_(ctx, path, mesh);
    if (ext_is(ext, "ply"))
        return tt_ply_read_(ctx, path, mesh);
    return tt_error(ctx, TT_ERR_UNSUPPORTED,
                    "%s: unknown mesh file extension '%s' (use .obj or .ply)", path, ext);
}

/* ---- buffered writer ------------------------------------------------------- */

tt_status tt_wbuf_open_(tt_context *ctx, const char *path, tt_wbuf *w)
{
    memset(w, 0, sizeof *w);
    w->ctx = ctx;
    w->limit = tt_context_limit(ctx, TT_LIMIT_OUTPUT_BYTES);
    w->buf = tt_alloc(ctx, WBUF_START);
    if (!w->buf)
        return tt_error(ctx, TT_ERR_NOMEM, "%s: out of memory", path);
    w->cap = WBUF_START;
    tt_status st = tt_output_open(ctx, path, &w->out);
    if (st) {
        tt_free(ctx, w->buf);
        w->buf = NULL;
    }
    return st;
}

static void flush(tt_wbuf *w)
{
    if (w->st || !w->len)
        return;
    if (w->total + w->len > w->limit) {
        w->st = tt_error(w->ctx, TT_ERR_LIMIT, "%s: output exceeds the limit of %llu bytes",
                         w->out.path, (unsigned long long)w->limit);
        return;
    }
    if (fwrite(w->buf, 1, w->len, w->out.file) != w->len)
        w->st = tt_error(w->ctx, TT_ERR_IO, "%s: write failed (disk full?)", w->out.path);
    w->total += w->len;
    w->len = 0;
}

/* Flush to make room; a file that fills the small first buffer is big:
 * continue with large blocks. */
static void flush_full(tt_wbuf *w)
{
    flush(w);
    if (!w->st && w->cap < WBUF_CAP) {
        unsigned char *b = tt_realloc(w->ctx, w->buf, WBUF_CAP);
        if (b) {
            w->buf = b;
            w->cap = WBUF_CAP;
        }
    }
}

unsigned char *tt_wbuf_room_(tt_wbuf *w, size_t n)
{
    if (w->cap - w->len < n)
        flush_full(w);
    if (w->st)
        return NULL;
    return w->buf + w->len;
}

void tt_wbuf_put_(tt_wbuf *w, const void *p, size_t n)
{
    const unsigned char *s = p;
    while (n && !w->st) {
        if (w->len == w->cap)
            flush_full(w);
        size_t k = w->cap - w->len < n ? w->cap - w->len : n;
        memcpy(w->buf + w->len, s, k);
        w->len += k;
        s += k;
        n -= k;
    }
}

void tt_wbuf_str_(tt_wbuf *w, const char *s) { tt_wbuf_put_(w, s, strlen(s)); }

tt_status tt_wbuf_finish_(tt_wbuf *w)
{
    flush(w);
    tt_free(w->ctx, w->buf);
    w->buf = NULL;
    if (w->st) {
        tt_output_abort(&w->out);
        return w->st;
    }
    return tt_output_commit(&w->out);
}

void tt_wbuf_abort_(tt_wbuf *w)
{
    tt_free(w->ctx, w->buf);
    w->buf = NULL;
    tt_output_abort(&w->out);
}

/* ---- numbers ----------------------------------------------------------------- */

/* The slow, plainly right way: printf and read back. */
static int format_float_slow(char *buf, float f)
{
    int n = 0;
    for (int prec = 7; prec <= 9; prec++) {
        n = snprintf(buf, 32, "%.*g", prec, (double)f);
        /* both ways of reading it back must give f: readers that parse a
         * double and round it to float included */
        if (prec == 9 || (strtof(buf, NULL) == f && (float)strtod(buf, NULL) == f))
            break;
    }
    return n;
}

static const double pow10_exact[23] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                       1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                                       1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};

/* d * 10^k with one rounding (|k| <= 22). */
static double scale10(double d, int k) { return k >= 0 ? d * pow10_exact[k] : d / pow10_exact[-k]; }

/* n * 10^-k in a form strtod reads (ddd, ddd.ddd, 0.000ddd or d.ddde-XX, like %g). */
static int emit(char *buf, int neg, uint64_t n, int k)
{
    while (n >= 10 && n % 10 == 0)
        n /= 10, k--;
    char dig[24];
    int nd = tt_format_uint_(dig, n);
    int e = nd - 1 - k; /* decimal exponent of the first digit */
    int len = 0;
    if (neg)
        buf[len++] = '-';
    if (e >= 0 && e < 9) {
        for (int i = 0; i <= e || i < nd; i++) {
            if (i == e + 1)
                buf[len++] = '.';
            buf[len++] = i < nd ? dig[i] : '0';
        }
    } else if (e < 0 && e >= -4) {
        buf[len++] = '0';
        buf[len++] = '.';
        for (int i = -1; i > e; i--)
            buf[len++] = '0';
        memcpy(buf + len, dig, (size_t)nd);
        len += nd;
    } else {
        buf[len++] = dig[0];
        if (nd > 1) {
            buf[len++] = '.';
            memcpy(buf + len, dig + 1, (size_t)nd - 1);
            len += nd - 1;
        }
        len += snprintf(buf + len, 8, "e%d", e);
    }
    buf[len] = '\0';
    return len;
}

/* Shortest decimal that rounds to f, found with double arithmetic: the
 * candidate n * 10^-k must lie within half a float ulp of f.  One rounding
 * in d * 10^k errs by ~1e-16 relative, far below the 6e-8 of a float ulp,
 * so only candidates within a 1e-6 sliver of the boundary are undecided:
 * those, and values outside the exact powers of ten, take the slow path. */
int tt_format_float_(char *buf, float f)
{
    if (f == 0) /* keep the sign of -0: it round-trips bit for bit */
        return snprintf(buf, 32, "%s", signbit(f) ? "-0" : "0");
    if (!isfinite(f) || fabsf(f) < 1e-15f || fabsf(f) > 1e15f)
        return format_float_slow(buf, f);
    int e2;
    float m = frexpf(fabsf(f), &e2); /* |f| = m 2^e2, m in [0.5, 1) */
    /* half the gap to the nearer neighbour (below a power of two it halves) */
    double h = ldexp(1.0, e2 - (m == 0.5f ? 26 : 25));
    double d = fabs((double)f);
    int e10 = (int)floor(log10(d)); /* may be off by one: only costs a digit */
    for (int p = 1; p <= 9; p++) {
        int k = p - 1 - e10;
        if (k > 22 || k < -22)
            return format_float_slow(buf, f);
        double scaled = scale10(d, k), hs = scale10(h, k);
        double n = floor(scaled + 0.5);
        double err = fabs(n - scaled);
        if (n < 1 || err >= hs * (1 + 1e-6))
            continue; /* p digits cannot hit f */
        if (err > hs * (1 - 1e-6))
            return format_float_slow(buf, f); /* too close to call */
        return emit(buf, f < 0, (uint64_t)n, k);
    }
    return format_float_slow(buf, f);
}

int tt_format_uint_(char *buf, uint64_t v)
{
    char tmp[24];
    int n = 0;
    do {
        tmp[n++] = (char)('0' + v % 10);
        v /= 10;
    } while (v);
    for (int i = 0; i < n; i++)
        buf[i] = tmp[n - 1 - i];
    buf[n] = '\0';
    return n;
}

void tt_mesh_comments_(const tt_write_options *opt,
                       void (*line)(void *user, const char *text, size_t len), void *user)
{
    char space[96];
    snprintf(space, sizeof space, "SPACE=%s", opt->space ? opt->space : "LPS");
    line(user, space, strlen(space));
    for (const char *c = opt->comment; c && *c;) {
        size_t n = strcspn(c, "\r\n");
        if (n)
            line(user, c, n);
        c += n;
        c += strspn(c, "\r\n");
    }
    const char *version = "tubetree " TT_VERSION_STRING;
    line(user, version, strlen(version));
}

/* ---- the polygon collector ------------------------------------------------------ */

void tt_builder_init_(tt_mesh_builder *b, tt_context *ctx, const char *name)
{
    memset(b, 0, sizeof *b);
    b->ctx = ctx;
    b->name = name;
}

void tt_builder_free_(tt_mesh_builder *b)
{
    tt_free(b->ctx, b->points);
    tt_free(b->ctx, b->normals);
    tt_free(b->ctx, b->idx);
    tt_free(b->ctx, b->sizes);
    tt_builder_init_(b, b->ctx, b->name);
}

static tt_status grow_points(tt_mesh_builder *b, size_t need)
{
    if (!tt_grow_(b->ctx, (void **)&b->points, &b->cap_points, need, 3 * sizeof(double)) ||
        (b->has_normals &&
         !tt_grow_(b->ctx, (void **)&b->normals, &b->cap_normals, need, 3 * sizeof(float))))
        return tt_error(b->ctx, TT_ERR_NOMEM, "%s: out of memory for %zu points", b->name, need);
    return TT_OK;
}

tt_status tt_builder_reserve_(tt_mesh_builder *b, size_t points, size_t corners, size_t polys)
{
    tt_status st = grow_points(b, points);
    if (st)
        return st;
    if (!tt_grow_(b->ctx, (void **)&b->idx, &b->cap_idx, corners, sizeof *b->idx) ||
        !tt_grow_(b->ctx, (void **)&b->sizes, &b->cap_poly, polys, sizeof *b->sizes))
        return tt_error(b->ctx, TT_ERR_NOMEM, "%s: out of memory for %zu faces", b->name, polys);
    return TT_OK;
}

/* "file.obj:12" for a line, "file.ply: vertex 7" for a record of a binary file. */
static const char *where(char *buf, size_t cap, const tt_mesh_builder *b, const char *what,
                         uint64_t num)
{
    if (!strcmp(what, "line"))
        snprintf(buf, cap, "%s:%llu", b->name, (unsigned long long)num);
    else
        snprintf(buf, cap, "%s: %s %llu", b->name, what, (unsigned long long)num);
    return buf;
}

tt_status tt_builder_point_(tt_mesh_builder *b, const double xyz[3], const float *normal,
                            const char *what, uint64_t num)
{
    char wbuf[1100];
#define W where(wbuf, sizeof wbuf, b, what, num)
    for (int k = 0; k < 3; k++) {
        if (!isfinite(xyz[k]))
            return tt_error(b->ctx, TT_ERR_INVALID, "%s: coordinate %c is not finite", W, 'x' + k);
        if (fabs(xyz[k]) > TT_COORD_MAX_MM)
            return tt_error(b->ctx, TT_ERR_INVALID,
                            "%s: coordinate %c = %g is beyond the bound of %g mm", W, 'x' + k,
                            xyz[k], TT_COORD_MAX_MM);
    }
    if (b->npoints >= UINT32_MAX)
        return tt_error(b->ctx, TT_ERR_LIMIT, "%s: more points than 32-bit indices can address", W);
    tt_status st = grow_points(b, b->npoints + 1);
    if (st)
        return st;
    memcpy(&b->points[3 * b->npoints], xyz, 3 * sizeof(double));
    if (b->has_normals) {
        float zero[3] = {0, 0, 0};
        memcpy(&b->normals[3 * b->npoints], normal ? normal : zero, 3 * sizeof(float));
    }
    b->npoints++;
    return TT_OK;
}


tt_status tt_builder_polygon_(tt_mesh_builder *b, const uint32_t *idx, size_t n,
                              const char *what, uint64_t num)
{
    char wbuf[1100];
    if (n < 3)
        return tt_error(b->ctx, TT_ERR_PARSE, "%s: a face needs at least 3 vertices, this has %zu",
                        W, n);
    uint64_t limit = tt_context_limit(b->ctx, TT_LIMIT_MESH_FACES);
    if (b->ntri_equiv + (n - 2) > limit)
        return tt_error(b->ctx, TT_ERR_LIMIT, "%s: more than %llu faces (the mesh-face limit)",
                        W, (unsigned long long)limit);
    if (!tt_grow_(b->ctx, (void **)&b->idx, &b->cap_idx, b->nidx + n, sizeof *b->idx) ||
        !tt_grow_(b->ctx, (void **)&b->sizes, &b->cap_poly, b->npoly + 1, sizeof *b->sizes))
        return tt_error(b->ctx, TT_ERR_NOMEM, "%s: out of memory after %zu faces", W, b->npoly);
    memcpy(&b->idx[b->nidx], idx, n * sizeof *idx);
    b->nidx += n;
    b->sizes[b->npoly++] = (uint32_t)n;
    b->ntri_equiv += n - 2;
    return TT_OK;
#undef W
}

tt_status tt_builder_finish_(tt_mesh_builder *b, tt_mesh *mesh)
{
    tt_context *ctx = b->ctx;
    tt_mesh_free(mesh);
    size_t at = 0;
    int all3 = 1, all4 = 1;
    uint32_t minn = UINT32_MAX, maxn = 0;
    for (size_t f = 0; f < b->npoly; f++) {
        uint32_t n = b->sizes[f];
        minn = n < minn ? n : minn;
        maxn = n > maxn ? n : maxn;
        all3 &= n == 3;
        all4 &= n == 4;
        for (uint32_t k = 0; k < n; k++)
            if (b->idx[at + k] >= b->npoints)
                return tt_error(ctx, TT_ERR_INVALID,
                                "%s: face %zu refers to vertex %u, but there are only %zu vertices",
                                b->name, f, b->idx[at + k], b->npoints);
        at += n;
    }
    unsigned fs = all4 && b->npoly ? 4 : 3;
    size_t nf = fs == 4 ? b->npoly : b->ntri_equiv;
    tt_status st = tt_mesh_reserve(ctx, mesh, b->npoints, nf, fs, b->has_normals, 0);
    if (st)
        return st;
    if (b->npoints) {
        memcpy(mesh->points, b->points, b->npoints * 3 * sizeof(double));
        if (b->has_normals)
            memcpy(mesh->normals, b->normals, b->npoints * 3 * sizeof(float));
    }
    if (all3 || all4) {
        if (b->nidx)
            memcpy(mesh->faces, b->idx, b->nidx * sizeof *b->idx);
    } else {
        size_t k = 0;
        at = 0;
        for (size_t f = 0; f < b->npoly; f++) {
            uint32_t n = b->sizes[f];
            for (uint32_t j = 1; j + 1 < n; j++) {
                mesh->faces[k++] = b->idx[at];
                mesh->faces[k++] = b->idx[at + j];
                mesh->faces[k++] = b->idx[at + j + 1];
            }
            at += n;
        }
        tt_warn(ctx, "%s: faces of %u to %u vertices: all %zu polygons were fan-triangulated "
                     "into %zu triangles",
                b->name, minn, maxn, b->npoly, nf);
    }
    mesh->point_count = b->npoints;
    mesh->face_count = nf;
    tt_builder_free_(b);
    return TT_OK;
}
