# Runs a libFuzzer binary on a fresh, writable copy of a seed corpus:
#   cmake -DSEEDS=<seed dir> -DWORK=<scratch dir> -P RunFuzzer.cmake -- <fuzzer> <libFuzzer options>...
# The corpus grows in <WORK>/corpus; a crash, leak, OOM or timeout leaves its
# reproducer in <WORK>/artifacts and fails the run.
cmake_minimum_required(VERSION 3.25)

set(command "")
set(seen_separator FALSE)
math(EXPR last "${CMAKE_ARGC} - 1")
foreach(i RANGE ${last})
  if(seen_separator)
    list(APPEND command "${CMAKE_ARGV${i}}")
  elseif("${CMAKE_ARGV${i}}" STREQUAL "--")
    set(seen_separator TRUE)
  endif()
endforeach()
if(NOT command OR NOT SEEDS OR NOT WORK)
  message(FATAL_ERROR "usage: cmake -DSEEDS=<dir> -DWORK=<dir> -P RunFuzzer.cmake -- <fuzzer> [options...]")
endif()
list(POP_FRONT command fuzzer)
if(NOT EXISTS "${fuzzer}")
  message(FATAL_ERROR "fuzzer ${fuzzer} does not exist (was it built?)")
endif()

file(GLOB seeds LIST_DIRECTORIES false "${SEEDS}/*")
if(NOT seeds)
  message(FATAL_ERROR "no seeds in ${SEEDS}")
endif()
file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}/corpus" "${WORK}/artifacts")
file(COPY ${seeds} DESTINATION "${WORK}/corpus"
  FILE_PERMISSIONS OWNER_READ OWNER_WRITE GROUP_READ WORLD_READ)

list(LENGTH seeds seed_count)
list(JOIN command " " options)
message(STATUS "${fuzzer}: ${seed_count} seeds from ${SEEDS}, options ${options}")
execute_process(
  COMMAND "${fuzzer}" ${command} "-artifact_prefix=${WORK}/artifacts/" "${WORK}/corpus"
  RESULT_VARIABLE status)

file(GLOB corpus "${WORK}/corpus/*")
list(LENGTH corpus corpus_count)
file(GLOB artifacts "${WORK}/artifacts/*")
if(NOT status EQUAL 0 OR artifacts)
  list(JOIN artifacts "\n  " artifact_list)
  message(FATAL_ERROR "${fuzzer} failed (exit status ${status}); reproducers:\n  ${artifact_list}\n"
                      "Rerun one with: ${fuzzer} <reproducer>")
endif()
message(STATUS "${fuzzer}: no findings; the corpus grew from ${seed_count} to ${corpus_count} inputs")
