# The Python module `mvtf` (pybind11) for Debian's /usr/bin/python3, built into
# <build>/python so that `PYTHONPATH=<build>/python /usr/bin/python3 -c "import mvtf"` works
# (docs/python.md). The interpreter is pinned: other pythons on PATH (pyenv) lack NumPy and
# would build an extension for another ABI.
set(MVTF_PYTHON /usr/bin/python3 CACHE FILEPATH "Python interpreter the module is built for")
set(Python_EXECUTABLE ${MVTF_PYTHON})
find_package(Python 3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG)
if(NOT pybind11_FOUND)
  message(FATAL_ERROR "pybind11 not found: apt-get install pybind11-dev, or configure with -DMVTF_WITH_PYTHON=OFF")
endif()

# One file per library module; bindings of modules that are not in the tree yet are absent.
set(mvtf_python_sources
  src/module.cpp src/common.cpp src/bind_core.cpp src/bind_io.cpp src/bind_synth.cpp src/bind_attributes.cpp
  src/bind_tf.cpp src/bind_analysis.cpp src/bind_guideme.cpp src/bind_render.cpp
  src/bind_learn.cpp src/bind_sampling.cpp src/bind_store.cpp)
# NO_EXTRAS: no LTO (a 30 s serial link for nothing measurable here) and no stripping.
pybind11_add_module(mvtf_python NO_EXTRAS ${mvtf_python_sources})
set_target_properties(mvtf_python PROPERTIES OUTPUT_NAME mvtf LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
target_link_libraries(mvtf_python PRIVATE mvtf::mvtf)
target_compile_definitions(mvtf_python PRIVATE MVTF_VERSION="${PROJECT_VERSION}")

# pytest through ctest: one test per file so that `ctest -j` runs them side by side.
if(MVTF_BUILD_TESTS)
  file(GLOB mvtf_python_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py)
  foreach(test_file ${mvtf_python_tests})
    get_filename_component(test_name ${test_file} NAME_WE)
    add_test(NAME python.${test_name}
             COMMAND ${MVTF_PYTHON} -m pytest -q -p no:cacheprovider ${test_file})
    set_tests_properties(python.${test_name} PROPERTIES
      ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1;MVTF_SOURCE_DIR=${PROJECT_SOURCE_DIR};OMP_NUM_THREADS=1"
      TIMEOUT 300)
  endforeach()
endif()
