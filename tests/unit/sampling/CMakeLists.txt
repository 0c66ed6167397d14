file(GLOB sampling_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
if(sampling_test_sources)
  mvtf_test(sampling_tests ${sampling_test_sources})
endif()
