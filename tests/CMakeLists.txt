# One GoogleTest executable per test file: tests/<stage>/<name>_test.cpp -> <stage>_<name>_test,
# linked against its stage (tests/cli/ against everything). CTest discovers each test case.
if(DEFINED ENV{DUET_DATA})
  set(DUET_TEST_DATA "$ENV{DUET_DATA}")
else()
  get_filename_component(DUET_TEST_DATA "${PROJECT_SOURCE_DIR}/../shared/data" ABSOLUTE)
endif()

add_library(duet_test_support STATIC test_support.cpp)
target_include_directories(duet_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(duet_test_support PUBLIC GTest::gtest GTest::gmock nlohmann_json::nlohmann_json)
target_compile_definitions(duet_test_support PRIVATE
  DUET_TEST_DATA_DEFAULT="${DUET_TEST_DATA}"
  DUET_FIXTURES_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
  DUET_REFERENCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/reference"
  DUET_BINARY="$<TARGET_FILE:duet>"
  DUET_WEB_NODE_MODULES="${PROJECT_BINARY_DIR}/web/node_modules"
  DUET_BROWSER_TESTS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/browser"
  DUET_CHROMIUM="/usr/bin/chromium")
duet_set_warnings(duet_test_support)

foreach(stage IN ITEMS core io body model decode vision render track segment pipeline cli)
  file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${stage}/*_test.cpp)
  foreach(source IN LISTS test_sources)
    get_filename_component(name ${source} NAME_WE)
    set(target ${stage}_${name})
    add_executable(${target} ${source})
    if(stage STREQUAL "cli" OR NOT TARGET duet_${stage})
      target_link_libraries(${target} PRIVATE duet_all)
      add_dependencies(${target} duet)
    else()
      target_link_libraries(${target} PRIVATE duet_${stage})
    endif()
    target_link_libraries(${target} PRIVATE duet_test_support GTest::gtest_main)
    duet_set_warnings(${target})
    gtest_discover_tests(${target}
      PROPERTIES ENVIRONMENT "DUET_DATA=${DUET_TEST_DATA}" LABELS "unit;${stage}"
      DISCOVERY_TIMEOUT 60)
  endforeach()
endforeach()

# The vectorised HMM kernels pick AVX-512, AVX2/FMA or plain Eigen code at run time; this runs
# the kernel tests again on the portable path so CI covers it on any CPU.
foreach(target IN ITEMS model_simd_kernels_test model_hmm_kernels_test model_forward_backward_batch_test
                        model_gaussian_hmm_test)
  if(TARGET ${target})
    add_test(NAME ${target}_portable COMMAND ${target})
    set_tests_properties(${target}_portable PROPERTIES
      ENVIRONMENT "DUET_SIMD=portable;DUET_DATA=${DUET_TEST_DATA}" LABELS "unit;model")
  endif()
endforeach()

# The installed package as a separate project uses it: scripts/check-install.sh installs this
# build into a prefix under it, builds examples/ against it with find_package(duet) and runs both
# examples on the data (seconds). It needs the whole tree built first, as `make test` does; not a
# unit test (CI's sanitizer build runs -L unit only). Skipped without the data.
add_test(NAME install_examples
         COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-install.sh ${PROJECT_BINARY_DIR})
set_tests_properties(install_examples PROPERTIES
  ENVIRONMENT "DUET_DATA=${DUET_TEST_DATA}" LABELS "install" SKIP_RETURN_CODE 77 TIMEOUT 900)
