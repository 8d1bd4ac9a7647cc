/* Tests of the extraction floor: one TT_TEST(name) per line. */
