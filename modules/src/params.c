/* Parameter values: THE parser of option text (CLI, Slicer, C API).  Every
 * value is checked against its definition here and nowhere else. */
#include "tubetree/modules.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct value {
    const tt_param_def *def;
    const char *group;
    int has;      /* holds a value (default or set) */
    int set;      /* set explicitly by tt_params_set */
    long i;       /* BOOL, INT, ENUM index */
    double d;     /* DOUBLE */
    double p[3];  /* POINT */
    char *text;   /* canonical text of the value (all types) */
} value;

struct tt_params {
    tt_context *ctx;
    value *v;
    size_t n, cap;
};

tt_status tt_params_create(tt_context *ctx, tt_params **out)
{
    *out = NULL;
    tt_params *p = tt_calloc(ctx, 1, sizeof *p);
    if (!p)
        return tt_error(ctx, TT_ERR_NOMEM, "out of memory");
    p->ctx = ctx;
    *out = p;
    return TT_OK;
}

void tt_params_destroy(tt_params *params)
{
    if (!params)
        return;
    for (size_t i = 0; i < params->n; i++)
        tt_free(params->ctx, params->v[i].text);
    tt_free(params->ctx, params->v);
    tt_free(params->ctx, params);
}

/* Option names: '-' and '_' are the same character ("radius-min" is also
 * "radius_min", the spelling SlicerExecutionModel allows in a longflag). */
static int name_eq(const char *a, const char *b)
{
    for (; *a && *b; a++, b++) {
        char x = *a == '_' ? '-' : *a, y = *b == '_' ? '-' : *b;
        if (x != y)
            return 0;
    }
    return *a == *b;
}

static value *lookup(const tt_params *p, const char *name)
{
    if (!p || !name)
        return NULL;
    for (size_t i = 0; i < p->n; i++)
        if (name_eq(p->v[i].def->name, name))
            return &p->v[i];
    return NULL;
}

/* ---- parsing of one value ---- */

static int word_eq(const char *a, const char *b, size_t blen)
{
    size_t i = 0;
    for (; i < blen && a[i]; i++)
        if (tolower((unsigned char)a[i]) != tolower((unsigned char)b[i]))
            return 0;
    return i == blen && a[i] == 0;
}

static int parse_bool(const char *t, long *out)
{
    static const char *const yes[] = {"true", "1", "yes", "on"};
    static const char *const no[] = {"false", "0", "no", "off"};
    for (int k = 0; k < 4; k++) {
        if (word_eq(t, yes[k], strlen(yes[k]))) {
            *out = 1;
            return 1;
        }
        if (word_eq(t, no[k], strlen(no[k]))) {
            *out = 0;
            return 1;
        }
    }
    return 0;
}

static int parse_double(const char *t, double *out)
{
    while (isspace((unsigned char)*t))
        t++;
    if (!*t)
        return 0;
    char *end;
    errno = 0;
    double d = strtod(t, &end);
    while (isspace((unsigned char)*end))
        end++;
    if (*end || errno == ERANGE || !isfinite(d))
        return 0;
    *out = d;
    return 1;
}

static int parse_long(const char *t, long *out)
{
    while (isspace((unsigned char)*t))
        t++;
    if (!*t)
        return 0;
    char *end;
    errno = 0;
    long v = strtol(t, &end, 10);
    while (isspace((unsigned char)*end))
        end++;
    if (*end || errno == ERANGE)
        return 0;
    *out = v;
    return 1;
}

/* Three numbers separated by ',' (spaces allowed). */
static int parse_point(const char *t, double p[3])
{
    char buf[256];
    size_t n = strlen(t);
    if (n >= sizeof buf)
        return 0;
    memcpy(buf, t, n + 1);
    char *s = buf;
    for (int k = 0; k < 3; k++) {
        char *comma = strchr(s, ',');
        if ((k < 2) != (comma != NULL))
            return 0;
        if (comma)
            *comma = 0;
        if (!parse_double(s, &p[k]))
            return 0;
        s = comma ? comma + 1 : s;
    }
    return 1;
}

/* Index of `t` in "a|b|c" (case-insensitive), -1 if absent; the canonical
 * spelling goes to canon (size >= 64). */
static int find_choice(const char *choices, const char *t, char *canon)
{
    int idx = 0;
    for (const char *c = choices; c && *c; idx++) {
        const char *bar = strchr(c, '|');
        size_t len = bar ? (size_t)(bar - c) : strlen(c);
        if (word_eq(t, c, len)) {
            size_t m = len < 63 ? len : 63;
            memcpy(canon, c, m);
            canon[m] = 0;
            return idx;
        }
        if (!bar)
            break;
        c = bar + 1;
    }
    return -1;
}

static char *dup_text(tt_context *ctx, const char *s)
{
    size_t n = strlen(s) + 1;
    char *d = tt_alloc(ctx, n);
    if (d)
        memcpy(d, s, n);
    return d;
}

static int has_range(const tt_param_def *d) { return d->min < d->max; }

/* The shortest of %.15g..%.17g that reads back as exactly v ("0.8", not
 * "0.80000000000000004"). */
static int shortest(char *buf, size_t size, double v)
{
    int n = 0;
    for (int prec = 15; prec <= 17; prec++) {
        n = snprintf(buf, size, "%.*g", prec, v);
        if (strtod(buf, NULL) == v)
            break;
    }
    return n;
}

/* A 3D Slicer markups file given for a point ("seed.mrk.json"). */
static int is_markups(const char *t)
{
    size_t n = strlen(t);
    return n > 5 && word_eq(t + n - 5, ".json", 5);
}

/* The first placed control point of a markups file, in LPS (the file says
 * whether it holds RAS or LPS). */
static tt_status point_from_markups(tt_context *ctx, const char *who, const char *path,
                                    double p[3])
{
    double *xyz = NULL;
    size_t n = 0;
    tt_status st = tt_markups_read_points(ctx, path, &xyz, &n);
    if (st) {
        char msg[1024];
        snprintf(msg, sizeof msg, "%s", tt_context_message(ctx));
        return tt_error(ctx, st, "--%s: %s", who, msg);
    }
    memcpy(p, xyz, 3 * sizeof *p);
    tt_free(ctx, xyz);
    return TT_OK;
}

/* Parse text for def into *out (out->text allocated).  `who` is how messages
 * name the option ("--level"). */
static tt_status parse_value(tt_context *ctx, const tt_param_def *d, const char *t, value *out)
{
    char canon[256];
    const char *who = d->name;
    switch (d->type) {
    case TT_PARAM_BOOL:
        if (!parse_bool(t, &out->i))
            return tt_error(ctx, TT_ERR_USAGE, "--%s: '%s' is not a boolean (true or false)", who, t);
        snprintf(canon, sizeof canon, "%s", out->i ? "true" : "false");
        break;
    case TT_PARAM_INT:
        if (!parse_long(t, &out->i))
            return tt_error(ctx, TT_ERR_USAGE, "--%s: '%s' is not an integer", who, t);
        if (has_range(d) && (out->i < d->min || out->i > d->max))
            return tt_error(ctx, TT_ERR_USAGE, "--%s: %ld is out of range [%g, %g]", who, out->i,
                            d->min, d->max);
        snprintf(canon, sizeof canon, "%ld", out->i);
        break;
    case TT_PARAM_DOUBLE:
        if (!parse_double(t, &out->d))
            return tt_error(ctx, TT_ERR_USAGE, "--%s: '%s' is not a finite number", who, t);
        if (has_range(d) && (out->d < d->min || out->d > d->max))
            return tt_error(ctx, TT_ERR_USAGE, "--%s: %g is out of range [%g, %g]", who, out->d,
                            d->min, d->max);
        shortest(canon, sizeof canon, out->d);
        break;
    case TT_PARAM_ENUM: {
        int k = find_choice(d->choices, t, canon);
        if (k < 0)
            return tt_error(ctx, TT_ERR_USAGE, "--%s: '%s' is not one of %s", who, t,
                            d->choices ? d->choices : "(no choices)");
        out->i = k;
        break;
    }
    case TT_PARAM_POINT: {
        /* one point (x,y,z, or a Slicer markups file: its first control
         * point), or (TT_PARAM_REPEAT) several joined by ';' */
        size_t n = 0, count = 0;
        const char *s = t;
        for (;;) {
            const char *semi = (d->flags & TT_PARAM_REPEAT) ? strchr(s, ';') : NULL;
            char one[4096];
            size_t len = semi ? (size_t)(semi - s) : strlen(s);
            double q[3];
            if (len >= sizeof one)
                len = sizeof one - 1;
            memcpy(one, s, len);
            one[len] = 0;
            if (is_markups(one)) {
                tt_status st = point_from_markups(ctx, who, one, q);
                if (st)
                    return st;
            } else if (!parse_point(one, q)) {
                return tt_error(ctx, TT_ERR_USAGE,
                                "--%s: '%s' is not a point x,y,z (three numbers, LPS mm) nor a "
                                "Slicer markups file (.mrk.json)", who, one);
            }
            if (count++ == 0)
                memcpy(out->p, q, sizeof q);
            if (n && n + 1 < sizeof canon)
                canon[n++] = ';';
            for (int k = 0; k < 3 && n + 40 < sizeof canon; k++) {
                if (k)
                    canon[n++] = ',';
                n += (size_t)shortest(canon + n, sizeof canon - n, q[k]);
            }
            if (n + 40 >= sizeof canon)
                return tt_error(ctx, TT_ERR_USAGE, "--%s: too many points", who);
            if (!semi)
                break;
            s = semi + 1;
        }
        break;
    }
    case TT_PARAM_PATH:
        if (!*t)
            return tt_error(ctx, TT_ERR_USAGE, "--%s: the file name is empty", who);
        /* fall through */
    case TT_PARAM_STRING:
    default:
        out->text = dup_text(ctx, t);
        return out->text ? TT_OK : tt_error(ctx, TT_ERR_NOMEM, "out of memory");
    }
    out->text = dup_text(ctx, canon);
    return out->text ? TT_OK : tt_error(ctx, TT_ERR_NOMEM, "out of memory");
}

/* Reset v to its definition's default. */
static tt_status set_default(tt_context *ctx, value *v)
{
    const tt_param_def *d = v->def;
    value nv = {.def = d, .group = v->group};
    if (d->default_value) {
        tt_status st = parse_value(ctx, d, d->default_value, &nv);
        if (st == TT_ERR_NOMEM)
            return st; /* not a fault of the table */
        if (st) { /* the message is the context's own buffer: copy it first */
            char why[512];
            snprintf(why, sizeof why, "%s", tt_context_message(ctx));
            return tt_error(ctx, TT_ERR_INTERNAL, "parameter table: default of %s: %s", d->name,
                            why);
        }
        nv.has = 1;
    } else if (d->type == TT_PARAM_ENUM) {
        nv.i = -1;
    }
    tt_free(ctx, v->text);
    *v = nv;
    return TT_OK;
}

tt_status tt_params_add(tt_context *ctx, tt_params *params, const char *group,
                        const tt_param_def *table)
{
    for (const tt_param_def *d = table; d && d->name; d++) {
        if (lookup(params, d->name))
            return tt_error(ctx, TT_ERR_INTERNAL, "parameter %s is defined twice (%s)", d->name,
                            group ? group : "?");
        if (params->n == params->cap) {
            size_t cap = params->cap ? 2 * params->cap : 32;
            value *nv = tt_realloc(ctx, params->v, cap * sizeof *nv);
            if (!nv)
                return tt_error(ctx, TT_ERR_NOMEM, "out of memory");
            params->v = nv;
            params->cap = cap;
        }
        value *v = &params->v[params->n];
        memset(v, 0, sizeof *v);
        v->def = d;
        v->group = group;
        tt_status st = set_default(ctx, v);
        if (st)
            return st;
        params->n++;
    }
    return TT_OK;
}

tt_status tt_params_add_stages(tt_context *ctx, tt_params *params, const char *first,
                               const char *last)
{
    const tt_stage *a = first ? tt_stage_find(first) : tt_stages()[0];
    const tt_stage *b = last ? tt_stage_find(last) : tt_stages()[tt_stage_count() - 1];
    if (!a || !b)
        return tt_error(ctx, TT_ERR_USAGE, "unknown stage '%s'", !a ? first : last);
    int ia = tt_stage_index(a), ib = tt_stage_index(b);
    if (ia > ib)
        return tt_error(ctx, TT_ERR_USAGE, "stage %s comes after %s", a->name, b->name);
    for (int i = ia; i <= ib; i++) {
        const tt_stage *s = tt_stages()[i];
        tt_status st = tt_params_add(ctx, params, s->name, s->params);
        if (st)
            return st;
    }
    return TT_OK;
}

tt_status tt_params_set(tt_context *ctx, tt_params *params, const char *name, const char *text)
{
    value *v = lookup(params, name);
    if (!v)
        return tt_error(ctx, TT_ERR_USAGE, "unknown option --%s", name ? name : "(null)");
    if (!text)
        return set_default(ctx, v);
    value nv = {.def = v->def, .group = v->group};
    tt_status st = parse_value(ctx, v->def, text, &nv);
    if (st)
        return st;
    nv.has = nv.set = 1;
    tt_free(ctx, v->text);
    *v = nv;
    return TT_OK;
}

tt_status tt_params_parse_args(tt_context *ctx, tt_params *params, int argc, char **argv,
                               const char **positional, int max_positional, int *n_positional)
{
    int npos = 0, options = 1;
    if (n_positional)
        *n_positional = 0;
    for (int i = 0; i < argc; i++) {
        const char *a = argv[i];
        if (options && !strcmp(a, "--")) {
            options = 0;
            continue;
        }
        if (!options || a[0] != '-' || a[1] == 0) {
            if (npos >= max_positional)
                return tt_error(ctx, TT_ERR_USAGE, "unexpected argument '%s'", a);
            positional[npos++] = a;
            if (n_positional)
                *n_positional = npos;
            continue;
        }
        char name[128];
        const char *val = NULL;
        const value *v = NULL;
        if (a[1] != '-') { /* -o VALUE */
            if (a[2] != 0)
                return tt_error(ctx, TT_ERR_USAGE, "unknown option %s", a);
            for (size_t k = 0; k < params->n && !v; k++)
                if (params->v[k].def->flag == a[1] && !(params->v[k].def->flags & TT_PARAM_NO_CLI))
                    v = &params->v[k];
            if (!v)
                return tt_error(ctx, TT_ERR_USAGE, "unknown option %s", a);
            snprintf(name, sizeof name, "%s", v->def->name);
        } else {
            const char *n = a + 2, *eq = strchr(n, '=');
            size_t len = eq ? (size_t)(eq - n) : strlen(n);
            if (len == 0 || len >= sizeof name)
                return tt_error(ctx, TT_ERR_USAGE, "unknown option %s", a);
            memcpy(name, n, len);
            name[len] = 0;
            if (eq)
                val = eq + 1;
            v = lookup(params, name);
            if (!v && !eq && (!strncmp(name, "no-", 3) || !strncmp(name, "no_", 3))) {
                /* --no-caps, --no_caps */
                const value *b = lookup(params, name + 3);
                if (b && b->def->type == TT_PARAM_BOOL && !(b->def->flags & TT_PARAM_NO_CLI)) {
                    tt_status st = tt_params_set(ctx, params, b->def->name, "false");
                    if (st)
                        return st;
                    continue;
                }
            }
            if (!v || (v->def->flags & TT_PARAM_NO_CLI))
                return tt_error(ctx, TT_ERR_USAGE, "unknown option --%s", name);
        }
        if (!val) {
            if (v->def->type == TT_PARAM_BOOL) {
                val = "true";
            } else {
                if (i + 1 >= argc)
                    return tt_error(ctx, TT_ERR_USAGE, "--%s: needs a value", name);
                val = argv[++i];
            }
        }
        if ((v->def->flags & TT_PARAM_REPEAT) && v->set && v->text) {
            /* --seed a --seed b: the list a;b */
            size_t la = strlen(v->text), lb = strlen(val);
            char *joined = tt_alloc(ctx, la + lb + 2);
            if (!joined)
                return tt_error(ctx, TT_ERR_NOMEM, "out of memory");
            memcpy(joined, v->text, la);
            joined[la] = ';';
            memcpy(joined + la + 1, val, lb + 1);
            tt_status st = tt_params_set(ctx, params, name, joined);
            tt_free(ctx, joined);
            if (st)
                return st;
            continue;
        }
        tt_status st = tt_params_set(ctx, params, name, val);
        if (st)
            return st;
    }
    return TT_OK;
}

/* ---- getters ---- */

/* The value of name in params, or of the registry default (static copy per
 * call site is not possible: parse into *tmp). */
static const value *get(const tt_params *params, const char *name, value *tmp)
{
    const value *v = lookup(params, name);
    if (v)
        return v;
    memset(tmp, 0, sizeof *tmp);
    const tt_param_def *d = tt_param_find(name, NULL);
    if (!d || !d->default_value)
        return NULL;
    /* parse without a context: the registry defaults are tested to parse */
    tmp->def = d;
    char canon[64];
    switch (d->type) {
    case TT_PARAM_BOOL: parse_bool(d->default_value, &tmp->i); break;
    case TT_PARAM_INT: parse_long(d->default_value, &tmp->i); break;
    case TT_PARAM_DOUBLE: parse_double(d->default_value, &tmp->d); break;
    case TT_PARAM_ENUM: tmp->i = find_choice(d->choices, d->default_value, canon); break;
    case TT_PARAM_POINT: parse_point(d->default_value, tmp->p); break;
    default: break;
    }
    tmp->has = 1;
    tmp->text = (char *)d->default_value; /* read only */
    return tmp;
}

int tt_params_has(const tt_params *params, const char *name) { return lookup(params, name) != NULL; }

int tt_params_is_set(const tt_params *params, const char *name)
{
    const value *v = lookup(params, name);
    return v && v->set;
}

int tt_params_bool(const tt_params *params, const char *name)
{
    value tmp;
    const value *v = get(params, name, &tmp);
    return v && v->has ? (int)v->i : 0;
}

long tt_params_int(const tt_params *params, const char *name)
{
    value tmp;
    const value *v = get(params, name, &tmp);
    return v && v->has ? v->i : 0;
}

double tt_params_double(const tt_params *params, const char *name)
{
    value tmp;
    const value *v = get(params, name, &tmp);
    return v && v->has ? v->d : 0.0;
}

const char *tt_params_string(const tt_params *params, const char *name)
{
    value tmp;
    const value *v = get(params, name, &tmp);
    if (!v || !v->has)
        return NULL;
    if (v == &tmp && v->def->type == TT_PARAM_ENUM)
        return v->def->default_value;
    return v->text;
}

int tt_params_enum(const tt_params *params, const char *name)
{
    value tmp;
    const value *v = get(params, name, &tmp);
    return v && v->has ? (int)v->i : -1;
}

int tt_params_point(const tt_params *params, const char *name, double xyz[3])
{
    value tmp;
    const value *v = get(params, name, &tmp);
    if (!v || !v->has)
        return 0;
    memcpy(xyz, v->p, sizeof v->p);
    return 1;
}

size_t tt_params_points(const tt_params *params, const char *name, double (*xyz)[3], size_t max)
{
    value tmp;
    const value *v = get(params, name, &tmp);
    if (!v || !v->has || !v->text)
        return 0;
    size_t k = 0;
    for (const char *s = v->text; s && *s && k < max;) {
        const char *semi = strchr(s, ';');
        char one[256];
        size_t len = semi ? (size_t)(semi - s) : strlen(s);
        if (len >= sizeof one)
            break;
        memcpy(one, s, len);
        one[len] = 0;
        if (parse_point(one, xyz[k]))
            k++;
        s = semi ? semi + 1 : NULL;
    }
    return k;
}

const char *tt_params_text(const tt_params *params, const char *name)
{
    return tt_params_string(params, name);
}

size_t tt_params_count(const tt_params *params) { return params ? params->n : 0; }

const tt_param_def *tt_params_def(const tt_params *params, size_t i)
{
    return params && i < params->n ? params->v[i].def : NULL;
}

const char *tt_params_group(const tt_params *params, size_t i)
{
    return params && i < params->n ? params->v[i].group : NULL;
}
