find_package(GTest REQUIRED)
find_package(pugixml REQUIRED)  # the loader tests read CommonRoad trajectories
include(GoogleTest)

# Real data lives beside the checkout (../shared/data); tests skip with a message when it is absent.
get_filename_component(CATF_SHARED_DATA "${CMAKE_SOURCE_DIR}/../shared/data" ABSOLUTE)

file(GLOB CATF_MAP_TEST_SOURCES CONFIGURE_DEPENDS map/*.cpp)
add_executable(catf_map_tests ${CATF_MAP_TEST_SOURCES})
list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)
find_package(GeographicLib REQUIRED)  # the real-map test projects nodes itself
target_link_libraries(catf_map_tests PRIVATE catf::map pugixml::pugixml ${GeographicLib_LIBRARIES} GTest::gtest_main)
target_include_directories(catf_map_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/map/src)
target_compile_definitions(catf_map_tests PRIVATE
  CATF_SHARED_DATA="${CATF_SHARED_DATA}"
  CATF_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  CATF_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
gtest_discover_tests(catf_map_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# The common base: files, CSV.
find_package(ZLIB REQUIRED)  # the tests write gzip files
file(GLOB CATF_COMMON_TEST_SOURCES CONFIGURE_DEPENDS common/*.cpp)
add_executable(catf_common_tests ${CATF_COMMON_TEST_SOURCES})
target_link_libraries(catf_common_tests PRIVATE catf::common ZLIB::ZLIB GTest::gtest_main)
target_include_directories(catf_common_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(catf_common_tests PRIVATE
  CATF_SHARED_DATA="${CATF_SHARED_DATA}"
  CATF_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  CATF_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
gtest_discover_tests(catf_common_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# One suite per part: tests/<part>/*.cpp -> catf_<part>_tests, linked to catf::<part>.
foreach(part feasibility dataset predictor)
  file(GLOB CATF_PART_TEST_SOURCES CONFIGURE_DEPENDS ${part}/*.cpp)
  if(CATF_PART_TEST_SOURCES AND TARGET catf_${part})
    add_executable(catf_${part}_tests ${CATF_PART_TEST_SOURCES})
    target_link_libraries(catf_${part}_tests PRIVATE catf::${part} catf::map GTest::gtest_main)
    target_include_directories(catf_${part}_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/${part}/src)
    target_compile_definitions(catf_${part}_tests PRIVATE
      CATF_SHARED_DATA="${CATF_SHARED_DATA}"
      CATF_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
      CATF_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
    gtest_discover_tests(catf_${part}_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
    add_dependencies(catf_${part}_tests catf)  # suites also run the command-line tool
  endif()
endforeach()
if(TARGET catf_feasibility_tests AND TARGET obstacles_octomap)
  add_dependencies(catf_feasibility_tests obstacles_octomap)
endif()

# The command-line tool, driven as a user would.
file(GLOB CATF_CLI_TEST_SOURCES CONFIGURE_DEPENDS cli/*.cpp)
if(CATF_CLI_TEST_SOURCES)
  add_executable(catf_cli_tests ${CATF_CLI_TEST_SOURCES})
  find_package(nlohmann_json REQUIRED)
  target_link_libraries(catf_cli_tests PRIVATE catf::map nlohmann_json::nlohmann_json ZLIB::ZLIB GTest::gtest_main)
  target_include_directories(catf_cli_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(catf_cli_tests PRIVATE
    CATF_SHARED_DATA="${CATF_SHARED_DATA}"
    CATF_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    CATF_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
  add_dependencies(catf_cli_tests catf)
  gtest_discover_tests(catf_cli_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endif()

# Embedding: install, then build examples/embed_query against the installed package.
add_test(NAME install_and_embed
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_and_embed.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})
set_tests_properties(install_and_embed PROPERTIES TIMEOUT 600)

# The map benchmark's smoke run: it fails on any disagreement with brute force (not on speed).
if(TARGET map_bench)
  add_test(NAME map_bench_quick COMMAND map_bench --quick)
  set_tests_properties(map_bench_quick PROPERTIES TIMEOUT 300)
endif()
