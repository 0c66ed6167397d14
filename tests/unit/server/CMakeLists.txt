# API tests of mvtf_server (added from server/CMakeLists.txt). Like tests/unit/<module>,
# one executable of every *_test.cpp; the loopback load test runs the `mvtf` CLI as a
# second process, so it needs the CLI built.
find_package(GTest REQUIRED)
include(GoogleTest)
file(GLOB server_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
if(server_test_sources)
  add_executable(server_tests ${server_test_sources})
  target_link_libraries(server_tests PRIVATE mvtf_server GTest::gtest_main GTest::gmock PkgConfig::HTTPLIB)
  target_compile_definitions(server_tests PRIVATE
    MVTF_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    MVTF_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
  gtest_discover_tests(server_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)
endif()
