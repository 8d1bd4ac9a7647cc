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
  src/stage_subdivide.c src/stage_export.c)
