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

# The PyTorch twin (tools/rag6d_twin, docs/pytorch-twin.md): write_twin_step runs a few rag6d
# training steps and writes their inputs and results; the twin's scripts recompute and compare.
# Skipped (exit 77) when the python below has no torch.
set(RAG6D_TWIN_PYTHON /usr/bin/python3 CACHE FILEPATH "python3 with torch and numpy for the twin's tests")
add_executable(write_twin_step twin/write_twin_step.cpp)
target_link_libraries(write_twin_step PRIVATE rag6d_train rag6d_flags)
set(twin ${CMAKE_SOURCE_DIR}/tools/rag6d_twin)
foreach(variant rag6d surfemb)
  add_test(NAME twin_parity_tiny_${variant} COMMAND ${RAG6D_TWIN_PYTHON} ${twin}/parity.py
           --writer $<TARGET_FILE:write_twin_step> --config ${CMAKE_SOURCE_DIR}/configs/tiny.json
           --variant ${variant} --work ${CMAKE_BINARY_DIR}/twin/tiny_${variant})
  set_tests_properties(twin_parity_tiny_${variant} PROPERTIES SKIP_RETURN_CODE 77)
endforeach()
set_tests_properties(twin_parity_tiny_rag6d PROPERTIES FIXTURES_SETUP twin_checkpoint)
# kb.features "network": the KB features are checkpointed buffers of the F_i width.
add_test(NAME twin_parity_tiny_rag6d_network_kb COMMAND ${RAG6D_TWIN_PYTHON} ${twin}/parity.py
         --writer $<TARGET_FILE:write_twin_step> --config ${CMAKE_SOURCE_DIR}/configs/tiny.json --variant rag6d
         --set "{\"kb\": {\"features\": \"network\"}}" --work ${CMAKE_BINARY_DIR}/twin/tiny_rag6d_network_kb)
set_tests_properties(twin_parity_tiny_rag6d_network_kb PROPERTIES SKIP_RETURN_CODE 77)
# train.retrieval_weight (the retrieval loss's value and its gradients through ReSPC) with
# model.respc.self_attention_skip (a parameter more, and its gradient).
add_test(NAME twin_parity_tiny_rag6d_retrieval_skip COMMAND ${RAG6D_TWIN_PYTHON} ${twin}/parity.py
         --writer $<TARGET_FILE:write_twin_step> --config ${CMAKE_SOURCE_DIR}/configs/tiny.json --variant rag6d
         --set "{\"model\": {\"respc\": {\"self_attention_skip\": true}}, \"train\": {\"retrieval_weight\": 0.5}}"
         --work ${CMAKE_BINARY_DIR}/twin/tiny_rag6d_retrieval_skip)
set_tests_properties(twin_parity_tiny_rag6d_retrieval_skip PROPERTIES SKIP_RETURN_CODE 77)
# model.object_slices: the rag6d variant's heads with one output slice per object, with the LM-O
# protocol's mask skips and whole mask (two mask channels per slice).
add_test(NAME twin_parity_tiny_rag6d_object_slices COMMAND ${RAG6D_TWIN_PYTHON} ${twin}/parity.py
         --writer $<TARGET_FILE:write_twin_step> --config ${CMAKE_SOURCE_DIR}/configs/tiny.json --variant rag6d
         --set "{\"model\": {\"object_slices\": true, \"mask_skips\": true, \"whole_mask\": true}}"
         --work ${CMAKE_BINARY_DIR}/twin/tiny_rag6d_object_slices)
set_tests_properties(twin_parity_tiny_rag6d_object_slices PROPERTIES SKIP_RETURN_CODE 77)
# The model switches on the SurfEmb ablation, whose per-object output slices they change:
# mask_skips alone, and with whole_mask (two mask channels per slice) as the LM-O protocol trains.
foreach(switches mask_skips mask_skips_whole_mask)
  if(switches STREQUAL "mask_skips")
    set(patch "{\"model\": {\"mask_skips\": true}}")
  else()
    set(patch "{\"model\": {\"mask_skips\": true, \"whole_mask\": true}}")
  endif()
  add_test(NAME twin_parity_tiny_surfemb_${switches} COMMAND ${RAG6D_TWIN_PYTHON} ${twin}/parity.py
           --writer $<TARGET_FILE:write_twin_step> --config ${CMAKE_SOURCE_DIR}/configs/tiny.json --variant surfemb
           --set ${patch} --work ${CMAKE_BINARY_DIR}/twin/tiny_surfemb_${switches})
  set_tests_properties(twin_parity_tiny_surfemb_${switches} PROPERTIES SKIP_RETURN_CODE 77)
endforeach()
add_test(NAME twin_export_round_trip COMMAND ${RAG6D_TWIN_PYTHON} ${twin}/test_export.py
         --checkpoint ${CMAKE_BINARY_DIR}/twin/tiny_rag6d/f32/final.safetensors
         --kb ${CMAKE_BINARY_DIR}/twin/tiny_rag6d/f32/kb --work ${CMAKE_BINARY_DIR}/twin/export)
set_tests_properties(twin_export_round_trip PROPERTIES SKIP_RETURN_CODE 77 FIXTURES_REQUIRED twin_checkpoint)
add_test(NAME twin_state_dict_snapshots COMMAND ${RAG6D_TWIN_PYTHON} ${twin}/test_snapshots.py --rag6d $<TARGET_FILE:rag6d>)
set_tests_properties(twin_state_dict_snapshots PROPERTIES SKIP_RETURN_CODE 77)

# Test names as "area: what", like the Catch2 tests'.
if(POLICY CMP0110)
  cmake_policy(SET CMP0110 NEW)
endif()

# One ctest test per tests/AREA/test_*.py file (unittest), named "AREA: test_name", run with
# PYTHON in that folder with the environment ENV (a list of VAR=value).
function(rag6d_add_unittests area python env)
  file(GLOB tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/test_*.py)
  foreach(test ${tests})
    get_filename_component(name ${test} NAME_WE)
    add_test(NAME "${area}: ${name}" COMMAND ${python} -m unittest -v ${name}
      WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${area})
    set_tests_properties("${area}: ${name}" PROPERTIES ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1;${env}")
  endforeach()
endfunction()

# The Python module's tests, run with the Python the module was built for.
if(RAG6D_PYTHON_MODULE_DIR)
  rag6d_add_unittests(python ${RAG6D_PYTHON}
    "PYTHONPATH=${RAG6D_PYTHON_MODULE_DIR};RAG6D_QUIET=1;RAG6D_EXE=$<TARGET_FILE:rag6d>;RAG6D_SOURCE_DIR=${CMAKE_SOURCE_DIR};RAG6D_SHARED_DATA=${RAG6D_SHARED_DATA}")
endif()

# The hand-run scripts' own tests (scripts/*.py use plain python3).
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  rag6d_add_unittests(scripts ${Python3_EXECUTABLE} "RAG6D_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
endif()

# The installed CMake package: installs this build into a temporary prefix, then configures, builds
# and runs examples/consumer against it (tests/package/consumer_test.cmake).
add_test(NAME "package: an example consumer builds against the installed tree and runs"
  COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DCONSUMER_DIR=${CMAKE_SOURCE_DIR}/examples/consumer
    -DWORK_DIR=${CMAKE_BINARY_DIR}/consumer_test -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
    -DCXX_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER} -DPYTHON=${RAG6D_PYTHON}
    -DPYTHON_DIR=${RAG6D_PYTHON_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/package/consumer_test.cmake)
