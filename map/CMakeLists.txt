# catf::map — drivable polygons, loaders, projection, exact grid index. No libtorch.
find_package(CGAL REQUIRED)
find_package(pugixml REQUIRED)
find_package(nlohmann_json REQUIRED)
list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)
find_package(GeographicLib REQUIRED)

file(GLOB CATF_MAP_SOURCES CONFIGURE_DEPENDS src/*.cpp src/loaders/*.cpp)
add_library(catf_map SHARED ${CATF_MAP_SOURCES})
add_library(catf::map ALIAS catf_map)
set_target_properties(catf_map PROPERTIES EXPORT_NAME map OUTPUT_NAME catf_map)
target_include_directories(catf_map
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${GeographicLib_INCLUDE_DIRS})
target_link_libraries(catf_map
  PUBLIC catf::common Threads::Threads
  PRIVATE CGAL::CGAL pugixml::pugixml nlohmann_json::nlohmann_json ${GeographicLib_LIBRARIES})
# The filtered predicates' error bounds assume every product is rounded on its own: no fused
# multiply-adds, even when a user's flags target a CPU that has them.
target_compile_options(catf_map PRIVATE -Wall -Wextra -ffp-contract=off)
# The grid query counts bits on every query near an edge; every x86-64 CPU since 2008 has POPCNT.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  target_compile_options(catf_map PRIVATE -mpopcnt)
endif()

install(TARGETS catf_map EXPORT catfTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/catf DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
