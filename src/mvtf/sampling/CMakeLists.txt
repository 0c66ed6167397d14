# Every .cpp of the module.
file(GLOB sampling_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
target_sources(mvtf PRIVATE ${sampling_sources})
