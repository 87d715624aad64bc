# The installed package: `cmake --install BUILD --prefix P` writes the stage libraries, their
# public headers, the umbrella header duet/duet.hpp and P/lib/cmake/duet/duetConfig.cmake, so a
# separate project links duet with
#   find_package(duet REQUIRED)
#   target_link_libraries(app PRIVATE duet::duet)   # or one stage: duet::io, duet::track, …
# Every stage duet_add_stage made (DUET_STAGE_TARGETS) is installed under its in-tree alias;
# nothing here names a stage. examples/ is such a project (scripts/check-install.sh).

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(DUET_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/duet)

# duet/duet.hpp includes every public header of the stages that are built, bottom to top.
set(DUET_UMBRELLA_INCLUDES "")
set(DUET_STAGE_NAMES "")
foreach(target IN LISTS DUET_STAGE_TARGETS)
  string(REGEX REPLACE "^duet_" "" stage ${target})
  list(APPEND DUET_STAGE_NAMES ${stage})
  file(GLOB headers CONFIGURE_DEPENDS RELATIVE ${PROJECT_SOURCE_DIR}/include
       ${PROJECT_SOURCE_DIR}/include/duet/${stage}/*.hpp)
  list(SORT headers)
  foreach(header IN LISTS headers)
    string(APPEND DUET_UMBRELLA_INCLUDES "#include \"${header}\"\n")
  endforeach()
  install(DIRECTORY include/duet/${stage} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/duet
          FILES_MATCHING PATTERN "*.hpp")
endforeach()
list(JOIN DUET_STAGE_NAMES ", " DUET_STAGE_LIST)
configure_file(cmake/duet.hpp.in ${PROJECT_BINARY_DIR}/include/duet/duet.hpp @ONLY)
target_include_directories(duet_all INTERFACE $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
                                              $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
install(FILES ${PROJECT_BINARY_DIR}/include/duet/duet.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/duet)

set_target_properties(duet_all PROPERTIES EXPORT_NAME duet)
install(TARGETS ${DUET_STAGE_TARGETS} duet_all EXPORT duetTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(EXPORT duetTargets NAMESPACE duet:: DESTINATION ${DUET_INSTALL_CMAKEDIR})

# What the config must find: the dependencies of the stages' public interface (DuetHelpers).
if(DUET_OPENCV_STAGES)
  list(JOIN DUET_OPENCV_COMPONENTS " " DUET_CONFIG_OPENCV_COMPONENTS)
  set(DUET_CONFIG_FIND_OPENCV
      "find_dependency(OpenCV ${OpenCV_VERSION_MAJOR} COMPONENTS ${DUET_CONFIG_OPENCV_COMPONENTS})")
else()
  set(DUET_CONFIG_FIND_OPENCV "")
endif()
configure_package_config_file(cmake/duetConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/cmake/duetConfig.cmake
                              INSTALL_DESTINATION ${DUET_INSTALL_CMAKEDIR})
# 0.x: a minor version may change the API.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/cmake/duetConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/cmake/duetConfig.cmake
              ${PROJECT_BINARY_DIR}/cmake/duetConfigVersion.cmake
        DESTINATION ${DUET_INSTALL_CMAKEDIR})

install(TARGETS duet RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
