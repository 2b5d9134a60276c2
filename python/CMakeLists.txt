# The Python package catf (docs/python.md): two pybind11 modules, catf._catf (map, feasibility,
# dataset) and catf._predictor (libtorch, imported on first use), and catf/__init__.py. Built when
# pybind11 and a Python 3 with numpy are found; build/python is importable (PYTHONPATH=build/python)
# and cmake --install puts the package in the prefix's site-packages.
if(CMAKE_VERSION VERSION_LESS 3.18)
  message(STATUS "catf: the Python module needs CMake 3.18 (FindPython's Development.Module); not built")
  return()
endif()

# Debian's python3 (with python3-numpy) unless told otherwise: a python3 first on PATH (pyenv, a
# venv) may have no numpy. -DPython_EXECUTABLE=... picks another.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the catf module is built for")
endif()
find_package(Python 3.8 COMPONENTS Interpreter Development.Module NumPy)
if(Python_FOUND)
  find_package(pybind11 2.6 CONFIG QUIET)
endif()
if(NOT Python_FOUND OR NOT pybind11_FOUND)
  message(STATUS "catf: the Python module is not built (needs pybind11-dev, python3-dev, python3-numpy)")
  return()
endif()
set(CATF_PYTHON_EXECUTABLE ${Python_EXECUTABLE} CACHE INTERNAL "The Python the tests run the catf module with")
message(STATUS "catf: the Python module for ${Python_EXECUTABLE} (${Python_VERSION}), pybind11 ${pybind11_VERSION}")

# The prefix's site-packages: lib/pythonX.Y/site-packages, or dist-packages for a Debian Python
# (which looks in PREFIX/lib/pythonX.Y/dist-packages for PREFIX /usr/local).
execute_process(
  COMMAND ${Python_EXECUTABLE} -c "import sysconfig
scheme = getattr(sysconfig, 'get_default_scheme', getattr(sysconfig, '_get_default_scheme', lambda: ''))()
print('dist-packages' if scheme == 'posix_local' else 'site-packages')"
  OUTPUT_VARIABLE _catf_site OUTPUT_STRIP_TRAILING_WHITESPACE)
set(CATF_PYTHON_INSTALL_DIR "lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/${_catf_site}"
    CACHE STRING "Where cmake --install puts the catf package, relative to the prefix")

set(CATF_PYTHON_PACKAGE ${CMAKE_BINARY_DIR}/python/catf)
configure_file(catf/__init__.py ${CATF_PYTHON_PACKAGE}/__init__.py COPYONLY)
file(RELATIVE_PATH _catf_to_lib "/${CATF_PYTHON_INSTALL_DIR}/catf" "/${CMAKE_INSTALL_LIBDIR}")

# One extension module: NO_EXTRAS (no LTO, no strip: the work is in the catf libraries).
function(catf_python_module target name)
  pybind11_add_module(${target} MODULE NO_EXTRAS ${ARGN})
  set_target_properties(${target} PROPERTIES OUTPUT_NAME ${name} LIBRARY_OUTPUT_DIRECTORY ${CATF_PYTHON_PACKAGE}
                        CXX_VISIBILITY_PRESET hidden INSTALL_RPATH "$ORIGIN/${_catf_to_lib}")
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_compile_options(${target} PRIVATE -Wall -Wextra)
  install(TARGETS ${target} LIBRARY DESTINATION ${CATF_PYTHON_INSTALL_DIR}/catf)
endfunction()

catf_python_module(catf_python _catf src/module.cpp src/errors.cpp src/arrays.cpp src/map.cpp src/predictions.cpp
                   src/offroad.cpp src/feasibility.cpp src/filter.cpp src/metrics.cpp src/tracks.cpp)
target_link_libraries(catf_python PRIVATE catf::map catf::feasibility catf::dataset)
target_compile_definitions(catf_python PRIVATE CATF_VERSION="${PROJECT_VERSION}")

# bench/python_bench.py's helper, a module of its own so that the package exports none.
catf_python_module(catf_python_bench _bench src/bench.cpp src/arrays.cpp)
target_link_libraries(catf_python_bench PRIVATE catf::map)
add_dependencies(catf_python catf_python_bench)

catf_python_module(catf_python_predictor _predictor src/predictor.cpp src/evaluate.cpp)
target_link_libraries(catf_python_predictor PRIVATE catf::predictor)
add_dependencies(catf_python catf_python_predictor)  # building the package builds both modules

install(FILES catf/__init__.py DESTINATION ${CATF_PYTHON_INSTALL_DIR}/catf)
