# libFuzzer targets for the volume readers, manifests, Zarr arrays and the TF parser (MVTF_BUILD_FUZZ=ON, clang; the "fuzz"
# preset). The parsers and the core they use are compiled here once more, instrumented
# for coverage (fuzzer-no-link) with AddressSanitizer and UndefinedBehaviorSanitizer, so a
# fuzz build needs neither the whole library nor sanitizer flags on every target.
# scripts/fuzz builds these and runs each for a bounded time.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "MVTF_BUILD_FUZZ needs clang (cmake --preset fuzz)")
endif()

set(mvtf_fuzz_sanitizers -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
set(mvtf_src ${PROJECT_SOURCE_DIR}/src/mvtf)
# The whole core and io (a manifest reaches every reader: GDCM and netCDF are linked, not
# instrumented), the TF module for its JSON parser, and the store's Zarr arrays.
find_package(JPEG REQUIRED)  # io/image.cpp (found in src/mvtf's scope too, not globally)
file(GLOB mvtf_fuzz_core ${mvtf_src}/core/*.cpp)
file(GLOB mvtf_fuzz_io_sources ${mvtf_src}/io/*.cpp)
file(GLOB mvtf_fuzz_tf ${mvtf_src}/tf/*.cpp)
add_library(mvtf_fuzz_io STATIC ${mvtf_fuzz_core} ${mvtf_fuzz_io_sources} ${mvtf_fuzz_tf} ${mvtf_src}/store/zarr.cpp)
target_include_directories(mvtf_fuzz_io PUBLIC ${PROJECT_SOURCE_DIR}/src PRIVATE ${SEGYIO_INCLUDE_DIR})
target_compile_options(mvtf_fuzz_io PRIVATE -fsanitize=fuzzer-no-link ${mvtf_fuzz_sanitizers})
target_link_libraries(mvtf_fuzz_io PUBLIC ZLIB::ZLIB PNG::PNG JPEG::JPEG nlohmann_json::nlohmann_json
  tinyxml2::tinyxml2 TBB::tbb Eigen3::Eigen ${SEGYIO_LIBRARY} gdcmMSFF PkgConfig::MVTF_ZSTD PkgConfig::MVTF_BLOSC)
if(netCDF_FOUND)
  target_link_libraries(mvtf_fuzz_io PUBLIC netCDF::netcdf)
else()
  target_link_libraries(mvtf_fuzz_io PUBLIC ${NETCDF_LIBRARY})
endif()
target_link_options(mvtf_fuzz_io INTERFACE ${mvtf_fuzz_sanitizers})

foreach(target fuzz_nrrd_header fuzz_nifti_header fuzz_metaimage_header fuzz_vti_header fuzz_vtk_header
        fuzz_pvti_header fuzz_raw_sidecar fuzz_segy fuzz_tf_json fuzz_zarr_array fuzz_manifest)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE mvtf_fuzz_io)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer ${mvtf_fuzz_sanitizers})
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()

# The HTTP layer and the store over the whole library: in this build mvtf and mvtf_server
# are compiled instrumented too (the fuzz build takes minutes longer for it).
if(TARGET mvtf_server)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib>=0.11)  # server/'s scope only
  foreach(lib mvtf mvtf_server)
    target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link ${mvtf_fuzz_sanitizers})
  endforeach()
  add_executable(fuzz_http fuzz_http.cpp)
  target_link_libraries(fuzz_http PRIVATE mvtf_server PkgConfig::HTTPLIB)
  # The store's metadata over a real store: the whole library, as instrumented for fuzz_http.
  add_executable(fuzz_store_meta fuzz_store_meta.cpp)
  target_link_libraries(fuzz_store_meta PRIVATE mvtf)
  foreach(target fuzz_http fuzz_store_meta)
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer ${mvtf_fuzz_sanitizers})
    target_link_options(${target} PRIVATE -fsanitize=fuzzer ${mvtf_fuzz_sanitizers})
  endforeach()
endif()

# Writes the seed corpus: small valid files of every layout the parsers know.
add_executable(fuzz_seeds fuzz_seeds.cpp)
target_link_libraries(fuzz_seeds PRIVATE mvtf_fuzz_io)
target_compile_options(fuzz_seeds PRIVATE ${mvtf_fuzz_sanitizers})
