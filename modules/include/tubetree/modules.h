/*
 * tubetree modules — the third floor: pipeline stages and their registry, and
 * the adapters to OpenSubdiv (subdivision), VTK (mesh and centerline files)
 * and GDCM (DICOM Surface Segmentation).  Same conventions as mesher.h.
 */
#ifndef TUBETREE_MODULES_H
#define TUBETREE_MODULES_H

#include "tubetree/extraction.h"

#ifdef __cplusplus
extern "C" {
#endif

#ifdef __cplusplus
}
#endif
#endif /* TUBETREE_MODULES_H */
