# Tests of demla::compare: one file per source file of compare/src.
demla_add_test(demla_compare_tests
  SOURCES
    test_process.cpp
  LIBS demla::compare)
