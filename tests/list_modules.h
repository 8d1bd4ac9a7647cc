/* Tests of the modules floor: one TT_TEST(name) per line. */
