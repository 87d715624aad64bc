cmake_minimum_required(VERSION 3.22)
project(duet VERSION 0.1.0 LANGUAGES CXX)

# Options default on only when duet is the top-level project (as fmt does).
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(DUET_TOP_LEVEL ON)
else()
  set(DUET_TOP_LEVEL OFF)
endif()
option(DUET_BUILD_TESTS "Build the GoogleTest suites" ${DUET_TOP_LEVEL})
option(DUET_BUILD_BENCHMARKS "Build the Google Benchmark programs" ${DUET_TOP_LEVEL})
option(DUET_BUILD_FUZZERS "Build libFuzzer targets (needs clang)" OFF)
# The fuzzers' sanitizers. Long local runs may use "undefined" alone: without AddressSanitizer a
# fuzzer runs several times as many inputs a second (README, "Fuzzing").
set(DUET_FUZZ_SANITIZERS "address,undefined" CACHE STRING "sanitizers of the libFuzzer targets")
option(DUET_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(DUET_WERROR "Treat warnings as errors" ON)
# The Python module (python/): skipped, with a message, where no interpreter with pybind11 and
# numpy is found.
option(DUET_BUILD_PYTHON "Build the Python module" ON)
# Off by default: with AVX enabled, GCC 12 reports false -Warray-bounds/-Wmaybe-uninitialized
# inside Eigen's vectorised loads, which -Werror turns into failures.
option(DUET_NATIVE "Optimise for AVX2/FMA CPUs (-march=x86-64-v3)" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
# The installed package's config finds the same components (cmake/DuetInstall.cmake).
set(DUET_OPENCV_COMPONENTS core imgproc imgcodecs videoio calib3d video)
find_package(OpenCV 4 REQUIRED COMPONENTS ${DUET_OPENCV_COMPONENTS})
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(fmt REQUIRED)
find_package(Threads REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)  # SHA-256 for `duet data fetch`
# PLplot draws the evaluation plots. Through pkg-config: Debian's plplotConfig.cmake requires
# every language binding to be installed.
find_package(PkgConfig REQUIRED)
pkg_check_modules(PLPLOT REQUIRED IMPORTED_TARGET plplot)

include(cmake/DuetHelpers.cmake)
if(DUET_NATIVE AND NOT DUET_SANITIZE)
  # The HMM kernels and the tracker are dense linear algebra; AVX2/FMA roughly double Eigen's speed.
  # Not -march=native: with AVX-512 GCC 12 warns falsely inside its own intrinsics headers.
  add_compile_options(-march=x86-64-v3)
endif()
if(DUET_BUILD_FUZZERS)
  # Coverage instrumentation for every library the fuzzers link.
  add_compile_options(-fsanitize=fuzzer-no-link)
  if(NOT DUET_SANITIZE)
    # The fuzzers' sanitizers in those libraries too (DUET_SANITIZE adds its own): otherwise only
    # the harness is checked and undefined behaviour in a reader goes unseen. Every report stops
    # the run, so that libFuzzer keeps the input.
    add_compile_options(-fsanitize=${DUET_FUZZ_SANITIZERS} -fno-sanitize-recover=all)
    add_link_options(-fsanitize=${DUET_FUZZ_SANITIZERS})
  endif()
endif()

# Stages, bottom to top (DEVELOPERS.md). A stage links only the stages below it, and names
# exactly the stages its code includes (the ones below those come with them).
duet_add_stage(core)
duet_add_stage(io)
duet_add_stage(body DEPENDS io)
duet_add_stage(model DEPENDS body io core)
duet_add_stage(decode DEPENDS model io core)
duet_add_stage(vision DEPENDS io OPENCV)
duet_add_stage(render DEPENDS vision body io OPENCV)
duet_add_stage(track DEPENDS render vision model body io core OPENCV)
duet_add_stage(segment DEPENDS decode model io)
duet_add_stage(pipeline DEPENDS track render vision decode model body io core OPENCV)

add_library(duet_all INTERFACE)
target_link_libraries(duet_all INTERFACE ${DUET_STAGE_TARGETS})
add_library(duet::duet ALIAS duet_all)

file(GLOB DUET_CLI_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/cli/*.cpp)
# The plotter is a library of its own so tests/cli/plot_test.cpp can call it directly.
list(REMOVE_ITEM DUET_CLI_SOURCES ${PROJECT_SOURCE_DIR}/src/cli/plot.cpp)
add_library(duet_cli_plot STATIC src/cli/plot.cpp)
target_include_directories(duet_cli_plot PUBLIC ${PROJECT_SOURCE_DIR}/src/cli)
target_link_libraries(duet_cli_plot PUBLIC duet_io PRIVATE PkgConfig::PLPLOT)
duet_set_warnings(duet_cli_plot)
add_executable(duet ${DUET_CLI_SOURCES})
target_link_libraries(duet PRIVATE duet_all duet_cli_plot CLI11::CLI11 nlohmann_json::nlohmann_json
                                    fmt::fmt OpenSSL::Crypto ${OpenCV_LIBS})
target_compile_definitions(duet PRIVATE DUET_VERSION="${PROJECT_VERSION}"
                                        DUET_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
duet_set_warnings(duet)
include(cmake/DuetWeb.cmake)
duet_add_web_bundles(duet ENTRIES viewer report FILES report.css)
set_target_properties(duet PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

if(DUET_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
  target_link_libraries(cli_plot_test PRIVATE duet_cli_plot)  # not part of duet_all
endif()
if(DUET_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(DUET_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
if(DUET_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()

include(cmake/DuetInstall.cmake)
