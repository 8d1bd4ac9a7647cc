/* TubeTK / ITK spatial-object text files (.tre, MetaIO): a sequence of
 * objects, each a header of "Key = value" lines; a Tube's header ends with
 * "Points =" followed by NPoints rows of the PointDim columns (ASCII).
 * Used: ObjectType, ID, ParentID, ParentPoint, NDims (3), PointDim (x y z and
 * the radius column named r, R, radius, Radius, rad, Rad, s or S, as ITK
 * reads it), NPoints, ElementSpacing (scales points; the radius by the first
 * spacing), TransformMatrix and Offset (applied as x' = M x + o), BinaryData
 * (refused: only ASCII points are read).  Other keys are skipped; objects
 * other than Tube (Scene, Group, ...) contribute nothing but their headers.
 *
 * Tree: each tube is a chain of its points; a tube with a parent tube hangs
 * at the parent's point ParentPoint when given, else at the parent point
 * nearest to either end of the child (the child is reversed when its last
 * point is the nearer end).  Tubes whose ParentID names no tube are roots.
 * Transforms of parent objects are not composed (each tube's own is used). */
#include "line_reader.h"
#include "grow_internal.h"
#include "tubetree/mesher.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

typedef struct {
    int64_t id, parent_id, parent_point;
    size_t first, count; /* into the point arrays */
    uint64_t line;       /* line of its ObjectType, for messages */
} tube;

typedef struct {
    tt_context *ctx;
    const char *name;
    double *xyz, *r;
    size_t n, cap;
    tube *t;
    size_t nt, capt;
} tre;

static tt_status parse(tre *T, tt_lines *lr)
{
    tt_context *ctx = T->ctx;
    char *line;
    size_t len;
    tt_status st = TT_OK;
    int rr;
    /* header state of the current object */
    int is_tube = 0, ndims = 3, binary = 0;
    int64_t id = -1, pid = -1, ppoint = -1, npoints = -1;
    int col_x = -1, col_y = -1, col_z = -1, col_r = -1, ncols = 0;
    double spacing[3] = {1, 1, 1}, M[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, off[3] = {0, 0, 0};
    uint64_t obj_line = 0;
    while ((rr = tt_lines_next_(lr, &line, &len, &st)) == 1) {
        char *eq = strchr(line, '=');
        if (!eq) {
            char *s = line;
            if (!tt_next_token_(&s))
                continue; /* blank */
            return tt_error(ctx, TT_ERR_PARSE, "%s:%llu: expected \"Key = value\"", T->name,
                            (unsigned long long)lr->lineno);
        }
        *eq = 0;
        char *ks = line, *key = tt_next_token_(&ks), *val = eq + 1;
        if (!key)
            return tt_error(ctx, TT_ERR_PARSE, "%s:%llu: a line with '=' but no key", T->name,
                            (unsigned long long)lr->lineno);
        char *vs = val, *v1 = tt_next_token_(&vs); /* later tokens: from vs */
        if (!strcmp(key, "ObjectType")) {
            is_tube = v1 && (!strcmp(v1, "Tube") || !strcmp(v1, "VesselTube") || !strcmp(v1, "DTITube"));
            ndims = 3, binary = 0;
            id = -1, pid = -1, ppoint = -1, npoints = -1;
            col_x = col_y = col_z = col_r = -1, ncols = 0;
            spacing[0] = spacing[1] = spacing[2] = 1;
            memcpy(M, (double[9]){1, 0, 0, 0, 1, 0, 0, 0, 1}, sizeof M);
            off[0] = off[1] = off[2] = 0;
            obj_line = lr->lineno;
            continue;
        }
        int64_t iv;
        int range;
        if (!strcmp(key, "ID") || !strcmp(key, "ParentID") || !strcmp(key, "ParentPoint") ||
            !strcmp(key, "NDims") || !strcmp(key, "NPoints")) {
            if (!v1 || !tt_parse_int64_(v1, &iv, &range))
                return tt_error(ctx, TT_ERR_PARSE, "%s:%llu: %s needs an integer", T->name,
                                (unsigned long long)lr->lineno, key);
            if (!strcmp(key, "ID")) id = iv;
            else if (!strcmp(key, "ParentID")) pid = iv;
            else if (!strcmp(key, "ParentPoint")) ppoint = iv;
            else if (!strcmp(key, "NDims")) ndims = (int)iv;
            else npoints = iv;
            continue;
        }
        if (!strcmp(key, "BinaryData")) {
            binary = v1 && (v1[0] == 'T' || v1[0] == 't' || v1[0] == '1');
            continue;
        }
        if (!strcmp(key, "ElementSpacing") || !strcmp(key, "Offset") || !strcmp(key, "Position") ||
            !strcmp(key, "TransformMatrix") || !strcmp(key, "Rotation")) {
            int want = (!strcmp(key, "TransformMatrix") || !strcmp(key, "Rotation")) ? 9 : 3;
            double v[9];
            char *tok = v1;
            int k = 0;
            for (; tok && k < want; tok = tt_next_token_(&vs))
                if (!tt_parse_double_(tok, &v[k++]) || !isfinite(v[k - 1]))
                    return tt_error(ctx, TT_ERR_PARSE, "%s:%llu: %s: \"%s\" is not a number", T->name,
                                    (unsigned long long)lr->lineno, key, tok);
            if (ndims == 3 && k != want)
                return tt_error(ctx, TT_ERR_PARSE, "%s:%llu: %s needs %d numbers, has %d", T->name,
                                (unsigned long long)lr->lineno, key, want, k);
            if (want == 9) memcpy(M, v, sizeof M);
            else if (!strcmp(key, "ElementSpacing")) memcpy(spacing, v, sizeof spacing);
            else memcpy(off, v, sizeof off);
            continue;
        }
        if (!strcmp(key, "PointDim")) {
            ncols = 0;
            for (char *tok = v1; tok; tok = tt_next_token_(&vs)) {
                if (!strcmp(tok, "x")) col_x = ncols;
                else if (!strcmp(tok, "y")) col_y = ncols;
                else if (!strcmp(tok, "z")) col_z = ncols;
                else if (col_r < 0 && (!strcmp(tok, "r") || !strcmp(tok, "R") || !strcmp(tok, "radius") ||
                                       !strcmp(tok, "Radius") || !strcmp(tok, "rad") ||
                                       !strcmp(tok, "Rad") || !strcmp(tok, "s") || !strcmp(tok, "S")))
                    col_r = ncols;
                ncols++;
            }
            continue;
        }
        if (strcmp(key, "Points") != 0)
            continue; /* Color, Root, Artery, Name, ... */
        /* the points of this object follow */
        uint64_t at = lr->lineno;
        if (binary)
            return tt_error(ctx, TT_ERR_UNSUPPORTED, "%s:%llu: binary point data is not supported (write the .tre as ASCII)",
                            T->name, (unsigned long long)at);
        if (npoints < 0)
            return tt_error(ctx, TT_ERR_PARSE, "%s:%llu: Points without NPoints", T->name, (unsigned long long)at);
        if (is_tube && ndims != 3)
            return tt_error(ctx, TT_ERR_UNSUPPORTED, "%s:%llu: a tube of NDims %d (only 3)", T->name,
                            (unsigned long long)at, ndims);
        if (ncols == 0) { /* ITK's default point layout */
            col_x = 0, col_y = 1, col_z = 2, col_r = 3, ncols = 4;
        }
        if (is_tube && (col_x < 0 || col_y < 0 || col_z < 0 || col_r < 0))
            return tt_error(ctx, TT_ERR_PARSE, "%s:%llu: PointDim lacks x, y, z or a radius column", T->name,
                            (unsigned long long)at);
        if ((uint64_t)npoints + T->n > tt_context_limit(ctx, TT_LIMIT_TREE_NODES))
            return tt_error(ctx, TT_ERR_LIMIT, "%s:%llu: %lld points exceed the limit of %llu", T->name,
                            (unsigned long long)at, (long long)npoints,
                            (unsigned long long)tt_context_limit(ctx, TT_LIMIT_TREE_NODES));
        if (is_tube && (!tt_grow_(ctx, (void **)&T->xyz, &T->cap, 3 * (T->n + (size_t)npoints), sizeof(double)) ||
                        !tt_grow_(ctx, (void **)&T->t, &T->capt, T->nt + 1, sizeof *T->t)))
            return tt_error(ctx, TT_ERR_NOMEM, "%s: out of memory for %lld points", T->name, (long long)npoints);
        if (is_tube) {
            size_t cr = T->cap / 3;
            double *nr = tt_realloc(ctx, T->r, (cr ? cr : 1) * sizeof(double));
            if (!nr)
                return tt_error(ctx, TT_ERR_NOMEM, "%s: out of memory", T->name);
            T->r = nr;
        }
        size_t first = T->n;
        for (int64_t k = 0; k < npoints; k++) {
            rr = tt_lines_next_(lr, &line, &len, &st);
            if (rr < 0)
                return st;
            if (rr == 0)
                return tt_error(ctx, TT_ERR_PARSE, "%s:%llu: the file ends after %lld of %lld points", T->name,
                                (unsigned long long)lr->lineno, (long long)k, (long long)npoints);
            char *s = line, *tok;
            int c = 0;
            double x[3] = {0, 0, 0}, rad = 0;
            while ((tok = tt_next_token_(&s))) {
                double v;
                if (!tt_parse_double_(tok, &v)) {
                    char b[48];
                    return tt_error(ctx, TT_ERR_PARSE, "%s:%llu: \"%s\" is not a number", T->name,
                                    (unsigned long long)lr->lineno, tt_token_display_(tok, b));
                }
                if (c == col_x) x[0] = v;
                if (c == col_y) x[1] = v;
                if (c == col_z) x[2] = v;
                if (c == col_r) rad = v;
                c++;
            }
            if (c == 0) {
                k--; /* blank line between points */
                continue;
            }
            if (c != ncols)
                return tt_error(ctx, TT_ERR_PARSE, "%s:%llu: a point has %d values, PointDim names %d", T->name,
                                (unsigned long long)lr->lineno, c, ncols);
            if (!is_tube)
                continue;
            double y[3];
            for (int i = 0; i < 3; i++) {
                double xs[3] = {x[0] * spacing[0], x[1] * spacing[1], x[2] * spacing[2]};
                y[i] = M[3 * i] * xs[0] + M[3 * i + 1] * xs[1] + M[3 * i + 2] * xs[2] + off[i];
            }
            rad *= spacing[0];
            for (int i = 0; i < 3; i++)
                if (!isfinite(y[i]) || fabs(y[i]) > TT_COORD_MAX_MM)
                    return tt_error(ctx, TT_ERR_INVALID, "%s:%llu: coordinate %g is not finite or beyond %g mm",
                                    T->name, (unsigned long long)lr->lineno, y[i], TT_COORD_MAX_MM);
            if (!(rad > 0) || !isfinite(rad) || rad > TT_COORD_MAX_MM)
                return tt_error(ctx, TT_ERR_INVALID, "%s:%llu: radius %g is not > 0", T->name,
                                (unsigned long long)lr->lineno, rad);
            memcpy(&T->xyz[3 * T->n], y, sizeof y);
            T->r[T->n] = rad;
            T->n++;
        }
        if (is_tube) {
            if (T->n - first < 2)
                return tt_error(ctx, TT_ERR_INVALID, "%s:%llu: tube %lld has %zu point(s), needs 2", T->name,
                                (unsigned long long)obj_line, (long long)id, T->n - first);
            T->t[T->nt++] = (tube){id, pid, ppoint, first, T->n - first, obj_line};
        }
        is_tube = 0;
    }
    if (rr < 0)
        return st;
    if (T->nt == 0)
        return tt_error(ctx, TT_ERR_NOT_FOUND, "%s: no Tube object with points", T->name);
    return TT_OK;
}

static tt_status assemble(tre *T, tt_tree **out)
{
    tt_context *ctx = T->ctx;
    int64_t *par = tt_calloc(ctx, T->n, sizeof *par);
    double *xyz = tt_calloc(ctx, 3 * T->n, sizeof *xyz);
    double *r = tt_calloc(ctx, T->n, sizeof *r);
    tt_status st = TT_OK;
    if (!par || !xyz || !r) {
        st = tt_error(ctx, TT_ERR_NOMEM, "%s: out of memory", T->name);
        goto done;
    }
    memcpy(xyz, T->xyz, 3 * T->n * sizeof *xyz);
    memcpy(r, T->r, T->n * sizeof *r);
    for (size_t k = 0; k < T->nt; k++) {
        const tube *t = &T->t[k];
        for (size_t j = 1; j < t->count; j++)
            par[t->first + j] = (int64_t)(t->first + j - 1);
        par[t->first] = -1;
        if (t->parent_id < 0)
            continue;
        long p = -1;
        for (size_t q = 0; q < T->nt; q++)
            if (T->t[q].id == t->parent_id && q != k)
                p = (long)q;
        if (p < 0) {
            tt_warn(ctx, "%s:%llu: tube %lld names parent %lld, which is not a tube here: a root", T->name,
                    (unsigned long long)t->line, (long long)t->id, (long long)t->parent_id);
            continue;
        }
        const tube *pt = &T->t[p];
        size_t best = pt->first;
        int reverse = 0;
        if (t->parent_point >= 0 && (size_t)t->parent_point < pt->count) {
            best = pt->first + (size_t)t->parent_point;
            double d0 = 0, d1 = 0;
            for (int i = 0; i < 3; i++) {
                d0 += pow(xyz[3 * t->first + (size_t)i] - xyz[3 * best + (size_t)i], 2);
                d1 += pow(xyz[3 * (t->first + t->count - 1) + (size_t)i] - xyz[3 * best + (size_t)i], 2);
            }
            reverse = d1 < d0;
        } else {
            double bd = INFINITY;
            for (size_t j = 0; j < pt->count; j++)
                for (int e = 0; e < 2; e++) {
                    size_t ci = e ? t->first + t->count - 1 : t->first, pj = pt->first + j;
                    double d = 0;
                    for (int i = 0; i < 3; i++)
                        d += pow(xyz[3 * ci + (size_t)i] - xyz[3 * pj + (size_t)i], 2);
                    if (d < bd) {
                        bd = d;
                        best = pj;
                        reverse = e;
                    }
                }
        }
        if (reverse) /* the child's chain runs from its last point */
            for (size_t j = 0; j + 1 < t->count; j++)
                par[t->first + j] = (int64_t)(t->first + j + 1);
        par[reverse ? t->first + t->count - 1 : t->first] = (int64_t)best;
    }
    /* a parent cycle among tubes shows up as a cycle here: tt_tree_from_points refuses it */
    st = tt_tree_from_points(ctx, T->n, xyz, r, par, NULL, out);
    if (st) {
        char msg[512];
        snprintf(msg, sizeof msg, "%s", tt_context_message(ctx));
        st = tt_error(ctx, st, "%s: tubes do not form a tree: %s", T->name, msg);
    }
done:
    tt_free(ctx, par);
    tt_free(ctx, xyz);
    tt_free(ctx, r);
    return st;
}

static tt_status run(tt_context *ctx, const char *name, tt_lines *lr, tt_tree **out)
{
    tre T;
    memset(&T, 0, sizeof T);
    T.ctx = ctx;
    T.name = name;
    tt_status st = parse(&T, lr);
    if (!st)
        st = assemble(&T, out);
    tt_free(ctx, T.xyz);
    tt_free(ctx, T.r);
    tt_free(ctx, T.t);
    return st;
}

tt_status tt_tre_parse(tt_context *ctx, const char *name, const char *data, size_t size, tt_tree **out)
{
    *out = NULL;
    tt_lines lr;
    tt_lines_init_mem_(&lr, ctx, name, data, size);
    tt_status st = run(ctx, name, &lr, out);
    tt_lines_free_(&lr);
    return st;
}

tt_status tt_tre_read(tt_context *ctx, const char *path, tt_tree **out)
{
    *out = NULL;
    FILE *f = fopen(path, "rb");
    if (!f)
        return tt_error(ctx, TT_ERR_IO, "%s: cannot open: %s", path, strerror(errno));
    tt_lines lr;
    tt_lines_init_file_(&lr, ctx, path, f);
    tt_status st = run(ctx, path, &lr, out);
    tt_lines_free_(&lr);
    fclose(f);
    return st;
}
