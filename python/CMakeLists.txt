# The Python package `robohop` (pybind11 from Debian: python3-pybind11 /
# pybind11-dev, for Debian's /usr/bin/python3). Built only when Python and
# pybind11 are found: `PYTHONPATH=build/python /usr/bin/python3 -c "import robohop"`.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python 3 QUIET COMPONENTS Interpreter Development.Module)
if(Python_FOUND)
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 2.6 CONFIG QUIET)
endif()
if(NOT Python_FOUND OR NOT pybind11_FOUND)
  message(STATUS "robohop: Python package OFF (needs python3-dev and pybind11-dev: scripts/install_deps.sh)")
  return()
endif()
message(STATUS "robohop: Python package ON (${Python_EXECUTABLE}, pybind11 ${pybind11_VERSION})")

set(ROBOHOP_PYTHON_DIR ${PROJECT_BINARY_DIR}/python/robohop)
pybind11_add_module(_robohop MODULE src/bind_map.cc src/bind_nav.cc src/bind_query.cc src/bind_bench.cc src/bind_sessions.cc)
target_link_libraries(_robohop PRIVATE robohop_storage robohop_planning robohop_mapping robohop_localization
                      robohop_navigation robohop_queries robohop_simulation robohop_report robohop_sessions nlohmann_json::nlohmann_json)
set_target_properties(_robohop PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${ROBOHOP_PYTHON_DIR})
target_compile_definitions(_robohop PRIVATE ROBOHOP_VERSION="${PROJECT_VERSION}")
# The plugins (torch, OpenCV I/O) are loaded on demand, never at import.
add_dependencies(_robohop robohop_opencv_io)

# The pure-Python part beside the extension, in the build tree.
set(ROBOHOP_PYTHON_FILES __init__.py __init__.pyi sim.pyi py.typed)
foreach(f ${ROBOHOP_PYTHON_FILES})
  configure_file(robohop/${f} ${ROBOHOP_PYTHON_DIR}/${f} COPYONLY)
endforeach()

# Installed where Debian's python3 finds it: /usr/lib/python3/dist-packages
# for the /usr prefix, lib/python3.X/dist-packages under any other (Debian's
# /usr/local/lib/python3.X/dist-packages); relative to the prefix.
if(NOT DEFINED ROBOHOP_PYTHON_INSTALL_DIR)
  if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
    execute_process(COMMAND ${Python_EXECUTABLE} -c
      "import sysconfig; s = 'deb_system' if 'deb_system' in sysconfig.get_scheme_names() else 'posix_prefix'; print(sysconfig.get_path('purelib', s, vars={'base': '.'}))"
      OUTPUT_VARIABLE _py_dir OUTPUT_STRIP_TRAILING_WHITESPACE)
  else()
    set(_py_dir "lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages")
  endif()
  string(REGEX REPLACE "^\\./" "" _py_dir "${_py_dir}")
  set(ROBOHOP_PYTHON_INSTALL_DIR "${_py_dir}" CACHE STRING "Where the robohop Python package is installed (relative to the prefix)")
endif()
install(TARGETS _robohop LIBRARY DESTINATION ${ROBOHOP_PYTHON_INSTALL_DIR}/robohop)
foreach(f ${ROBOHOP_PYTHON_FILES})
  install(FILES robohop/${f} DESTINATION ${ROBOHOP_PYTHON_INSTALL_DIR}/robohop)
endforeach()

if(ROBOHOP_BUILD_TESTS)
  # One CTest entry for the pytest suite (python/tests), against the build
  # tree's package and CLI. pytest exits 5 when it collects no test, which
  # CTest counts as a failure like any non-zero status.
  # The tests on Gardens Point (../shared/data) are an entry of their own,
  # which exits 77 (reported as skipped) when they skip for want of the data.
  set(_pytest_env PYTHONPATH=${PROJECT_BINARY_DIR}/python PYTHONDONTWRITEBYTECODE=1
                  ROBOHOP_BIN=$<TARGET_FILE:robohop> ROBOHOP_SOURCE_DIR=${PROJECT_SOURCE_DIR}
                  ROBOHOP_TEST_MODELS_DIR=${PROJECT_BINARY_DIR}/test_models)
  add_test(NAME python_tests
           COMMAND ${CMAKE_COMMAND} -E env ${_pytest_env}
                   ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider -k "not gardens_point"
                   ${CMAKE_CURRENT_SOURCE_DIR}/tests
           WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
  set_tests_properties(python_tests PROPERTIES TIMEOUT 300)
  add_test(NAME python_gardens_point_tests
           COMMAND ${CMAKE_COMMAND} -E env ${_pytest_env} ROBOHOP_PYTEST_SKIP_EXIT=77
                   ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider -k gardens_point
                   ${CMAKE_CURRENT_SOURCE_DIR}/tests
           WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
  set_tests_properties(python_gardens_point_tests PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77)
  # Importing the package must not load libtorch (nor numpy): checked in
  # the importing process's /proc/self/maps. (Its wall time is measured by
  # bench/startup.py --python, not tested.)
  add_test(NAME python_import_loads_no_libtorch
           COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${PROJECT_BINARY_DIR}/python PYTHONDONTWRITEBYTECODE=1
                   ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/tests/import_check.py)
  set_tests_properties(python_import_loads_no_libtorch PROPERTIES TIMEOUT 60)
  # The overhead benchmark still runs (tiny sizes; its numbers are not
  # checked: speed targets live in bench/, README's Performance).
  add_test(NAME python_overhead_bench_runs
           COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${PROJECT_BINARY_DIR}/python PYTHONDONTWRITEBYTECODE=1
                   ${Python_EXECUTABLE} ${PROJECT_SOURCE_DIR}/bench/python_overhead.py --nodes 2000 --rounds 1
                   --seconds 0.05 --json)
  set_tests_properties(python_overhead_bench_runs PROPERTIES TIMEOUT 120)
endif()
