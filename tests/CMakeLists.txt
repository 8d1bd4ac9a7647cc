# One test binary (tt_tests) with a list of tests; ctest runs each test in its
# own process so a crash fails one test, not the suite.  Exit 77 = skipped.
set(TT_TEST_LISTS list_mesher.h)
file(GLOB TT_TEST_SOURCES_MESHER CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mesher/test_*.c)
set(TT_TEST_SOURCES runner.c ${TT_TEST_SOURCES_MESHER})
set(TT_TEST_LIBS tt_mesher)
if(NOT TT_MESHER_ONLY)
  list(APPEND TT_TEST_LISTS list_extraction.h list_modules.h list_apps.h)
  file(GLOB TT_TEST_SOURCES_REST CONFIGURE_DEPENDS
       ${CMAKE_CURRENT_SOURCE_DIR}/extraction/test_*.c
       ${CMAKE_CURRENT_SOURCE_DIR}/modules/test_*.c
       ${CMAKE_CURRENT_SOURCE_DIR}/apps/test_*.c)
  list(APPEND TT_TEST_SOURCES ${TT_TEST_SOURCES_REST})
  list(APPEND TT_TEST_LIBS tt_modules tt_extraction cjson ${TT_TEST_LIBS_EXTRA})
endif()

add_executable(tt_tests ${TT_TEST_SOURCES})
target_include_directories(tt_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(tt_tests PRIVATE
  TT_SOURCE_DIR="${PROJECT_SOURCE_DIR}" TT_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}"
  $<$<BOOL:${TT_MESHER_ONLY}>:TT_MESHER_ONLY>)
target_link_libraries(tt_tests PRIVATE ${TT_TEST_LIBS})
tt_strict(tt_tests)

foreach(list ${TT_TEST_LISTS})
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${list})
  file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/${list} lines REGEX "^TT_TEST\\(")
  foreach(line ${lines})
    string(REGEX REPLACE "^TT_TEST\\(([A-Za-z0-9_]+)\\).*" "\\1" name "${line}")
    add_test(NAME ${name} COMMAND tt_tests ${name})
    set_tests_properties(${name} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
  endforeach()
endforeach()

# The ground floor needs only libc and libm: every object of tt_mesher in one
# shared library linked with -lm and --no-undefined (a symbol from anywhere
# else fails the link), and a test reading its dependencies (ldd) and its
# undefined symbols (nm).
if(TT_MESHER_ONLY AND NOT TT_SANITIZE AND NOT TT_FUZZ)
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/mesher_floor_empty.c "/* objects come from tt_mesher */\n")
  add_library(tt_mesher_floor SHARED ${CMAKE_CURRENT_BINARY_DIR}/mesher_floor_empty.c)
  add_dependencies(tt_mesher_floor tt_mesher)
  target_link_libraries(tt_mesher_floor PRIVATE -Wl,--whole-archive $<TARGET_FILE:tt_mesher>
                        -Wl,--no-whole-archive m)
  target_link_options(tt_mesher_floor PRIVATE -Wl,--no-undefined)
  add_test(NAME mesher_floor_needs_only_libc_libm
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mesher_floor.sh $<TARGET_FILE:tt_mesher_floor>)
endif()

add_subdirectory(bench)
# Fuzz targets and the replay of their corpora (owner: harden).
add_subdirectory(fuzz)
# The CLI under valgrind memcheck (owner: harden): not in sanitizer builds.
find_program(TT_VALGRIND valgrind)
if(NOT TT_MESHER_ONLY AND NOT TT_SANITIZE AND NOT TT_FUZZ AND TT_VALGRIND)
  add_test(NAME valgrind_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/valgrind.sh
           $<TARGET_FILE:tubetree> ${CMAKE_CURRENT_BINARY_DIR}/valgrind-work)
  set_tests_properties(valgrind_cli PROPERTIES TIMEOUT 900)
endif()

# vtkTubeTreeSurfaceFilter in a real VTK pipeline: a small C++ program of its
# own (the runner is C), one ctest entry (owner: seg).
if(NOT TT_MESHER_ONLY)
  add_executable(test_vtk_filter modules/test_vtk_filter.cxx)
  target_link_libraries(test_vtk_filter PRIVATE tt_vtkfilter VTK::FiltersCore VTK::FiltersSources)
  tt_strict(test_vtk_filter)
  vtk_module_autoinit(TARGETS test_vtk_filter MODULES VTK::FiltersCore VTK::FiltersSources)
  add_test(NAME vtk_filter_in_pipeline COMMAND test_vtk_filter)
endif()
# Cohorts on Snakemake and Slurm, the Orthanc plugin (owner: cohort).
add_subdirectory(cohort)

# The installed prefix: C consumers and the Python package (owner: install).
if(NOT TT_MESHER_ONLY AND NOT TT_SANITIZE AND NOT TT_FUZZ)
  add_subdirectory(install)
endif()
# The independent exact test (CGAL's self_intersections, owner: strict): a
# C++ tool reading a mesh file, the generator of the sample trees, and one
# ctest meshing a fixed sample through the CLI and asserting 0 pairs with
# either quad diagonal (tests/cgal/cgal_sample.sh).
find_path(TT_CGAL_INCLUDE CGAL/Polygon_mesh_processing/self_intersections.h)
find_library(TT_GMP gmp)
find_library(TT_MPFR mpfr)
add_executable(strict_trees cgal/strict_trees.c)
target_link_libraries(strict_trees PRIVATE tt_mesher m)
tt_strict(strict_trees)
if(NOT TT_MESHER_ONLY AND NOT TT_SANITIZE AND NOT TT_FUZZ AND TT_CGAL_INCLUDE AND TT_GMP AND TT_MPFR)
  add_executable(cgal_selfint cgal/cgal_selfint.cxx)
  target_include_directories(cgal_selfint SYSTEM PRIVATE ${TT_CGAL_INCLUDE})
  target_compile_options(cgal_selfint PRIVATE -O2)
  target_compile_definitions(cgal_selfint PRIVATE NDEBUG)
  target_link_libraries(cgal_selfint PRIVATE ${TT_MPFR} ${TT_GMP})
  add_test(NAME cgal_selfint_sample_clean
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cgal/cgal_sample.sh test
                   ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} ${CMAKE_CURRENT_BINARY_DIR}/cgal-work
                   ${PROJECT_SOURCE_DIR}/../shared/data)
  set_tests_properties(cgal_selfint_sample_clean PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900)
endif()
