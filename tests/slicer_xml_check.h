/* SlicerExecutionModel's rules for a CLI module description, written out
 * from its ModuleDescriptionParser (what 3D Slicer runs on `tubetree --xml`;
 * the XSD in that repository does not compile, the parser is the reference):
 * the element set and where each may appear, the attributes each parameter
 * type takes, names and longflags made of letters, digits and '_' (not
 * starting with a digit), a flag of one character, index and flags never
 * together, channels input/output, indices 0..n-1.  Plus what Slicer needs
 * to call the program: every parameter has an index or a flag, defaults of
 * the declared type, enumeration defaults among their elements.
 *
 * sx_parse() reads the XML into a small tree; sx_check() returns NULL or the
 * first rule broken; sx_params() lists the parameters for a Slicer-style
 * command line.  Static functions: include in one test file each. */
#ifndef TT_TESTS_SLICER_XML_CHECK_H
#define TT_TESTS_SLICER_XML_CHECK_H

#include <ctype.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct sx_node {
    char tag[48];
    char attr[6][2][96];
    int nattr;
    char *text; /* character data directly inside, entities decoded */
    struct sx_node *kid[160];
    int nkid;
} sx_node;

static void sx_free(sx_node *n)
{
    if (!n)
        return;
    for (int i = 0; i < n->nkid; i++)
        sx_free(n->kid[i]);
    free(n->text);
    free(n);
}

static void sx_text_add(sx_node *n, const char *s, size_t len)
{
    size_t old = n->text ? strlen(n->text) : 0;
    char *t = realloc(n->text, old + len + 1);
    if (!t)
        return;
    size_t k = old;
    for (size_t i = 0; i < len; i++) {
        if (s[i] == '&') {
            static const char *const ent[] = {"&amp;", "&lt;", "&gt;", "&quot;", "&apos;"};
            static const char rep[] = "&<>\"'";
            int hit = 0;
            for (int e = 0; e < 5 && !hit; e++)
                if (!strncmp(s + i, ent[e], strlen(ent[e]))) {
                    t[k++] = rep[e];
                    i += strlen(ent[e]) - 1;
                    hit = 1;
                }
            if (hit)
                continue;
        }
        t[k++] = s[i];
    }
    t[k] = 0;
    n->text = t;
}

/* Parses an element at *p (pointing at '<'); NULL on malformed XML. */
static sx_node *sx_element(const char **p, const char **err)
{
    const char *s = *p;
    if (*s != '<' || s[1] == '/') {
        *err = "expected an element";
        return NULL;
    }
    sx_node *n = calloc(1, sizeof *n);
    s++;
    size_t len = strcspn(s, " \t\r\n/>");
    if (len == 0 || len >= sizeof n->tag) {
        free(n);
        *err = "bad tag name";
        return NULL;
    }
    memcpy(n->tag, s, len);
    s += len;
    for (;;) { /* attributes */
        while (isspace((unsigned char)*s))
            s++;
        if (*s == '/' || *s == '>')
            break;
        size_t an = strcspn(s, "= \t\r\n");
        const char *q = s + an;
        while (isspace((unsigned char)*q))
            q++;
        if (*q != '=' || n->nattr == 6 || an >= 96) {
            sx_free(n);
            *err = "bad attribute";
            return NULL;
        }
        q++;
        while (isspace((unsigned char)*q))
            q++;
        char quote = *q;
        const char *end = (quote == '"' || quote == '\'') ? strchr(q + 1, quote) : NULL;
        if (!end || (size_t)(end - q - 1) >= 96) {
            sx_free(n);
            *err = "unquoted attribute";
            return NULL;
        }
        memcpy(n->attr[n->nattr][0], s, an);
        memcpy(n->attr[n->nattr][1], q + 1, (size_t)(end - q - 1));
        n->nattr++;
        s = end + 1;
    }
    if (*s == '/') {
        *p = s + 2;
        return n;
    }
    s++;
    for (;;) {
        const char *lt = strchr(s, '<');
        if (!lt) {
            sx_free(n);
            *err = "unclosed element";
            return NULL;
        }
        sx_text_add(n, s, (size_t)(lt - s));
        if (lt[1] == '/') {
            size_t tl = strlen(n->tag);
            if (strncmp(lt + 2, n->tag, tl) || lt[2 + tl] != '>') {
                sx_free(n);
                *err = "mismatched closing tag";
                return NULL;
            }
            *p = lt + 3 + tl;
            return n;
        }
        if (!strncmp(lt, "<!--", 4)) {
            const char *e = strstr(lt, "-->");
            if (!e) {
                sx_free(n);
                *err = "unclosed comment";
                return NULL;
            }
            s = e + 3;
            continue;
        }
        if (n->nkid == 160) {
            sx_free(n);
            *err = "too many children";
            return NULL;
        }
        const char *q = lt;
        sx_node *k = sx_element(&q, err);
        if (!k) {
            sx_free(n);
            return NULL;
        }
        n->kid[n->nkid++] = k;
        s = q;
    }
}

static sx_node *sx_parse(const char *xml, const char **err)
{
    *err = NULL;
    if (strncmp(xml, "<?xml ", 6)) { /* the parser's first check */
        *err = "the first line must be <?xml ...?>";
        return NULL;
    }
    const char *s = strstr(xml, "?>");
    if (!s) {
        *err = "unterminated declaration";
        return NULL;
    }
    s += 2;
    while (isspace((unsigned char)*s))
        s++;
    sx_node *root = sx_element(&s, err);
    while (root && isspace((unsigned char)*s))
        s++;
    if (root && *s) {
        *err = "content after the root element";
        sx_free(root);
        return NULL;
    }
    return root;
}

static const char *sx_attr(const sx_node *n, const char *name)
{
    for (int i = 0; i < n->nattr; i++)
        if (!strcmp(n->attr[i][0], name))
            return n->attr[i][1];
    return NULL;
}

/* The element's text without surrounding white space, in a rotating buffer. */
static const char *sx_trim(const char *t)
{
    static char buf[4][4096];
    static int r;
    char *b = buf[r++ & 3];
    t = t ? t : "";
    while (isspace((unsigned char)*t))
        t++;
    snprintf(b, 4096, "%s", t);
    size_t n = strlen(b);
    while (n && isspace((unsigned char)b[n - 1]))
        b[--n] = 0;
    return b;
}

static const sx_node *sx_kid(const sx_node *n, const char *tag)
{
    for (int i = 0; i < n->nkid; i++)
        if (!strcmp(n->kid[i]->tag, tag))
            return n->kid[i];
    return NULL;
}

static const char *sx_kid_text(const sx_node *n, const char *tag)
{
    const sx_node *k = sx_kid(n, tag);
    return k ? sx_trim(k->text) : NULL;
}

static int sx_in(const char *s, const char *const *list)
{
    for (; *list; list++)
        if (!strcmp(s, *list))
            return 1;
    return 0;
}

/* validVariable: letters, digits, '_', not starting with a digit. */
static int sx_identifier(const char *s)
{
    if (!*s || !(isalpha((unsigned char)*s) || *s == '_'))
        return 0;
    for (; *s; s++)
        if (!(isalnum((unsigned char)*s) || *s == '_'))
            return 0;
    return 1;
}

static const char *const sx_param_tags[] = {
    "integer", "float", "double", "string", "boolean", "integer-vector", "float-vector",
    "string-vector", "double-vector", "point", "region", "string-enumeration",
    "integer-enumeration", "float-enumeration", "double-enumeration", "file", "directory",
    "transform", "image", "geometry", "table", "measurement", NULL};

/* The attributes the parser accepts on each parameter element, and their values. */
static const char *sx_check_attrs(const sx_node *p, char *msg, size_t size)
{
    for (int i = 0; i < p->nattr; i++) {
        const char *a = p->attr[i][0], *v = p->attr[i][1];
        int tf = !strcmp(v, "true") || !strcmp(v, "false");
        int ok = 0;
        if (!strcmp(p->tag, "point") || !strcmp(p->tag, "region"))
            ok = (!strcmp(a, "multiple") && tf) ||
                 (!strcmp(a, "coordinateSystem") && sx_in(v, (const char *const[]){"ijk", "lps", "ras", NULL}));
        else if (!strcmp(p->tag, "file"))
            ok = (!strcmp(a, "multiple") && tf) || !strcmp(a, "fileExtensions");
        else if (!strcmp(p->tag, "geometry"))
            ok = ((!strcmp(a, "multiple") || !strcmp(a, "aggregate")) && tf) ||
                 (!strcmp(a, "type") && sx_in(v, (const char *const[]){"fiberbundle", "model", NULL})) ||
                 !strcmp(a, "fileExtensions");
        else if (!strcmp(p->tag, "image"))
            ok = ((!strcmp(a, "multiple") || !strcmp(a, "hidden")) && tf) ||
                 (!strcmp(a, "type") &&
                  sx_in(v, (const char *const[]){"any", "scalar", "label", "tensor",
                                                 "diffusion-weighted", "vector", NULL})) ||
                 !strcmp(a, "fileExtensions") || !strcmp(a, "reference");
        else if (!strcmp(p->tag, "boolean") || strstr(p->tag, "-enumeration"))
            ok = !strcmp(a, "hidden") && tf;
        else if (sx_in(p->tag, (const char *const[]){"integer", "float", "double", "string",
                                                    "directory", NULL}))
            ok = !strcmp(a, "multiple") && tf;
        else
            ok = 1; /* table, transform, measurement, vectors: not used here */
        if (!ok) {
            snprintf(msg, size, "<%s>: attribute %s=\"%s\" is not accepted", p->tag, a, v);
            return msg;
        }
    }
    return NULL;
}

static int sx_number(const char *s, int integer, double *v)
{
    char *end;
    if (!*s)
        return 0;
    if (integer) {
        long x = strtol(s, &end, 10);
        *v = (double)x;
    } else {
        *v = strtod(s, &end);
    }
    return *end == 0;
}

/* One parameter element; index_seen counts indices (bitmask of 0..63). */
static const char *sx_check_param(const sx_node *p, unsigned long long *index_seen, char *msg,
                                  size_t size)
{
    static const char *const kids[] = {"name", "flag", "longflag", "label", "description",
                                       "default", "channel", "index", "element", "constraints",
                                       NULL};
    const char *bad = sx_check_attrs(p, msg, size);
    if (bad)
        return bad;
    int has_index = 0, has_flag = 0;
    for (int i = 0; i < p->nkid; i++) {
        const sx_node *k = p->kid[i];
        const char *t = sx_trim(k->text);
        if (!sx_in(k->tag, kids)) {
            snprintf(msg, size, "Unrecognized element <%s> in <%s>", k->tag, p->tag);
            return msg;
        }
        if (!strcmp(k->tag, "flag") || !strcmp(k->tag, "longflag")) {
            while (*t == '-')
                t++;
            if (has_index) {
                snprintf(msg, size, "<%s> cannot be specified because an index has been specified", k->tag);
                return msg;
            }
            if (!strcmp(k->tag, "flag") && strlen(t) != 1) {
                snprintf(msg, size, "<flag> can only contain one character: \"%s\"", t);
                return msg;
            }
            if (!strcmp(k->tag, "longflag") && !sx_identifier(t)) {
                snprintf(msg, size, "<longflag> can only contain letters, numbers and underscores: \"%s\"", t);
                return msg;
            }
            has_flag = 1;
        } else if (!strcmp(k->tag, "name") && !sx_identifier(t)) {
            snprintf(msg, size, "<name> can only contain letters, numbers and underscores: \"%s\"", t);
            return msg;
        } else if (!strcmp(k->tag, "index")) {
            double v;
            if (has_flag) {
                snprintf(msg, size, "<index> cannot be specified because a <longflag> and/or <flag> has been specified");
                return msg;
            }
            if (!sx_number(t, 1, &v) || v < 0 || v > 63 || (*index_seen >> (int)v & 1)) {
                snprintf(msg, size, "<index> \"%s\" is not a new index 0..63", t);
                return msg;
            }
            *index_seen |= 1ull << (int)v;
            has_index = 1;
        } else if (!strcmp(k->tag, "channel") && strcmp(t, "input") && strcmp(t, "output")) {
            snprintf(msg, size, "<channel> \"%s\" is neither input nor output", t);
            return msg;
        } else if (!strcmp(k->tag, "element") && !strstr(p->tag, "-enumeration")) {
            snprintf(msg, size, "<element> inside <%s>", p->tag);
            return msg;
        } else if (!strcmp(k->tag, "constraints")) {
            for (int c = 0; c < k->nkid; c++)
                if (!sx_in(k->kid[c]->tag, (const char *const[]){"minimum", "maximum", "step", NULL})) {
                    snprintf(msg, size, "Unrecognized element <%s> in <constraints>", k->kid[c]->tag);
                    return msg;
                }
        }
    }
    const char *name = sx_kid_text(p, "name");
    if (!name) {
        snprintf(msg, size, "<%s> without a <name>", p->tag);
        return msg;
    }
    if (!has_index && !has_flag) {
        snprintf(msg, size, "%s: neither an index nor a flag (Slicer cannot pass it)", name);
        return msg;
    }
    static const char *const need_channel[] = {"image", "geometry", "file", "directory",
                                               "transform", "point", "region", "table",
                                               "measurement", NULL};
    if (sx_in(p->tag, need_channel) && !sx_kid(p, "channel")) {
        snprintf(msg, size, "%s: <%s> needs a <channel>", name, p->tag);
        return msg;
    }
    const char *def = sx_kid_text(p, "default");
    double v;
    if (!strcmp(p->tag, "boolean") && def && strcmp(def, "true") && strcmp(def, "false")) {
        snprintf(msg, size, "%s: boolean default \"%s\"", name, def);
        return msg;
    }
    if ((!strcmp(p->tag, "integer") || !strcmp(p->tag, "double") || !strcmp(p->tag, "float"))) {
        if (!def || !sx_number(def, !strcmp(p->tag, "integer"), &v)) {
            snprintf(msg, size, "%s: <%s> default \"%s\" is not a number", name, p->tag, def ? def : "");
            return msg;
        }
        const sx_node *c = sx_kid(p, "constraints");
        const char *lo = c ? sx_kid_text(c, "minimum") : NULL, *hi = c ? sx_kid_text(c, "maximum") : NULL;
        double a, b;
        if (lo && hi && sx_number(lo, 0, &a) && sx_number(hi, 0, &b) && (v < a || v > b)) {
            snprintf(msg, size, "%s: default %s outside [%s, %s]", name, def, lo, hi);
            return msg;
        }
    }
    if (strstr(p->tag, "-enumeration")) {
        int found = 0, n = 0;
        for (int i = 0; i < p->nkid; i++)
            if (!strcmp(p->kid[i]->tag, "element")) {
                n++;
                found |= def && !strcmp(sx_trim(p->kid[i]->text), def);
            }
        if (!n || !found) {
            snprintf(msg, size, "%s: the default is not one of its %d elements", name, n);
            return msg;
        }
    }
    return NULL;
}

/* NULL when the description keeps every rule; else the first rule broken. */
static const char *sx_check(const sx_node *root, char *msg, size_t size)
{
    static const char *const top[] = {"category", "title", "description", "version",
                                      "documentation-url", "license", "contributor",
                                      "acknowledgements", "location", "index", "parameters",
                                      NULL};
    if (strcmp(root->tag, "executable"))
        return "<executable> must be the outer most tag";
    unsigned long long index_seen = 0;
    char names[256][64], flags[256][64];
    int nnames = 0, nflags = 0;
    for (int i = 0; i < root->nkid; i++) {
        const sx_node *g = root->kid[i];
        if (!sx_in(g->tag, top)) {
            snprintf(msg, size, "Unrecognized element <%s> in <executable>", g->tag);
            return msg;
        }
        if (strcmp(g->tag, "parameters")) {
            if (g->nkid) {
                snprintf(msg, size, "<%s> holds elements", g->tag);
                return msg;
            }
            continue;
        }
        if (g->nattr > 1 || (g->nattr == 1 && (strcmp(g->attr[0][0], "advanced") ||
                                               (strcmp(g->attr[0][1], "true") &&
                                                strcmp(g->attr[0][1], "false"))))) {
            snprintf(msg, size, "<parameters> takes only advanced=\"true|false\"");
            return msg;
        }
        for (int k = 0; k < g->nkid; k++) {
            const sx_node *p = g->kid[k];
            if (!strcmp(p->tag, "label") || !strcmp(p->tag, "description"))
                continue;
            if (!sx_in(p->tag, sx_param_tags)) {
                snprintf(msg, size, "Unrecognized element <%s> in <parameters>", p->tag);
                return msg;
            }
            const char *bad = sx_check_param(p, &index_seen, msg, size);
            if (bad)
                return bad;
            const char *nm = sx_kid_text(p, "name"), *lf = sx_kid_text(p, "longflag");
            for (int q = 0; q < nnames; q++)
                if (!strcmp(names[q], nm)) {
                    snprintf(msg, size, "parameter name %s twice", nm);
                    return msg;
                }
            if (nnames < 256)
                snprintf(names[nnames++], 64, "%s", nm);
            if (lf) {
                for (int q = 0; q < nflags; q++)
                    if (!strcmp(flags[q], lf)) {
                        snprintf(msg, size, "longflag %s twice", lf);
                        return msg;
                    }
                if (nflags < 256)
                    snprintf(flags[nflags++], 64, "%s", lf);
            }
        }
    }
    /* indices 0..n-1: Slicer passes them in order after the flags */
    if (index_seen & (index_seen + 1))
        return "the indices are not 0..n-1 without gaps";
    return NULL;
}

#endif
