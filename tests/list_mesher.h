/* Tests of the mesher floor: one TT_TEST(name) per line. */
TT_TEST(context_error_and_warnings)
TT_TEST(tree_from_points_basic)
TT_TEST(ideal_matches_brute_force)
TT_TEST(ideal_known_values)
TT_TEST(selfint_crossing_tubes)
TT_TEST(selfint_touching_faces_not_counted)
TT_TEST(selfint_folded_and_shared_vertex_crossing)
