# The second floor: volumes and vessel tracking.  Own algorithms in C; ITK only
# in the adapter translation units (few, because ITK headers are slow).
add_library(tt_extraction STATIC
  src/volume.c
  src/grid.c src/lumen.c src/thinning.c src/skeleton.c src/radii.c src/outer_wall.c src/cross_section.c src/tree_clean.c src/tree_roots.c src/extract.c src/seed.c src/more_trees.c src/intensity.c src/lumen_band.c src/lumen_neck.c src/plausible.c src/evaluate.c src/smooth.c
  src/phantom.c src/phantom_kinds.c src/read.c src/volume_check.c src/volume_isolated.c src/isolate.c src/dicom_series.c src/dicom_precheck.c src/dicom_write.c src/labelmap.c src/mask_wall.c
)
target_include_directories(tt_extraction PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                         PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
find_package(ZLIB REQUIRED) # volume_check.c: the length of compressed voxel data
target_link_libraries(tt_extraction PUBLIC tt_mesher PRIVATE tt_extraction_itk ZLIB::ZLIB)
tt_strict(tt_extraction)

# The ITK adapters (extern "C" headers, no own algorithms): the only
# translation units that see ITK headers, in one target.
if(TT_FUZZ_ITK_LIB)
  # Fuzz build (clang): Debian's ITK headers accept only GCC, so the adapters
  # come prebuilt from a GCC build (tests/fuzz/run.sh passes its library).
  add_library(tt_extraction_itk STATIC IMPORTED)
  set_target_properties(tt_extraction_itk PROPERTIES IMPORTED_LOCATION ${TT_FUZZ_ITK_LIB}
                        IMPORTED_LINK_INTERFACE_LANGUAGES CXX
                        INTERFACE_LINK_LIBRARIES "${ITK_LIBRARIES};gdcmMSFF")
else()
add_library(tt_extraction_itk STATIC
  src/itk_filters.cxx
  src/itk_io.cxx
)
target_include_directories(tt_extraction_itk SYSTEM PRIVATE ${ITK_INCLUDE_DIRS})
target_link_libraries(tt_extraction_itk PRIVATE ${ITK_LIBRARIES} gdcmMSFF)
tt_strict(tt_extraction_itk)
if(TT_SANITIZE)
  # UBSan flags pointer arithmetic on null inside ITK 5.2's own templates
  # (ConstNeighborhoodIterator::SetPixelPointers via BinaryContourImageFilter);
  # these adapters hold no own algorithms, ASan stays on.
  target_compile_options(tt_extraction_itk PRIVATE -fno-sanitize=pointer-overflow)
endif()
endif()
