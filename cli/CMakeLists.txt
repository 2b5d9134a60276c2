find_package(nlohmann_json REQUIRED)
# The command line: catf (no libtorch: it starts fast) and catf-predict (the commands that run a
# network: train, predict, eval, demo), which catf starts when one of them is asked for.
# catf view's page: cli/view/viewer.html, script and styles inline, compiled in as a string.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/view/viewer.html CATF_VIEWER_PAGE)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/view/viewer.html)
configure_file(view/viewer_page.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/viewer_page.h @ONLY)

add_library(catf_cli_support STATIC args.cpp help.cpp map_source.cpp tracks_flag.cpp
            cmd_feasibility_common.cpp cmd_demo.cpp run_main.cpp view_page.cpp)
target_include_directories(catf_cli_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(catf_cli_support PUBLIC catf::map catf::feasibility catf::dataset
                      PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(catf_cli_support PRIVATE CATF_VERSION="${PROJECT_VERSION}")
target_compile_options(catf_cli_support PRIVATE -Wall -Wextra)

add_executable(catf main.cpp cmd_query.cpp cmd_map_info.cpp cmd_offroad.cpp cmd_feasibility.cpp cmd_metrics.cpp cmd_filter.cpp
               cmd_dataset.cpp cmd_generate.cpp cmd_render.cpp cmd_view.cpp)
target_link_libraries(catf PRIVATE catf_cli_support)
target_compile_options(catf PRIVATE -Wall -Wextra)

add_executable(catf-predict predict_main.cpp cmd_train.cpp cmd_predict.cpp cmd_eval.cpp cmd_calibrate.cpp cmd_ensemble.cpp cmd_model_info.cpp cmd_demo_predict.cpp
               data_flags.cpp benchmark_cases.cpp)
target_link_libraries(catf-predict PRIVATE catf_cli_support catf::predictor)
target_compile_options(catf-predict PRIVATE -Wall -Wextra)
add_dependencies(catf catf-predict)  # building catf builds both: catf starts catf-predict

install(TARGETS catf catf-predict RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
