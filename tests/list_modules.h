/* Tests of the modules floor: one TT_TEST(name) per line. */
TT_TEST(subdivide_quad_counts)
TT_TEST(subdivide_face_provenance)
TT_TEST(subdivide_limit_radius_true)
TT_TEST(subdivide_open_ends_planar_and_normals_outward)
TT_TEST(subdivide_fit_straight_tube)
TT_TEST(subdivide_rejects_bad_input)
