# The second floor: volumes and vessel tracking.  Own algorithms in C; ITK only
# in the adapter translation units (few, because ITK headers are slow).
add_library(tt_extraction STATIC
  src/volume.c
)
target_include_directories(tt_extraction PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                         PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(tt_extraction PUBLIC tt_mesher)
tt_strict(tt_extraction)
