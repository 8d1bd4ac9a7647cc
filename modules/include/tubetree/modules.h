/*
 * tubetree modules — the third floor: pipeline stages and their registry, and
 * the adapters to OpenSubdiv (subdivision), VTK (mesh and centerline files)
 * and GDCM (DICOM Surface Segmentation).  Same conventions as mesher.h.
 * One header per subject; this one includes them all:
 *   subdivide.h     Catmull–Clark, the ring scale, the memory guard, preparing
 *                   for the subdivided surface (the fit itself: fit.h)
 *   export.h        mesh files out and back in
 *   stages.h        stages, parameters, jobs, the stage runner
 *   centerlines.h   VMTK .vtp, 3D Slicer markups, centerline files by extension
 *   segmentation.h  DICOM Surface Segmentation, label maps
 *   preview.h       the preview picture
 */
#ifndef TUBETREE_MODULES_H
#define TUBETREE_MODULES_H

#include "tubetree/extraction.h"
#include "tubetree/fit.h"
#include "tubetree/subdivide.h"
#include "tubetree/export.h"
#include "tubetree/stages.h"
#include "tubetree/centerlines.h"
#include "tubetree/segmentation.h"
#include "tubetree/preview.h"

#endif /* TUBETREE_MODULES_H */
