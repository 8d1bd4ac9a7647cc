// Thin adapter over VTK's mesh writers and readers (see vtk_io.h).
#include "vtk_io.h"
#include "vtp_precheck.h"

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkFloatArray.h>
#include <vtkIdTypeArray.h>
#include <vtkIntArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataReader.h>
#include <vtkPolyDataWriter.h>
#include <vtkSTLReader.h>
#include <vtkSTLWriter.h>
#include <vtkSmartPointer.h>
#include <vtkStringArray.h>
#include <vtkUnsignedCharArray.h>
#include <vtkXMLPolyDataReader.h>
#include <vtkXMLPolyDataWriter.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <new>
#include <string>

namespace {

const char *format_name(tt_vtk_format f)
{
    return f == TT_VTK_XML ? "VTK XML" : (f == TT_VTK_LEGACY || f == TT_VTK_LEGACY51) ? "legacy VTK" : "STL";
}

vtkSmartPointer<vtkPolyData> to_polydata(const tt_mesh *m, const char *space)
{
    auto pd = vtkSmartPointer<vtkPolyData>::New();
    vtkNew<vtkPoints> pts;
    pts->SetDataTypeToDouble();
    pts->SetNumberOfPoints((vtkIdType)m->point_count);
    auto *pa = vtkDoubleArray::SafeDownCast(pts->GetData());
    std::memcpy(pa->GetPointer(0), m->points, m->point_count * 3 * sizeof(double));
    pd->SetPoints(pts);

    // Cells as offsets + connectivity (VTK 9 layout), filled in one pass.
    vtkNew<vtkIdTypeArray> offsets, conn;
    offsets->SetNumberOfValues((vtkIdType)m->face_count + 1);
    conn->SetNumberOfValues((vtkIdType)(m->face_count * m->face_size));
    for (size_t f = 0; f <= m->face_count; f++)
        offsets->SetValue((vtkIdType)f, (vtkIdType)(f * m->face_size));
    for (size_t i = 0; i < m->face_count * m->face_size; i++)
        conn->SetValue((vtkIdType)i, (vtkIdType)m->faces[i]);
    vtkNew<vtkCellArray> polys;
    polys->SetData(offsets, conn);
    pd->SetPolys(polys);

    if (m->normals) {
        vtkNew<vtkFloatArray> n;
        n->SetName("Normals");
        n->SetNumberOfComponents(3);
        n->SetNumberOfTuples((vtkIdType)m->point_count);
        std::memcpy(n->GetPointer(0), m->normals, m->point_count * 3 * sizeof(float));
        pd->GetPointData()->SetNormals(n);
    }
    if (m->face_segment) {
        vtkNew<vtkIntArray> s;
        s->SetName("SegmentId");
        s->SetNumberOfTuples((vtkIdType)m->face_count);
        static_assert(sizeof(int) == sizeof(int32_t), "int size");
        std::memcpy(s->GetPointer(0), m->face_segment, m->face_count * sizeof(int32_t));
        pd->GetCellData()->AddArray(s);
    }
    if (space) {
        vtkNew<vtkStringArray> s;
        s->SetName("SPACE");
        s->InsertNextValue(space);
        pd->GetFieldData()->AddArray(s);
    }
    return pd;
}

void space_from_header(const char *h, char *space)
{
    const char *s = h ? std::strstr(h, "SPACE=") : nullptr;
    if (!s)
        return;
    s += 6;
    size_t n = 0;
    while (n < 7 && s[n] >= 'A' && s[n] <= 'Z')
        n++;
    std::memcpy(space, s, n);
    space[n] = '\0';
}

} // namespace

extern "C" tt_status tt_vtk_write(tt_context *ctx, const tt_mesh *mesh, const char *path,
                                  tt_vtk_format format, const char *space, const char *header,
                                  int ascii)
{
    if (format == TT_VTK_STL && mesh->face_size != 3)
        return tt_error(ctx, TT_ERR_USAGE, "vtk_io: %s: STL needs triangles", path);
    char *tmp = nullptr;
    tt_status st = tt_temp_path(ctx, path, &tmp);
    if (st)
        return st;
    int ok = 0;
    try {
        vtkSmartPointer<vtkPolyData> pd = to_polydata(mesh, format == TT_VTK_STL ? nullptr : space);
        if (format == TT_VTK_XML) {
            vtkNew<vtkXMLPolyDataWriter> w;
            w->SetInputData(pd);
            w->SetFileName(tmp);
            if (ascii) {
                w->SetDataModeToAscii();
            } else {
                // Raw appended binary, no compression: zlib costs ~10 s for
                // 1.6 M quads; LZ4 keeps most of the speed (readers since VTK 8).
                w->SetDataModeToAppended();
                w->SetCompressorTypeToLZ4();
            }
            ok = w->Write() == 1 && w->GetErrorCode() == 0;
        } else if (format == TT_VTK_LEGACY || format == TT_VTK_LEGACY51) {
            vtkNew<vtkPolyDataWriter> w;
            w->SetInputData(pd);
            w->SetFileName(tmp);
            // VTK 9 writes 5.1 unless told; 4.2 is what other software reads.
            w->SetFileVersion(format == TT_VTK_LEGACY51 ? vtkDataWriter::VTK_LEGACY_READER_VERSION_5_1
                                                        : vtkDataWriter::VTK_LEGACY_READER_VERSION_4_2);
            w->SetHeader(header ? header : "tubetree");
            if (ascii)
                w->SetFileTypeToASCII();
            else
                w->SetFileTypeToBinary();
            ok = w->Write() == 1 && w->GetErrorCode() == 0;
        } else {
            vtkNew<vtkSTLWriter> w;
            w->SetInputData(pd);
            w->SetFileName(tmp);
            w->SetFileTypeToBinary();
            vtkNew<vtkUnsignedCharArray> h; // exactly 80 bytes, space padded
            h->SetNumberOfValues(80);
            std::memset(h->GetPointer(0), ' ', 80);
            if (header)
                std::memcpy(h->GetPointer(0), header, std::min<size_t>(80, std::strlen(header)));
            w->SetBinaryHeader(h);
            ok = w->Write() == 1 && w->GetErrorCode() == 0;
        }
    } catch (std::bad_alloc const &) {
        std::remove(tmp);
        tt_free(ctx, tmp);
        return tt_error(ctx, TT_ERR_NOMEM, "vtk_io: %s: out of memory writing %zu faces", path,
                        mesh->face_count);
    }
    if (!ok) {
        std::remove(tmp);
        tt_free(ctx, tmp);
        return tt_error(ctx, TT_ERR_IO, "vtk_io: %s: the %s writer failed (disk full or no access?)",
                        path, format_name(format));
    }
    st = tt_rename_into_place(ctx, tmp, path);
    tt_free(ctx, tmp);
    return st;
}

extern "C" tt_status tt_vtk_read(tt_context *ctx, const char *path, tt_vtk_format format,
                                 tt_mesh *out, char *space)
{
    char found[8] = "";
    vtkSmartPointer<vtkPolyData> pd;
    FILE *probe = std::fopen(path, "rb");
    if (!probe)
        return tt_error(ctx, TT_ERR_IO, "vtk_io: %s: cannot open for reading", path);
    std::fclose(probe);
    try {
        if (format == TT_VTK_XML) {
            // Declared sizes against the file before VTK allocates from them.
            const uint64_t faces = tt_context_limit(ctx, TT_LIMIT_MESH_FACES);
            if (tt_status pre = tt_vtp_precheck_(ctx, path, faces, faces, "--max-faces"))
                return pre;
            vtkNew<vtkXMLPolyDataReader> r;
            r->SetFileName(path);
            r->Update();
            if (r->GetErrorCode() != 0)
                return tt_error(ctx, TT_ERR_PARSE, "vtk_io: %s: not a readable VTK XML PolyData file",
                                path);
            pd = r->GetOutput();
        } else if (format == TT_VTK_LEGACY) {
            vtkNew<vtkPolyDataReader> r;
            r->SetFileName(path);
            r->Update();
            if (r->GetErrorCode() != 0 || !r->IsFilePolyData())
                return tt_error(ctx, TT_ERR_PARSE, "vtk_io: %s: not a readable legacy VTK polydata file",
                                path);
            space_from_header(r->GetHeader(), found);
            pd = r->GetOutput();
        } else {
            vtkNew<vtkSTLReader> r;
            r->SetFileName(path);
            r->MergingOff(); // welded by tt_stl_weld (stl.h): VTK's locator is slow
            r->Update();
            if (r->GetErrorCode() != 0)
                return tt_error(ctx, TT_ERR_PARSE, "vtk_io: %s: not a readable STL file", path);
            if (vtkUnsignedCharArray *bh = r->GetBinaryHeader()) {
                std::string h((const char *)bh->GetPointer(0), (size_t)bh->GetNumberOfValues());
                space_from_header(h.c_str(), found);
            } else {
                space_from_header(r->GetHeader(), found);
            }
            pd = r->GetOutput();
        }
        if (!pd || !pd->GetPoints() || pd->GetNumberOfPolys() == 0)
            return tt_error(ctx, TT_ERR_PARSE, "vtk_io: %s: no polygons in the %s file", path,
                            format_name(format));
        if (vtkStringArray *s = vtkStringArray::SafeDownCast(pd->GetFieldData()->GetAbstractArray("SPACE")))
            if (s->GetNumberOfValues() > 0)
                std::snprintf(found, sizeof found, "%s", s->GetValue(0).c_str());

        vtkCellArray *polys = pd->GetPolys();
        vtkIdType nf = polys->GetNumberOfCells(), np = pd->GetNumberOfPoints();
        unsigned fs = (unsigned)polys->GetCellSize(0);
        if (fs != 3 && fs != 4)
            return tt_error(ctx, TT_ERR_UNSUPPORTED, "vtk_io: %s: polygon 0 has %u vertices (3 or 4 supported)",
                            path, fs);
        vtkDataArray *nrm = pd->GetPointData()->GetNormals();
        tt_mesh_free(out);
        tt_status st = tt_mesh_reserve(ctx, out, (size_t)np, (size_t)nf, fs, nrm != nullptr, 0);
        if (st)
            return st;
        for (vtkIdType i = 0; i < np; i++) {
            double p[3];
            pd->GetPoint(i, p);
            std::memcpy(&out->points[3 * i], p, sizeof p);
            if (nrm) {
                double n[3];
                nrm->GetTuple(i, n);
                for (int k = 0; k < 3; k++)
                    out->normals[3 * i + k] = (float)n[k];
            }
        }
        vtkIdType c = 0, npts;
        const vtkIdType *ids;
        for (polys->InitTraversal(); polys->GetNextCell(npts, ids); c++) {
            if ((unsigned)npts != fs) {
                tt_mesh_free(out);
                return tt_error(ctx, TT_ERR_UNSUPPORTED, "vtk_io: %s: polygon %lld has %lld vertices, "
                                "polygon 0 has %u", path, (long long)c, (long long)npts, fs);
            }
            for (unsigned k = 0; k < fs; k++)
                out->faces[fs * c + k] = (uint32_t)ids[k];
        }
        out->point_count = (size_t)np;
        out->face_count = (size_t)nf;
    } catch (std::bad_alloc const &) {
        tt_mesh_free(out);
        return tt_error(ctx, TT_ERR_NOMEM, "vtk_io: %s: out of memory reading", path);
    }
    if (space)
        std::memcpy(space, found, sizeof found);
    return TT_OK;
}
