# catf::common — what every part shares: the error root, whole-file reads (gzip by content) and
# atomic writes, CSV, the JSON writer, the checksummed container. Below catf::map; depends on zlib
# and, inside json.cpp only, the header-only nlohmann_json (its escaping).
find_package(ZLIB REQUIRED)
find_package(nlohmann_json REQUIRED)

file(GLOB CATF_COMMON_SOURCES CONFIGURE_DEPENDS src/*.cpp)
add_library(catf_common SHARED ${CATF_COMMON_SOURCES})
add_library(catf::common ALIAS catf_common)
set_target_properties(catf_common PROPERTIES EXPORT_NAME common OUTPUT_NAME catf_common)
target_include_directories(catf_common
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(catf_common PRIVATE ZLIB::ZLIB nlohmann_json::nlohmann_json)
target_compile_options(catf_common PRIVATE -Wall -Wextra)

install(TARGETS catf_common EXPORT catfTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/catf DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
