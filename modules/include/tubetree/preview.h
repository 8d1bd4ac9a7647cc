/*
 * tubetree preview — the preview picture: the surface over maximum-intensity projections.
 * Part of modules.h (the third floor); same conventions as mesher.h.
 */
#ifndef TUBETREE_PREVIEW_H
#define TUBETREE_PREVIEW_H

#include "tubetree/extraction.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ======================================================================== */
/* Preview picture: the surface over maximum-intensity projections of the  */
/* volume, made without a display (preview.c, preview_project.c,           */
/* preview_raster.c; PNG through libspng).  Panels, left to right: the      */
/* frontal projection (seen from the front: the patient's right on the left */
/* of the picture, head at the top), the same with the surface, and a       */
/* lateral view from the patient's left with the surface (anterior on the   */
/* left).                                                                    */
/* ======================================================================== */
typedef struct tt_preview_options {
    unsigned max_size;            /* longest side of a panel in pixels (default 1024, >= 16) */
    double window_center;         /* display window in the volume's units; default NAN:    */
    double window_width;          /* from the vessel the surface models (the volume sampled
                                     just inside the surface: its median shown at 80 % of
                                     white, against soft tissue on CT or the projection's
                                     median otherwise); without a surface, or width <= 0,
                                     the projection's 0.5 / 99.5 percentiles               */
    unsigned char color[3];       /* surface colour (default 235, 90, 60)                */
    double opacity;               /* surface over the projection, 0..1 (default 0.55)    */
    int outline;                  /* draw the silhouette opaque (default 1)              */
    double margin_mm;             /* around the surface when there is no volume (10)     */
    int annotate;                 /* the patient's sides at the top corners, a scale bar (1) */
    int side_by_side;             /* with a volume and a surface: the projection alone on
                                     the left, with the surface on the right, so vessels
                                     the surface misses or invents stand out (1)         */
    int lateral;                  /* side by side: a lateral panel as well (1)           */
    int suppress_bone;            /* CT with a surface: voxels far brighter than the
                                     vessel (cortical bone, metal) are not projected (1) */
} tt_preview_options;

void tt_preview_options_default(tt_preview_options *opt);

/* Where the panels lie in patient space: frontal panel pixel (col,row) has
 * its centre at L = x0 + (col + 0.5) * mm_per_pixel,
 * S = z0 - (row + 0.5) * mm_per_pixel (LPS x and z; the projection runs along
 * y, anterior to posterior); lateral panel pixel (col,row) at
 * P = y0 + (col + 0.5) * mm_per_pixel and the same S (projected along x).
 * The picture is picture_width x height; the frontal panel with the surface
 * starts at picture column overlay_x (0 when there is one panel), the
 * lateral one at lateral_x (0 when there is none); max_size applies to each
 * panel. */
typedef struct tt_preview_layout {
    unsigned width, height;       /* of the frontal panels */
    double mm_per_pixel;
    double x0, z0;                /* left edge (min x) and top edge (max z), mm */
    unsigned picture_width;       /* the whole picture */
    unsigned overlay_x;           /* first column of the frontal panel with the surface */
    unsigned lateral_x;           /* first column of the lateral panel, 0 = none */
    unsigned lateral_width;       /* its width (0 = none) */
    double y0;                    /* its left edge (min y, anterior), mm */
} tt_preview_layout;

/* The layout tt_render_preview uses: the volume's physical extent when vol is
 * given (projected along y), else the surface's bounding box plus margin. */
tt_status tt_preview_layout_for(tt_context *ctx, const tt_volume *vol, const tt_mesh *surface,
                                const tt_preview_options *opt, tt_preview_layout *layout);

/* Render and write an RGB PNG (temporary name, renamed).  vol may be NULL
 * (surface only, on black); surface may be NULL or empty (projection only);
 * not both.  opt may be NULL.  The projection follows the volume's direction
 * cosines: an oblique or tilted volume is projected along the patient's
 * anterior–posterior axis, not along an index axis. */
tt_status tt_render_preview(tt_context *ctx, const tt_volume *vol, const tt_mesh *surface,
                            const tt_preview_options *opt, const char *path);

/* The same into memory: rgb[3 * picture_width * height] (tt_alloc'ed; caller
 * tt_frees). */
tt_status tt_render_preview_rgb(tt_context *ctx, const tt_volume *vol, const tt_mesh *surface,
                                const tt_preview_options *opt, unsigned char **rgb,
                                tt_preview_layout *layout);

#ifdef __cplusplus
}
#endif
#endif /* TUBETREE_PREVIEW_H */
