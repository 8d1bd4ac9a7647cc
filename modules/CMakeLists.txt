# The third floor: the stage interface and registry, and the adapters to
# OpenSubdiv, VTK and GDCM (each one .cxx behind one C header).
add_library(tt_modules STATIC
  src/registry.c
  src/osd_adapter.cxx src/subdivide.c src/fit.c
)
target_include_directories(tt_modules PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                      PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(tt_modules PUBLIC tt_extraction tt_mesher)
target_link_libraries(tt_modules PRIVATE tt_osd)
tt_strict(tt_modules)
# Stages, parameters, jobs and the pipeline runner (owner: pipeline).
target_sources(tt_modules PRIVATE src/params.c src/job.c src/pipeline.c
  src/stage_read.c src/stage_extract.c src/stage_prepare.c src/stage_tile.c
  src/stage_subdivide.c src/stage_export.c src/run.c src/report.c src/slicer_xml.c
  src/prepare_surface.c)
target_link_libraries(tt_modules PRIVATE cjson)

# Output pieces (owner: seg), each in its own target so only it sees its
# library's headers: the preview picture (libspng) and the DICOM Surface
# Segmentation (GDCM); tt_modules carries them to its users.
add_library(tt_preview STATIC src/preview.c src/preview_project.c src/preview_raster.c)
target_include_directories(tt_preview PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tt_preview PUBLIC tt_extraction tt_mesher PRIVATE tt_spng m)
tt_strict(tt_preview)
target_link_libraries(tt_modules PUBLIC tt_preview)
add_library(tt_surface_seg STATIC src/surface_seg.c src/gdcm_seg.cxx)
target_include_directories(tt_surface_seg PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tt_surface_seg PUBLIC tt_extraction tt_mesher PRIVATE gdcmMSFF m)
tt_strict(tt_surface_seg)
target_link_libraries(tt_modules PUBLIC tt_surface_seg)
# osd: mesh export (VTK's writers/readers only in vtk_io.cxx; glTF in C).
target_sources(tt_modules PRIVATE src/export.c src/gltf.c src/stl.c src/vtk_io.cxx)
target_link_libraries(tt_modules PRIVATE cjson VTK::CommonCore VTK::CommonDataModel VTK::IOXML VTK::IOLegacy VTK::IOGeometry)
vtk_module_autoinit(TARGETS tt_modules MODULES VTK::CommonCore VTK::CommonDataModel VTK::IOXML VTK::IOLegacy VTK::IOGeometry)

# prep: centerline files (VMTK .vtp through VTK's XML reader/writer).
target_sources(tt_modules PRIVATE src/centerlines.c src/vtk_centerlines.cxx src/vtp_precheck.c
  src/markups.c src/vtk_isolated.c)

# The VTK / ParaView filter (owner: seg): its own shared library, so VTK and
# ParaView users link one library and include vtkTubeTreeSurfaceFilter.h.
add_library(tt_vtkfilter SHARED src/vtkTubeTreeSurfaceFilter.cxx)
target_include_directories(tt_vtkfilter PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/src>)
target_link_libraries(tt_vtkfilter PUBLIC VTK::CommonCore VTK::CommonDataModel
                      VTK::CommonExecutionModel PRIVATE tt_modules)
tt_strict(tt_vtkfilter)
vtk_module_autoinit(TARGETS tt_vtkfilter MODULES VTK::CommonCore VTK::CommonDataModel
                    VTK::CommonExecutionModel)
