# ctest helper: run EXE with ARG; pass only if it exits with EXPECTED and its stderr matches
# MATCH (a crash reports a signal, not a code, and fails).
#   cmake -DEXE=... -DARG=... -DEXPECTED=2 -DMATCH=regex -P expect_exit.cmake
execute_process(COMMAND "${EXE}" ${ARG} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT "${rc}" STREQUAL "${EXPECTED}")
  message(FATAL_ERROR "${EXE} ${ARG}: exit '${rc}', expected ${EXPECTED}; stderr: ${err}")
endif()
if(NOT err MATCHES "${MATCH}")
  message(FATAL_ERROR "${EXE} ${ARG}: stderr does not match '${MATCH}': ${err}")
endif()
string(REGEX MATCHALL "\n" lines "${err}")
list(LENGTH lines n)
if(NOT n EQUAL 1)
  message(FATAL_ERROR "${EXE} ${ARG}: expected a one-line message, got ${n} lines: ${err}")
endif()
