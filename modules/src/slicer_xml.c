/* The SlicerExecutionModel description of tubetree, generated from one
 * parameter set: the module's inputs and outputs (tt_slicer_params below),
 * every stage's table and the module's defaults (tt_slicer_defaults) -- the
 * same set `tubetree --surface ...` (apps/cmd_slicer.c) parses.  3D Slicer
 * runs `tubetree --xml` and builds its GUI from it.
 *
 * SlicerExecutionModel's rules (ModuleDescriptionParser): names and
 * longflags are letters, digits and '_' (not starting with a digit), so
 * "radius-min" is offered as radius_min (the CLI takes both spellings); a
 * flag is one character; a parameter has an index or flags, never both.
 * Slicer passes a boolean as a bare flag when checked and omits it
 * otherwise, so a boolean that is on by default is offered as its "no_"
 * form with its own label (off_label).  Numbers without a default (an
 * automatic value) are offered as text fields left empty: Slicer omits an
 * empty string, so the program picks the value. */
#include "tubetree/pipeline.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

typedef struct buf {
    tt_context *ctx;
    char *s;
    size_t n, cap;
    int failed;
} buf;

static void put(buf *b, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

static void put(buf *b, const char *fmt, ...)
{
    if (b->failed)
        return;
    for (;;) {
        va_list ap;
        va_start(ap, fmt);
        int k = vsnprintf(b->s ? b->s + b->n : NULL, b->s ? b->cap - b->n : 0, fmt, ap);
        va_end(ap);
        if (k < 0) {
            b->failed = 1;
            return;
        }
        if (b->s && b->n + (size_t)k < b->cap) {
            b->n += (size_t)k;
            return;
        }
        size_t cap = b->cap ? 2 * b->cap : 8192;
        while (cap < b->n + (size_t)k + 1)
            cap *= 2;
        char *ns = tt_realloc(b->ctx, b->s, cap);
        if (!ns) {
            b->failed = 1;
            return;
        }
        b->s = ns;
        b->cap = cap;
    }
}

/* Text with &, <, >, " escaped. */
static void put_text(buf *b, const char *t)
{
    for (; t && *t; t++) {
        switch (*t) {
        case '&': put(b, "&amp;"); break;
        case '<': put(b, "&lt;"); break;
        case '>': put(b, "&gt;"); break;
        case '"': put(b, "&quot;"); break;
        default: put(b, "%c", *t); break;
        }
    }
}

static void put_elem(buf *b, const char *indent, const char *tag, const char *text)
{
    put(b, "%s<%s>", indent, tag);
    put_text(b, text);
    put(b, "</%s>\n", tag);
}

/* The installed README (modules/CMakeLists.txt sets it from the install prefix:
 * file://PREFIX/share/doc/tubetree/README.md) and the license (docs/LICENSE.md). */
#ifndef TT_DOCUMENTATION_URL
#define TT_DOCUMENTATION_URL "file:///usr/local/share/doc/tubetree/README.md"
#endif
#ifndef TT_LICENSE
#define TT_LICENSE "BSD-3-Clause (the text: share/doc/tubetree/docs/LICENSE.md)"
#endif

/* The module's own inputs and outputs (group "io"). */
const tt_param_def tt_slicer_params[] = {
    {"input-volume", TT_PARAM_PATH, NULL, 0, 0, NULL,
     "the CT angiography volume (HU); Slicer passes it as a NRRD file", "CT volume", 0,
     TT_PARAM_NO_CLI | TT_PARAM_IMAGE | TT_PARAM_POSITIONAL, NULL, NULL},
    {"surface", TT_PARAM_PATH, NULL, 0, 0, ".vtp",
     "the vessel surface model to write (a closed quad or triangle surface in LPS mm; the "
     "file's SPACE field says so)", "Vessel surface", 0, TT_PARAM_OUTPUT | TT_PARAM_MODEL,
     NULL, NULL},
    {"centerlines", TT_PARAM_PATH, NULL, 0, 0, ".vtp",
     "the centerline tree to write: VMTK-style polylines with MaximumInscribedSphereRadius, "
     "CenterlineIds, TractIds, Blanking, GroupIds and Abscissas", "Centerlines", 0,
     TT_PARAM_OUTPUT | TT_PARAM_MODEL, NULL, NULL},
    {"centerline-curves", TT_PARAM_PATH, NULL, 0, 0, ".mrk.json",
     "the centerline tree as markups curves (one curve per branch, its radius as a "
     "measurement)", "Centerline curves", 0, TT_PARAM_OUTPUT, NULL, NULL},
    {"report", TT_PARAM_PATH, NULL, 0, 0, ".json",
     "report.json: input, parameters, timings, counts, mesh checks and warnings", "Report", 0,
     TT_PARAM_OUTPUT, NULL, NULL},
    /* passed by some Slicer versions; not used */
    {"returnparameterfile", TT_PARAM_PATH, NULL, 0, 0, NULL, "(Slicer) return parameters", NULL,
     0, TT_PARAM_NO_SLICER, NULL, NULL},
    {"processinformationaddress", TT_PARAM_STRING, NULL, 0, 0, NULL, "(Slicer) process info",
     NULL, 0, TT_PARAM_NO_SLICER, NULL, NULL},
    {NULL, 0, NULL, 0, 0, NULL, NULL, NULL, 0, 0, NULL, NULL},
};

/* Where the module differs from the stage tables: closed ends (a watertight
 * model), no preview picture and no DICOM file next to Slicer's outputs. */
const char *const tt_slicer_defaults[] = {"caps", "true", "preview", "false", "seg", "false", NULL};

tt_status tt_slicer_params_create(tt_context *ctx, tt_params **out)
{
    tt_params *p = NULL;
    tt_status st = tt_params_create(ctx, &p);
    if (!st)
        st = tt_params_add(ctx, p, "io", tt_slicer_params);
    if (!st)
        st = tt_params_add_stages(ctx, p, NULL, NULL);
    for (const char *const *d = tt_slicer_defaults; !st && d[0]; d += 2)
        st = tt_params_set(ctx, p, d[0], d[1]);
    if (st) {
        tt_params_destroy(p);
        p = NULL;
    }
    *out = p;
    return st;
}

/* A Slicer identifier: '-' -> '_', with an optional prefix. */
static void put_ident(buf *b, const char *prefix, const char *name)
{
    put(b, "%s", prefix);
    for (const char *c = name; *c; c++)
        put(b, "%c", *c == '-' ? '_' : *c);
}

static const char *tag_of(const tt_param_def *d, int automatic)
{
    if (automatic)
        return "string";
    switch (d->type) {
    case TT_PARAM_BOOL: return "boolean";
    case TT_PARAM_INT: return "integer";
    case TT_PARAM_DOUBLE: return "double";
    case TT_PARAM_ENUM: return "string-enumeration";
    case TT_PARAM_POINT: return "point";
    case TT_PARAM_PATH:
        return d->flags & TT_PARAM_IMAGE ? "image" : d->flags & TT_PARAM_MODEL ? "geometry" : "file";
    case TT_PARAM_STRING:
    default: return "string";
    }
}

static void put_choices(buf *b, const char *c)
{
    while (c && *c) {
        const char *bar = strchr(c, '|');
        size_t len = bar ? (size_t)(bar - c) : strlen(c);
        char one[64];
        snprintf(one, sizeof one, "%.*s", (int)(len < 63 ? len : 63), c);
        put_elem(b, "      ", "element", one);
        c = bar ? bar + 1 : NULL;
    }
}

/* One parameter; *index counts the positional ones. */
static void put_param(buf *b, const tt_params *params, const tt_param_def *d, int *index)
{
    const char *now = tt_params_text(params, d->name);
    int negated = d->type == TT_PARAM_BOOL && tt_params_bool(params, d->name);
    /* an automatic number or choice: an empty text field, omitted by Slicer */
    int automatic = (d->type == TT_PARAM_INT || d->type == TT_PARAM_DOUBLE ||
                     d->type == TT_PARAM_ENUM) && !now;
    const char *tag = tag_of(d, automatic);
    put(b, "    <%s", tag);
    if (d->type == TT_PARAM_POINT)
        put(b, " multiple=\"false\" coordinateSystem=\"lps\"");
    else if (d->flags & TT_PARAM_MODEL)
        put(b, " type=\"model\"");
    if (d->type == TT_PARAM_PATH && d->choices) {
        put(b, " fileExtensions=\"");
        put_text(b, d->choices);
        put(b, "\"");
    }
    put(b, ">\n      <name>");
    put_ident(b, negated ? "no_" : "", d->name);
    put(b, "</name>\n");
    if (d->flags & TT_PARAM_POSITIONAL) {
        put(b, "      <index>%d</index>\n", (*index)++);
    } else {
        if (d->flag)
            put(b, "      <flag>%c</flag>\n", d->flag);
        put(b, "      <longflag>");
        put_ident(b, negated ? "no_" : "", d->name);
        put(b, "</longflag>\n");
    }
    const char *label = negated ? d->off_label : d->label;
    const char *help = negated ? d->off_help : d->help;
    put_elem(b, "      ", "label", label ? label : d->name);
    put(b, "      <description>");
    put_text(b, help ? help : "");
    if (automatic && !strstr(help ? help : "", "automatic"))
        put(b, " (leave empty: automatic)");
    else if (automatic)
        put(b, " -- leave empty for that");
    if (d->type == TT_PARAM_ENUM && automatic) {
        put(b, " [");
        put_text(b, d->choices);
        put(b, "]");
    }
    put(b, "</description>\n");
    if (d->type == TT_PARAM_POINT || d->type == TT_PARAM_PATH)
        put(b, "      <channel>%s</channel>\n", d->flags & TT_PARAM_OUTPUT ? "output" : "input");
    if (d->type == TT_PARAM_BOOL)
        put_elem(b, "      ", "default", "false"); /* unchecked: the program's default */
    else if (now && d->type != TT_PARAM_POINT && d->type != TT_PARAM_PATH)
        put_elem(b, "      ", "default", now);
    if (d->type == TT_PARAM_ENUM && !automatic)
        put_choices(b, d->choices);
    if ((d->type == TT_PARAM_INT || d->type == TT_PARAM_DOUBLE) && !automatic && d->min < d->max) {
        double step = d->type == TT_PARAM_INT ? 1 : (d->max - d->min) / 1000;
        put(b, "      <constraints>\n        <minimum>%.10g</minimum>\n"
               "        <maximum>%.10g</maximum>\n        <step>%.10g</step>\n"
               "      </constraints>\n",
            d->min, d->max, step);
    }
    put(b, "    </%s>\n", tag);
}

static int offered(const tt_param_def *d) { return !(d->flags & TT_PARAM_NO_SLICER); }

/* The groups of a set in order of first appearance: one <parameters> per
 * group and advanced-ness. */
static void put_groups(buf *b, const tt_params *params)
{
    size_t n = tt_params_count(params);
    int index = 0;
    for (size_t i = 0; i < n; i++) {
        const char *g = tt_params_group(params, i);
        size_t first = 0;
        while (first < i && strcmp(tt_params_group(params, first), g))
            first++;
        if (first < i)
            continue; /* the group was written at its first parameter */
        const tt_stage *stage = tt_stage_find(g);
        for (int advanced = 0; advanced < 2; advanced++) {
            int any = 0;
            for (size_t k = i; k < n; k++) {
                const tt_param_def *d = tt_params_def(params, k);
                if (strcmp(tt_params_group(params, k), g) || !offered(d) ||
                    !!(d->flags & TT_PARAM_ADVANCED) != advanced)
                    continue;
                if (!any) {
                    put(b, "  <parameters%s>\n", advanced ? " advanced=\"true\"" : "");
                    put(b, "    <label>");
                    put_text(b, stage ? stage->name : "Input and output");
                    put(b, "%s</label>\n", advanced ? " (advanced)" : "");
                    put_elem(b, "    ", "description",
                             stage ? stage->summary
                                   : "The CT volume and the models and files to create");
                    any = 1;
                }
                put_param(b, params, d, &index);
            }
            if (any)
                put(b, "  </parameters>\n");
        }
    }
}

tt_status tt_slicer_xml_params(tt_context *ctx, const tt_params *params, char **xml)
{
    *xml = NULL;
    buf b = {ctx, NULL, 0, 0, 0};
    put(&b, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<executable>\n");
    put(&b, "  <category>Segmentation</category>\n  <title>tubetree: vessel surface</title>\n");
    put(&b, "  <description>Tracks the vessel tree in a CT angiography volume and builds a "
            "smooth, watertight surface model of it (Felkel, Wegenkittl and Buhler, Surface "
            "Models of Tube Trees; Catmull-Clark subdivision), in patient coordinates (LPS "
            "mm).</description>\n");
    put(&b, "  <version>%s</version>\n", TT_VERSION_STRING);
    put_elem(&b, "  ", "documentation-url", TT_DOCUMENTATION_URL);
    put_elem(&b, "  ", "license", TT_LICENSE);
    put_elem(&b, "  ", "contributor", "The tubetree developers");
    put_elem(&b, "  ", "acknowledgements",
             "The tiling follows P. Felkel, R. Wegenkittl and K. Buhler, Surface Models of Tube "
             "Trees. Built on ITK, VTK, OpenSubdiv, GDCM "
             "and cJSON.");
    put_groups(&b, params);
    put(&b, "</executable>\n");
    if (b.failed) {
        tt_free(ctx, b.s);
        return tt_error(ctx, TT_ERR_NOMEM, "Slicer XML: out of memory");
    }
    *xml = b.s;
    return TT_OK;
}

tt_status tt_slicer_xml(tt_context *ctx, char **xml)
{
    *xml = NULL;
    tt_params *p = NULL;
    tt_status st = tt_slicer_params_create(ctx, &p);
    if (!st)
        st = tt_slicer_xml_params(ctx, p, xml);
    tt_params_destroy(p);
    return st;
}
