/* SWC trees: "id type x y z radius parent" per line, '#' comments.
 *
 * Reading is strict and streaming: every data line is checked as it is read
 * (fields, numbers, finiteness, the coordinate bound TT_COORD_MAX_MM, r > 0),
 * memory grows with the points only (at most TT_LIMIT_TREE_NODES of them, a
 * bounded line length), and every error names the file and the line.  The
 * structure (parents exist, no duplicate ids, no cycles) is checked once all
 * points are in, by sorting the ids; tt_tree_from_points builds the segments.
 *
 * Conventions decided here:
 *   - ids are any int64 except -1, in any order; parent -1 means "root"; any
 *     other parent value must be the id of a point in the file.
 *   - the type column must be an integer and is otherwise ignored.
 *   - a '#' anywhere starts a comment that runs to the end of the line.
 *   - coordinates and radii beyond TT_COORD_MAX_MM are refused (a unit error
 *     or garbage, and they would wreck the precision of later geometry). */
#define _POSIX_C_SOURCE 200809L
#include "line_reader.h"
#include "tree_internal.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

typedef struct points {
    double *xyz, *r;
    int64_t *id, *par;
    uint64_t *line;
    size_t n, cap;
} points;

static void points_free(tt_context *ctx, points *p)
{
    tt_free(ctx, p->xyz);
    tt_free(ctx, p->r);
    tt_free(ctx, p->id);
    tt_free(ctx, p->par);
    tt_free(ctx, p->line);
    memset(p, 0, sizeof *p);
}

/* Doubling, but never beyond the node limit. */
static int points_grow(tt_context *ctx, points *p, uint64_t limit)
{
    size_t cap = p->cap ? p->cap * 2 : 1024;
    if (cap > limit)
        cap = (size_t)limit;
    if (cap > SIZE_MAX / (3 * sizeof(double)))
        return 0;
    void *a = tt_realloc(ctx, p->xyz, cap * 3 * sizeof(double));
    if (a)
        p->xyz = a;
    void *b = a ? tt_realloc(ctx, p->r, cap * sizeof(double)) : NULL;
    if (b)
        p->r = b;
    void *c = b ? tt_realloc(ctx, p->id, cap * sizeof(int64_t)) : NULL;
    if (c)
        p->id = c;
    void *d = c ? tt_realloc(ctx, p->par, cap * sizeof(int64_t)) : NULL;
    if (d)
        p->par = d;
    void *e = d ? tt_realloc(ctx, p->line, cap * sizeof(uint64_t)) : NULL;
    if (e)
        p->line = e;
    if (!e)
        return 0;
    p->cap = cap;
    return 1;
}

static const char *const field_names[7] = {"id", "type", "x", "y", "z", "radius", "parent"};

#define LINE_ERR(code, ...) \
    do { \
        char m_[512]; \
        snprintf(m_, sizeof m_, __VA_ARGS__); \
        return tt_error(ctx, code, "%s:%llu: %s", name, (unsigned long long)lineno, m_); \
    } while (0)

/* One line: blank, comment, or a point appended to p. */
static tt_status parse_line(tt_context *ctx, const char *name, uint64_t lineno, char *s,
                            points *p)
{
    char *hash = strchr(s, '#');
    if (hash)
        *hash = '\0';
    char *tok[8];
    int nt = 0;
    char *t;
    while (nt < 8 && (t = tt_next_token_(&s)))
        tok[nt++] = t;
    if (nt == 0)
        return TT_OK;
    char shown[48];
    if (nt < 7)
        LINE_ERR(TT_ERR_PARSE, "%d field%s, expected 7 (id type x y z radius parent): '%s' is missing",
                 nt, nt == 1 ? "" : "s", field_names[nt]);
    if (nt > 7)
        LINE_ERR(TT_ERR_PARSE, "unexpected text '%s' after the 7 fields id type x y z radius parent",
                 tt_token_display_(tok[7], shown));
    /* left to right, so that the first bad field is the one reported */
    int64_t iv[3];  /* id, type, parent */
    double dv[4];   /* x, y, z, radius */
    for (int k = 0; k < 7; k++) {
        const char *fname = field_names[k];
        if (k < 2 || k == 6) {
            int range;
            if (!tt_parse_int64_(tok[k], &iv[k == 6 ? 2 : k], &range))
                LINE_ERR(TT_ERR_PARSE, "%s '%s' is not %s", fname, tt_token_display_(tok[k], shown),
                         range ? "within the 64-bit integer range" : "an integer");
            continue;
        }
        double *v = &dv[k - 2];
        if (!tt_parse_double_(tok[k], v))
            LINE_ERR(TT_ERR_PARSE, "%s '%s' is not a number", fname, tt_token_display_(tok[k], shown));
        if (!isfinite(*v))
            LINE_ERR(TT_ERR_INVALID, "%s '%s' is not finite", fname, tt_token_display_(tok[k], shown));
        if (fabs(*v) > TT_COORD_MAX_MM)
            LINE_ERR(TT_ERR_INVALID, "%s %g is beyond the bound of %g mm (a unit error?)", fname,
                     *v, TT_COORD_MAX_MM);
    }
    if (!(dv[3] > 0))
        LINE_ERR(TT_ERR_INVALID, "radius %g is not > 0", dv[3]);
    if (iv[0] == -1)
        LINE_ERR(TT_ERR_PARSE, "id -1 is reserved: it means 'no parent'");
    if (iv[2] == iv[0])
        LINE_ERR(TT_ERR_TOPOLOGY, "point %lld is its own parent", (long long)iv[0]);
    uint64_t limit = tt_context_limit(ctx, TT_LIMIT_TREE_NODES);
    if (p->n >= limit)
        LINE_ERR(TT_ERR_LIMIT, "more than %llu points (the tree-node limit)",
                 (unsigned long long)limit);
    if (p->n == p->cap && !points_grow(ctx, p, limit))
        LINE_ERR(TT_ERR_NOMEM, "out of memory after %zu points", p->n);
    size_t i = p->n++;
    p->id[i] = iv[0];
    p->par[i] = iv[2];
    memcpy(&p->xyz[3 * i], dv, 3 * sizeof(double));
    p->r[i] = dv[3];
    p->line[i] = lineno;
    return TT_OK;
}

typedef struct id_index {
    int64_t id;
    size_t i;
} id_index;

static int cmp_id(const void *a, const void *b)
{
    const id_index *x = a, *y = b;
    if (x->id != y->id)
        return x->id < y->id ? -1 : 1;
    return x->i < y->i ? -1 : x->i > y->i;
}

/* ids -> indices: parents resolved, duplicates refused; then the tree. */
static tt_status build(tt_context *ctx, const char *name, uint64_t lines, points *p,
                       tt_tree **out)
{
    if (p->n == 0)
        return tt_error(ctx, TT_ERR_PARSE, "%s: empty: no point lines in %llu line%s", name,
                        (unsigned long long)lines, lines == 1 ? "" : "s");
    tt_status st = TT_OK;
    id_index *map = tt_alloc(ctx, p->n * sizeof *map);
    int64_t *pidx = tt_alloc(ctx, p->n * sizeof *pidx);
    if (!map || !pidx) {
        st = tt_error(ctx, TT_ERR_NOMEM, "%s: out of memory for %zu points", name, p->n);
        goto done;
    }
    for (size_t i = 0; i < p->n; i++) {
        map[i].id = p->id[i];
        map[i].i = i;
    }
    qsort(map, p->n, sizeof *map, cmp_id);
    /* a duplicate is reported at its earliest second occurrence */
    size_t dup = SIZE_MAX, first = 0;
    for (size_t k = 1; k < p->n; k++)
        if (map[k].id == map[k - 1].id && (dup == SIZE_MAX || map[k].i < dup)) {
            dup = map[k].i;
            first = map[k - 1].i;
        }
    if (dup != SIZE_MAX) {
        st = tt_error(ctx, TT_ERR_TOPOLOGY, "%s:%llu: duplicate id %lld (first on line %llu)", name,
                      (unsigned long long)p->line[dup], (long long)p->id[dup],
                      (unsigned long long)p->line[first]);
        goto done;
    }
    for (size_t i = 0; i < p->n; i++) {
        if (p->par[i] == -1) {
            pidx[i] = -1;
            continue;
        }
        size_t lo = 0, hi = p->n;
        while (lo < hi) {
            size_t mid = lo + (hi - lo) / 2;
            if (map[mid].id < p->par[i])
                lo = mid + 1;
            else
                hi = mid;
        }
        if (lo == p->n || map[lo].id != p->par[i]) {
            st = tt_error(ctx, TT_ERR_TOPOLOGY, "%s:%llu: parent %lld of point %lld does not exist",
                          name, (unsigned long long)p->line[i], (long long)p->par[i],
                          (long long)p->id[i]);
            goto done;
        }
        pidx[i] = (int64_t)map[lo].i;
    }
    size_t bad;
    st = tt_tree_from_points_at_(ctx, p->n, p->xyz, p->r, pidx, p->id, out, &bad);
    if (st) {
        char msg[1024];
        snprintf(msg, sizeof msg, "%s", tt_context_message(ctx));
        if (bad < p->n)
            tt_error(ctx, st, "%s:%llu: %s", name, (unsigned long long)p->line[bad], msg);
        else
            tt_error(ctx, st, "%s: %s", name, msg);
    }
done:
    tt_free(ctx, map);
    tt_free(ctx, pidx);
    return st;
}

static tt_status parse_lines(tt_context *ctx, tt_lines *lr, tt_tree **out)
{
    points p = {0};
    tt_status st = TT_OK;
    char *line;
    size_t len;
    int got;
    while ((got = tt_lines_next_(lr, &line, &len, &st)) > 0)
        if ((st = parse_line(ctx, lr->name, lr->lineno, line, &p)))
            break;
    if (!st)
        st = build(ctx, lr->name, lr->lineno, &p, out);
    points_free(ctx, &p);
    return st;
}

tt_status tt_swc_parse(tt_context *ctx, const char *name, const char *data, size_t size,
                       tt_tree **out)
{
    *out = NULL;
    tt_lines lr;
    tt_lines_init_mem_(&lr, ctx, name ? name : "<memory>", data, data ? size : 0);
    tt_status st = parse_lines(ctx, &lr, out);
    tt_lines_free_(&lr);
    return st;
}

tt_status tt_swc_read(tt_context *ctx, const char *path, tt_tree **out)
{
    *out = NULL;
    FILE *f = fopen(path, "rb");
    if (!f)
        return tt_error(ctx, TT_ERR_IO, "%s: cannot open: %s", path, strerror(errno));
    struct stat sb;
    if (fstat(fileno(f), &sb) == 0 && S_ISDIR(sb.st_mode)) {
        fclose(f);
        return tt_error(ctx, TT_ERR_IO, "%s: is a directory, not an SWC file", path);
    }
    tt_lines lr;
    tt_lines_init_file_(&lr, ctx, path, f);
    tt_status st = parse_lines(ctx, &lr, out);
    tt_lines_free_(&lr);
    fclose(f);
    return st;
}

/* ---- writing ------------------------------------------------------------- */

/* The shortest of %.15g, %.16g, %.17g that reads back as exactly x. */
static int format_double(char *buf, size_t cap, double x)
{
    int n = 0;
    for (int prec = 15; prec <= 17; prec++) {
        n = snprintf(buf, cap, "%.*g", prec, x);
        if (prec == 17 || strtod(buf, NULL) == x)
            break;
    }
    return n;
}

/* fprintf that counts the bytes (write errors are caught by tt_output_commit). */
static void put(FILE *f, uint64_t *bytes, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
static void put(FILE *f, uint64_t *bytes, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int n = vfprintf(f, fmt, ap);
    va_end(ap);
    if (n > 0)
        *bytes += (uint64_t)n;
}

tt_status tt_swc_write(tt_context *ctx, const tt_tree *tree, const char *path,
                       const char *header_comment)
{
    size_t nseg = tt_tree_segment_count(tree);
    if (nseg == 0)
        return tt_error(ctx, TT_ERR_INVALID, "%s: nothing to write: the tree has no segments", path);
    const tt_segment *seg = tt_tree_segments(tree);
    const tt_section *sec = tt_tree_sections(tree);
    for (size_t s = 0; s < nseg; s++)
        if (seg[s].parent >= (int32_t)s)
            return tt_error(ctx, TT_ERR_INTERNAL, "%s: segment %zu comes before its parent", path, s);
    int64_t *last_id = tt_alloc(ctx, nseg * sizeof *last_id);
    if (!last_id)
        return tt_error(ctx, TT_ERR_NOMEM, "%s: out of memory", path);
    tt_output o;
    tt_status st = tt_output_open(ctx, path, &o);
    if (st) {
        tt_free(ctx, last_id);
        return st;
    }
    FILE *f = o.file;
    size_t npoints = tt_tree_section_count(tree) - (nseg - tt_tree_component_count(tree));
    uint64_t bytes = 0; /* written so far, for the output limit */
    put(f, &bytes, "# tubetree %s SWC: id type x y z radius parent (mm)\n", TT_VERSION_STRING);
    put(f, &bytes, "# %zu component%s, %zu segments, %zu points\n", tt_tree_component_count(tree),
        tt_tree_component_count(tree) == 1 ? "" : "s", nseg, npoints);
    for (const char *c = header_comment; c && *c;) {
        const char *e = strchr(c, '\n');
        size_t n = e ? (size_t)(e - c) : strlen(c);
        put(f, &bytes, "# %.*s\n", (int)n, c);
        c += n + (e != NULL);
    }
    uint64_t limit = tt_context_limit(ctx, TT_LIMIT_OUTPUT_BYTES);
    int64_t next = 1;
    char v[4][32];
    for (size_t s = 0; s < nseg && !st; s++) {
        int64_t parent = seg[s].parent < 0 ? -1 : last_id[seg[s].parent];
        for (uint32_t k = seg[s].parent < 0 ? 0 : 1; k < seg[s].count; k++) {
            const tt_section *x = &sec[seg[s].first + k];
            for (int j = 0; j < 3; j++)
                format_double(v[j], sizeof v[j], x->c[j]);
            format_double(v[3], sizeof v[3], x->r);
            put(f, &bytes, "%lld 0 %s %s %s %s %lld\n", (long long)next, v[0], v[1], v[2], v[3],
                (long long)parent);
            parent = next++;
        }
        last_id[s] = parent;
        if (bytes > limit)
            st = tt_error(ctx, TT_ERR_LIMIT, "%s: output exceeds the limit of %llu bytes", path,
                          (unsigned long long)limit);
    }
    tt_free(ctx, last_id);
    if (st) {
        tt_output_abort(&o);
        return st;
    }
    return tt_output_commit(&o);
}
