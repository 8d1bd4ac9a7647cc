/*
 * vtkTubeTreeSurfaceFilter — tubetree as a VTK / ParaView filter.
 *
 * Input:  vtkPolyData with centerline polylines (VMTK style: one polyline per
 *         inlet-to-outlet path, sharing their common part; or one polyline per
 *         branch starting on its parent) and a point array of radii
 *         (RadiusArrayName, default "MaximumInscribedSphereRadius").
 * Output: the smooth vessel surface as quads (Catmull–Clark level Level of the
 *         tiled tube tree), point normals "Normals", cell array "SegmentId"
 *         (the tree segment each face came from).  Coordinates stay in the
 *         input's units and space; a field-data array SPACE is passed on.
 *
 * Thin: the polylines become arrays, tt_tree_from_paths builds the tree and
 * the tubetree stages prepare -> tile -> subdivide (tt_pipeline_run) do the
 * rest, with the same defaults as the tubetree command.  Library tt_vtkfilter.
 *
 *   vtkNew<vtkTubeTreeSurfaceFilter> f;
 *   f->SetInputConnection(centerlines->GetOutputPort());
 *   f->SetLevel(3); f->CapsOn();
 */
#ifndef vtkTubeTreeSurfaceFilter_h
#define vtkTubeTreeSurfaceFilter_h

#include <vtkPolyDataAlgorithm.h>

class vtkTubeTreeSurfaceFilter : public vtkPolyDataAlgorithm {
public:
    static vtkTubeTreeSurfaceFilter *New();
    vtkTypeMacro(vtkTubeTreeSurfaceFilter, vtkPolyDataAlgorithm);
    void PrintSelf(ostream &os, vtkIndent indent) override;

    /* Point array with the radii (default "MaximumInscribedSphereRadius"). */
    vtkSetStringMacro(RadiusArrayName);
    vtkGetStringMacro(RadiusArrayName);
    /* Catmull–Clark levels, 0..10 (default 2; 0 = the quad base mesh). */
    vtkSetClampMacro(Level, int, 0, 10);
    vtkGetMacro(Level, int);
    /* Close the root and every leaf (default on: a closed surface). */
    vtkSetMacro(Caps, bool);
    vtkGetMacro(Caps, bool);
    vtkBooleanMacro(Caps, bool);
    /* Fit the subdivided surface to the radii (default on). */
    vtkSetMacro(Fit, bool);
    vtkGetMacro(Fit, bool);
    vtkBooleanMacro(Fit, bool);
    /* Down-sample and clean the centerlines first (default on). */
    vtkSetMacro(Prepare, bool);
    vtkGetMacro(Prepare, bool);
    vtkBooleanMacro(Prepare, bool);
    /* A later path's point within MergeTolerance x radius of the tree so far
     * follows it (default 0.5). */
    vtkSetClampMacro(MergeTolerance, double, 0.0, 10.0);
    vtkGetMacro(MergeTolerance, double);

protected:
    vtkTubeTreeSurfaceFilter();
    ~vtkTubeTreeSurfaceFilter() override;
    int RequestData(vtkInformation *, vtkInformationVector **, vtkInformationVector *) override;

    char *RadiusArrayName;
    int Level;
    bool Caps;
    bool Fit;
    bool Prepare;
    double MergeTolerance;

private:
    vtkTubeTreeSurfaceFilter(const vtkTubeTreeSurfaceFilter &) = delete;
    void operator=(const vtkTubeTreeSurfaceFilter &) = delete;
};

#endif
