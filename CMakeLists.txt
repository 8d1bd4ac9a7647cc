cmake_minimum_required(VERSION 3.20)
# C for all own logic; CXX only for the thin adapters to ITK, VTK, GDCM and
# OpenSubdiv (and because ITK's find module runs a C and a C++ try-compile).
project(tubetree VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(TT_MESHER_ONLY "Build only the pure-C mesher floor and its tests (no ITK/VTK/GDCM/OpenSubdiv)" OFF)
option(TT_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(TT_FUZZ "Build libFuzzer targets (needs clang)" OFF)
# Warnings fail the build only where we say so (the ci-* presets, which
# tests/run.sh uses): a user's build on another compiler warns and goes on.
option(TT_WITH_OSD "Subdivision with OpenSubdiv (OFF: tt_subdivide and --level > 0 report 'not in this build')" ON)
option(TT_WERROR "Treat warnings in own code as errors (the ci-* presets)" OFF)

if(TT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(TT_FUZZ)
  # Coverage for libFuzzer in every own target; the fuzz_* executables add
  # -fsanitize=fuzzer (tests/fuzz).  Configure with CC=clang-14 CXX=clang++-14.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined -g)
  add_link_options(-fsanitize=address,undefined)
endif()

# Warnings for own code (never for third-party headers, which are included
# as SYSTEM by their imported targets); errors with TT_WERROR.
function(tt_strict target)
  target_compile_options(${target} PRIVATE
    $<$<COMPILE_LANGUAGE:C>:-Wall -Wextra -Wshadow -Wstrict-prototypes -Wno-unused-parameter>
    $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wno-unused-parameter>
    $<$<BOOL:${TT_WERROR}>:-Werror>)
endfunction()

add_subdirectory(mesher)
if(NOT TT_MESHER_ONLY)
  # --- Debian bookworm's libraries (installed by apps/install-deps.sh) ---
  find_package(ITK 5.2 REQUIRED COMPONENTS
    ITKCommon ITKIOImageBase ITKIOGDCM ITKIONIFTI ITKIONRRD ITKIOMeta
    ITKImageFeature ITKDistanceMap ITKImageIntensity ITKThresholding
    ITKImageGrid ITKSmoothing ITKImageFilterBase ITKSpatialObjects ITKIOSpatialObjects)
  find_package(VTK 9.1 REQUIRED COMPONENTS
    CommonCore CommonDataModel CommonExecutionModel IOXML IOLegacy IOGeometry
    FiltersCore FiltersGeneral FiltersSources)
  find_package(GDCM REQUIRED CONFIG)
  find_package(cJSON REQUIRED CONFIG)
  # OpenSubdiv's shipped CMake config is broken on bookworm (it names a static
  # libosdCPU.a that is not installed): import the shared library ourselves.
  if(TT_WITH_OSD)
    find_path(OSD_INCLUDE_DIR opensubdiv/far/topologyRefinerFactory.h REQUIRED)
    find_library(OSD_CPU_LIBRARY osdCPU REQUIRED)
    add_library(tt_osd SHARED IMPORTED)
    set_target_properties(tt_osd PROPERTIES IMPORTED_LOCATION ${OSD_CPU_LIBRARY}
                          INTERFACE_INCLUDE_DIRECTORIES ${OSD_INCLUDE_DIR})
  endif()
  find_library(SPNG_LIBRARY spng REQUIRED)
  find_path(SPNG_INCLUDE_DIR spng.h REQUIRED)
  add_library(tt_spng SHARED IMPORTED)
  set_target_properties(tt_spng PROPERTIES IMPORTED_LOCATION ${SPNG_LIBRARY}
                        INTERFACE_INCLUDE_DIRECTORIES ${SPNG_INCLUDE_DIR})
  add_subdirectory(extraction)
  add_subdirectory(modules)
  add_subdirectory(apps)
  if(NOT TT_FUZZ)
    include(cmake/tt_install.cmake)
  endif()
endif()

enable_testing()
add_subdirectory(tests)
