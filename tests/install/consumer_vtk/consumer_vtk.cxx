// A straight vessel through the installed vtkTubeTreeSurfaceFilter: a closed
// quad surface labelled SegmentId.  Exit 0 when it is.
#include <vtkTubeTreeSurfaceFilter.h>

#include <vtkCellData.h>
#include <vtkDoubleArray.h>
#include <vtkLineSource.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>

#include <cstdio>

int main()
{
    vtkNew<vtkLineSource> line;
    line->SetPoint1(0, 0, 0);
    line->SetPoint2(0, 0, 40);
    line->SetResolution(40);
    line->Update();
    vtkPolyData *pd = line->GetOutput();
    vtkNew<vtkDoubleArray> r;
    r->SetName("MaximumInscribedSphereRadius");
    for (vtkIdType i = 0; i < pd->GetNumberOfPoints(); i++)
        r->InsertNextValue(2.5);
    pd->GetPointData()->AddArray(r);
    vtkNew<vtkTubeTreeSurfaceFilter> f;
    f->SetInputData(pd);
    f->SetLevel(1);
    f->CapsOn();
    f->Update();
    vtkPolyData *out = f->GetOutput();
    vtkIdType quads = out->GetNumberOfPolys();
    bool labelled = out->GetCellData()->GetArray("SegmentId") != nullptr;
    std::printf("consumer_vtk: %lld quads, SegmentId %s\n", (long long)quads,
                labelled ? "present" : "missing");
    return quads > 0 && labelled ? 0 : 1;
}
