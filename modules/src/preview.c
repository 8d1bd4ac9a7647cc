/* preview.png: what the pipeline found, for a person to check at a glance.
 * Panels, left to right: a maximum-intensity projection seen from the front
 * (the viewer stands anterior, looks posterior along +y of LPS; the
 * patient's right on the left of the picture, head at the top), the same
 * with the surface drawn over it, and a lateral view from the patient's
 * left with the surface (anterior on the left).  Square pixels in
 * millimetres, one scale for all panels.  The projection and its window:
 * preview_project.c; the surface: preview_raster.c.  PNG through libspng. */
#include "preview_internal.h"

#include <math.h>
#include <spng.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MIN_SIDE 512.0
#define PANEL_GAP 4u /* dark columns between the panels */
/* On CT, voxels brighter than the vessel's 90th percentile by BONE_MARGIN_HU
 * (or by half the vessel's own spread, when larger) are not projected:
 * cortical bone and metal would flood the projection. */
#define BONE_MARGIN_HU 200.0
/* Soft tissue on CT (HU), which the window shows dark gray. */
#define TISSUE_HU 40.0
/* The vessel's 90th percentile is shown at this share of white. */
#define VESSEL_GRAY 0.9

void tt_preview_options_default(tt_preview_options *opt)
{
    memset(opt, 0, sizeof *opt);
    opt->max_size = 1024;
    opt->window_center = NAN;
    opt->window_width = NAN;
    opt->color[0] = 235;
    opt->color[1] = 90;
    opt->color[2] = 60;
    opt->opacity = 0.55;
    opt->outline = 1;
    opt->margin_mm = 10.0;
    opt->annotate = 1;
    opt->side_by_side = 1;
    opt->lateral = 1;
    opt->suppress_bone = 1;
}

/* ---- layout ------------------------------------------------------------- */

static void grow_box(double box[6], const double q[3])
{
    for (int k = 0; k < 3; k++) {
        if (q[k] < box[2 * k]) box[2 * k] = q[k];
        if (q[k] > box[2 * k + 1]) box[2 * k + 1] = q[k];
    }
}

tt_status tt_preview_layout_for(tt_context *ctx, const tt_volume *vol, const tt_mesh *surface,
                                const tt_preview_options *opt, tt_preview_layout *layout)
{
    tt_preview_options def;
    if (!opt) {
        tt_preview_options_default(&def);
        opt = &def;
    }
    memset(layout, 0, sizeof *layout);
    if (opt->max_size < 16 || opt->max_size > 16384)
        return tt_error(ctx, TT_ERR_USAGE, "preview: max_size %u outside 16..16384", opt->max_size);
    /* xmin xmax ymin ymax zmin zmax */
    double box[6] = {INFINITY, -INFINITY, INFINITY, -INFINITY, INFINITY, -INFINITY};
    double finest = INFINITY;
    if (vol) {
        tt_status st = preview_check_volume(ctx, vol);
        if (st)
            return st;
        preview_axes p;
        if (preview_axes_for(vol, 0, 1, &p) != 0)
            return tt_error(ctx, TT_ERR_INVALID, "preview: volume direction matrix is singular");
        for (int corner = 0; corner < 8; corner++) {
            double idx[3], q[3];
            for (int k = 0; k < 3; k++)
                idx[k] = (corner >> k & 1) ? (double)vol->dim[k] - 0.5 : -0.5;
            for (int r = 0; r < 3; r++) {
                q[r] = vol->origin[r];
                for (int k = 0; k < 3; k++)
                    q[r] += vol->direction[3 * r + k] * vol->spacing[k] * idx[k];
            }
            grow_box(box, q);
        }
        finest = fmin(vol->spacing[p.a], vol->spacing[p.b]);
    } else {
        if (!surface || surface->point_count == 0)
            return tt_error(ctx, TT_ERR_USAGE, "preview: neither a volume nor a surface to draw");
        for (size_t i = 0; i < surface->point_count; i++) {
            const double *q = surface->points + 3 * i;
            if (isfinite(q[0]) && isfinite(q[1]) && isfinite(q[2]))
                grow_box(box, q);
        }
        if (!(box[0] <= box[1]))
            return tt_error(ctx, TT_ERR_INVALID, "preview: the surface has no finite point");
        double m = opt->margin_mm > 0 && isfinite(opt->margin_mm) ? opt->margin_mm : 0.0;
        if (box[1] - box[0] + 2 * m <= 0 && box[5] - box[4] + 2 * m <= 0)
            m = 1.0;
        for (int k = 0; k < 3; k++) {
            box[2 * k] -= m;
            box[2 * k + 1] += m;
        }
        finest = 0.0;
    }
    /* voxel-sized pixels, but never a picture smaller than MIN_SIDE (a person
     * must see it at a glance) nor larger than max_size */
    double ex = box[1] - box[0], ey = box[3] - box[2], ez = box[5] - box[4];
    double longest = fmax(ex, ez);
    double mm = fmin(finest, longest / MIN_SIDE);
    mm = fmax(mm, longest / (double)opt->max_size);
    if (!(mm > 0) || !isfinite(mm))
        return tt_error(ctx, TT_ERR_INVALID, "preview: empty or infinite extent");
    double w = ceil(ex / mm - 1e-9), h = ceil(ez / mm - 1e-9);
    layout->width = (unsigned)fmax(1.0, fmin(w, (double)opt->max_size));
    layout->height = (unsigned)fmax(1.0, fmin(h, (double)opt->max_size));
    layout->mm_per_pixel = mm;
    /* centre the picture on the box */
    layout->x0 = 0.5 * (box[0] + box[1]) - 0.5 * layout->width * mm;
    layout->z0 = 0.5 * (box[4] + box[5]) + 0.5 * layout->height * mm;
    layout->picture_width = layout->width;
    if (vol && surface && surface->face_count && opt->side_by_side) {
        layout->overlay_x = layout->width + PANEL_GAP;
        layout->picture_width = 2 * layout->width + PANEL_GAP;
        if (opt->lateral && isfinite(ey)) {
            double lw = ceil(ey / mm - 1e-9);
            layout->lateral_width = (unsigned)fmax(1.0, fmin(lw, (double)opt->max_size));
            layout->y0 = 0.5 * (box[2] + box[3]) - 0.5 * layout->lateral_width * mm;
            layout->lateral_x = layout->picture_width + PANEL_GAP;
            layout->picture_width = layout->lateral_x + layout->lateral_width;
        }
    }
    return TT_OK;
}

/* ---- window ------------------------------------------------------------- */

/* The display window [lo, hi] and the bone cut for the projection. */
typedef struct window {
    double lo, hi;
    float cut;
    int from_vessel; /* lo/hi still to be set from the projection (non-CT) */
    int widen;       /* derived from the vessel: hi at least the projection's 99th
                        percentile, so a surface on a dim structure does not
                        saturate the brighter vessels it missed */
} window;

static void choose_window(const tt_volume *vol, const tt_mesh *surface, const float *normals,
                          const tt_preview_options *opt, window *W)
{
    W->cut = INFINITY;
    W->from_vessel = W->widen = 0;
    W->lo = W->hi = NAN;
    if (opt->window_width > 0 && isfinite(opt->window_width) && isfinite(opt->window_center)) {
        W->lo = opt->window_center - 0.5 * opt->window_width;
        W->hi = opt->window_center + 0.5 * opt->window_width;
    }
    double q10, q50, q90;
    if (!surface || !normals || preview_vessel_levels(vol, surface, normals, &q10, &q50, &q90))
        return;
    int ct = preview_looks_ct(vol);
    if (ct && opt->suppress_bone)
        W->cut = (float)(q90 + fmax(BONE_MARGIN_HU, 0.5 * (q90 - q10)));
    if (isfinite(W->lo))
        return;
    (void)q50;
    W->widen = 1;
    if (ct && q90 > TISSUE_HU) {
        W->lo = TISSUE_HU - 0.35 * (q90 - TISSUE_HU);
        W->hi = W->lo + (q90 - W->lo) / VESSEL_GRAY;
    } else {
        W->lo = q90; /* background from the projection, see finish_window */
        W->from_vessel = 1;
    }
}

/* Complete the window from the frontal projection: the vessel against the
 * projection's median (non-CT), or the 0.5 / 99.5 percentiles when nothing
 * better is known. */
static void finish_window(const preview_grid *g, window *W)
{
    if (W->from_vessel) {
        double v = W->lo, b = preview_grid_quantile(g, 0.5);
        W->from_vessel = 0;
        W->lo = NAN;
        if (isfinite(b) && v > b) {
            W->lo = b - 0.15 * (v - b);
            W->hi = W->lo + (v - W->lo) / VESSEL_GRAY;
        }
    }
    if (isfinite(W->lo) && W->hi > W->lo) {
        if (W->widen) {
            double top = preview_grid_quantile(g, 0.99);
            if (top > W->hi)
                W->hi = top;
            W->widen = 0;
        }
        return;
    }
    W->widen = 0;
    W->lo = preview_grid_quantile(g, 0.005);
    W->hi = preview_grid_quantile(g, 0.995);
    if (!isfinite(W->lo)) {
        W->lo = 0.0;
        W->hi = 1.0;
    } else if (!(W->hi > W->lo)) {
        W->lo -= 1.0;
        W->hi += 1.0;
    }
}

/* ---- putting it together ------------------------------------------------ */

/* The surface over `gray` (or a dark background) into rgb[3 * w * h]. */
static void compose(const unsigned char *gray, const preview_raster *R,
                    const tt_preview_options *opt, int have_volume, unsigned char *rgb)
{
    double alpha = have_volume ? fmin(fmax(opt->opacity, 0.0), 1.0) : 1.0;
    for (unsigned y = 0; y < R->h; y++)
        for (unsigned x = 0; x < R->w; x++) {
            size_t k = (size_t)y * R->w + x;
            double base[3];
            if (gray)
                base[0] = base[1] = base[2] = gray[k];
            else { /* surface only: a dark, slightly blue background */
                base[0] = 18;
                base[1] = 20;
                base[2] = 28;
            }
            double out[3] = {base[0], base[1], base[2]};
            if (isfinite(R->depth[k])) {
                int edge = opt->outline && have_volume &&
                           !(preview_covered(R, (long)x - 1, y) && preview_covered(R, (long)x + 1, y) &&
                             preview_covered(R, x, (long)y - 1) && preview_covered(R, x, (long)y + 1));
                for (int c = 0; c < 3; c++) {
                    double s = opt->color[c] * (double)R->shade[k];
                    out[c] = edge ? opt->color[c] : (1 - alpha) * base[c] + alpha * s;
                }
            }
            for (int c = 0; c < 3; c++)
                rgb[3 * k + c] = (unsigned char)(out[c] < 0 ? 0 : out[c] > 255 ? 255 : out[c] + 0.5);
        }
}

/* ---- orientation letters and a scale bar -------------------------------- */

/* 5 x 7 glyphs, rows top to bottom, bit 4 = leftmost column. */
static const unsigned char *glyph(char c)
{
    static const unsigned char digits[10][7] = {
        {0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E}, {0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E},
        {0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F}, {0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E},
        {0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02}, {0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E},
        {0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E}, {0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08},
        {0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E}, {0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C}};
    static const unsigned char R[7] = {0x1E, 0x11, 0x11, 0x1E, 0x14, 0x12, 0x11};
    static const unsigned char L[7] = {0x10, 0x10, 0x10, 0x10, 0x10, 0x10, 0x1F};
    static const unsigned char m[7] = {0x00, 0x00, 0x1A, 0x15, 0x15, 0x11, 0x11};
    static const unsigned char A[7] = {0x0E, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11};
    static const unsigned char P[7] = {0x1E, 0x11, 0x11, 0x1E, 0x10, 0x10, 0x10};
    static const unsigned char blank[7] = {0};
    if (c >= '0' && c <= '9')
        return digits[c - '0'];
    switch (c) {
    case 'R': return R;
    case 'L': return L;
    case 'A': return A;
    case 'P': return P;
    case 'm': return m;
    default: return blank;
    }
}

/* A panel of a picture: its pixels are rgb[3 * (y * stride + x0 + x)], x < w. */
typedef struct panel {
    unsigned char *rgb;
    unsigned stride, x0, w, h;
} panel;

static void put_px(const panel *P, long x, long y, unsigned char v)
{
    if (x < 0 || y < 0 || x >= (long)P->w || y >= (long)P->h)
        return;
    unsigned char *p = P->rgb + 3 * ((size_t)y * P->stride + P->x0 + (size_t)x);
    p[0] = p[1] = p[2] = v;
}

/* Light text with a dark shadow, `scale` pixels per font pixel; returns its width. */
static long draw_text(const panel *P, long x, long y, int scale, const char *text, int pass)
{
    long cx = x;
    for (const char *t = text; *t; t++, cx += 6 * scale) {
        const unsigned char *g = glyph(*t);
        for (int r = 0; r < 7; r++)
            for (int c = 0; c < 5; c++)
                if (g[r] >> (4 - c) & 1)
                    for (int dy = 0; dy < scale; dy++)
                        for (int dx = 0; dx < scale; dx++) {
                            long px = cx + c * scale + dx, py = y + r * scale + dy;
                            if (pass == 0) /* shadow first, one font pixel down-right */
                                put_px(P, px + 1, py + 1, 0);
                            else
                                put_px(P, px, py, 235);
                        }
    }
    return cx - x;
}

/* The patient's sides at the top corners ("R" and "L" frontal, "A" and "P"
 * lateral); with `bar_too`, a scale bar of a round length (about a fifth of
 * the width) bottom left. */
static void annotate(const panel *P, const tt_preview_layout *L, const char *left,
                     const char *right, int bar_too)
{
    unsigned w = P->w, h = P->h;
    int s = w >= 700 ? 3 : w >= 300 ? 2 : 1;
    long pad = 4 * s;
    static const double lengths[] = {1, 2, 5, 10, 20, 50, 100, 200, 500};
    double want = 0.2 * w * L->mm_per_pixel, bar = lengths[0];
    for (size_t i = 0; i < sizeof lengths / sizeof lengths[0]; i++)
        if (lengths[i] <= want)
            bar = lengths[i];
    long bar_px = (long)(bar / L->mm_per_pixel + 0.5);
    char label[16];
    snprintf(label, sizeof label, "%d mm", (int)bar);
    long text_h = 7 * s;
    for (int pass = 0; pass < 2; pass++) {
        draw_text(P, pad, pad, s, left, pass);
        draw_text(P, (long)w - pad - 5 * s, pad, s, right, pass);
        if (!bar_too)
            continue;
        long y0 = (long)h - pad - 2 * s;
        for (long y = y0; y < y0 + 2 * s; y++)
            for (long x = pad; x < pad + bar_px; x++)
                put_px(P, x + (pass == 0), y + (pass == 0), pass ? 235 : 0);
        draw_text(P, pad, y0 - 2 * s - text_h, s, label, pass);
    }
}

/* One view: its projection (when there is a volume) and the surface over
 * it, into rgb[3 * w * h]; *gray_out keeps the projection alone when asked. */
static tt_status render_view(tt_context *ctx, const tt_volume *vol, const unsigned char *bone,
                             const tt_mesh *surface, const float *normals,
                             const tt_preview_options *opt, const preview_view *V, window *W,
                             unsigned char *rgb, unsigned char **gray_out)
{
    size_t npix = (size_t)V->w * V->hgt;
    unsigned char *gray = NULL;
    preview_grid g = {0};
    preview_raster R = {V->w, V->hgt, NULL, NULL};
    tt_status st = TT_OK;
    if (vol) {
        preview_axes p;
        if (preview_axes_for(vol, V->h, V->d, &p) != 0) {
            st = tt_error(ctx, TT_ERR_INVALID, "preview: volume direction matrix is singular");
            goto done;
        }
        if ((st = preview_project(ctx, vol, &p, bone, &g)))
            goto done;
        if (!(W->hi > W->lo) || W->from_vessel || W->widen)
            finish_window(&g, W);
        gray = tt_alloc(ctx, npix);
        if (!gray) {
            st = tt_error(ctx, TT_ERR_NOMEM, "preview: out of memory");
            goto done;
        }
        preview_warp(&g, &p, V, W->lo, W->hi, gray);
    }
    R.depth = tt_alloc(ctx, npix * sizeof(float));
    R.shade = tt_calloc(ctx, npix, sizeof(float));
    if (!R.depth || !R.shade) {
        st = tt_error(ctx, TT_ERR_NOMEM, "preview: out of memory for a %ux%u picture", V->w,
                      V->hgt);
        goto done;
    }
    for (size_t i = 0; i < npix; i++)
        R.depth[i] = INFINITY;
    if (surface && surface->face_count && (st = preview_rasterize(ctx, surface, normals, V, &R)))
        goto done;
    compose(gray, &R, opt, vol != NULL, rgb);
done:
    tt_free(ctx, g.v);
    tt_free(ctx, R.depth);
    tt_free(ctx, R.shade);
    if (gray_out && !st)
        *gray_out = gray;
    else
        tt_free(ctx, gray);
    return st;
}

/* Copy a w-wide panel into the picture at column x0. */
static void put_panel(unsigned char *pic, unsigned pic_w, unsigned x0, const unsigned char *src,
                      unsigned w, unsigned h, int gray)
{
    for (unsigned y = 0; y < h; y++) {
        unsigned char *row = pic + 3 * ((size_t)pic_w * y + x0);
        if (gray)
            for (unsigned x = 0; x < w; x++)
                row[3 * x] = row[3 * x + 1] = row[3 * x + 2] = src[(size_t)y * w + x];
        else
            memcpy(row, src + (size_t)3 * w * y, (size_t)3 * w);
    }
}

tt_status tt_render_preview_rgb(tt_context *ctx, const tt_volume *vol, const tt_mesh *surface,
                                const tt_preview_options *opt, unsigned char **rgb_out,
                                tt_preview_layout *layout)
{
    *rgb_out = NULL;
    tt_preview_options def;
    if (!opt) {
        tt_preview_options_default(&def);
        opt = &def;
    }
    if (surface && surface->point_count && !surface->points)
        return tt_error(ctx, TT_ERR_INVALID, "preview: surface has points but no coordinates");
    tt_preview_layout L;
    tt_status st = tt_preview_layout_for(ctx, vol, surface, opt, &L);
    if (st)
        return st;
    float *normals = NULL;
    unsigned char *front = NULL, *gray = NULL, *side = NULL, *pic = NULL, *bone = NULL;
    if (surface && surface->face_count && !(normals = preview_vertex_normals(ctx, surface)))
        return TT_ERR_NOMEM;
    window W;
    W.lo = W.hi = NAN;
    W.cut = INFINITY;
    W.from_vessel = W.widen = 0;
    if (vol)
        choose_window(vol, surface, normals, opt, &W);
    if (vol && isfinite(W.cut) && !(bone = preview_bone_mask(ctx, vol, W.cut))) {
        tt_free(ctx, normals);
        return TT_ERR_NOMEM;
    }
    preview_view Vf, Vl;
    preview_view_frontal(&Vf, &L);
    preview_view_lateral(&Vl, &L);
    front = tt_alloc(ctx, (size_t)3 * L.width * L.height);
    if (L.lateral_x)
        side = tt_alloc(ctx, (size_t)3 * L.lateral_width * L.height);
    pic = tt_calloc(ctx, (size_t)3 * L.picture_width * L.height, 1);
    if (!front || !pic || (L.lateral_x && !side)) {
        st = tt_error(ctx, TT_ERR_NOMEM, "preview: out of memory for a %ux%u picture",
                      L.picture_width, L.height);
        goto done;
    }
    if ((st = render_view(ctx, vol, bone, surface, normals, opt, &Vf, &W, front,
                          L.overlay_x ? &gray : NULL)))
        goto done;
    if (L.lateral_x &&
        (st = render_view(ctx, vol, bone, surface, normals, opt, &Vl, &W, side, NULL)))
        goto done;
    if (L.overlay_x) { /* [projection | gap | + surface | gap | lateral + surface] */
        memset(pic, 12, (size_t)3 * L.picture_width * L.height);
        put_panel(pic, L.picture_width, 0, gray, L.width, L.height, 1);
        put_panel(pic, L.picture_width, L.overlay_x, front, L.width, L.height, 0);
        if (L.lateral_x)
            put_panel(pic, L.picture_width, L.lateral_x, side, L.lateral_width, L.height, 0);
    } else
        put_panel(pic, L.picture_width, 0, front, L.width, L.height, 0);
    if (opt->annotate) {
        panel left = {pic, L.picture_width, 0, L.width, L.height};
        annotate(&left, &L, "R", "L", 1);
        if (L.overlay_x) {
            panel right = {pic, L.picture_width, L.overlay_x, L.width, L.height};
            annotate(&right, &L, "R", "L", 0);
        }
        if (L.lateral_x) {
            panel lat = {pic, L.picture_width, L.lateral_x, L.lateral_width, L.height};
            annotate(&lat, &L, "A", "P", 0);
        }
    }
done:
    tt_free(ctx, normals);
    tt_free(ctx, bone);
    tt_free(ctx, front);
    tt_free(ctx, gray);
    tt_free(ctx, side);
    if (st) {
        tt_free(ctx, pic);
        return st;
    }
    *rgb_out = pic;
    if (layout)
        *layout = L;
    return TT_OK;
}

tt_status tt_render_preview(tt_context *ctx, const tt_volume *vol, const tt_mesh *surface,
                            const tt_preview_options *opt, const char *path)
{
    unsigned char *rgb = NULL;
    tt_preview_layout L;
    tt_status st = tt_render_preview_rgb(ctx, vol, surface, opt, &rgb, &L);
    if (st)
        return st;
    tt_output out;
    st = tt_output_open(ctx, path, &out);
    if (st) {
        tt_free(ctx, rgb);
        return st;
    }
    spng_ctx *enc = spng_ctx_new(SPNG_CTX_ENCODER);
    int e = enc ? 0 : SPNG_EMEM;
    struct spng_ihdr ihdr = {L.picture_width, L.height, 8, SPNG_COLOR_TYPE_TRUECOLOR, 0, 0, 0};
    char desc[384];
    snprintf(desc, sizeof desc,
             "coronal view from anterior; %s %u; panel pixel (col,row) centre at LPS"
             " x = %.6g + (col+0.5)*%.6g, z = %.6g - (row+0.5)*%.6g mm; lateral view from"
             " the patient's left from column %u (0: none), y = %.6g + (col+0.5)*%.6g",
             L.overlay_x ? "projection left, with the surface from column"
                         : "one panel from column",
             L.overlay_x, L.x0, L.mm_per_pixel, L.z0, L.mm_per_pixel, L.lateral_x, L.y0,
             L.mm_per_pixel);
    struct spng_text text[2];
    memset(text, 0, sizeof text);
    snprintf(text[0].keyword, sizeof text[0].keyword, "Software");
    text[0].type = SPNG_TEXT;
    text[0].text = (char *)"tubetree " TT_VERSION_STRING;
    text[0].length = strlen(text[0].text);
    snprintf(text[1].keyword, sizeof text[1].keyword, "Description");
    text[1].type = SPNG_TEXT;
    text[1].text = desc;
    text[1].length = strlen(desc);
    if (!e) e = spng_set_png_file(enc, (FILE *)out.file);
    if (!e) e = spng_set_ihdr(enc, &ihdr);
    if (!e) e = spng_set_text(enc, text, 2);
    if (!e) e = spng_set_option(enc, SPNG_IMG_COMPRESSION_LEVEL, 4);
    if (!e)
        e = spng_encode_image(enc, rgb, (size_t)3 * L.picture_width * L.height, SPNG_FMT_PNG,
                              SPNG_ENCODE_FINALIZE);
    spng_ctx_free(enc);
    tt_free(ctx, rgb);
    if (e) {
        tt_output_abort(&out);
        return tt_error(ctx, TT_ERR_IO, "%s: PNG encoding failed: %s", path, spng_strerror(e));
    }
    return tt_output_commit(&out);
}
