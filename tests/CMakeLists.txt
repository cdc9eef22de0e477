# One Catch2 program per library (tests/<library>/*.cpp); every TEST_CASE becomes a ctest test.
include(Catch)
add_library(rag6d_catch_main STATIC catch_main.cpp)
target_link_libraries(rag6d_catch_main PUBLIC Catch2::Catch2)

foreach(area core nn render pose bop synth models train apps)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/*.cpp)
  if(sources)
    add_executable(test_${area} ${sources})
    if(area STREQUAL "apps")
      # The command-line tests run the real program.
      target_link_libraries(test_${area} PRIVATE rag6d_catch_main rag6d_flags rag6d_train rag6d_synth)
      target_compile_definitions(test_${area} PRIVATE RAG6D_EXE="$<TARGET_FILE:rag6d>")
      add_dependencies(test_${area} rag6d)
      if(RAG6D_MPI)
        target_compile_definitions(test_${area} PRIVATE RAG6D_MPIEXEC="${MPIEXEC_EXECUTABLE}")
      endif()
    elseif(area STREQUAL "bop" OR area STREQUAL "train")
      # Their fixtures render a tiny synthetic split (tests/synth/synth_datasets.h).
      target_link_libraries(test_${area} PRIVATE rag6d_catch_main rag6d_flags rag6d_${area} rag6d_synth)
    else()
      target_link_libraries(test_${area} PRIVATE rag6d_catch_main rag6d_flags rag6d_${area})
    endif()
    target_include_directories(test_${area} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_compile_definitions(test_${area} PRIVATE
      RAG6D_SHARED_DATA="${RAG6D_SHARED_DATA}" RAG6D_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
      RAG6D_BINARY_DIR="${CMAKE_BINARY_DIR}")
    # A test is run by its name: one that matches no test case (a name that ctest split at a ';')
    # must fail, not pass having run nothing.
    catch_discover_tests(test_${area} TEST_PREFIX "${area}: " EXTRA_ARGS --warn NoTests)
  endif()
endforeach()

# Test names as "area: what", like the Catch2 tests'.
if(POLICY CMP0110)
  cmake_policy(SET CMP0110 NEW)
endif()

# The Python module's tests (tests/python/test_*.py, unittest), one ctest test per file, run with
# the Python the module was built for.
if(RAG6D_PYTHON_MODULE_DIR)
  file(GLOB python_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/python/test_*.py)
  foreach(test ${python_tests})
    get_filename_component(name ${test} NAME_WE)
    add_test(NAME "python: ${name}" COMMAND ${RAG6D_PYTHON} -m unittest -v ${name}
      WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/python)
    set_tests_properties("python: ${name}" PROPERTIES ENVIRONMENT
      "PYTHONPATH=${RAG6D_PYTHON_MODULE_DIR};PYTHONDONTWRITEBYTECODE=1;RAG6D_QUIET=1;RAG6D_EXE=$<TARGET_FILE:rag6d>;RAG6D_SOURCE_DIR=${CMAKE_SOURCE_DIR};RAG6D_SHARED_DATA=${RAG6D_SHARED_DATA}")
  endforeach()
endif()

# The installed CMake package: installs this build into a temporary prefix, then configures, builds
# and runs examples/consumer against it (tests/package/consumer_test.cmake).
add_test(NAME "package: an example consumer builds against the installed tree and runs"
  COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DCONSUMER_DIR=${CMAKE_SOURCE_DIR}/examples/consumer
    -DWORK_DIR=${CMAKE_BINARY_DIR}/consumer_test -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
    -DCXX_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER} -DPYTHON=${RAG6D_PYTHON}
    -DPYTHON_DIR=${RAG6D_PYTHON_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/package/consumer_test.cmake)
