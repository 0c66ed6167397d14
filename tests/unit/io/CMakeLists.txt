file(GLOB io_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
if(io_test_sources)
  mvtf_test(io_tests ${io_test_sources})
endif()

# The readers, the TF parser and the HTTP API under libFuzzer: configures the "fuzz" preset
# (clang) into build-fuzz, builds the fuzz targets (the library instrumented for fuzz_http:
# minutes on a fresh machine) and runs each for 20 s from a seed corpus (scripts/fuzz).
add_test(NAME fuzz_headers COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/fuzz ${PROJECT_SOURCE_DIR}/build-fuzz 20)
set_tests_properties(fuzz_headers PROPERTIES TIMEOUT 1800 LABELS fuzz RUN_SERIAL TRUE)
