# Benchmark programs (bench_*): print figures, never part of the test suite.
# io: writing a level-2-sized mesh as PLY/OBJ (mesher floor only)
add_executable(bench_write bench_write.c)
target_link_libraries(bench_write PRIVATE tt_mesher m)
tt_strict(bench_write)
if(NOT TT_MESHER_ONLY)
  # osd: subdivision and mesh export
  foreach(b bench_subdivide bench_export)
    add_executable(${b} ${b}.c)
    target_link_libraries(${b} PRIVATE tt_modules tt_extraction tt_mesher m)
    tt_strict(${b})
  endforeach()
endif()
