# Small helpers so a stage, a test or a benchmark is one line.

set(DUET_STAGE_TARGETS "" CACHE INTERNAL "")
# The stages that link OpenCV: the installed package's config finds OpenCV only when one does.
set(DUET_OPENCV_STAGES "" CACHE INTERNAL "")

function(duet_set_warnings target)
  if(MSVC)
    target_compile_options(${target} PRIVATE /W4)
  else()
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
      # OpenCV's headers mix enum types in arithmetic; GCC 12 warns about it in C++20.
      target_compile_options(${target} PRIVATE -Wshadow=local -Wno-deprecated-enum-enum-conversion)
    else()
      target_compile_options(${target} PRIVATE -Wshadow-uncaptured-local
                                               -Wno-deprecated-enum-enum-conversion)
    endif()
    if(DUET_WERROR)
      target_compile_options(${target} PRIVATE -Werror)
    endif()
  endif()
  if(DUET_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer
                                             -fno-sanitize-recover=undefined)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
  endif()
endfunction()

# duet_add_stage(NAME [DEPENDS stage... [OPENCV]]) builds src/NAME/*.cpp into duet_NAME
# (alias duet::NAME, and duet::NAME once installed: EXPORT_NAME), its public headers in
# include/duet/NAME/. A stage whose folder holds no sources yet is skipped.
function(duet_add_stage name)
  cmake_parse_arguments(ARG "" "" "DEPENDS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/${name}/*.cpp)
  if(NOT sources)
    return()
  endif()
  add_library(duet_${name} STATIC ${sources})
  add_library(duet::${name} ALIAS duet_${name})
  target_include_directories(duet_${name} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                                                 $<INSTALL_INTERFACE:include>)
  target_link_libraries(duet_${name} PUBLIC Eigen3::Eigen Threads::Threads fmt::fmt
                                            nlohmann_json::nlohmann_json)
  foreach(dep IN LISTS ARG_DEPENDS)
    if(dep STREQUAL "OPENCV")
      target_link_libraries(duet_${name} PUBLIC ${OpenCV_LIBS})
      # OpenCV's imported targets carry their include folders to an installed duet's users.
      target_include_directories(duet_${name} SYSTEM
                                 PUBLIC "$<BUILD_INTERFACE:${OpenCV_INCLUDE_DIRS}>")
      set(DUET_OPENCV_STAGES ${DUET_OPENCV_STAGES} ${name} CACHE INTERNAL "")
    elseif(TARGET duet_${dep})
      target_link_libraries(duet_${name} PUBLIC duet_${dep})
    endif()
  endforeach()
  set_target_properties(duet_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME ${name})
  duet_set_warnings(duet_${name})
  set(DUET_STAGE_TARGETS ${DUET_STAGE_TARGETS} duet_${name} CACHE INTERNAL "")
endfunction()
