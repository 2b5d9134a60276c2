cmake_minimum_required(VERSION 3.16)
project(catf VERSION 0.1.0 LANGUAGES CXX)

# Parts: common <- map <- feasibility, dataset <- predictor <- cli. Data flows one way; nothing flows back.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(CATF_BUILD_TESTS "Build the GoogleTest suites" ON)
option(CATF_BUILD_BENCH "Build the benchmarks (needs GEOS)" ON)
option(CATF_BUILD_PYTHON "Build the Python package catf when pybind11 is found (docs/python.md)" ON)
option(CATF_BUILD_FUZZERS "Build the libFuzzer targets (clang only; see scripts/fuzz.sh)" OFF)
# The suites' command-line tests need the catf tool (and catf-predict, libtorch's) built first;
# scripts/tsan.sh, which leaves those tests out, turns this off and builds no libtorch code.
option(CATF_TESTS_NEED_CLI "Build the catf tool before the test suites that run it" ON)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

include(GNUInstallDirs)
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

find_package(Threads REQUIRED)

add_subdirectory(common)
add_subdirectory(map)
add_subdirectory(feasibility)
add_subdirectory(dataset)
add_subdirectory(predictor)
add_subdirectory(cli)
if(CATF_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(CATF_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(CATF_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(CATF_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()

# Installed CMake package: find_package(catf) gives catf::map.
include(CMakePackageConfigHelpers)
install(EXPORT catfTargets NAMESPACE catf:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/catf)
configure_package_config_file(cmake/catfConfig.cmake.in ${CMAKE_BINARY_DIR}/catfConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/catf)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/catfConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/catfConfig.cmake ${CMAKE_BINARY_DIR}/catfConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/catf)
install(DIRECTORY data/maps DESTINATION ${CMAKE_INSTALL_DATADIR}/catf/data)
# The bundled models: an installed catf finds them in PREFIX/share/catf/models.
install(DIRECTORY data/models DESTINATION ${CMAKE_INSTALL_DATADIR}/catf FILES_MATCHING PATTERN "*.catf" PATTERN "*.md")
