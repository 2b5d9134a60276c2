find_package(GTest REQUIRED)
find_package(nlohmann_json REQUIRED)  # the tests parse the commands' JSON
find_package(pugixml REQUIRED)  # the loader tests read CommonRoad trajectories
include(GoogleTest)

# Real data lives beside the checkout (../shared/data); tests skip with a message when it is absent.
get_filename_component(CATF_SHARED_DATA "${CMAKE_SOURCE_DIR}/../shared/data" ABSOLUTE)

file(GLOB CATF_MAP_TEST_SOURCES CONFIGURE_DEPENDS map/*.cpp)
add_executable(catf_map_tests ${CATF_MAP_TEST_SOURCES})
list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)
find_package(GeographicLib REQUIRED)  # the real-map test projects nodes itself
target_link_libraries(catf_map_tests PRIVATE catf::map pugixml::pugixml ${GeographicLib_LIBRARIES} nlohmann_json::nlohmann_json
                      GTest::gtest_main)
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
target_link_libraries(catf_common_tests PRIVATE catf::common ZLIB::ZLIB nlohmann_json::nlohmann_json GTest::gtest_main)
target_include_directories(catf_common_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(catf_common_tests PRIVATE
  CATF_SHARED_DATA="${CATF_SHARED_DATA}"
  CATF_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  CATF_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
gtest_discover_tests(catf_common_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# One suite per part: tests/<part>/*.cpp -> catf_<part>_tests, linked to catf::<part>.
foreach(part feasibility dataset predictor)
  file(GLOB CATF_PART_TEST_SOURCES CONFIGURE_DEPENDS ${part}/*.cpp)
  add_executable(catf_${part}_tests ${CATF_PART_TEST_SOURCES})
  target_link_libraries(catf_${part}_tests PRIVATE catf::${part} catf::map nlohmann_json::nlohmann_json ZLIB::ZLIB GTest::gtest_main)
  target_include_directories(catf_${part}_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/${part}/src)
  target_compile_definitions(catf_${part}_tests PRIVATE
    CATF_SHARED_DATA="${CATF_SHARED_DATA}"
    CATF_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    CATF_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
  gtest_discover_tests(catf_${part}_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
  if(CATF_TESTS_NEED_CLI)
    add_dependencies(catf_${part}_tests catf)  # suites also run the command-line tool
  endif()
endforeach()
add_dependencies(catf_feasibility_tests obstacles_octomap)
# The predictor suite tests the networks directly: the internal headers and libtorch.
get_property(CATF_TORCH_LIBRARIES GLOBAL PROPERTY CATF_TORCH_LIBRARIES)
target_link_libraries(catf_predictor_tests PRIVATE ${CATF_TORCH_LIBRARIES})
# The networks' tests, one file a concept as predictor/src/nn/ is, compile as one translation
# unit: each would parse <torch/torch.h> again (about 20 s apiece), and CI builds them twice.
file(GLOB CATF_NN_TEST_SOURCES CONFIGURE_DEPENDS predictor/test_nn_*.cpp)
set_source_files_properties(${CATF_NN_TEST_SOURCES} predictor/test_config.cpp predictor/test_coverage.cpp
  predictor/test_losses.cpp predictor/test_predictor.cpp PROPERTIES UNITY_GROUP nn_tests)
set_target_properties(catf_predictor_tests PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE GROUP)

# The command-line tool, driven as a user would.
file(GLOB CATF_CLI_TEST_SOURCES CONFIGURE_DEPENDS cli/*.cpp)
add_executable(catf_cli_tests ${CATF_CLI_TEST_SOURCES})
target_link_libraries(catf_cli_tests PRIVATE catf::map nlohmann_json::nlohmann_json ZLIB::ZLIB GTest::gtest_main)
target_include_directories(catf_cli_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(catf_cli_tests PRIVATE
  CATF_SHARED_DATA="${CATF_SHARED_DATA}"
  CATF_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  CATF_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
add_dependencies(catf_cli_tests catf)
gtest_discover_tests(catf_cli_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# Embedding: install, then build examples/embed_query against the installed package.
add_test(NAME install_and_embed
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_and_embed.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})
set_tests_properties(install_and_embed PROPERTIES TIMEOUT 600)

# Embedding the predictor: install, then build examples/embed_predict against the installed package.
add_test(NAME install_and_embed_predict
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/predictor/install_and_embed_predict.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})
set_tests_properties(install_and_embed_predict PROPERTIES TIMEOUT 600)

add_test(NAME filter_effect COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/predictor/filter_effect_test.sh ${CMAKE_SOURCE_DIR})
add_test(NAME parked_drift COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/predictor/parked_drift_test.sh ${CMAKE_SOURCE_DIR})
# The scripts' pipelines are labelled `pipeline`: they test the scripts (the sanitizer stage
# skips them; the CLI tests run their commands under it), and start first (COST: the longest).
add_test(NAME filter_sweep_quick
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/predictor/filter_sweep_quick.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})
set_tests_properties(filter_sweep_quick PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77 LABELS pipeline COST 60)
# The Table 1 pipeline (scripts/table1.sh) on a tiny town: runs, resuming, results.json.
add_test(NAME table1_quick
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/predictor/table1_quick.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})
set_tests_properties(table1_quick PROPERTIES TIMEOUT 300 LABELS pipeline COST 90)
# The Fig. 4 pictures (scripts/fig4.sh) on a shared recording.
add_test(NAME fig4_quick
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/predictor/fig4_quick.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})
set_tests_properties(fig4_quick PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77 LABELS pipeline COST 30)

# The benchmarks' smoke runs: they fail on a disagreement or a failed configuration, not on speed.
if(TARGET map_bench)
  add_test(NAME map_bench_quick COMMAND map_bench --quick)
  set_tests_properties(map_bench_quick PROPERTIES TIMEOUT 300)
  add_test(NAME predictor_bench_quick COMMAND predictor_bench --quick)
  set_tests_properties(predictor_bench_quick PROPERTIES TIMEOUT 300)
  add_test(NAME predictor_bench_model_quick COMMAND predictor_bench --model catf_cpu --agents-cpu 16 --threads 1)
  set_tests_properties(predictor_bench_model_quick PROPERTIES TIMEOUT 300
    ENVIRONMENT "CATF_MODEL_DIR=${CMAKE_SOURCE_DIR}/data/models" PASS_REGULAR_EXPRESSION "\"compare\":\"model_vs_preset\"")
  add_test(NAME train_bench_quick COMMAND train_bench --quick)
  set_tests_properties(train_bench_quick PROPERTIES TIMEOUT 300)
  add_test(NAME allreduce_bench_quick COMMAND allreduce_bench --reps 5)
  set_tests_properties(allreduce_bench_quick PROPERTIES TIMEOUT 120)
  add_test(NAME feasibility_bench_quick COMMAND feasibility_bench --repeats 1)
  set_tests_properties(feasibility_bench_quick PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77)
  add_test(NAME latency_bench_quick COMMAND latency_bench --calls 5 --warmup 1 --threads 1)
  set_tests_properties(latency_bench_quick PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77)
endif()

# The Python package (tests/python, pytest): one ctest per file, run with the Python the modules
# were built for, against build/python, the CLI and the shared data (skipped when absent); and the
# Python benchmark's smoke run (it fails on a disagreement, not on speed).
if(TARGET catf_python)
  set(CATF_PYTHON_TEST_ENV "PYTHONPATH=${CMAKE_BINARY_DIR}/python;CATF_SOURCE_DIR=${CMAKE_SOURCE_DIR}"
      "CATF_BUILD_DIR=${CMAKE_BINARY_DIR};CATF_BIN_DIR=${CMAKE_BINARY_DIR}/bin;CATF_SHARED_DATA=${CATF_SHARED_DATA}"
      "MPLBACKEND=Agg;PYTHONDONTWRITEBYTECODE=1")  # no __pycache__ in the source tree
  file(GLOB CATF_PYTHON_TESTS CONFIGURE_DEPENDS python/test_*.py)
  foreach(test_file ${CATF_PYTHON_TESTS})
    get_filename_component(name ${test_file} NAME_WE)
    string(REGEX REPLACE "^test_" "python_" name ${name})
    add_test(NAME ${name} COMMAND ${CATF_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${test_file})
    set_tests_properties(${name} PROPERTIES TIMEOUT 300 ENVIRONMENT "${CATF_PYTHON_TEST_ENV}")
  endforeach()
  add_test(NAME python_bench_quick COMMAND ${CATF_PYTHON_EXECUTABLE} ${CMAKE_SOURCE_DIR}/bench/python_bench.py --quick)
  set_tests_properties(python_bench_quick PROPERTIES TIMEOUT 300 ENVIRONMENT "${CATF_PYTHON_TEST_ENV}")
  if(TARGET latency_bench)
    add_test(NAME python_latency_quick COMMAND ${CATF_PYTHON_EXECUTABLE} ${CMAKE_SOURCE_DIR}/bench/python_latency.py
             --calls 5 --warmup 1 --threads 1 --latency-bench $<TARGET_FILE:latency_bench>)
    set_tests_properties(python_latency_quick PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77
                         ENVIRONMENT "${CATF_PYTHON_TEST_ENV}")
  endif()
endif()
