/*
 * tubetree — the umbrella header: every floor's public API.
 *   mesher.h      context, errors, trees, tiling, mesh checker, SWC/OBJ/PLY
 *   fit.h         the radius-exact fit and the fidelity measure
 *   extraction.h  CT volumes, the phantom, vessel tracking
 *   modules.h     subdivision, export, DICOM Surface Segmentation, preview,
 *                 the stages and their parameters (one header each, see there)
 *   pipeline.h    the whole pipeline: input path -> output directory, report
 */
#ifndef TUBETREE_TUBETREE_H
#define TUBETREE_TUBETREE_H

#include "tubetree/mesher.h"
#include "tubetree/extraction.h"
#include "tubetree/modules.h"
#include "tubetree/pipeline.h"

#endif
