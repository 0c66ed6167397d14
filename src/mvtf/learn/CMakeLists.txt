# Every .cpp of the module.
file(GLOB learn_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
target_sources(mvtf PRIVATE ${learn_sources})
