# libFuzzer targets, one per reader: fuzz/<name>_fuzzer.cpp. Needs clang.
file(GLOB fuzz_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_fuzzer.cpp)
foreach(source IN LISTS fuzz_sources)
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE duet_io)
  if(name STREQUAL "model_file_fuzzer")
    target_link_libraries(${name} PRIVATE duet_model)  # the one target above the io stage
  endif()
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer,${DUET_FUZZ_SANITIZERS}
                                         -fno-sanitize-recover=all)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,${DUET_FUZZ_SANITIZERS})
endforeach()
