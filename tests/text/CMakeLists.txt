demla_add_test(demla_text_tests
  SOURCES test_number.cpp
  LIBS demla::text)
