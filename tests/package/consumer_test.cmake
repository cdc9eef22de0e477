# cmake -DBUILD_DIR=... -DCONSUMER_DIR=... -DWORK_DIR=... -DCXX_COMPILER=... [-DCXX_LAUNCHER=...]
#       [-DPYTHON=... -DPYTHON_DIR=...] -P consumer_test.cmake
# Installs the build into WORK_DIR/prefix, checks that the exported targets carry none of the
# build's own flags (-march=native, warnings), builds examples/consumer against the prefix with
# find_package(rag6d) and runs it; with the Python module, imports it from the prefix.
function(run)
  execute_process(COMMAND ${ARGV} RESULT_VARIABLE status OUTPUT_VARIABLE out ERROR_VARIABLE out)
  if(NOT status EQUAL 0)
    message(FATAL_ERROR "failed (${status}): ${ARGV}\n${out}")
  endif()
  set(output "${out}" PARENT_SCOPE)
endfunction()

file(REMOVE_RECURSE ${WORK_DIR})
set(prefix ${WORK_DIR}/prefix)
run(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})

file(GLOB_RECURSE exported ${prefix}/*/rag6dTargets*.cmake)
if(NOT exported)
  message(FATAL_ERROR "no rag6dTargets.cmake under ${prefix}")
endif()
foreach(file ${exported})
  file(READ ${file} text)
  foreach(flag -march -Wall -Wextra -Wno- -fsanitize rag6d_flags ${BUILD_DIR})
    string(FIND "${text}" "${flag}" at)
    if(NOT at EQUAL -1)
      message(FATAL_ERROR "${file} passes '${flag}' on to consumers")
    endif()
  endforeach()
endforeach()

set(launcher "")
if(CXX_LAUNCHER)
  set(launcher -DCMAKE_CXX_COMPILER_LAUNCHER=${CXX_LAUNCHER})
endif()
run(${CMAKE_COMMAND} -S ${CONSUMER_DIR} -B ${WORK_DIR}/build -DCMAKE_BUILD_TYPE=Release
  -DCMAKE_CXX_COMPILER=${CXX_COMPILER} ${launcher} -DCMAKE_PREFIX_PATH=${prefix})
run(${CMAKE_COMMAND} --build ${WORK_DIR}/build)
run(${WORK_DIR}/build/rag6d_consumer ${WORK_DIR})
message(STATUS "${output}")
if(NOT output MATCHES "read 2 estimates of method consumer")
  message(FATAL_ERROR "unexpected output of the consumer:\n${output}")
endif()

if(PYTHON AND PYTHON_DIR AND EXISTS ${prefix}/${PYTHON_DIR})
  set(ENV{PYTHONPATH} ${prefix}/${PYTHON_DIR})
  run(${PYTHON} -c "import rag6d, os; assert rag6d.__file__.startswith('${prefix}'), rag6d.__file__; print(rag6d.__version__)")
endif()
file(REMOVE_RECURSE ${WORK_DIR})
