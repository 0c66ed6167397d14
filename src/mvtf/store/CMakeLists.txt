# Every .cpp of the module; chunks are compressed with blosc or zstd (numcodecs' codecs,
# so zarr-python reads them).
file(GLOB store_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
target_sources(mvtf PRIVATE ${store_sources})
find_package(PkgConfig REQUIRED)
pkg_check_modules(MVTF_ZSTD REQUIRED IMPORTED_TARGET GLOBAL libzstd)
pkg_check_modules(MVTF_BLOSC REQUIRED IMPORTED_TARGET GLOBAL blosc)
target_link_libraries(mvtf PRIVATE PkgConfig::MVTF_ZSTD PkgConfig::MVTF_BLOSC)
