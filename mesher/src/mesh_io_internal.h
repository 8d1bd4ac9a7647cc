/* Private to mesher/: what the OBJ and PLY readers and writers share
 * (mesh_io.c): a buffered writer over tt_output, float formatting, and a
 * polygon collector that turns what a file holds into a tt_mesh. */
#ifndef TT_MESH_IO_INTERNAL_H
#define TT_MESH_IO_INTERNAL_H

#include "tubetree/mesher.h"

#include <stdint.h>
#include <stdio.h>

/* ---- writing: large blocks through fwrite ---------------------------------- */
typedef struct tt_wbuf {
    tt_context *ctx;
    tt_output out;
    unsigned char *buf;
    size_t len, cap;
    uint64_t total, limit; /* bytes written so far, TT_LIMIT_OUTPUT_BYTES */
    tt_status st;          /* first error */
} tt_wbuf;

tt_status tt_wbuf_open_(tt_context *ctx, const char *path, tt_wbuf *w);
/* Room for n more bytes at the end of the buffer (flushes first if needed);
 * NULL after an error.  n <= 4096.  Advance with w->len += written. */
unsigned char *tt_wbuf_room_(tt_wbuf *w, size_t n);
void tt_wbuf_put_(tt_wbuf *w, const void *p, size_t n);
void tt_wbuf_str_(tt_wbuf *w, const char *s);
/* Flush, check, rename into place; on any earlier error remove the temporary file. */
tt_status tt_wbuf_finish_(tt_wbuf *w);
void tt_wbuf_abort_(tt_wbuf *w);

/* Shortest decimal (at most 9 significant digits) that reads back as the
 * float f; returns its length.  buf needs 32 bytes. */
int tt_format_float_(char *buf, float f);
/* Decimal digits of v; returns the length.  buf needs 24 bytes. */
int tt_format_uint_(char *buf, uint64_t v);

/* Header comment lines shared by both formats: "SPACE=LPS", the user comment
 * (one line per '\n'-separated part), the version.  Calls line(user, text)
 * for each. */
void tt_mesh_comments_(const tt_write_options *opt, void (*line)(void *user, const char *text,
                                                                  size_t len),
                       void *user);

tt_status tt_obj_write_(tt_context *ctx, const tt_mesh *mesh, const char *path,
                        const tt_write_options *opt);
tt_status tt_ply_write_(tt_context *ctx, const tt_mesh *mesh, const char *path,
                        const tt_write_options *opt);

/* ---- reading: collect points and polygons, then make a tt_mesh ------------- */
typedef struct tt_mesh_builder {
    tt_context *ctx;
    const char *name;
    double *points;   /* [3 * npoints] */
    float *normals;   /* [3 * npoints] when has_normals (set before the first point) */
    size_t npoints, cap_points, cap_normals;
    uint32_t *idx;    /* all polygon corners, in order */
    size_t nidx, cap_idx;
    uint32_t *sizes;  /* corners per polygon */
    size_t npoly, cap_poly;
    size_t ntri_equiv; /* triangles after fan triangulation */
    int has_normals;
} tt_mesh_builder;

void tt_builder_init_(tt_mesh_builder *b, tt_context *ctx, const char *name);
void tt_builder_free_(tt_mesh_builder *b);
/* Capacity hints (declared counts that have already been checked against the file size). */
tt_status tt_builder_reserve_(tt_mesh_builder *b, size_t points, size_t corners, size_t polys);
/* Append a point; what/num name it in messages ("line", 12 / "vertex", 7). */
tt_status tt_builder_point_(tt_mesh_builder *b, const double xyz[3], const float *normal,
                            const char *what, uint64_t num);
/* Append a polygon of n >= 3 corners (0-based indices, checked at the end). */
tt_status tt_builder_polygon_(tt_mesh_builder *b, const uint32_t *idx, size_t n,
                              const char *what, uint64_t num);
/* Check indices, pick the face size (triangulating if mixed) and move into
 * mesh (which is freed first).  The builder is left empty. */
tt_status tt_builder_finish_(tt_mesh_builder *b, tt_mesh *mesh);

tt_status tt_obj_read_(tt_context *ctx, const char *path, tt_mesh *mesh);
tt_status tt_ply_read_(tt_context *ctx, const char *path, tt_mesh *mesh);

#endif
