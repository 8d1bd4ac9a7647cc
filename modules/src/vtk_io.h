/*
 * Thin adapter over VTK 9.1's own mesh writers and readers (C++ inside, C
 * outside): vtkXMLPolyDataWriter/Reader (.vtp), vtkPolyDataWriter/Reader
 * (legacy .vtk), vtkSTLWriter/Reader (binary .stl).  No geometry here: the
 * caller (export.c) converts the space and splits quads first.
 */
#ifndef TT_VTK_IO_H
#define TT_VTK_IO_H

#include "tubetree/mesher.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum tt_vtk_format {
    TT_VTK_XML = 0,    /* .vtp */
    TT_VTK_LEGACY = 1, /* .vtk, "DataFile Version 4.2" (what most readers take) */
    TT_VTK_LEGACY51 = 3, /* .vtk, "DataFile Version 5.1" (VTK 9 only; offsets + connectivity) */
    TT_VTK_STL = 2     /* .stl, binary, triangles only */
} tt_vtk_format;

/* Writes mesh (points, faces, normals as point data "Normals" if set,
 * face_segment as cell data "SegmentId" if set) through a temporary name.
 * space ("LPS"/"RAS") goes to the field-data string array SPACE (.vtp .vtk),
 * and `header` (one line, e.g. "tubetree 0.1.0 SPACE=LPS") to the legacy
 * header or the 80-byte STL header (truncated to 80 bytes). */
tt_status tt_vtk_write(tt_context *ctx, const tt_mesh *mesh, const char *path,
                       tt_vtk_format format, const char *space, const char *header, int ascii);

/* Reads a file written by any VTK-compatible tool: polygons of 3 or 4
 * vertices (all one size), normals if present.  space (>= 8 bytes, may be
 * NULL) receives the value after "SPACE=" in the header (.vtk .stl) or the
 * SPACE field-data array (.vtp, .vtk), "" if none.  STL points are merged. */
tt_status tt_vtk_read(tt_context *ctx, const char *path, tt_vtk_format format, tt_mesh *out,
                      char *space);

#ifdef __cplusplus
}
#endif
#endif
