file(GLOB store_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
if(store_test_sources)
  mvtf_test(store_tests ${store_test_sources})
endif()
