/* Tests of the extraction floor: one TT_TEST(name) per line. */
TT_TEST(phantom_tree_shape)
TT_TEST(phantom_volume_axial)
TT_TEST(phantom_volume_oblique_anisotropic)
TT_TEST(phantom_volume_limit)
TT_TEST(thin_cylinder_to_line)
TT_TEST(thin_torus_keeps_loop)
TT_TEST(thin_y_three_branches)
TT_TEST(thin_empty_and_tiny)
