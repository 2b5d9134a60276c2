# libFuzzer targets (configure with clang and -DCATF_BUILD_FUZZERS=ON; scripts/fuzz.sh does it).
# The whole project is then compiled with -fsanitize=fuzzer-no-link,address,undefined.
set(CATF_FUZZ_LINK -fsanitize=fuzzer,address,undefined)

foreach(reader lanelet2 argoverse2 commonroad geojson)
  add_executable(fuzz_${reader} fuzz_map_reader.cpp)
  target_compile_definitions(fuzz_${reader} PRIVATE CATF_FUZZ_READER=load_${reader})
  target_link_libraries(fuzz_${reader} PRIVATE catf::map)
  target_link_options(fuzz_${reader} PRIVATE ${CATF_FUZZ_LINK})
endforeach()

add_executable(fuzz_gunzip fuzz_gunzip.cpp)
target_link_libraries(fuzz_gunzip PRIVATE catf::common)
target_link_options(fuzz_gunzip PRIVATE ${CATF_FUZZ_LINK})

add_executable(fuzz_index_file fuzz_index_file.cpp)
target_link_libraries(fuzz_index_file PRIVATE catf::map)
target_link_options(fuzz_index_file PRIVATE ${CATF_FUZZ_LINK})

add_executable(make_index_seed make_index_seed.cpp)
target_link_libraries(make_index_seed PRIVATE catf::map)
target_link_options(make_index_seed PRIVATE -fsanitize=address,undefined)

add_executable(fuzz_prediction_csv fuzz_prediction_csv.cpp)
target_link_libraries(fuzz_prediction_csv PRIVATE catf::feasibility catf::map)
target_link_options(fuzz_prediction_csv PRIVATE ${CATF_FUZZ_LINK})

foreach(target fuzz_tracks fuzz_zarr)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE catf::dataset catf::map)
  target_include_directories(${target} PRIVATE ${CMAKE_SOURCE_DIR}/dataset/src)
  target_link_options(${target} PRIVATE ${CATF_FUZZ_LINK})
endforeach()

# Model files: the container code is plain C++, compiled in directly (no libtorch needed).
add_executable(fuzz_checkpoint fuzz_checkpoint.cpp ${CMAKE_SOURCE_DIR}/predictor/src/checkpoint.cpp
  ${CMAKE_SOURCE_DIR}/predictor/src/config.cpp)  # check_weights_fit reads the configuration
target_include_directories(fuzz_checkpoint PRIVATE ${CMAKE_SOURCE_DIR}/predictor/src ${CMAKE_SOURCE_DIR}/predictor/include)
target_link_libraries(fuzz_checkpoint PRIVATE catf::feasibility catf::map)
target_link_options(fuzz_checkpoint PRIVATE ${CATF_FUZZ_LINK})
