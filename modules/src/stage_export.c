/* Stage "export": checks the final mesh and writes the outputs the job asks
 * for: one mesh file (tt_job_output) and/or the standard set in a directory
 * (tt_job_outdir). */
#include "stages.h"
#include "tubetree/pipeline.h"

#include <stdio.h>

static const tt_param_def params[] = {
    {"space", TT_PARAM_ENUM, "LPS", 0, 0, "LPS|RAS",
     "coordinate space of the mesh files, centerlines.vtp and centerlines.mrk.json: LPS "
     "(DICOM, ITK) or RAS (3D Slicer's world)",
     "Space", 0, TT_PARAM_NO_SLICER, NULL, NULL},
    {"triangles", TT_PARAM_BOOL, "false", 0, 0, NULL, "write triangles instead of quads",
     "Triangles", 0, TT_PARAM_NO_SLICER, NULL, NULL},
    {"ascii", TT_PARAM_BOOL, "false", 0, 0, NULL, "write PLY (and VTK) files as text",
     "ASCII", 0, TT_PARAM_NO_SLICER, NULL, NULL},
    {"self-intersections", TT_PARAM_BOOL, "true", 0, 0, NULL,
     "check the surface for self-intersections (in the report)", "Check self-intersections", 0,
     TT_PARAM_ADVANCED, "Skip the self-intersection check",
     "do not test the surface for self-intersecting face pairs (faster; the report gives null)"},
    {"preview", TT_PARAM_BOOL, "true", 0, 0, NULL,
     "write preview.png: the surface over a maximum-intensity projection", "Preview", 0,
     TT_PARAM_NO_SLICER, "No preview", "do not write preview.png"},
    {"seg", TT_PARAM_BOOL, "true", 0, 0, NULL,
     "write surface-seg.dcm: a DICOM Surface Segmentation of the surface", "DICOM surface", 0,
     TT_PARAM_NO_SLICER, "No DICOM surface", "do not write surface-seg.dcm"},
    {"vtk-version", TT_PARAM_ENUM, "4.2", 0, 0, "4.2|5.1",
     "legacy .vtk files: DataFile Version 4.2 (read by most software) or 5.1 (VTK 9's own)",
     "Legacy VTK version", 0, TT_PARAM_NO_SLICER, NULL, NULL},
    {"labelmap", TT_PARAM_BOOL, "true", 0, 0, NULL,
     "write labelmap.nii.gz: the surface voxelised on the CT's grid (volume inputs)",
     "Label map", 0, TT_PARAM_NO_SLICER, "No label map", "do not write labelmap.nii.gz"},
    {"labelmap-seg", TT_PARAM_BOOL, "true", 0, 0, NULL,
     "write labelmap-seg.dcm: the voxelised surface as a DICOM Segmentation (labelmap SEG; "
     "volume inputs)", "DICOM labelmap", 0, TT_PARAM_NO_SLICER, "No DICOM labelmap",
     "do not write labelmap-seg.dcm"},
    {"reproducible", TT_PARAM_BOOL, "false", 0, 0, NULL,
     "UIDs derived from the input instead of random ones (with SOURCE_DATE_EPOCH set, "
     "byte-identical outputs for the same input and options)", "Reproducible", 0,
     TT_PARAM_ADVANCED, NULL, NULL},
    {NULL, 0, NULL, 0, 0, NULL, NULL, NULL, 0, 0, NULL, NULL},
};

static void export_options(const tt_params *p, tt_export_options *opt)
{
    tt_export_options_default(opt);
    opt->space = tt_params_string(p, "space");
    opt->triangles = tt_params_bool(p, "triangles");
    opt->ascii = tt_params_bool(p, "ascii");
    opt->vtk_version = tt_params_enum(p, "vtk-version") == 1 ? 51 : 42;
}

/* dir/name into buf; TT_ERR_IO when it does not fit. */
static tt_status join(tt_context *ctx, char *buf, size_t size, const char *dir, const char *name)
{
    if ((size_t)snprintf(buf, size, "%s/%s", dir, name) >= size)
        return tt_error(ctx, TT_ERR_IO, "%s: path too long", dir);
    return TT_OK;
}

static tt_status write_mesh(tt_context *ctx, tt_job *job, const tt_mesh *m, const char *path,
                            const tt_export_options *opt)
{
    tt_status st = tt_export_mesh(ctx, m, path, opt);
    return st ? st : tt_job_add_file(job, path);
}

/* Branches of the fit target preparation removed: the end of such a segment
 * lies outside the prepared tree's round cones by more than a quarter of its
 * radius.  Listed (end point, radius) into buf, counted in *n. */
static tt_status removed_branches(tt_context *ctx, const tt_tree *fit, const tt_tree *prepared,
                                  char *buf, size_t size, size_t *n)
{
    *n = 0;
    buf[0] = '\0';
    tt_ideal *id = NULL;
    tt_status st = tt_ideal_create(ctx, prepared, &id);
    if (st)
        return st;
    size_t used = 0;
    for (size_t i = 0; i < tt_tree_segment_count(fit); i++) {
        const tt_segment *g = &tt_tree_segments(fit)[i];
        const tt_section *e = &tt_tree_sections(fit)[g->first + g->count - 1];
        if (g->parent < 0 || tt_ideal_distance(id, e->c, NULL) <= 0.25 * e->r)
            continue;
        (*n)++;
        int k = snprintf(buf + used, size - used, "%s(%.1f %.1f %.1f r %.2f)", *n > 1 ? " " : "",
                         e->c[0], e->c[1], e->c[2], e->r);
        if (k < 0 || (size_t)k >= size - used) { /* the list is cut; the count is not */
            buf[used] = '\0';
            used = size;
            break;
        }
        used += (size_t)k;
    }
    tt_ideal_destroy(id);
    return TT_OK;
}

/* centerlines.vtp.  From a segmentation its radii are the mask's inscribed
 * radii (MaximumInscribedSphereRadius is what it says; centerlines.swc keeps
 * the tube radii the surface was fitted to). */
static tt_status write_vmtk(tt_context *ctx, const tt_params *p, tt_job *job, const tt_tree *fit,
                            const tt_tree *tiled, const char *dir, const tt_export_options *opt)
{
    char path[4096];
    uint8_t *mask = NULL;
    tt_tree *inscribed = NULL;
    int32_t *groups = NULL;
    size_t outside = 0;
    tt_status st = join(ctx, path, sizeof path, dir, TT_OUT_CENTERLINES_VTP);
    /* GroupIds: the surface's SegmentId (a segment of the tiled tree) */
    if (!st && fit != tiled)
        st = tt_tree_group_ids(ctx, fit, tiled, &groups);
    if (!st)
        st = tt_job_segmentation_mask_(ctx, p, job, &mask);
    if (!st && mask)
        st = tt_tree_inscribed_radii_(ctx, tt_job_volume(job), mask, fit, &inscribed, &outside);
    if (!st && inscribed) {
        tt_job_fact(job, "centerlines_inscribed_radii", 1.0);
        tt_job_fact(job, "centerlines_points_outside_mask", (double)outside);
    }
    if (!st)
        st = tt_vmtk_write_groups(ctx, inscribed ? inscribed : fit, groups, path, opt->space);
    if (!st)
        st = tt_job_add_file(job, path);
    tt_free(ctx, groups);
    tt_tree_destroy(inscribed);
    tt_free(ctx, mask);
    return st;
}

/* centerlines.swc/.vtp: the tree the surface is fitted to (the fit target:
 * the cleaned input), so that its round cones are the surface's shape;
 * branches preparation removed (no tube on the surface) are named in the
 * SWC header and counted in report.json.  centerlines-prepared.swc: the
 * prepared tree the surface was tiled from (when it differs). */
static tt_status write_centerlines(tt_context *ctx, const tt_params *p, tt_job *job,
                                   const tt_volume *vol, const tt_export_options *opt,
                                   const char *dir)
{
    const tt_tree *tree = tt_job_tree(job), *fit = tt_job_fit_tree(job);
    char path[4096], header[4096], list[3072];
    size_t removed = 0;
    tt_status st = fit != tree ? removed_branches(ctx, fit, tree, list, sizeof list, &removed)
                               : TT_OK;
    if (st)
        return st;
    snprintf(header, sizeof header,
             "tubetree %s centerlines; space LPS; units mm%s%s\n%s%s%s%s",
             TT_VERSION_STRING, vol->meta && vol->meta->series_uid[0] ? "; source series " : "",
             vol->meta ? vol->meta->series_uid : "",
             fit != tree ? "the tree the surface is fitted to; the tiled tree is "
                           TT_OUT_PREPARED_SWC : "the tree as tiled",
             removed ? "\nbranches preparation removed (not on the surface; end point mm, "
                       "radius): " : "", removed ? list : "", "");
    tt_job_fact(job, "centerlines_removed_branches", (double)removed);
    if ((st = join(ctx, path, sizeof path, dir, TT_OUT_CENTERLINES_SWC)) ||
        (st = tt_swc_write(ctx, fit, path, header)) || (st = tt_job_add_file(job, path)))
        return st;
    if ((st = write_vmtk(ctx, p, job, fit, tree, dir, opt)))
        return st;
    if ((st = join(ctx, path, sizeof path, dir, TT_OUT_CENTERLINES_MRK)) ||
        (st = tt_markups_write_curves(ctx, fit, path, opt->space)) ||
        (st = tt_job_add_file(job, path)))
        return st;
    if (fit != tree) {
        snprintf(header, sizeof header, "tubetree %s prepared centerlines (the tree tiled); "
                 "space LPS; units mm", TT_VERSION_STRING);
        if ((st = join(ctx, path, sizeof path, dir, TT_OUT_PREPARED_SWC)) ||
            (st = tt_swc_write(ctx, tree, path, header)) || (st = tt_job_add_file(job, path)))
            return st;
    }
    return TT_OK;
}

/* The surface voxelised on the CT's grid: labelmap.nii.gz and
 * labelmap-seg.dcm (only with a volume: a centerline input has no grid). */
static tt_status write_labelmaps(tt_context *ctx, const tt_params *p, tt_job *job,
                                 const tt_mesh *m, const char *dir)
{
    tt_volume *vol = tt_job_volume(job);
    int nii = tt_params_bool(p, "labelmap"), seg = tt_params_bool(p, "labelmap-seg");
    if (!vol->data || !(nii || seg))
        return TT_OK;
    uint8_t *mask = NULL;
    size_t inside = 0;
    char path[4096];
    tt_status st = tt_surface_labelmap(ctx, m, vol, &mask, &inside);
    if (!st)
        st = tt_job_fact(job, "labelmap_voxels", (double)inside);
    if (!st && nii && !(st = join(ctx, path, sizeof path, dir, TT_OUT_LABELMAP)) &&
        !(st = tt_labelmap_write(ctx, vol, mask, path)))
        st = tt_job_add_file(job, path);
    if (!st && seg && !(st = join(ctx, path, sizeof path, dir, TT_OUT_LABELMAP_SEG))) {
        tt_seg_options so;
        tt_seg_options_default(&so);
        so.reproducible_uids = tt_params_bool(p, "reproducible");
        so.series_description = "tubetree vessel labelmap";
        so.series_number = 9002;
        if (!(st = tt_write_labelmap_segmentation(ctx, vol, mask, vol->meta, &so, path)))
            st = tt_job_add_file(job, path);
    }
    tt_free(ctx, mask);
    return st;
}

/* The standard set of a run, into the job's output directory. */
static tt_status write_outdir(tt_context *ctx, const tt_params *p, tt_job *job, const tt_mesh *m,
                              const tt_export_options *opt, const char *dir)
{
    char path[4096];
    tt_status st;
    if ((st = join(ctx, path, sizeof path, dir, TT_OUT_SURFACE_VTP)) ||
        (st = write_mesh(ctx, job, m, path, opt)) || (st = tt_job_progress(ctx, job, 0.5)))
        return st;
    if ((st = join(ctx, path, sizeof path, dir, TT_OUT_SURFACE_STL)) ||
        (st = write_mesh(ctx, job, m, path, opt)) || (st = tt_job_progress(ctx, job, 0.6)))
        return st;
    tt_volume *vol = tt_job_volume(job);
    if (tt_job_tree(job) && (st = write_centerlines(ctx, p, job, vol, opt, dir)))
        return st;
    if ((st = tt_job_progress(ctx, job, 0.7)))
        return st;
    if (tt_params_bool(p, "seg")) {
        tt_seg_options so;
        tt_seg_options_default(&so);
        so.reproducible_uids = tt_params_bool(p, "reproducible");
        if ((st = join(ctx, path, sizeof path, dir, TT_OUT_SEGMENTATION)) ||
            (st = tt_write_surface_segmentation(ctx, m, vol->data ? vol->meta : NULL, &so, path)) ||
            (st = tt_job_add_file(job, path)))
            return st;
    }
    if ((st = tt_job_progress(ctx, job, 0.8)) || (st = write_labelmaps(ctx, p, job, m, dir)) ||
        (st = tt_job_progress(ctx, job, 0.85)))
        return st;
    if (tt_params_bool(p, "preview")) {
        if ((st = join(ctx, path, sizeof path, dir, TT_OUT_PREVIEW)) ||
            (st = tt_render_preview(ctx, vol->data ? vol : NULL, m, NULL, path)) ||
            (st = tt_job_add_file(job, path)))
            return st;
    }
    return TT_OK;
}

static tt_status run(tt_context *ctx, const tt_params *p, tt_job *job)
{
    const tt_mesh *m = tt_job_final_mesh(job);
    if (!m)
        return tt_error(ctx, TT_ERR_INTERNAL, "export: the job holds no mesh");
    tt_check_options co = {tt_params_bool(p, "self-intersections")};
    tt_mesh_report rep;
    tt_status st = tt_mesh_check(ctx, m, &co, &rep);
    if (st)
        return st;
    tt_job_set_check(job, &rep);
    tt_job_fact(job, "manifold", rep.manifold);
    tt_job_fact(job, "oriented", rep.oriented);
    tt_job_fact(job, "closed", rep.closed);
    tt_job_fact(job, "boundary_loops", (double)rep.boundary_loops);
    if (rep.self_intersections_checked)
        tt_job_fact(job, "self_intersections", (double)rep.self_intersections);
    if (!rep.oriented)
        tt_warn(ctx, "export: the surface is not a consistently oriented 2-manifold "
                     "(%zu non-manifold edges, %zu misoriented edges, %zu non-manifold vertices)",
                rep.nonmanifold_edges, rep.misoriented_edges, rep.nonmanifold_vertices);
    if (rep.self_intersections_checked && rep.self_intersections)
        tt_warn(ctx, "export: the surface has %zu self-intersecting face pairs",
                rep.self_intersections);
    if ((st = tt_job_progress(ctx, job, 0.3)))
        return st;
    tt_export_options opt;
    export_options(p, &opt);
    if (tt_job_output(job) && (st = write_mesh(ctx, job, m, tt_job_output(job), &opt)))
        return st;
    if (tt_job_outdir(job))
        return write_outdir(ctx, p, job, m, &opt, tt_job_outdir(job));
    return TT_OK;
}

const tt_stage tt_stage_export = {"export", "check the surface and write the output files",
                                  TT_KIND_MESH, TT_KIND_PATH, params, run};
