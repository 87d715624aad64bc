# The Python module `duet` (pybind11): built into ${PROJECT_BINARY_DIR}/python/duet so that
# PYTHONPATH=build/python finds it, installed into the interpreter's platlib (site-packages, or
# dist-packages for Debian's interpreter). Needs an interpreter with numpy and pybind11.

if(DUET_SANITIZE OR DUET_BUILD_FUZZERS)
  # An instrumented extension needs its runtime loaded before the interpreter starts.
  message(STATUS "duet: the Python module is not built with sanitizers or fuzzers")
  return()
endif()

# The interpreter: the one given (-DPython3_EXECUTABLE=…), else the first of `python3` on PATH
# and /usr/bin/python3 that can import numpy and pybind11 (a pyenv or venv python3 on PATH often
# lacks them while Debian's has python3-numpy and python3-pybind11).
if(NOT Python3_EXECUTABLE)
  find_program(DUET_PATH_PYTHON3 python3 NO_CACHE)
  foreach(candidate IN ITEMS "${DUET_PATH_PYTHON3}" /usr/bin/python3)
    if(candidate AND EXISTS "${candidate}")
      execute_process(COMMAND "${candidate}" -c "import numpy, pybind11"
                      RESULT_VARIABLE has_modules OUTPUT_QUIET ERROR_QUIET)
      if(has_modules EQUAL 0)
        set(Python3_EXECUTABLE "${candidate}" CACHE FILEPATH "Python interpreter of the duet module")
        break()
      endif()
    endif()
  endforeach()
  if(NOT Python3_EXECUTABLE)
    message(STATUS "duet: no Python 3 with numpy and pybind11 found (scripts/install-deps.sh "
                   "installs them); the Python module is not built")
    return()
  endif()
endif()

find_package(Python3 COMPONENTS Interpreter Development.Module)
execute_process(COMMAND "${Python3_EXECUTABLE}" -c "import pybind11; print(pybind11.get_cmake_dir())"
                OUTPUT_VARIABLE DUET_PYBIND11_DIR OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
find_package(pybind11 CONFIG HINTS "${DUET_PYBIND11_DIR}")
execute_process(COMMAND "${Python3_EXECUTABLE}" -c "import numpy"
                RESULT_VARIABLE DUET_PYTHON_NUMPY OUTPUT_QUIET ERROR_QUIET)
if(NOT Python3_FOUND OR NOT pybind11_FOUND OR NOT DUET_PYTHON_NUMPY EQUAL 0)
  message(STATUS "duet: ${Python3_EXECUTABLE} lacks its headers, pybind11 or numpy "
                 "(scripts/install-deps.sh installs them); the Python module is not built")
  return()
endif()
message(STATUS "duet: Python module for ${Python3_EXECUTABLE} (pybind11 ${pybind11_VERSION})")

set(DUET_PYTHON_DIR ${PROJECT_BINARY_DIR}/python/duet)
file(GLOB DUET_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
pybind11_add_module(duet_python MODULE ${DUET_PYTHON_SOURCES})
target_link_libraries(duet_python PRIVATE duet_all ${OpenCV_LIBS})
set_target_properties(duet_python PROPERTIES OUTPUT_NAME _duet LIBRARY_OUTPUT_DIRECTORY
                                             ${DUET_PYTHON_DIR})
duet_set_warnings(duet_python)

# The package's Python files beside the extension (copied again whenever they change).
set(DUET_PYTHON_FILES __init__.py __init__.pyi py.typed)
foreach(file IN LISTS DUET_PYTHON_FILES)
  configure_file(duet/${file} ${DUET_PYTHON_DIR}/${file} COPYONLY)
endforeach()

execute_process(
  COMMAND "${Python3_EXECUTABLE}" -c "import sysconfig; print(sysconfig.get_path('platlib'))"
  OUTPUT_VARIABLE DUET_PYTHON_PLATLIB OUTPUT_STRIP_TRAILING_WHITESPACE)
set(DUET_PYTHON_INSTALL_DIR "${DUET_PYTHON_PLATLIB}" CACHE PATH
    "Where cmake --install puts the duet Python package (the interpreter's platlib)")
install(TARGETS duet_python LIBRARY DESTINATION ${DUET_PYTHON_INSTALL_DIR}/duet)
list(TRANSFORM DUET_PYTHON_FILES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/duet/)
install(FILES ${DUET_PYTHON_FILES} DESTINATION ${DUET_PYTHON_INSTALL_DIR}/duet)

if(DUET_BUILD_TESTS)
  if(DEFINED ENV{DUET_DATA})
    set(DUET_PYTHON_TEST_DATA "$ENV{DUET_DATA}")
  else()
    get_filename_component(DUET_PYTHON_TEST_DATA "${PROJECT_SOURCE_DIR}/../shared/data" ABSOLUTE)
  endif()
  set(environment "PYTHONPATH=${PROJECT_BINARY_DIR}/python" "DUET_DATA=${DUET_PYTHON_TEST_DATA}"
                  "DUET_BINARY=$<TARGET_FILE:duet>" "MPLBACKEND=Agg" "PYTHONDONTWRITEBYTECODE=1")
  add_test(NAME python_tests
           COMMAND "${Python3_EXECUTABLE}" -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/tests
           WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
  set_tests_properties(python_tests PROPERTIES ENVIRONMENT "${environment}" LABELS "python"
                                               TIMEOUT 900)
  # The notebook example, as CI runs it: it writes its plot into the build folder; exit 77
  # (skipped) without the shared data.
  add_test(NAME python_notebook_example
           COMMAND "${Python3_EXECUTABLE}" ${PROJECT_SOURCE_DIR}/examples/notebook.py
                   --out ${PROJECT_BINARY_DIR}/python/notebook.png
           WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
  set_tests_properties(python_notebook_example PROPERTIES ENVIRONMENT "${environment}"
                                                          LABELS "python" SKIP_RETURN_CODE 77)
endif()
