/* Tests of the mesher floor: one TT_TEST(name) per line. */
TT_TEST(context_error_and_warnings)
TT_TEST(tree_from_points_basic)
TT_TEST(ideal_matches_brute_force)
TT_TEST(ideal_known_values)
