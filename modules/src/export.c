/* tt_export_mesh / tt_import_mesh: one entry point for every mesh format.
 * The space conversion (RAS negates x and y: a 180° turn about z, so faces
 * keep their orientation) and the quad split happen here, in C; the writers
 * (vtk_io.cxx for VTK formats, stl.c for binary STL, gltf.c for .glb, mesher's
 * tt_mesh_write for .obj/.ply) only write what they are given. */
#include "tubetree/modules.h"

#include "gltf.h"
#include "stl.h"
#include "vtk_io.h"
#include "vtk_isolated.h"

#include <ctype.h>
#include <stdio.h>
#include <string.h>

typedef enum { FMT_VTP, FMT_VTK, FMT_STL, FMT_OBJ, FMT_PLY, FMT_GLB, FMT_UNKNOWN } fmt;

static fmt format_of(const char *path)
{
    const char *dot = strrchr(path, '.');
    const char *slash = strrchr(path, '/');
    if (!dot || (slash && dot < slash))
        return FMT_UNKNOWN;
    char ext[8] = "";
    size_t n = strlen(dot + 1);
    if (n >= sizeof ext)
        return FMT_UNKNOWN;
    for (size_t i = 0; i < n && i + 1 < sizeof ext; i++)
        ext[i] = (char)tolower((unsigned char)dot[1 + i]);
    static const char *names[] = {"vtp", "vtk", "stl", "obj", "ply", "glb"};
    for (int i = 0; i < 6; i++)
        if (strcmp(ext, names[i]) == 0)
            return (fmt)i;
    return FMT_UNKNOWN;
}

void tt_export_options_default(tt_export_options *opt)
{
    memset(opt, 0, sizeof *opt);
    opt->space = "LPS";
    opt->vtk_version = 42;
}

/* A copy of `in` with x and y negated (points and normals). */
static tt_status to_ras(tt_context *ctx, const tt_mesh *in, tt_mesh *out)
{
    tt_status st = tt_mesh_reserve(ctx, out, in->point_count, in->face_count, in->face_size,
                                   in->normals != NULL, in->face_segment != NULL);
    if (st)
        return st;
    for (size_t i = 0; i < in->point_count; i++) {
        out->points[3 * i] = -in->points[3 * i];
        out->points[3 * i + 1] = -in->points[3 * i + 1];
        out->points[3 * i + 2] = in->points[3 * i + 2];
        if (in->normals) {
            out->normals[3 * i] = -in->normals[3 * i];
            out->normals[3 * i + 1] = -in->normals[3 * i + 1];
            out->normals[3 * i + 2] = in->normals[3 * i + 2];
        }
    }
    memcpy(out->faces, in->faces, (size_t)in->face_size * in->face_count * sizeof *in->faces);
    if (in->face_segment)
        memcpy(out->face_segment, in->face_segment, in->face_count * sizeof *in->face_segment);
    out->point_count = in->point_count;
    out->face_count = in->face_count;
    return TT_OK;
}

tt_status tt_export_mesh(tt_context *ctx, const tt_mesh *mesh, const char *path,
                         const tt_export_options *opt_in)
{
    tt_export_options opt;
    if (opt_in)
        opt = *opt_in;
    else
        tt_export_options_default(&opt);
    if (!mesh || !path)
        return tt_error(ctx, TT_ERR_USAGE, "tt_export_mesh: mesh and path are required");
    const char *space = opt.space ? opt.space : "LPS";
    int ras;
    if (strcmp(space, "LPS") == 0 || strcmp(space, "lps") == 0)
        ras = 0, space = "LPS";
    else if (strcmp(space, "RAS") == 0 || strcmp(space, "ras") == 0)
        ras = 1, space = "RAS";
    else
        return tt_error(ctx, TT_ERR_USAGE, "tt_export_mesh: %s: space \"%s\" is not LPS or RAS",
                        path, space);
    fmt f = format_of(path);
    if (f == FMT_UNKNOWN)
        return tt_error(ctx, TT_ERR_USAGE,
                        "tt_export_mesh: %s: unknown extension (use .vtp .vtk .stl .obj .ply .glb)", path);
    if (mesh->point_count == 0 || mesh->face_count == 0)
        return tt_error(ctx, TT_ERR_INVALID, "tt_export_mesh: %s: the mesh is empty", path);
    if (f == FMT_GLB && ras) {
        tt_warn(ctx, "%s: glTF has its own frame (metres, +Y up): --space RAS does not apply", path);
        ras = 0;
    }

    tt_mesh spaced, split;
    tt_mesh_init(&spaced);
    tt_mesh_init(&split);
    const tt_mesh *m = mesh;
    tt_status st = TT_OK;
    if (ras) {
        st = to_ras(ctx, mesh, &spaced);
        m = &spaced;
    }
    int need_tri = f == FMT_STL || f == FMT_GLB || (opt.triangles && f != FMT_OBJ && f != FMT_PLY);
    if (!st && need_tri && m->face_size == 4) {
        st = tt_mesh_triangulate(ctx, m, &split);
        m = &split;
    }
    char header[160];
    snprintf(header, sizeof header, "tubetree %s SPACE=%s%s%s", TT_VERSION_STRING, space,
             opt.comment ? " " : "", opt.comment ? opt.comment : "");
    if (!st) {
        switch (f) {
        case FMT_VTP:
            st = tt_vtk_write(ctx, m, path, TT_VTK_XML, space, header, opt.ascii);
            break;
        case FMT_VTK:
            st = tt_vtk_write(ctx, m, path, opt.vtk_version == 51 ? TT_VTK_LEGACY51 : TT_VTK_LEGACY,
                              space, header, opt.ascii);
            break;
        case FMT_STL:
            st = tt_stl_write(ctx, m, path, header);
            break;
        case FMT_OBJ:
        case FMT_PLY: {
            tt_write_options wo;
            memset(&wo, 0, sizeof wo);
            wo.ascii = opt.ascii;
            wo.triangles = opt.triangles;
            wo.space = space;
            wo.comment = opt.comment;
            st = tt_mesh_write(ctx, m, path, &wo);
            break;
        }
        case FMT_GLB:
            st = tt_gltf_write(ctx, m, path, opt.comment);
            break;
        default:
            st = tt_error(ctx, TT_ERR_INTERNAL, "tt_export_mesh: format %d", (int)f);
        }
    }
    tt_mesh_free(&split);
    tt_mesh_free(&spaced);
    return st;
}

/* "SPACE=XXX" within the first 4 KiB of a text header (OBJ/PLY comments). */
static void scan_space(const char *path, char *space)
{
    char buf[4097];
    FILE *f = fopen(path, "rb");
    if (!f)
        return;
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    fclose(f);
    buf[n] = '\0';
    for (size_t i = 0; i + 6 < n; i++) {
        if (memcmp(buf + i, "SPACE=", 6) == 0) {
            size_t k = 0;
            while (k < 7 && i + 6 + k < n && buf[i + 6 + k] >= 'A' && buf[i + 6 + k] <= 'Z')
                k++;
            memcpy(space, buf + i + 6, k);
            space[k] = '\0';
            return;
        }
    }
}

tt_status tt_import_mesh(tt_context *ctx, const char *path, tt_mesh *out, char *space)
{
    char found[8] = "";
    tt_status st;
    switch (format_of(path)) {
    case FMT_VTP:
        st = tt_vtk_read_guarded_(ctx, path, TT_VTK_XML, out, found);
        break;
    case FMT_VTK:
        st = tt_vtk_read_guarded_(ctx, path, TT_VTK_LEGACY, out, found);
        break;
    case FMT_STL:
        st = tt_vtk_read_guarded_(ctx, path, TT_VTK_STL, out, found);
        if (!st)
            st = tt_stl_weld(ctx, out);
        break;
    case FMT_OBJ:
    case FMT_PLY:
        st = tt_mesh_read(ctx, path, out);
        if (!st)
            scan_space(path, found);
        break;
    case FMT_GLB:
        st = tt_gltf_read(ctx, path, out);
        if (!st)
            strcpy(found, "LPS"); /* converted back from the glTF frame */
        break;
    default:
        return tt_error(ctx, TT_ERR_USAGE,
                        "tt_import_mesh: %s: unknown extension (use .vtp .vtk .stl .obj .ply .glb)", path);
    }
    if (!st && space)
        memcpy(space, found, sizeof found);
    return st;
}
