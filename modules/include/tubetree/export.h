/*
 * tubetree export — mesh export: .vtp .vtk .stl .obj .ply .glb, and reading them back.
 * Part of modules.h (the third floor); same conventions as mesher.h.
 */
#ifndef TUBETREE_EXPORT_H
#define TUBETREE_EXPORT_H

#include "tubetree/mesher.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ======================================================================== */
/* Mesh export.  Coordinates are LPS mm inside tubetree; the    */
/* space option converts at the file.  Every file names its space.          */
/*   .vtp  VTK XML PolyData (vtkXMLPolyDataWriter, binary), point normals,  */
/*         field-data string array SPACE = "LPS"/"RAS"                      */
/*   .vtk  legacy VTK (vtkPolyDataWriter), header line "... SPACE=LPS"      */
/*   .stl  binary STL, triangles, 80-byte header "... SPACE=LPS"            */
/*   .obj .ply  tt_mesh_write (comment "SPACE=LPS"); quads unless triangles */
/*   .glb  glTF 2.0 binary: triangles, metres, +Y up.  Fixed transform from  */
/*         LPS mm (the space option does not apply; the patient faces +Z):   */
/*            gx = x/1000, gy = z/1000, gz = -y/1000   (a rotation, det +1)  */
/*         inverse:  x = 1000 gx, y = -1000 gz, z = 1000 gy.                 */
/*         asset.extras.tubetree records it.                                 */
/* ======================================================================== */
typedef struct tt_export_options {
    const char *space;  /* "LPS" (default when NULL) or "RAS": RAS negates x and y */
    int triangles;      /* split quads (.vtp .vtk .obj .ply); .stl/.glb always triangles */
    int ascii;          /* .ply / .vtk / .vtp as text (default binary) */
    const char *comment;/* extra header comment or NULL */
    int vtk_version;    /* legacy .vtk: 42 = "DataFile Version 4.2" (default), 51 = 5.1 */
} tt_export_options;

void tt_export_options_default(tt_export_options *opt);
/* Dispatch by the extension of path (case-insensitive).  Written to a
 * temporary name and renamed into place.  opt may be NULL. */
tt_status tt_export_mesh(tt_context *ctx, const tt_mesh *mesh, const char *path,
                         const tt_export_options *opt);
/* Read a mesh file back (.vtp .vtk .stl via VTK's readers, .obj .ply via
 * tt_mesh_read, .glb written by tt_export_mesh, converted back to LPS mm).
 * Coordinates are returned as stored (no space conversion); space (may be
 * NULL, >= 8 bytes) receives the space the file declares, "" if none.
 * STL points are merged by exact position. */
tt_status tt_import_mesh(tt_context *ctx, const char *path, tt_mesh *out, char *space);

#ifdef __cplusplus
}
#endif
#endif /* TUBETREE_EXPORT_H */
