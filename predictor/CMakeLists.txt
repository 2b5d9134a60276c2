# catf::predictor — CATF / CATF_l and the baselines in libtorch (Debian's libtorch-dev, CPU):
# features, training, inference, model files. libtorch is private: the public headers
# (include/catf/predictor) include none of it, so users of the installed package need no torch.
find_package(nlohmann_json REQUIRED)
find_package(Torch REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
# The test suite (created in tests/) links libtorch too: make Torch's imported targets visible there.
get_property(_catf_torch_targets DIRECTORY PROPERTY IMPORTED_TARGETS)
foreach(t ${_catf_torch_targets})
  get_target_property(_global ${t} IMPORTED_GLOBAL)
  if(NOT _global)
    set_target_properties(${t} PROPERTIES IMPORTED_GLOBAL TRUE)
  endif()
endforeach()
set_property(GLOBAL PROPERTY CATF_TORCH_LIBRARIES "${TORCH_LIBRARIES}")

# The sources: src/*.cpp, and the networks, one concept a file, in src/nn/*.cpp.
file(GLOB CATF_PREDICTOR_SOURCES CONFIGURE_DEPENDS src/*.cpp src/nn/*.cpp)
add_library(catf_predictor SHARED ${CATF_PREDICTOR_SOURCES})
add_library(catf::predictor ALIAS catf_predictor)
set_target_properties(catf_predictor PROPERTIES EXPORT_NAME predictor OUTPUT_NAME catf_predictor)
target_include_directories(catf_predictor
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_include_directories(catf_predictor SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(catf_predictor
  PUBLIC catf::dataset catf::feasibility catf::map
  PRIVATE ${TORCH_LIBRARIES} opencv_core opencv_imgproc nlohmann_json::nlohmann_json)
target_compile_options(catf_predictor PRIVATE -Wall -Wextra)

# <torch/torch.h> costs about 20 s per translation unit: the torch sources (every file of src/nn
# and those listed) share one precompiled header; the others (features, evaluation, the model
# file, plots) skip it.
file(GLOB CATF_PREDICTOR_NN_SOURCES CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} src/nn/*.cpp)
set(CATF_PREDICTOR_TORCH_SOURCES ${CATF_PREDICTOR_NN_SOURCES} src/coverage.cpp src/runtime.cpp src/losses.cpp src/train.cpp
  src/predictor.cpp src/replicas.cpp src/distributed.cpp src/ensemble.cpp src/rank_group.cpp)
target_precompile_headers(catf_predictor PRIVATE <torch/torch.h>)
foreach(source ${CATF_PREDICTOR_SOURCES})
  file(RELATIVE_PATH rel ${CMAKE_CURRENT_SOURCE_DIR} ${source})
  if(NOT rel IN_LIST CATF_PREDICTOR_TORCH_SOURCES)
    set_source_files_properties(${source} PROPERTIES SKIP_PRECOMPILE_HEADERS ON)
  endif()
endforeach()

# The networks' files compile as one translation unit (a unity group): one file each, they paid
# for libtorch's templates 17 times over (64 s -> 276 s a build on the 2-core VM), and CI builds
# the predictor twice. Their anonymous namespaces hold distinct names so that they can share one.
set_source_files_properties(${CATF_PREDICTOR_NN_SOURCES} PROPERTIES UNITY_GROUP nn)
set_target_properties(catf_predictor PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE GROUP)

install(TARGETS catf_predictor EXPORT catfTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/catf DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

# Distributed training: libtorch's c10d and its Gloo process group, whose headers need Gloo's
# (Debian: libgloo-dev); src/distributed.cpp turns them on (USE_C10D_GLOO).
find_path(CATF_GLOO_INCLUDE gloo/context.h)
if(NOT CATF_GLOO_INCLUDE)
  message(FATAL_ERROR "gloo/context.h not found: install libgloo-dev (scripts/setup.sh does)")
endif()
