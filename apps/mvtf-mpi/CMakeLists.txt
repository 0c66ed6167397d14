# mvtf-mpi: the store build (with derived attributes and per-brick GMMs) split across MPI
# ranks (Debian's OpenMPI). CTest checks that 2 ranks write a store byte-identical to the
# serial `mvtf store build`.
find_package(MPI COMPONENTS CXX)
if(NOT MPI_CXX_FOUND)
  message(STATUS "mvtf-mpi: MPI not found, not built")
  return()
endif()
add_executable(mvtf_mpi main.cpp)
set_target_properties(mvtf_mpi PROPERTIES OUTPUT_NAME mvtf-mpi)
target_link_libraries(mvtf_mpi PRIVATE mvtf MPI::MPI_CXX)
if(CLI11_FOUND)
  target_link_libraries(mvtf_mpi PRIVATE CLI11::CLI11)
endif()
if(MVTF_BUILD_TESTS)
  add_test(NAME mvtf_mpi.build_matches_serial
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mpi_matches_serial.sh $<TARGET_FILE:mvtf_cli> $<TARGET_FILE:mvtf_mpi>
                   ${MPIEXEC_EXECUTABLE})
  set_tests_properties(mvtf_mpi.build_matches_serial PROPERTIES TIMEOUT 120)
endif()
