# One library, one folder per stage; each folder's CMakeLists adds its sources.
find_package(JPEG REQUIRED)  # io/image.cpp: JPEG frames for streaming
add_library(mvtf)
add_library(mvtf::mvtf ALIAS mvtf)
target_include_directories(mvtf PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(mvtf
  PUBLIC TBB::tbb Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE ZLIB::ZLIB PNG::PNG JPEG::JPEG ${SEGYIO_LIBRARY} gdcmMSFF tinyxml2::tinyxml2 Threads::Threads)
target_include_directories(mvtf PRIVATE ${SEGYIO_INCLUDE_DIR})
if(netCDF_FOUND)
  target_link_libraries(mvtf PRIVATE netCDF::netcdf)
else()
  target_link_libraries(mvtf PRIVATE ${NETCDF_LIBRARY})
endif()

foreach(module core io synth attributes analysis tf learn imgproc sampling guideme render store)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
