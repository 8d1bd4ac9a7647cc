# libtubetree_orthanc.so: the Orthanc plugin (C11 on Orthanc's C plugin SDK,
# Debian orthanc-dev).  Built only when OrthancCPlugin.h is found, and not in
# sanitizer/fuzz builds (Orthanc is not instrumented: it could not load it).
if(TT_SANITIZE OR TT_FUZZ)
  return()
endif()
find_path(ORTHANC_PLUGIN_INCLUDE_DIR orthanc/OrthancCPlugin.h)
if(NOT ORTHANC_PLUGIN_INCLUDE_DIR)
  message(STATUS "tubetree: orthanc/OrthancCPlugin.h not found (Debian orthanc-dev): no Orthanc plugin")
  return()
endif()
find_package(Threads REQUIRED)
add_library(tubetree_orthanc MODULE plugin.c jobs.c)
set_target_properties(tubetree_orthanc PROPERTIES PREFIX "lib" C_VISIBILITY_PRESET hidden
                      CXX_VISIBILITY_PRESET hidden)
target_include_directories(tubetree_orthanc SYSTEM PRIVATE ${ORTHANC_PLUGIN_INCLUDE_DIR})
target_link_libraries(tubetree_orthanc PRIVATE tt_modules tt_extraction tt_mesher cjson Threads::Threads)
# no undefined symbols left for Orthanc's dlopen to trip over
target_link_options(tubetree_orthanc PRIVATE -Wl,--no-undefined)
tt_strict(tubetree_orthanc)
