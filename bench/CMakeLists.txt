find_package(GEOS REQUIRED)
find_package(CGAL REQUIRED)
# Each benchmark prints JSON lines and compares against a reference measured in the same run.
file(GLOB CATF_BENCH_SUPPORT CONFIGURE_DEPENDS support/*.cpp)
add_executable(map_bench map_bench.cpp ${CATF_BENCH_SUPPORT})
target_link_libraries(map_bench PRIVATE catf::map GEOS::geos_c CGAL::CGAL Threads::Threads)
target_include_directories(map_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(map_bench PRIVATE -Wall -Wextra)

# offroad_bench: r_o,K of 1 M hypotheses x 50 steps (catf::feasibility) against a per-point loop
# and the brute-force definition, measured in the same run.
add_executable(offroad_bench offroad_bench.cpp support/lane_network.cpp)
target_link_libraries(offroad_bench PRIVATE catf::feasibility catf::map Threads::Threads)
target_include_directories(offroad_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(offroad_bench PRIVATE -Wall -Wextra)

# raster_bench: BEV rasters per second (catf::dataset) with the cached map layer against the
# uncached reference (the index queried at every pixel, lane lines drawn per sample), same run.
add_executable(raster_bench raster_bench.cpp)
target_link_libraries(raster_bench PRIVATE catf::dataset catf::map Threads::Threads)
target_compile_definitions(raster_bench PRIVATE CATF_SHARED_DATA="${CMAKE_SOURCE_DIR}/../shared/data")
target_compile_options(raster_bench PRIVATE -Wall -Wextra)

# The predictor benchmark (bench/predictor_bench.cpp): CATF vs CATF_l inference speed and memory.
add_executable(predictor_bench predictor_bench.cpp)
target_link_libraries(predictor_bench PRIVATE catf::predictor)
target_compile_options(predictor_bench PRIVATE -Wall -Wextra)

# train_bench: training samples/s of a configuration against a reference configuration, same run.
add_executable(train_bench train_bench.cpp)
target_link_libraries(train_bench PRIVATE catf::predictor)
target_compile_options(train_bench PRIVATE -Wall -Wextra)

# start_bench: whole-command wall time of catf (no libtorch) and catf-predict against /bin/true.
add_executable(start_bench start_bench.cpp)
target_compile_options(start_bench PRIVATE -Wall -Wextra)
add_dependencies(start_bench catf)

# allreduce_bench: one training step's gradient all-reduce on its own, two ranks on 127.0.0.1
# (the predictor's c10d/Gloo group), against the all-reduce of one float in the same run.
add_executable(allreduce_bench allreduce_bench.cpp)
target_link_libraries(allreduce_bench PRIVATE catf::predictor)
target_compile_options(allreduce_bench PRIVATE -Wall -Wextra)

# memory_bench: load latency and random-line throughput of one core by working-set size, against
# the smallest size (in L1) in the same run: what the large maps' rates in map_bench meet.
add_executable(memory_bench memory_bench.cpp)
target_compile_options(memory_bench PRIVATE -Wall -Wextra)

# latency_bench: one predict call's latency percentiles (features and network, 200 calls) for real
# scenes of about 20 and 100 agents, on 1 and 2 threads; bench/python_latency.py runs it as its
# reference.
add_executable(latency_bench latency_bench.cpp)
target_link_libraries(latency_bench PRIVATE catf::predictor catf::dataset catf::map)
target_include_directories(latency_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(latency_bench PRIVATE CATF_SHARED_DATA="${CMAKE_SOURCE_DIR}/../shared/data")
target_compile_options(latency_bench PRIVATE -Wall -Wextra)

# feasibility_bench: hypotheses per second of the full check (road, kinematics, stationary agents)
# on a real map, one core, against the road test alone in the same run.
add_executable(feasibility_bench feasibility_bench.cpp)
target_link_libraries(feasibility_bench PRIVATE catf::feasibility catf::dataset catf::map)
target_compile_definitions(feasibility_bench PRIVATE CATF_SHARED_DATA="${CMAKE_SOURCE_DIR}/../shared/data")
target_compile_options(feasibility_bench PRIVATE -Wall -Wextra)
