# Two programs that use duet as an installed package, the way a project of one's own would:
#   cmake -S examples -B build-examples -DCMAKE_PREFIX_PATH=<where duet was installed>
#   cmake --build build-examples
# scripts/check-install.sh installs a build, builds these against it and runs them.
cmake_minimum_required(VERSION 3.22)
project(duet_examples LANGUAGES CXX)

find_package(duet REQUIRED)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

add_executable(respond_clip respond_clip.cpp)
target_link_libraries(respond_clip PRIVATE duet::duet)

add_executable(track_video track_video.cpp)
target_link_libraries(track_video PRIVATE duet::duet)

foreach(example IN ITEMS respond_clip track_video)
  target_compile_options(${example} PRIVATE -Wall -Wextra -Wpedantic -Werror
                                            -Wno-deprecated-enum-enum-conversion)
endforeach()
