# mvtf_server: the studio's HTTP API (cpp-httplib, Debian's libcpp-httplib-dev 0.11 as a
# compiled library found through pkg-config) over the mvtf library.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib>=0.11)

file(GLOB server_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(mvtf_server STATIC ${server_sources})
target_include_directories(mvtf_server PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mvtf_server PUBLIC mvtf PRIVATE PkgConfig::HTTPLIB Threads::Threads)
# Where `mvtf serve` finds the built UI by default (web/CMakeLists.txt builds it there).
set(MVTF_WEB_DIST_DIR ${CMAKE_BINARY_DIR}/web/dist CACHE INTERNAL "")
target_compile_definitions(mvtf_server PUBLIC MVTF_WITH_SERVER=1 MVTF_WEB_DIST_DIR="${MVTF_WEB_DIST_DIR}")

# The API tests live in tests/unit/server; tests/CMakeLists.txt's module list is fixed, so
# they are added from here.
if(MVTF_BUILD_TESTS AND EXISTS ${PROJECT_SOURCE_DIR}/tests/unit/server/CMakeLists.txt)
  add_subdirectory(${PROJECT_SOURCE_DIR}/tests/unit/server ${CMAKE_BINARY_DIR}/tests/unit/server)
endif()
