# Tests of text/: the input-file reader and the number parser.
add_executable(text_tests
  input_file_test.cpp
  number_text_test.cpp
)
target_link_libraries(text_tests PRIVATE kinhaptics::text kinhaptics::options test_util GTest::gtest_main)
gtest_discover_tests(text_tests DISCOVERY_MODE PRE_TEST)
