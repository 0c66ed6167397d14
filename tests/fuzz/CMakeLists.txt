# libFuzzer targets for the volume header parsers (MVTF_BUILD_FUZZ=ON, clang; the "fuzz"
# preset). The parsers and the core they use are compiled here once more, instrumented
# for coverage (fuzzer-no-link) with AddressSanitizer and UndefinedBehaviorSanitizer, so a
# fuzz build needs neither the whole library nor sanitizer flags on every target.
# scripts/fuzz builds these and runs each for a bounded time.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "MVTF_BUILD_FUZZ needs clang (cmake --preset fuzz)")
endif()

set(mvtf_fuzz_sanitizers -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
set(mvtf_src ${PROJECT_SOURCE_DIR}/src/mvtf)
add_library(mvtf_fuzz_io STATIC
  ${mvtf_src}/core/error.cpp ${mvtf_src}/core/dtype.cpp ${mvtf_src}/core/grid.cpp ${mvtf_src}/core/volume.cpp ${mvtf_src}/core/json_limit.cpp
  ${mvtf_src}/io/bytes_io.cpp ${mvtf_src}/io/nrrd.cpp ${mvtf_src}/io/nifti.cpp ${mvtf_src}/io/metaimage.cpp
  ${mvtf_src}/io/vtk_image.cpp ${mvtf_src}/io/vtk_legacy.cpp)
target_include_directories(mvtf_fuzz_io PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_compile_options(mvtf_fuzz_io PRIVATE -fsanitize=fuzzer-no-link ${mvtf_fuzz_sanitizers})
target_link_libraries(mvtf_fuzz_io PUBLIC ZLIB::ZLIB nlohmann_json::nlohmann_json tinyxml2::tinyxml2)
target_link_options(mvtf_fuzz_io INTERFACE ${mvtf_fuzz_sanitizers})

foreach(target fuzz_nrrd_header fuzz_nifti_header fuzz_metaimage_header fuzz_vti_header fuzz_vtk_header)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE mvtf_fuzz_io)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer ${mvtf_fuzz_sanitizers})
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()

# Writes the seed corpus: small valid files of every layout the parsers know.
add_executable(fuzz_seeds fuzz_seeds.cpp)
target_link_libraries(fuzz_seeds PRIVATE mvtf_fuzz_io)
target_compile_options(fuzz_seeds PRIVATE ${mvtf_fuzz_sanitizers})
