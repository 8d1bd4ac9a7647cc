// Thin VTK adapters for the peer benchmarks (see peer_vtk.h): wrap the
// arrays, run the peer's filters, copy the triangles out.
#include "peer_vtk.h"

#include <vtkCellArray.h>
#include <vtkCleanPolyData.h>
#include <vtkDoubleArray.h>
#include <vtkFlyingEdges3D.h>
#include <vtkFloatArray.h>
#include <vtkIdList.h>
#include <vtkImageData.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataConnectivityFilter.h>
#include <vtkSmartPointer.h>
#include <vtkTriangleFilter.h>
#include <vtkTubeFilter.h>
#include <vtkWindowedSincPolyDataFilter.h>

#include <cstdlib>

template <class T> using vsp = vtkSmartPointer<T>;

static int copy_out(vtkPolyData *pd, peer_tris *out)
{
    vtkIdType np = pd->GetNumberOfPoints();
    vtkCellArray *polys = pd->GetPolys();
    vtkIdType nc = polys ? polys->GetNumberOfCells() : 0;
    out->points = static_cast<double *>(std::malloc(sizeof(double) * 3 * (size_t)(np ? np : 1)));
    out->tris = static_cast<uint32_t *>(std::malloc(sizeof(uint32_t) * 3 * (size_t)(nc ? nc : 1)));
    if (!out->points || !out->tris)
        return 1;
    for (vtkIdType i = 0; i < np; i++)
        pd->GetPoint(i, out->points + 3 * i);
    size_t t = 0;
    auto ids = vsp<vtkIdList>::New();
    for (vtkIdType c = 0; c < nc; c++) {
        polys->GetCellAtId(c, ids);
        if (ids->GetNumberOfIds() != 3)
            continue;
        for (int k = 0; k < 3; k++)
            out->tris[3 * t + k] = (uint32_t)ids->GetId(k);
        t++;
    }
    out->npoints = (size_t)np;
    out->ntris = t;
    return 0;
}

extern "C" int peer_contour(const float *vox, const size_t dim[3], const double spacing[3],
                            double level, int smooth_iterations, double pass_band,
                            int largest_region, peer_tris *out)
{
    auto img = vsp<vtkImageData>::New();
    img->SetDimensions((int)dim[0], (int)dim[1], (int)dim[2]);
    img->SetSpacing(spacing[0], spacing[1], spacing[2]);
    img->SetOrigin(0, 0, 0);
    auto a = vsp<vtkFloatArray>::New();
    a->SetArray(const_cast<float *>(vox), (vtkIdType)(dim[0] * dim[1] * dim[2]), 1);
    a->SetName("scalars");
    img->GetPointData()->SetScalars(a);
    auto fe = vsp<vtkFlyingEdges3D>::New();
    fe->SetInputData(img);
    fe->SetValue(0, level);
    fe->ComputeNormalsOff();
    fe->ComputeGradientsOff();
    fe->ComputeScalarsOff();
    vtkAlgorithm *last = fe;
    auto conn = vsp<vtkPolyDataConnectivityFilter>::New();
    auto clean = vsp<vtkCleanPolyData>::New(); // drops the other regions' points
    if (largest_region) {
        conn->SetInputConnection(last->GetOutputPort());
        conn->SetExtractionModeToLargestRegion();
        clean->SetInputConnection(conn->GetOutputPort());
        clean->PointMergingOff();
        last = clean;
    }
    auto ws = vsp<vtkWindowedSincPolyDataFilter>::New();
    if (smooth_iterations > 0) {
        ws->SetInputConnection(last->GetOutputPort());
        ws->SetNumberOfIterations(smooth_iterations);
        ws->SetPassBand(pass_band);
        ws->BoundarySmoothingOff();
        ws->FeatureEdgeSmoothingOff();
        ws->NonManifoldSmoothingOn();
        ws->NormalizeCoordinatesOn();
        last = ws;
    }
    last->Update();
    vtkPolyData *pd = vtkPolyData::SafeDownCast(last->GetOutputDataObject(0));
    return pd ? copy_out(pd, out) : 1;
}

extern "C" int peer_tubes(size_t npolys, const size_t *offsets, const double *xyz,
                          const double *radius, int sides, peer_tris *out)
{
    size_t n = offsets[npolys];
    auto pts = vsp<vtkPoints>::New();
    pts->SetDataTypeToDouble();
    pts->SetNumberOfPoints((vtkIdType)n);
    auto r = vsp<vtkDoubleArray>::New();
    r->SetName("radius");
    r->SetNumberOfValues((vtkIdType)n);
    for (size_t i = 0; i < n; i++) {
        pts->SetPoint((vtkIdType)i, xyz + 3 * i);
        r->SetValue((vtkIdType)i, radius[i]);
    }
    auto lines = vsp<vtkCellArray>::New();
    for (size_t k = 0; k < npolys; k++) {
        lines->InsertNextCell((vtkIdType)(offsets[k + 1] - offsets[k]));
        for (size_t i = offsets[k]; i < offsets[k + 1]; i++)
            lines->InsertCellPoint((vtkIdType)i);
    }
    auto pd = vsp<vtkPolyData>::New();
    pd->SetPoints(pts);
    pd->SetLines(lines);
    pd->GetPointData()->SetScalars(r);
    auto tube = vsp<vtkTubeFilter>::New();
    tube->SetInputData(pd);
    tube->SetVaryRadiusToVaryRadiusByAbsoluteScalar();
    tube->SetNumberOfSides(sides);
    tube->CappingOff();
    auto tri = vsp<vtkTriangleFilter>::New();
    tri->SetInputConnection(tube->GetOutputPort());
    tri->Update();
    return copy_out(tri->GetOutput(), out);
}
