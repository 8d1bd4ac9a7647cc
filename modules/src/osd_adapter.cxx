// Thin adapter over OpenSubdiv Far (see osd_adapter.h).  Follows the Far
// tutorials (far_tutorial_0 "basic uniform refinement" and the limit
// tutorial): TopologyDescriptor -> TopologyRefinerFactory::Create ->
// RefineUniform -> PrimvarRefiner::Interpolate per level -> Limit.
#include "osd_adapter.h"

#include <opensubdiv/far/error.h>
#include <opensubdiv/far/primvarRefiner.h>
#include <opensubdiv/far/topologyDescriptor.h>
#include <opensubdiv/far/topologyRefinerFactory.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <new>
#include <vector>

using namespace OpenSubdiv;

namespace {

// Primvar element with the interface PrimvarRefiner expects.
struct Vec3 {
    double p[3];
    void Clear(void * = nullptr) { p[0] = p[1] = p[2] = 0.0; }
    void AddWithWeight(Vec3 const &s, double w)
    {
        p[0] += w * s.p[0];
        p[1] += w * s.p[1];
        p[2] += w * s.p[2];
    }
};

// Far reports errors through a process-wide callback; keep the last message
// per thread so concurrent contexts do not mix them up.
thread_local char osd_message[256];
void on_osd_error(Far::ErrorType, const char *message)
{
    std::snprintf(osd_message, sizeof osd_message, "%s", message ? message : "?");
}

} // namespace

extern "C" tt_status tt_osd_refine(tt_context *ctx, const tt_mesh *base, int level, int limit,
                                   tt_mesh *out)
{
    if (level < 0 || level > 10)
        return tt_error(ctx, TT_ERR_USAGE, "osd_adapter: subdivision level %d outside 0..10", level);
    if (!base || !out || base == out)
        return tt_error(ctx, TT_ERR_USAGE, "osd_adapter: need distinct base and output meshes");
    if (base->face_count == 0 || base->point_count == 0)
        return tt_error(ctx, TT_ERR_INVALID, "osd_adapter: the base mesh is empty");
    if (base->face_size != 3 && base->face_size != 4)
        return tt_error(ctx, TT_ERR_USAGE, "osd_adapter: face size %u unsupported", base->face_size);
    // Estimate before refining: quads x4 per level, triangles x3 then x4.
    double estimate = (double)base->face_count * (base->face_size == 3 && level > 0 ? 0.75 : 1.0) *
                      std::pow(4.0, level);
    if (estimate > (double)tt_context_limit(ctx, TT_LIMIT_MESH_FACES))
        return tt_error(ctx, TT_ERR_LIMIT,
                        "osd_adapter: level %d of %zu faces gives %.0f faces, over the limit of %llu",
                        level, base->face_count, estimate,
                        (unsigned long long)tt_context_limit(ctx, TT_LIMIT_MESH_FACES));
    if (base->face_count > (size_t)INT32_MAX || base->point_count > (size_t)INT32_MAX)
        return tt_error(ctx, TT_ERR_LIMIT, "osd_adapter: base mesh exceeds 32-bit indices");

    osd_message[0] = '\0';
    Far::SetErrorCallback(on_osd_error);
    Far::TopologyRefiner *refiner = nullptr;
    tt_status st = TT_OK;
    try {
        std::vector<int> counts(base->face_count, (int)base->face_size);
        Far::TopologyDescriptor desc;
        desc.numVertices = (int)base->point_count;
        desc.numFaces = (int)base->face_count;
        desc.numVertsPerFace = counts.data();
        static_assert(sizeof(Far::Index) == sizeof(uint32_t), "index size");
        desc.vertIndicesPerFace = reinterpret_cast<const Far::Index *>(base->faces);

        Sdc::Options sdc;
        sdc.SetVtxBoundaryInterpolation(Sdc::Options::VTX_BOUNDARY_EDGE_ONLY);
        using Factory = Far::TopologyRefinerFactory<Far::TopologyDescriptor>;
        refiner = Factory::Create(desc, Factory::Options(Sdc::SCHEME_CATMARK, sdc));
        if (!refiner)
            return tt_error(ctx, TT_ERR_MESH, "osd_adapter: OpenSubdiv refused the base mesh: %s",
                            osd_message[0] ? osd_message : "invalid topology");
        if (level > 0) {
            Far::TopologyRefiner::UniformOptions uo(level);
            uo.fullTopologyInLastLevel = limit ? 1 : 0; // Limit() needs it
            refiner->RefineUniform(uo);
        }
        Far::TopologyLevel const &last = refiner->GetLevel(level);
        size_t nv = (size_t)last.GetNumVertices(), nf = (size_t)last.GetNumFaces();

        tt_mesh_free(out);
        st = tt_mesh_reserve(ctx, out, nv, nf, level > 0 ? 4u : base->face_size, 1,
                             base->face_segment != nullptr);
        if (st) {
            delete refiner;
            return st;
        }

        // Positions: ping-pong through two buffers; the last level is
        // interpolated straight into out->points (no copy, no extra buffer).
        Far::PrimvarRefinerReal<double> primvar(*refiner);
        static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 layout");
        Vec3 *final_pos = reinterpret_cast<Vec3 *>(out->points);
        std::vector<Vec3> a, b;
        if (level == 0) {
            std::memcpy(final_pos, base->points, nv * sizeof(Vec3));
        } else {
            const Vec3 *src = reinterpret_cast<const Vec3 *>(base->points);
            for (int l = 1; l <= level; l++) {
                Vec3 *dst = final_pos;
                if (l < level) {
                    b.resize((size_t)refiner->GetLevel(l).GetNumVertices());
                    dst = b.data();
                }
                primvar.Interpolate(l, src, dst);
                if (l < level) {
                    a.swap(b);
                    src = a.data();
                }
            }
        }
        std::vector<Vec3>().swap(a);
        std::vector<Vec3>().swap(b);
        if (limit) {
            std::vector<Vec3> src(final_pos, final_pos + nv), t1(nv), t2(nv);
            Vec3 *ps = src.data(), *p1 = t1.data(), *p2 = t2.data();
            primvar.Limit(ps, final_pos, p1, p2);
            if (osd_message[0]) {
                delete refiner;
                tt_mesh_free(out);
                return tt_error(ctx, TT_ERR_INTERNAL, "osd_adapter: limit projection failed: %s",
                                osd_message);
            }
            for (size_t i = 0; i < nv; i++) {
                const double *u = t1[i].p, *v = t2[i].p;
                double n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
                               u[0] * v[1] - u[1] * v[0]};
                double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
                double s = len > 0.0 ? 1.0 / len : 0.0; // 0: caller derives it from faces
                for (int k = 0; k < 3; k++)
                    out->normals[3 * i + k] = (float)(n[k] * s);
            }
        }
        out->point_count = nv;

        // Faces of the last level, and the face -> base-face segment map.
        unsigned fs = out->face_size;
        for (size_t f = 0; f < nf; f++) {
            Far::ConstIndexArray fv = last.GetFaceVertices((Far::Index)f);
            if ((unsigned)fv.size() != fs) {
                delete refiner;
                tt_mesh_free(out);
                return tt_error(ctx, TT_ERR_INTERNAL, "osd_adapter: face %zu has %d vertices", f,
                                fv.size());
            }
            for (unsigned k = 0; k < fs; k++)
                out->faces[fs * f + k] = (uint32_t)fv[(int)k];
        }
        out->face_count = nf;
        if (base->face_segment) {
            if (level == 0)
                std::memcpy(out->face_segment, base->face_segment, nf * sizeof(int32_t));
            const int32_t *src = base->face_segment;
            std::vector<int32_t> s, t;
            for (int l = 1; l <= level; l++) {
                int32_t *dst = out->face_segment;
                if (l < level) {
                    t.resize((size_t)refiner->GetLevel(l).GetNumFaces());
                    dst = t.data();
                }
                primvar.InterpolateFaceUniform(l, src, dst);
                if (l < level) {
                    s.swap(t);
                    src = s.data();
                }
            }
        }
    } catch (std::bad_alloc const &) {
        st = tt_error(ctx, TT_ERR_NOMEM, "osd_adapter: out of memory refining %zu faces to level %d",
                      base->face_count, level);
        tt_mesh_free(out);
    } catch (...) {
        st = tt_error(ctx, TT_ERR_INTERNAL, "osd_adapter: OpenSubdiv threw refining %zu faces",
                      base->face_count);
        tt_mesh_free(out);
    }
    delete refiner;
    return st;
}
