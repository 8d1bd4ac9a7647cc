/* Tests of the extraction floor: one TT_TEST(name) per line. */
TT_TEST(phantom_tree_shape)
TT_TEST(phantom_volume_axial)
TT_TEST(phantom_volume_oblique_anisotropic)
TT_TEST(phantom_volume_limit)
