/* The SlicerExecutionModel description of tubetree, generated from the stage
 * parameter tables: 3D Slicer runs `tubetree --xml` and builds its GUI from it.
 *
 * Slicer passes a boolean as a bare flag when checked and omits it otherwise,
 * so a boolean whose default is true is offered negated ("no_prepare",
 * --no-prepare), which the CLI parser understands.  Numbers without a default
 * (automatic values) are not offered: Slicer would always pass a number. */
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

/* Slicer names are identifiers: '-' -> '_'. */
static void put_name(buf *b, const char *prefix, const char *name)
{
    put(b, "      <name>%s", prefix);
    for (const char *c = name; *c; c++)
        put(b, "%c", *c == '-' ? '_' : *c);
    put(b, "</name>\n");
}

static void put_param(buf *b, const tt_param_def *d)
{
    int negated = d->type == TT_PARAM_BOOL && d->default_value &&
                  !strcmp(d->default_value, "true");
    const char *tag = "string";
    switch (d->type) {
    case TT_PARAM_BOOL: tag = "boolean"; break;
    case TT_PARAM_INT: tag = "integer"; break;
    case TT_PARAM_DOUBLE: tag = "double"; break;
    case TT_PARAM_STRING: tag = "string"; break;
    case TT_PARAM_ENUM: tag = "string-enumeration"; break;
    case TT_PARAM_POINT: tag = "point"; break;
    case TT_PARAM_PATH: tag = "file"; break;
    }
    if ((d->type == TT_PARAM_INT || d->type == TT_PARAM_DOUBLE || d->type == TT_PARAM_ENUM) &&
        !d->default_value)
        return;
    if (d->type == TT_PARAM_POINT)
        put(b, "    <point multiple=\"false\" coordinateSystem=\"lps\">\n");
    else
        put(b, "    <%s>\n", tag);
    put_name(b, negated ? "no_" : "", d->name);
    put(b, "      <longflag>%s%s</longflag>\n", negated ? "no-" : "", d->name);
    if (d->flag)
        put(b, "      <flag>%c</flag>\n", d->flag);
    put(b, "      <label>");
    if (negated)
        put(b, "Do not: ");
    put_text(b, d->label ? d->label : d->name);
    put(b, "</label>\n");
    put_elem(b, "      ", "description", d->help ? d->help : "");
    if (d->type == TT_PARAM_POINT || d->type == TT_PARAM_PATH)
        put(b, "      <channel>input</channel>\n");
    if (negated)
        put_elem(b, "      ", "default", "false");
    else if (d->default_value && d->type != TT_PARAM_POINT)
        put_elem(b, "      ", "default", d->default_value);
    if (d->type == TT_PARAM_ENUM) {
        const char *c = d->choices;
        while (c && *c) {
            const char *bar = strchr(c, '|');
            size_t len = bar ? (size_t)(bar - c) : strlen(c);
            char one[64];
            snprintf(one, sizeof one, "%.*s", (int)(len < 63 ? len : 63), c);
            put_elem(b, "      ", "element", one);
            c = bar ? bar + 1 : NULL;
        }
    }
    if ((d->type == TT_PARAM_INT || d->type == TT_PARAM_DOUBLE) && d->min < d->max) {
        double step = d->type == TT_PARAM_INT ? 1 : (d->max - d->min) / 1000;
        put(b, "      <constraints>\n        <minimum>%.10g</minimum>\n"
               "        <maximum>%.10g</maximum>\n        <step>%.10g</step>\n"
               "      </constraints>\n",
            d->min, d->max, step);
    }
    put(b, "    </%s>\n", d->type == TT_PARAM_POINT ? "point" : tag);
}

tt_status tt_slicer_xml(tt_context *ctx, char **xml)
{
    *xml = NULL;
    buf b = {ctx, NULL, 0, 0, 0};
    put(&b, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<executable>\n");
    put(&b, "  <category>Segmentation</category>\n  <title>tubetree: vessel surface</title>\n");
    put(&b, "  <description>Tracks the vessel tree in a CT angiography volume and builds a "
            "smooth, watertight surface model of it (Felkel, Wegenkittl and Buhler, Surface "
            "Models of Tube Trees; Catmull-Clark subdivision), in patient coordinates (LPS "
            "mm).</description>\n");
    put(&b, "  <version>%s</version>\n  <contributor>tubetree</contributor>\n",
        TT_VERSION_STRING);
    put(&b, "  <parameters>\n    <label>Input and output</label>\n"
            "    <description>The CT volume, where the vessel is, and the models to "
            "create</description>\n");
    put(&b, "    <image>\n      <name>inputVolume</name>\n      <label>CT volume</label>\n"
            "      <channel>input</channel>\n      <index>0</index>\n"
            "      <description>CT angiography volume (HU)</description>\n    </image>\n");
    put(&b, "    <geometry type=\"model\">\n      <name>surface</name>\n"
            "      <longflag>surface</longflag>\n      <label>Vessel surface</label>\n"
            "      <channel>output</channel>\n"
            "      <description>The vessel surface model (LPS)</description>\n"
            "    </geometry>\n");
    put(&b, "    <geometry type=\"model\">\n      <name>centerlines</name>\n"
            "      <longflag>centerlines</longflag>\n      <label>Centerlines</label>\n"
            "      <channel>output</channel>\n"
            "      <description>The centerline tree as polylines with a radius array "
            "(LPS)</description>\n    </geometry>\n");
    put(&b, "    <file fileExtensions=\".json\">\n      <name>report</name>\n"
            "      <longflag>report</longflag>\n      <label>Report</label>\n"
            "      <channel>output</channel>\n"
            "      <description>report.json: input, parameters, timings, counts and mesh "
            "checks</description>\n    </file>\n");
    put(&b, "  </parameters>\n");

    for (const tt_stage *const *s = tt_stages(); *s; s++) {
        for (int advanced = 0; advanced < 2; advanced++) {
            int any = 0;
            for (const tt_param_def *d = (*s)->params; d && d->name; d++) {
                if ((d->flags & TT_PARAM_NO_SLICER) || !!(d->flags & TT_PARAM_ADVANCED) != advanced)
                    continue;
                if (!any) {
                    put(&b, "  <parameters%s>\n    <label>", advanced ? " advanced=\"true\"" : "");
                    put_text(&b, (*s)->name);
                    put(&b, "%s</label>\n", advanced ? " (advanced)" : "");
                    put(&b, "    <description>");
                    put_text(&b, (*s)->summary);
                    put(&b, "</description>\n");
                    any = 1;
                }
                put_param(&b, d);
            }
            if (any)
                put(&b, "  </parameters>\n");
        }
    }
    put(&b, "</executable>\n");
    if (b.failed) {
        tt_free(ctx, b.s);
        return tt_error(ctx, TT_ERR_NOMEM, "Slicer XML: out of memory");
    }
    *xml = b.s;
    return TT_OK;
}
