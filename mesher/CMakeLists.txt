# The ground floor: pure C11, libc and libm only.
add_library(tt_mesher
  src/context.c
  src/tree.c
  src/mesh.c
  src/output.c
  src/ideal.c
  src/selfint.c
)
target_include_directories(tt_mesher PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                     PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(tt_mesher PUBLIC m)
tt_strict(tt_mesher)
