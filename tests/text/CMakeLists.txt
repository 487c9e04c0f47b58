demla_add_test(demla_text_tests
  SOURCES test_number.cpp test_markup.cpp
  LIBS demla::text)
