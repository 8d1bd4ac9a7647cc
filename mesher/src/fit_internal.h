/* Private to mesher/: the pieces of the radius-exact fit (tubetree/fit.h),
 * one file per stage: fidelity.c (the measure), fit_hold.c (the per-vertex
 * moves, fold tests, halving, the guard and regrowing), fit_project.c (the
 * ray, the projection rounds with smoothing between, the end-of-fit fold
 * repair) and fit.c (weights and limits, the order of the stages). */
#ifndef TT_FIT_INTERNAL_H
#define TT_FIT_INTERNAL_H

#include "tubetree/fit.h"

#include "selfint.h"

#include <math.h>

#define FIT_GATHER_MAX 256 /* cones gathered per vertex; more: full queries */
#define FIT_HALVINGS 6     /* halvings of a move before the vertex stays put */
#define FIT_EXTRA_ROUNDS 4 /* relaxation rounds beyond fit_relax while folds appear */
#define FIT_PAIR_PASSES 3  /* tests for new intersecting pairs during the relaxation */
#define FIT_FOLD_TURN -0.85 /* cosine: a face's normal turned more than 148 degrees */
#define FIT_SPAN_PULL 0.75  /* a spanning vertex's step towards its neighbours' centroid */
#define FIT_REPAIR_ROUNDS 8 /* rounds of the end-of-fit fold repair before halving */
#define FIT_REPAIR_PULL 0.75 /* its step towards the neighbours' centroid */
#define FIT_REPAIR_TRIES 3  /* projections tried: all the way, half, a quarter */
#define FIT_REGROW_PASSES 8 /* passes that double held-back moves again */

static inline int fit_is_joint(const tt_ideal_info *info, double zone)
{
    return isfinite(info->joint_distance) && info->joint_distance < zone * info->joint_radius;
}

/* ---- fidelity.c: relative distances of vertices in tube/joint bins ------ */

typedef struct {
    float *tube, *joint;
    size_t nt, nj;
    double tube_signed, tube_max, joint_max;
} fit_bins;

tt_status fit_bins_init(tt_context *ctx, fit_bins *b, size_t n);
void fit_bins_add(fit_bins *b, double d, const tt_ideal_info *info, double zone);
void fit_bins_finish(fit_bins *b, tt_fidelity *f);
void fit_bins_free(tt_context *ctx, fit_bins *b);

/* ---- fit_hold.c: per-vertex moves, halved where they fold or intersect -- */

typedef struct {
    tt_mesh *m;
    double *p0;        /* points before the fit */
    double *p1;        /* points after the relaxation: the full moves */
    uint8_t *halved;   /* halvings applied; FIT_HALVINGS = not moved */
    size_t *vf_start;  /* vertex -> faces (CSR) */
    uint32_t *vf;
    double *fn;        /* face normals before the fit [3 * faces] (2 x vector area) */
    double *fc;        /* face normals now, kept current by fit_refresh() [3 * faces] */
    uint8_t *fold0;    /* faces folded before the fit (by folded_at) */
} fit_moves;

tt_status fit_moves_init(tt_context *ctx, fit_moves *mv, tt_mesh *m);
void fit_moves_free(tt_context *ctx, fit_moves *mv);
/* 2 x the vector area of the corner k of face q (fs corners). */
void fit_corner(const double *pts, const uint32_t *q, unsigned fs, unsigned k, double c[3]);
void fit_refresh_around(fit_moves *mv, size_t v);
void fit_refresh(fit_moves *mv, const uint32_t *list, size_t n);
int fit_folded(const fit_moves *mv, size_t f);
int fit_folds_around(const fit_moves *mv, size_t v);
void fit_mark_near(const fit_moves *mv, size_t v, uint8_t *dirty);
size_t fit_unfold(fit_moves *mv, uint8_t *check, uint8_t *scratch, uint8_t *touched);
tt_status fit_regrow(tt_context *ctx, fit_moves *mv, const tt_selfint_delta *idx, size_t *grown);
tt_status fit_guard(tt_context *ctx, fit_moves *mv, size_t *repairs, size_t *left, size_t *grown);

/* ---- fit_project.c: the relaxation and the end-of-fit fold repair ------- */

/* active[v]: 0 stays, 1 relaxing (joint region: closest point, smoothed
 * tangentially), 2 spanning (smoothed in full), 3 tube (along the normal,
 * round 0 only). */
typedef struct {
    size_t *start; /* vertex -> gathered cones (CSR); full[v]: use the index */
    uint32_t *ids;
    uint8_t *full, *active, *boundary;
    double *limit, *weight;
    size_t *nb_start; /* vertex -> edge neighbours (CSR) */
    uint32_t *nb;
} fit_relax;

void fit_relax_free(tt_context *ctx, fit_relax *rx);
tt_status fit_neighbours(tt_context *ctx, const tt_mesh *m, fit_relax *rx);
double fit_eval_at(const tt_ideal *ideal, const fit_relax *rx, size_t v, const double q[3]);
double fit_eval_at_info(const tt_ideal *ideal, const fit_relax *rx, size_t v, const double q[3],
                        tt_ideal_info *info);
void fit_project(const tt_ideal *ideal, const fit_relax *rx, tt_mesh *m, const double *p0,
                 const tt_fit_options *opt, int round, size_t unreached[2]);
void fit_smooth(const fit_relax *rx, tt_mesh *m, const double *p0, double *tmp);
size_t fit_joint_faces(const fit_moves *mv, const fit_relax *rx, uint32_t *jf);
void fit_local_normals(fit_moves *mv, const fit_relax *rx, const uint32_t *jf, size_t njf);
tt_status fit_span_new_pairs(tt_context *ctx, fit_moves *mv, fit_relax *rx, size_t *fresh);
size_t fit_repair_folds(const tt_ideal *ideal, fit_moves *mv, const fit_relax *rx, uint8_t *dirty,
                        uint8_t *set, uint32_t *list, double *tmp);

#endif
