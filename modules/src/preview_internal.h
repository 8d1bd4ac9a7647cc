/* Internals of preview.png shared by preview.c (layout, composition, PNG),
 * preview_project.c (maximum-intensity projection and its window) and
 * preview_raster.c (the surface).  Not installed. */
#ifndef TT_PREVIEW_INTERNAL_H
#define TT_PREVIEW_INTERNAL_H

#include "tubetree/modules.h"

#define PREVIEW_BACKGROUND (-1e30f)

/* One view of the patient: picture columns run along LPS axis h, rows along
 * -z (head at the top), the projection along LPS axis d.  Frontal: h = x,
 * d = y, seen from anterior (nearest = smallest y).  Lateral: h = y, d = x,
 * seen from the patient's left (nearest = largest x; anterior on the left of
 * the picture).  Panel pixel (col,row) has its centre at h = h0 + (col+0.5)
 * mm, z = z0 - (row+0.5) mm. */
typedef struct preview_view {
    int h, d;
    double near_sign;  /* depth = near_sign * q[d]; smaller is nearer */
    double light[3];   /* unit, towards the light */
    double h0, z0, mm;
    unsigned w, hgt;
} preview_view;

void preview_view_frontal(preview_view *v, const tt_preview_layout *L);
void preview_view_lateral(preview_view *v, const tt_preview_layout *L);

/* Projection geometry of a volume for a view (shear-warp, see preview_project.c). */
typedef struct preview_axes {
    int a, b, c;         /* index axes: a,b span the base grid, c is projected */
    double ainv[4];      /* A^-1, row-major */
    double s[2];         /* A^-1 d: base shift per slice of c */
    double o[2];         /* origin h, z */
} preview_axes;

/* The maximum along the view's depth on the base grid. */
typedef struct preview_grid {
    float *v;            /* [nu * nv], PREVIEW_BACKGROUND where no voxel projects */
    long umin, vmin;
    size_t nu, nv;
} preview_grid;

/* 0 on success, -1 when the volume's axes cannot be projected (singular). */
int preview_axes_for(const tt_volume *vol, int h, int d, preview_axes *p);
tt_status preview_check_volume(tt_context *ctx, const tt_volume *vol);
/* Voxels brighter than `cut`, dilated by about a millimetre: 1 = bone.
 * tt_alloc'ed [voxel count]; NULL without memory (message set). */
unsigned char *preview_bone_mask(tt_context *ctx, const tt_volume *vol, float cut);
/* MIP of the voxels outside `bone` (NULL: all). */
tt_status preview_project(tt_context *ctx, const tt_volume *vol, const preview_axes *p,
                          const unsigned char *bone, preview_grid *g);
/* Quantile q of the projected values (NAN when none). */
double preview_grid_quantile(const preview_grid *g, double q);
void preview_warp(const preview_grid *g, const preview_axes *p, const preview_view *V,
                  double wlo, double whi, unsigned char *gray);

/* The vessel's own intensity: the volume sampled along short inward rays
 * from the surface's vertices (outward oriented mesh), the brightest sample
 * of each ray; quantiles q10 / q50 / q90 of those.  Returns 0 when at least
 * 16 rays fell inside the volume, else -1. */
int preview_vessel_levels(const tt_volume *vol, const tt_mesh *surface, const float *normals,
                          double *q10, double *q50, double *q90);
/* Whether the volume's values look like CT (HU): its modality says so, or,
 * without a modality, it holds air near -1000. */
int preview_looks_ct(const tt_volume *vol);

/* Surface raster of one view: depth (INFINITY = empty) and shade 0..1. */
typedef struct preview_raster {
    unsigned w, h;
    float *depth;
    float *shade;
} preview_raster;

/* Unit vertex normals of a triangle or quad mesh (area weighted), tt_alloc'ed
 * [3 * point_count]; NULL without memory (message set). */
float *preview_vertex_normals(tt_context *ctx, const tt_mesh *m);
/* Draw the mesh, z-buffered, smoothly shaded (two-sided Lambert from the
 * interpolated vertex normals). */
tt_status preview_rasterize(tt_context *ctx, const tt_mesh *m, const float *normals,
                            const preview_view *V, preview_raster *R);
int preview_covered(const preview_raster *R, long x, long y);

#endif
