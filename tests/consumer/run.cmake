# The installed package as another project meets it: installs the build into a fresh prefix,
# configures tests/consumer/ against it (find_package(anisofit) through CMAKE_PREFIX_PATH),
# builds it and runs it. Fails at the first step that fails, with that step's output.
# Usage (CMakeLists.txt registers it as consumer_test):
#   cmake -DBUILD_DIR=build -DWORK_DIR=DIR -DCXX=c++ -DGENERATOR=Ninja [-DLAUNCHER=ccache]
#         -P tests/consumer/run.cmake
foreach(var BUILD_DIR WORK_DIR CXX GENERATOR)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "consumer: -D${var}=... is missing")
  endif()
endforeach()
set(source_dir ${CMAKE_CURRENT_LIST_DIR})
set(prefix ${WORK_DIR}/prefix)
set(consumer_build ${WORK_DIR}/build)
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})

# step(NAME COMMAND...): runs the command, and fails the test with its output when it fails.
function(step name)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE status OUTPUT_VARIABLE out ERROR_VARIABLE out)
  if(NOT status EQUAL 0)
    message(FATAL_ERROR "consumer: ${name} failed (${status}):\n${out}")
  endif()
  set(step_output "${out}" PARENT_SCOPE)
endfunction()

step("cmake --install" ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})
set(tool_args)
if(LAUNCHER)
  list(APPEND tool_args -DCMAKE_CXX_COMPILER_LAUNCHER=${LAUNCHER})
endif()
step("configuring the consumer" ${CMAKE_COMMAND} -S ${source_dir} -B ${consumer_build}
     -G ${GENERATOR} -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=${CXX}
     -DCMAKE_PREFIX_PATH=${prefix} ${tool_args})
# The package found must be the one just installed, not another on the system.
file(STRINGS ${consumer_build}/CMakeCache.txt found REGEX "^anisofit_DIR:")
string(REGEX REPLACE "^anisofit_DIR:[A-Z]+=" "" found "${found}")
file(REAL_PATH "${prefix}" real_prefix)
file(REAL_PATH "${found}" real_found)
string(FIND "${real_found}" "${real_prefix}/" at)
if(NOT at EQUAL 0)
  message(FATAL_ERROR "consumer: found anisofit in '${found}', not in the prefix '${prefix}'")
endif()
step("building the consumer" ${CMAKE_COMMAND} --build ${consumer_build})
step("running the consumer" ${consumer_build}/consumer ${WORK_DIR}/samples.csv)
message("${step_output}")
foreach(line "takagi lobe at the normal: 2\n" "samples read back: 2000\n"
             "fitted takagi: " "anisofit consumer: ok\n")
  string(FIND "${step_output}" "${line}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "consumer: the output lacks '${line}'")
  endif()
endforeach()
