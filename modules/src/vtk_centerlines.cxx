// Thin VTK adapter for centerline polylines: only VTK calls (see the header).
#include "vtk_centerlines.h"
#include "vtp_precheck.h"

#include <vtkCellArray.h>
#include <vtkDataArray.h>
#include <vtkDoubleArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkXMLPolyDataReader.h>
#include <vtkXMLPolyDataWriter.h>

#include <cstdio>
#include <exception>
#include <string>

static const char *default_array(const char *a) { return a ? a : "MaximumInscribedSphereRadius"; }

extern "C" tt_status tt_vtk_read_lines(tt_context *ctx, const char *path, const char *radius_array,
                                       size_t *npaths, size_t **offsets, double **xyz,
                                       double **radius)
{
    *npaths = 0;
    *offsets = nullptr;
    *xyz = nullptr;
    *radius = nullptr;
    const char *arr = default_array(radius_array);
    FILE *probe = std::fopen(path, "rb");
    if (!probe)
        return tt_error(ctx, TT_ERR_IO, "%s: cannot open for reading", path);
    std::fclose(probe);
    // Declared sizes against the file before VTK allocates from them.
    const uint64_t nodes = tt_context_limit(ctx, TT_LIMIT_TREE_NODES);
    if (tt_status pre = tt_vtp_precheck_(ctx, path, nodes, nodes, "--max-nodes"))
        return pre;
    try {
        vtkNew<vtkXMLPolyDataReader> r;
        r->SetFileName(path);
        r->Update();
        if (r->GetErrorCode() != 0)
            return tt_error(ctx, TT_ERR_PARSE, "%s: not a readable VTK XML PolyData file", path);
        vtkPolyData *pd = r->GetOutput();
        if (!pd || !pd->GetPoints() || pd->GetNumberOfLines() == 0)
            return tt_error(ctx, TT_ERR_NOT_FOUND, "%s: no lines (centerline paths) in the file", path);
        vtkDataArray *ra = pd->GetPointData()->GetArray(arr);
        if (!ra || ra->GetNumberOfComponents() != 1) {
            std::string have;
            for (int i = 0; i < pd->GetPointData()->GetNumberOfArrays(); i++) {
                const char *n = pd->GetPointData()->GetArrayName(i);
                have += have.empty() ? "" : ", ";
                have += n ? n : "(unnamed)";
            }
            return tt_error(ctx, TT_ERR_NOT_FOUND,
                            "%s: no 1-component point array \"%s\" (the file has: %s)", path, arr,
                            have.empty() ? "none" : have.c_str());
        }
        vtkCellArray *lines = pd->GetLines();
        size_t nl = (size_t)lines->GetNumberOfCells(), total = 0;
        vtkIdType n;
        const vtkIdType *ids;
        for (lines->InitTraversal(); lines->GetNextCell(n, ids);)
            total += (size_t)n;
        size_t *off = (size_t *)tt_calloc(ctx, nl + 1, sizeof(size_t));
        double *x = (double *)tt_calloc(ctx, 3 * (total ? total : 1), sizeof(double));
        double *rad = (double *)tt_calloc(ctx, total ? total : 1, sizeof(double));
        if (!off || !x || !rad) {
            tt_free(ctx, off);
            tt_free(ctx, x);
            tt_free(ctx, rad);
            return tt_error(ctx, TT_ERR_NOMEM, "%s: out of memory for %zu points", path, total);
        }
        size_t k = 0, c = 0;
        vtkIdType np = pd->GetNumberOfPoints();
        for (lines->InitTraversal(); lines->GetNextCell(n, ids); c++) {
            off[c] = k;
            for (vtkIdType i = 0; i < n; i++, k++) {
                if (ids[i] < 0 || ids[i] >= np) {
                    tt_free(ctx, off);
                    tt_free(ctx, x);
                    tt_free(ctx, rad);
                    return tt_error(ctx, TT_ERR_PARSE, "%s: line %zu refers to point %lld of %lld",
                                    path, c, (long long)ids[i], (long long)np);
                }
                pd->GetPoint(ids[i], &x[3 * k]);
                rad[k] = ra->GetComponent(ids[i], 0);
            }
        }
        off[nl] = k;
        *npaths = nl;
        *offsets = off;
        *xyz = x;
        *radius = rad;
        return TT_OK;
    } catch (const std::exception &e) {
        return tt_error(ctx, TT_ERR_INTERNAL, "%s: VTK failed: %s", path, e.what());
    }
}

extern "C" tt_status tt_vtk_write_lines(tt_context *ctx, const char *path, const char *radius_array,
                                        size_t npaths, const size_t *offsets, const double *xyz,
                                        const double *radius)
{
    char *tmp = nullptr;
    tt_status st = tt_temp_path(ctx, path, &tmp);
    if (st)
        return st;
    bool ok = false;
    try {
        vtkNew<vtkPoints> pts;
        pts->SetDataTypeToDouble();
        size_t total = offsets[npaths];
        pts->SetNumberOfPoints((vtkIdType)total);
        vtkNew<vtkDoubleArray> ra;
        ra->SetName(default_array(radius_array));
        ra->SetNumberOfTuples((vtkIdType)total);
        for (size_t i = 0; i < total; i++) {
            pts->SetPoint((vtkIdType)i, &xyz[3 * i]);
            ra->SetValue((vtkIdType)i, radius[i]);
        }
        vtkNew<vtkCellArray> lines;
        for (size_t l = 0; l < npaths; l++) {
            lines->InsertNextCell((vtkIdType)(offsets[l + 1] - offsets[l]));
            for (size_t i = offsets[l]; i < offsets[l + 1]; i++)
                lines->InsertCellPoint((vtkIdType)i);
        }
        vtkNew<vtkPolyData> pd;
        pd->SetPoints(pts);
        pd->SetLines(lines);
        pd->GetPointData()->AddArray(ra);
        vtkNew<vtkXMLPolyDataWriter> w;
        w->SetFileName(tmp);
        w->SetInputData(pd);
        ok = w->Write() == 1 && w->GetErrorCode() == 0;
    } catch (const std::exception &e) {
        std::remove(tmp);
        tt_free(ctx, tmp);
        return tt_error(ctx, TT_ERR_INTERNAL, "%s: VTK failed: %s", path, e.what());
    }
    if (!ok) {
        std::remove(tmp);
        tt_free(ctx, tmp);
        return tt_error(ctx, TT_ERR_IO, "%s: VTK could not write the centerlines", path);
    }
    st = tt_rename_into_place(ctx, tmp, path);
    tt_free(ctx, tmp);
    return st;
}
