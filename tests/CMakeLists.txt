# One GoogleTest executable per stage, from tests/<stage>/*_test.cpp.
if(DEFINED ENV{DUET_DATA})
  set(DUET_TEST_DATA "$ENV{DUET_DATA}")
else()
  get_filename_component(DUET_TEST_DATA "${PROJECT_SOURCE_DIR}/../shared/data" ABSOLUTE)
endif()

foreach(stage IN ITEMS io model decode vision render track segment cli)
  file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${stage}/*_test.cpp)
  if(NOT test_sources)
    continue()
  endif()
  add_executable(${stage}_tests ${test_sources} ${CMAKE_CURRENT_SOURCE_DIR}/test_support.cpp)
  target_include_directories(${stage}_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  if(stage STREQUAL "cli")
    target_link_libraries(${stage}_tests PRIVATE duet_all GTest::gtest_main GTest::gmock)
    add_dependencies(${stage}_tests duet)
  else()
    target_link_libraries(${stage}_tests PRIVATE duet_${stage} GTest::gtest_main GTest::gmock)
  endif()
  target_compile_definitions(${stage}_tests PRIVATE
    DUET_TEST_DATA_DEFAULT="${DUET_TEST_DATA}"
    DUET_FIXTURES_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
    DUET_REFERENCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/reference"
    DUET_BINARY="$<TARGET_FILE:duet>")
  duet_set_warnings(${stage}_tests)
  gtest_discover_tests(${stage}_tests
    PROPERTIES ENVIRONMENT "DUET_DATA=${DUET_TEST_DATA}" LABELS "unit;${stage}"
    DISCOVERY_TIMEOUT 60)
endforeach()
