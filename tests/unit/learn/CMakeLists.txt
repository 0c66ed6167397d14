file(GLOB learn_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
if(learn_test_sources)
  mvtf_test(learn_tests ${learn_test_sources})
endif()
