# The top floor: the tubetree command line.  It uses only public headers.
add_executable(tubetree
  tubetree.c
)
target_link_libraries(tubetree PRIVATE tt_modules tt_extraction tt_mesher)
tt_strict(tubetree)
