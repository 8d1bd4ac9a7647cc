# The third floor: the stage interface and registry, and the adapters to
# OpenSubdiv, VTK and GDCM (each one .cxx behind one C header).
add_library(tt_modules STATIC
  src/registry.c
  src/subdivide.c
)
target_include_directories(tt_modules PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                      PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(tt_modules PUBLIC tt_extraction tt_mesher)
if(TT_WITH_OSD)
  target_sources(tt_modules PRIVATE src/osd_adapter.cxx)
  target_link_libraries(tt_modules PRIVATE tt_osd)
else()
  target_sources(tt_modules PRIVATE src/osd_none.c) # subdivision: "not in this build"
endif()
tt_strict(tt_modules)
# Stages, parameters, jobs and the pipeline runner (owner: pipeline).
target_sources(tt_modules PRIVATE src/params.c src/job.c src/pipeline.c
  src/stage_read.c src/stage_extract.c src/stage_prepare.c src/stage_tile.c
  src/stage_subdivide.c src/stage_export.c src/run.c src/report.c src/slicer_xml.c
  src/prepare_surface.c src/stage_mask.c)
# install: the surface voxelised on the CT's grid (pure C).
target_sources(tt_modules PRIVATE src/labelmap.c)
target_link_libraries(tt_modules PRIVATE cjson)

# Output pieces (owner: seg), each in its own target so only it sees its
# library's headers: the preview picture (libspng) and the DICOM Surface
# Segmentation (GDCM); tt_modules carries them to its users.
add_library(tt_preview STATIC src/preview.c src/preview_project.c src/preview_raster.c)
target_include_directories(tt_preview PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tt_preview PUBLIC tt_extraction tt_mesher PRIVATE tt_spng m)
tt_strict(tt_preview)
target_link_libraries(tt_modules PUBLIC tt_preview)
add_library(tt_surface_seg STATIC src/surface_seg.c src/gdcm_seg.cxx src/labelmap_seg.c)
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


# libtubetree.so.0 (owner: install): the whole C API of every floor in one
# shared library for users outside this tree (the Python package, C
# programs through find_package or pkg-config).  The static libraries above
# stay what the CLI and the tests link.  Only the functions the public
# headers declare are exported (a version script generated from them);
# private helpers (names ending in '_') and the C++ adapters stay local.
set(TT_PUBLIC_HEADERS
  ${PROJECT_SOURCE_DIR}/mesher/include/tubetree/mesher.h
  ${PROJECT_SOURCE_DIR}/mesher/include/tubetree/fit.h
  ${PROJECT_SOURCE_DIR}/extraction/include/tubetree/extraction.h
  ${CMAKE_CURRENT_SOURCE_DIR}/include/tubetree/modules.h
  ${CMAKE_CURRENT_SOURCE_DIR}/include/tubetree/subdivide.h
  ${CMAKE_CURRENT_SOURCE_DIR}/include/tubetree/export.h
  ${CMAKE_CURRENT_SOURCE_DIR}/include/tubetree/stages.h
  ${CMAKE_CURRENT_SOURCE_DIR}/include/tubetree/centerlines.h
  ${CMAKE_CURRENT_SOURCE_DIR}/include/tubetree/segmentation.h
  ${CMAKE_CURRENT_SOURCE_DIR}/include/tubetree/preview.h
  ${CMAKE_CURRENT_SOURCE_DIR}/include/tubetree/pipeline.h
  ${CMAKE_CURRENT_SOURCE_DIR}/include/tubetree/tubetree.h)
set(TT_PUBLIC_HEADERS ${TT_PUBLIC_HEADERS} PARENT_SCOPE)
if(NOT TT_FUZZ)
  set(tt_map ${CMAKE_CURRENT_BINARY_DIR}/libtubetree.map)
  add_custom_command(OUTPUT ${tt_map}
    COMMAND ${CMAKE_COMMAND} -DOUT=${tt_map} "-DHEADERS=${TT_PUBLIC_HEADERS}"
            -P ${PROJECT_SOURCE_DIR}/cmake/tt_exports.cmake
    DEPENDS ${TT_PUBLIC_HEADERS} ${PROJECT_SOURCE_DIR}/cmake/tt_exports.cmake
    COMMENT "libtubetree: export list from the public headers" VERBATIM)
  add_custom_target(tt_shared_map DEPENDS ${tt_map})
  # An empty source: every object comes whole from the static libraries.
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/tt_shared_empty.c "/* objects come from the static libraries */\n")
  add_library(tt_shared SHARED ${CMAKE_CURRENT_BINARY_DIR}/tt_shared_empty.c)
  add_dependencies(tt_shared tt_shared_map)
  set_target_properties(tt_shared PROPERTIES OUTPUT_NAME tubetree EXPORT_NAME tubetree
    VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
    LINK_DEPENDS ${tt_map} LINKER_LANGUAGE CXX)
  set(tt_whole "")
  foreach(lib tt_modules tt_preview tt_surface_seg tt_extraction tt_mesher)
    list(APPEND tt_whole $<TARGET_FILE:${lib}>)
    add_dependencies(tt_shared ${lib})
  endforeach()
  target_link_options(tt_shared PRIVATE -Wl,--version-script=${tt_map}
    $<$<NOT:$<BOOL:${TT_SANITIZE}>>:-Wl,--no-undefined>)
  # The archives whole, then as ordinary libraries for their own dependencies
  # (ITK, VTK, GDCM, OpenSubdiv, libspng, cJSON: shared system libraries).
  target_link_libraries(tt_shared PRIVATE -Wl,--whole-archive ${tt_whole} -Wl,--no-whole-archive
                        tt_modules tt_extraction tt_mesher)
  target_include_directories(tt_shared INTERFACE
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/mesher/include>
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/extraction/include>
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:include>)
endif()

# The Slicer description points at the README installed by cmake/tt_install.cmake.
include(GNUInstallDirs)
set_property(SOURCE src/slicer_xml.c APPEND PROPERTY COMPILE_DEFINITIONS
             "TT_DOCUMENTATION_URL=\"file://${CMAKE_INSTALL_FULL_DOCDIR}/README.md\"")

# The VTK / ParaView filter (owner: seg): its own shared library, so VTK and
# ParaView users link one library and include vtkTubeTreeSurfaceFilter.h.
# It reaches tubetree through libtubetree.so (only the public API), so it
# exports nothing but its class.
add_library(tt_vtkfilter SHARED src/vtkTubeTreeSurfaceFilter.cxx)
set_target_properties(tt_vtkfilter PROPERTIES VERSION ${PROJECT_VERSION}
                      SOVERSION ${PROJECT_VERSION_MAJOR})
target_include_directories(tt_vtkfilter PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/src>
                           $<INSTALL_INTERFACE:include/tubetree>)
# installed beside libtubetree.so.0, which it finds there ($ORIGIN)
set_target_properties(tt_vtkfilter PROPERTIES EXPORT_NAME vtkfilter INSTALL_RPATH "$ORIGIN")
target_link_libraries(tt_vtkfilter PUBLIC VTK::CommonCore VTK::CommonDataModel
                      VTK::CommonExecutionModel)
if(TARGET tt_shared)
  target_link_libraries(tt_vtkfilter PRIVATE tt_shared)
else()
  target_link_libraries(tt_vtkfilter PRIVATE tt_modules)
endif()
tt_strict(tt_vtkfilter)
vtk_module_autoinit(TARGETS tt_vtkfilter MODULES VTK::CommonCore VTK::CommonDataModel
                    VTK::CommonExecutionModel)
