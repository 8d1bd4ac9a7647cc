# The top floor: the tubetree command line.  It uses only public headers.
add_executable(tubetree
  tubetree.c
  cli.c cmd_mesh.c cmd_check.c cmd_prepare.c cmd_extract.c cmd_run.c cmd_demo.c cmd_slicer.c cmd_phantom.c
)
target_link_libraries(tubetree PRIVATE tt_modules tt_extraction tt_mesher cjson)
tt_strict(tubetree)
add_subdirectory(orthanc)
