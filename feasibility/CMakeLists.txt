# catf::feasibility — predictions on disk, off-road rate and displacement metrics, the hypothesis
# filter, the off-road losses (exact L_o and a signed-distance surrogate) and the OctoMap obstacle
# layer. Builds on catf::map. No libtorch. OpenCV and OctoMap are private: they stay out of the
# public headers, so users of the installed package need neither.
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
find_package(octomap REQUIRED)

file(GLOB CATF_FEASIBILITY_SOURCES CONFIGURE_DEPENDS src/*.cpp)
add_library(catf_feasibility SHARED ${CATF_FEASIBILITY_SOURCES})
add_library(catf::feasibility ALIAS catf_feasibility)
set_target_properties(catf_feasibility PROPERTIES EXPORT_NAME feasibility OUTPUT_NAME catf_feasibility)
target_include_directories(catf_feasibility
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_include_directories(catf_feasibility SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS} ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(catf_feasibility
  PUBLIC catf::map
  PRIVATE opencv_core opencv_imgproc ${OCTOMAP_LIBRARIES})
target_compile_options(catf_feasibility PRIVATE -Wall -Wextra)

install(TARGETS catf_feasibility EXPORT catfTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/catf DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

# The OctoMap example (examples/obstacles_octomap): builds an octree from a synthetic point cloud,
# saves it as .bt and shows its effect on the off-road rate. Built here so the tests can run it.
set(CATF_OCTOMAP_EXAMPLE ${CMAKE_SOURCE_DIR}/examples/obstacles_octomap/main.cpp)
add_executable(obstacles_octomap ${CATF_OCTOMAP_EXAMPLE})
target_link_libraries(obstacles_octomap PRIVATE catf::feasibility catf::map ${OCTOMAP_LIBRARIES})
target_include_directories(obstacles_octomap SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
target_compile_options(obstacles_octomap PRIVATE -Wall -Wextra)
