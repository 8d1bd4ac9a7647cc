/* Tests of the apps floor: one TT_TEST(name) per line. */
