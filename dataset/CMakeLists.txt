# catf::dataset — track readers (INTERACTION, CommonRoad, l5kit zarr), agent-centric samples,
# splits, bird's-eye-view rasters (OpenCV) and the synthetic town. No libtorch.
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
find_package(ZLIB REQUIRED)
find_package(pugixml REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(BLOSC REQUIRED IMPORTED_TARGET blosc)

# src/readers: one file per track format (readers.cpp dispatches); src/town: the synthetic town.
file(GLOB CATF_DATASET_SOURCES CONFIGURE_DEPENDS src/*.cpp src/readers/*.cpp src/town/*.cpp)
add_library(catf_dataset SHARED ${CATF_DATASET_SOURCES})
add_library(catf::dataset ALIAS catf_dataset)
set_target_properties(catf_dataset PROPERTIES EXPORT_NAME dataset OUTPUT_NAME catf_dataset)
target_include_directories(catf_dataset
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# Eigen is header-only and appears in the public headers (rigid transforms). The installed package
# names its include directory directly, so find_package(catf) needs no find_dependency(Eigen3).
target_link_libraries(catf_dataset
  PUBLIC catf::map catf::feasibility $<BUILD_INTERFACE:Eigen3::Eigen>
  PRIVATE opencv_core opencv_imgproc ZLIB::ZLIB pugixml::pugixml nlohmann_json::nlohmann_json
          PkgConfig::BLOSC Threads::Threads)
target_include_directories(catf_dataset SYSTEM INTERFACE $<INSTALL_INTERFACE:${EIGEN3_INCLUDE_DIR}>)
target_include_directories(catf_dataset SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_options(catf_dataset PRIVATE -Wall -Wextra)

install(TARGETS catf_dataset EXPORT catfTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/catf DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
