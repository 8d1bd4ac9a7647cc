# The ground floor: pure C11, libc and libm only.
add_library(tt_mesher
  src/context.c
  src/tree.c
  src/mesh.c
  src/output.c
  src/stale.c
  src/line_reader.c
  src/swc.c
  src/mesh_io.c
  src/mesh_obj.c
  src/mesh_ply.c
  src/example_tree.c
  src/ideal.c
  src/selfint.c src/move_guarded.c
  src/selfint_cache.c
  src/prepare.c
  src/prepare_poly.c
  src/prepare_joint.c
  src/prepare_memo.c
  src/prepare_verify.c
  src/prepare_check.c
  src/paths_to_tree.c
  src/tre.c
  src/derived.c
  src/frames.c
  src/tile.c
  src/check.c
  src/random_tree.c
  src/normals.c
  src/fidelity.c
  src/fit.c
  src/fit_hold.c
  src/fit_project.c
)
target_include_directories(tt_mesher PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                     PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(tt_mesher PUBLIC m)
tt_strict(tt_mesher)
# The ground floor is also -Wconversion clean (implicit narrowing and sign
# changes spelled out).
target_compile_options(tt_mesher PRIVATE $<$<COMPILE_LANGUAGE:C>:-Wconversion>)
