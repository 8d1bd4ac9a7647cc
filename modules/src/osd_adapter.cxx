// Thin adapter over OpenSubdiv Far (see osd_adapter.h).  Follows the Far
// tutorials (far_tutorial_0 "basic uniform refinement" and the limit
// tutorial): TopologyDescriptor -> TopologyRefinerFactory::Create ->
// RefineUniform -> PrimvarRefiner::Interpolate per level -> Limit.
//
// Memory is the cost at 10^6 base quads (16 M output quads at level 2): Far's
// tables are ~150 bytes per output quad, so the order of allocations below
// keeps our own arrays out of Far's peak where it can:
//   - the last level is refined without full topology unless Limit needs it;
//   - intermediate levels go through two scratch buffers (not zeroed), the
//     last level straight into out->points (or, with limit, into a scratch
//     buffer that Limit reads and out->points receives);
//   - faces are copied in one block, then the refiner is deleted before the
//     normals (limit only) are allocated; the caller adds face_segment and
//     face normals after this returns, when Far's memory is free again.
#include "osd_adapter.h"

#include <opensubdiv/far/error.h>
#include <opensubdiv/far/primvarRefiner.h>
#include <opensubdiv/far/topologyDescriptor.h>
#include <opensubdiv/far/topologyRefinerFactory.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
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
static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 layout");
static_assert(sizeof(Far::Index) == sizeof(uint32_t), "index size");

// Far reports errors through a process-wide callback; keep the last message
// per thread so concurrent contexts do not mix them up.
thread_local char osd_message[256];
void on_osd_error(Far::ErrorType, const char *message)
{
    std::snprintf(osd_message, sizeof osd_message, "%s", message ? message : "?");
}

// Scratch array of Vec3 from the context's allocator, uninitialised (every
// element is written by Interpolate/Limit before it is read), freed on scope
// exit so an exception from Far leaks nothing.
struct Scratch {
    tt_context *ctx;
    Vec3 *v = nullptr;
    explicit Scratch(tt_context *c) : ctx(c) {}
    Scratch(Scratch const &) = delete;
    Scratch &operator=(Scratch const &) = delete;
    ~Scratch() { release(); }
    void release()
    {
        tt_free(ctx, v);
        v = nullptr;
    }
    bool alloc(size_t n)
    {
        release();
        v = n ? static_cast<Vec3 *>(tt_alloc(ctx, n * sizeof(Vec3))) : nullptr;
        return v != nullptr || n == 0;
    }
};

using Refiner = std::unique_ptr<Far::TopologyRefiner>;

tt_status no_memory(tt_context *ctx, const tt_mesh *base, int level)
{
    return tt_error(ctx, TT_ERR_NOMEM, "osd_adapter: out of memory refining %zu faces to level %d",
                    base->face_count, level);
}

// The children of parent face p are child faces [first(p), first(p) + n(p))
// in Far's uniform refinement (QuadRefinement numbers child faces by the
// parent's face-vertex offsets).  tt_subdivide relies on it for face_segment:
// check it on a sample of every level rather than trust it silently.
bool parent_major(Far::TopologyRefiner const &r, int level, unsigned base_face_size)
{
    for (int l = 1; l <= level; l++) {
        Far::TopologyLevel const &child = r.GetLevel(l);
        unsigned per = l == 1 ? base_face_size : 4u;
        int nf = child.GetNumFaces();
        int step = nf > 4096 ? nf / 4096 : 1;
        for (int c = 0; c < nf; c += step)
            if (child.GetFaceParentFace(c) != (Far::Index)((unsigned)c / per))
                return false;
        if (nf > 0 && child.GetFaceParentFace(nf - 1) != (Far::Index)((unsigned)(nf - 1) / per))
            return false;
    }
    return true;
}

// Faces of the last level into out->faces: one block copy when Far's
// face-vertex array is contiguous with `fs` per face (uniform Catmark levels
// >= 1 are all quads), else face by face.
bool copy_faces(Far::TopologyLevel const &last, unsigned fs, uint32_t *dst, size_t nf)
{
    if (nf == 0)
        return true;
    Far::ConstIndexArray f0 = last.GetFaceVertices(0), fl = last.GetFaceVertices((Far::Index)(nf - 1));
    if ((unsigned)f0.size() == fs && (unsigned)fl.size() == fs &&
        &fl[0] == &f0[0] + (size_t)fs * (nf - 1)) {
        std::memcpy(dst, &f0[0], (size_t)fs * nf * sizeof(uint32_t));
        return true;
    }
    for (size_t f = 0; f < nf; f++) {
        Far::ConstIndexArray fv = last.GetFaceVertices((Far::Index)f);
        if ((unsigned)fv.size() != fs)
            return false;
        for (unsigned k = 0; k < fs; k++)
            dst[fs * f + k] = (uint32_t)fv[(int)k];
    }
    return true;
}

tt_status refine(tt_context *ctx, const tt_mesh *base, int level, int limit, tt_mesh *out)
{
    std::vector<int> counts(base->face_count, (int)base->face_size);
    Far::TopologyDescriptor desc;
    desc.numVertices = (int)base->point_count;
    desc.numFaces = (int)base->face_count;
    desc.numVertsPerFace = counts.data();
    desc.vertIndicesPerFace = reinterpret_cast<const Far::Index *>(base->faces);

    Sdc::Options sdc;
    sdc.SetVtxBoundaryInterpolation(Sdc::Options::VTX_BOUNDARY_EDGE_ONLY);
    using Factory = Far::TopologyRefinerFactory<Far::TopologyDescriptor>;
    Refiner refiner(Factory::Create(desc, Factory::Options(Sdc::SCHEME_CATMARK, sdc)));
    std::vector<int>().swap(counts);
    if (!refiner)
        return tt_error(ctx, TT_ERR_MESH, "osd_adapter: OpenSubdiv refused the base mesh: %s",
                        osd_message[0] ? osd_message : "invalid topology");
    if (level > 0) {
        Far::TopologyRefiner::UniformOptions uo(level);
        uo.fullTopologyInLastLevel = limit ? 1 : 0; // only Limit() needs it
        refiner->RefineUniform(uo);
        if (!parent_major(*refiner, level, base->face_size))
            return tt_error(ctx, TT_ERR_INTERNAL,
                            "osd_adapter: OpenSubdiv's child faces are not in parent order");
    }
    Far::TopologyLevel const &last = refiner->GetLevel(level);
    size_t nv = (size_t)last.GetNumVertices(), nf = (size_t)last.GetNumFaces();
    unsigned fs = level > 0 ? 4u : base->face_size;

    tt_status st = tt_mesh_reserve(ctx, out, nv, 0, fs, 0, 0); // points only, for now
    if (st)
        return st;
    Vec3 *points = reinterpret_cast<Vec3 *>(out->points);
    const Vec3 *base_points = reinterpret_cast<const Vec3 *>(base->points);

    // Positions.  Level l < level goes to scratch buffer (level - l) % 2, so
    // buffer 1 (level-1, the larger) and buffer 0 (level-2) ping-pong; the
    // last level goes to out->points, or with limit to `limit_src`.
    Far::PrimvarRefinerReal<double> primvar(*refiner);
    Scratch buf[2] = {Scratch(ctx), Scratch(ctx)}, limit_src(ctx);
    if ((level >= 2 && !buf[1].alloc((size_t)refiner->GetLevel(level - 1).GetNumVertices())) ||
        (level >= 3 && !buf[0].alloc((size_t)refiner->GetLevel(level - 2).GetNumVertices())) ||
        (limit && !limit_src.alloc(nv)))
        return no_memory(ctx, base, level);
    Vec3 *last_dst = limit ? limit_src.v : points;
    if (level == 0)
        std::memcpy(last_dst, base_points, nv * sizeof(Vec3));
    const Vec3 *src = base_points;
    for (int l = 1; l <= level; l++) {
        Vec3 *dst = l == level ? last_dst : buf[(level - l) % 2].v;
        primvar.Interpolate(l, src, dst);
        src = dst;
    }
    buf[0].release();
    buf[1].release();

    Scratch tan1(ctx), tan2(ctx);
    if (limit) {
        if (!tan1.alloc(nv) || !tan2.alloc(nv))
            return no_memory(ctx, base, level);
        osd_message[0] = '\0';
        primvar.Limit(limit_src.v, points, tan1.v, tan2.v);
        if (osd_message[0])
            return tt_error(ctx, TT_ERR_INTERNAL, "osd_adapter: limit projection failed: %s",
                            osd_message);
        limit_src.release();
    }
    out->point_count = nv;

    if ((st = tt_mesh_reserve(ctx, out, nv, nf, fs, 0, 0)))
        return st;
    if (!copy_faces(last, fs, out->faces, nf))
        return tt_error(ctx, TT_ERR_INTERNAL, "osd_adapter: a level-%d face is not a %u-gon", level, fs);
    out->face_count = nf;
    refiner.reset(); // Far's tables go before the normals come

    if (limit) {
        if ((st = tt_mesh_reserve(ctx, out, nv, nf, fs, 1, 0)))
            return st;
        for (size_t i = 0; i < nv; i++) {
            const double *u = tan1.v[i].p, *v = tan2.v[i].p;
            double n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
                           u[0] * v[1] - u[1] * v[0]};
            double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
            double s = len > 0.0 ? 1.0 / len : 0.0; // 0: caller derives it from faces
            for (int k = 0; k < 3; k++)
                out->normals[3 * i + k] = (float)(n[k] * s);
        }
    }
    return TT_OK;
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
    if (base->face_count > (size_t)INT32_MAX || base->point_count > (size_t)INT32_MAX ||
        estimate > (double)INT32_MAX)
        return tt_error(ctx, TT_ERR_LIMIT, "osd_adapter: the refined mesh exceeds 32-bit indices");

    osd_message[0] = '\0';
    Far::SetErrorCallback(on_osd_error);
    tt_mesh_free(out);
    tt_status st;
    try {
        st = refine(ctx, base, level, limit, out);
    } catch (std::bad_alloc const &) {
        st = no_memory(ctx, base, level);
    } catch (...) {
        st = tt_error(ctx, TT_ERR_INTERNAL, "osd_adapter: OpenSubdiv threw refining %zu faces",
                      base->face_count);
    }
    if (st)
        tt_mesh_free(out);
    return st;
}
