# The Python module `rag6d` (pybind11), built for Debian's /usr/bin/python3 (the Python with numpy
# and torch; the pyenv python first on PATH has neither). Installed into lib/python3/dist-packages
# (Debian's layout): PYTHONPATH=PREFIX/lib/python3/dist-packages python3 -c "import rag6d". In the
# build tree it is build/python/. Without pybind11-dev or python3-dev it is skipped (docs/python.md).
set(RAG6D_PYTHON /usr/bin/python3 CACHE FILEPATH "The Python the rag6d module is built for")
set(Python_EXECUTABLE ${RAG6D_PYTHON})
find_package(Python COMPONENTS Interpreter Development.Module QUIET)
if(Python_FOUND)
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 CONFIG QUIET)
endif()
if(NOT Python_FOUND OR NOT pybind11_FOUND)
  message(STATUS "rag6d: the Python module is skipped: it needs ${RAG6D_PYTHON} with pybind11-dev and python3-dev "
                 "(scripts/install-deps.sh installs them)")
  return()
endif()

file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# NO_EXTRAS: no link-time optimisation (it only covers these few files and warns) and no stripping.
pybind11_add_module(rag6d_python MODULE NO_EXTRAS ${sources})
set_target_properties(rag6d_python PROPERTIES OUTPUT_NAME rag6d LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
target_link_libraries(rag6d_python PRIVATE rag6d_train rag6d_flags)
target_compile_definitions(rag6d_python PRIVATE RAG6D_VERSION="${PROJECT_VERSION}")
set(RAG6D_PYTHON_DIR ${CMAKE_INSTALL_LIBDIR}/python3/dist-packages CACHE STRING
  "Where cmake --install puts the Python module, under the prefix")
install(TARGETS rag6d_python LIBRARY DESTINATION ${RAG6D_PYTHON_DIR})
# Read by tests/CMakeLists.txt: the module's folder in this build, and the Python to run the tests with.
set(RAG6D_PYTHON_MODULE_DIR ${CMAKE_BINARY_DIR}/python PARENT_SCOPE)
