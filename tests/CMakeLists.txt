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

# The dependency order of the libraries, checked on the sources; the second test proves the check
# fails on a violation (a tree whose core/ includes a train/ header).
add_test(NAME layout_no_library_includes_a_library_above_it
  COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_SOURCE_DIR} -P ${CMAKE_SOURCE_DIR}/cmake/check_layering.cmake)
set(layering_bad ${CMAKE_CURRENT_BINARY_DIR}/layering_violation)
file(MAKE_DIRECTORY ${layering_bad}/core ${layering_bad}/train)
file(WRITE ${layering_bad}/core/uses_train.h "#include \"train/trainer.h\"\n")
add_test(NAME layout_check_catches_core_including_train
  COMMAND ${CMAKE_COMMAND} -DROOT=${layering_bad} -P ${CMAKE_SOURCE_DIR}/cmake/check_layering.cmake)
set_tests_properties(layout_check_catches_core_including_train
  PROPERTIES PASS_REGULAR_EXPRESSION "core/uses_train.h: #include \"train/trainer.h\"")
