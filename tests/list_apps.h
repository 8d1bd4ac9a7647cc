/* Tests of the apps floor: one TT_TEST(name) per line. */
TT_TEST(cli_mesh_base_and_check)
TT_TEST(cli_mesh_levels_and_caps)
TT_TEST(cli_bad_options_name_the_option)
TT_TEST(cli_bad_input_names_the_file_leaves_nothing)
TT_TEST(cli_run_outdir_safety)
TT_TEST(cli_run_centerlines_end_to_end)
TT_TEST(cli_xml_for_slicer)
TT_TEST(cli_phantom_extract_run_and_slicer)
