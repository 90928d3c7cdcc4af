# Fuzz tests of the project loader, the octree codec and the mesh importer
# (CTest label fuzz).
# This file serves two configurations:
#
# - VOXTREE_FUZZ=ON, compiler clang: builds the libFuzzer targets
#   fuzz-projectfile, fuzz-octree and fuzz-meshimport with ASan and UBSan, instruments the core
#   library for them, and registers tests that run them.
# - any other build with VOXTREE_BUILD_TESTS: builds replay drivers (the same
#   fuzz targets with a plain main()) that run the seed corpora as the tests
#   fuzz.<name>-replay, builds the corpus generator fuzz-make-corpus (target
#   fuzz-corpus rewrites tests/fuzz/corpus with it), and, with
#   VOXTREE_FUZZ_WITH_CLANG and clang++ available, builds this source tree
#   again with clang in fuzz mode (ExternalProject) and runs those fuzzers
#   for a bounded time as the tests fuzz.<name>.
#
# Seeds live in corpus/<name>/; reproducers of bugs found go to crashes/.

set(voxtree_fuzz_targets projectfile octree meshimport)
set(voxtree_fuzz_source_projectfile FuzzProjectFile.cpp)
set(voxtree_fuzz_source_octree FuzzOctree.cpp)
set(voxtree_fuzz_source_meshimport FuzzMeshImporter.cpp)

# Bounds of one CI run of a fuzzer: run time, memory, time per input.
set(voxtree_fuzz_options -max_total_time=30 -rss_limit_mb=2048 -malloc_limit_mb=1024 -timeout=10)

# Registers fuzz.<name>: runs `fuzzer` on a fresh writable copy of corpus/<name>.
function(voxtree_add_fuzz_run name fuzzer)
  add_test(NAME fuzz.${name}
    COMMAND ${CMAKE_COMMAND}
      -DSEEDS=${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}
      -DWORK=${CMAKE_CURRENT_BINARY_DIR}/run-${name}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/RunFuzzer.cmake
      -- ${fuzzer} ${voxtree_fuzz_options})
  set_tests_properties(fuzz.${name} PROPERTIES LABELS fuzz TIMEOUT 120
    ENVIRONMENT "UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1")
endfunction()

if(VOXTREE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "VOXTREE_FUZZ=ON needs clang (libFuzzer); configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  set(sanitize -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  # Coverage and sanitizer instrumentation for the library under test, with
  # its VOXTREE_ASSERTs compiled in (RelWithDebInfo defines NDEBUG).
  target_compile_options(voxtree PRIVATE -fsanitize=fuzzer-no-link ${sanitize} -UNDEBUG)
  foreach(name IN LISTS voxtree_fuzz_targets)
    add_executable(fuzz-${name} ${voxtree_fuzz_source_${name}})
    target_compile_options(fuzz-${name} PRIVATE -fsanitize=fuzzer ${sanitize})
    target_link_options(fuzz-${name} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_libraries(fuzz-${name} PRIVATE Voxtree::core)
    set_target_properties(fuzz-${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    voxtree_add_fuzz_run(${name} $<TARGET_FILE:fuzz-${name}>)
    add_test(NAME fuzz.${name}-replay COMMAND fuzz-${name} -runs=0 ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
    set_tests_properties(fuzz.${name}-replay PROPERTIES LABELS fuzz TIMEOUT 120)
  endforeach()
  # Checksum-repairing mutations, so mutants get past the CRCs (libFuzzer only).
  target_compile_definitions(fuzz-projectfile PRIVATE VOXTREE_FUZZ_CUSTOM_MUTATOR)
  return()
endif()

add_executable(fuzz-make-corpus MakeCorpus.cpp)
target_link_libraries(fuzz-make-corpus PRIVATE Voxtree::core)
set_target_properties(fuzz-make-corpus PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
add_custom_target(fuzz-corpus
  COMMAND fuzz-make-corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus ${PROJECT_SOURCE_DIR}/tests/data/meshes
  COMMENT "Rewriting the fuzz seed corpora in ${CMAKE_CURRENT_SOURCE_DIR}/corpus"
  VERBATIM)

foreach(name IN LISTS voxtree_fuzz_targets)
  add_executable(fuzz-${name}-replay ${voxtree_fuzz_source_${name}} ReplayMain.cpp)
  target_link_libraries(fuzz-${name}-replay PRIVATE Voxtree::core)
  set_target_properties(fuzz-${name}-replay PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
  add_test(NAME fuzz.${name}-replay COMMAND fuzz-${name}-replay ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  set_tests_properties(fuzz.${name}-replay PROPERTIES LABELS fuzz TIMEOUT 120)
endforeach()

if(NOT VOXTREE_FUZZ_WITH_CLANG)
  return()
endif()
find_program(VOXTREE_FUZZ_CLANGXX NAMES clang++ clang++-19 clang++-18 clang++-17 clang++-16 clang++-15 clang++-14
  DOC "clang++ used to build the libFuzzer targets (VOXTREE_FUZZ_WITH_CLANG)")
if(NOT VOXTREE_FUZZ_CLANGXX)
  message(STATUS "clang++ not found: skipping the fuzz tests fuzz.projectfile, fuzz.octree and fuzz.meshimport "
                 "(the fuzz.*-replay tests still run the seed corpora)")
  return()
endif()
message(STATUS "Fuzz tests: building the libFuzzer targets with ${VOXTREE_FUZZ_CLANGXX}")

include(ExternalProject)
set(clang_build ${CMAKE_CURRENT_BINARY_DIR}/clang)
ExternalProject_Add(voxtree-fuzz-clang
  SOURCE_DIR ${PROJECT_SOURCE_DIR}
  PREFIX ${CMAKE_CURRENT_BINARY_DIR}/clang-ep
  BINARY_DIR ${clang_build}
  CMAKE_ARGS
    -DCMAKE_CXX_COMPILER=${VOXTREE_FUZZ_CLANGXX}
    -DVOXTREE_FUZZ=ON
    -DVOXTREE_BUILD_EDITOR=OFF
    -DVOXTREE_BUILD_BENCHMARKS=OFF
    -DCMAKE_BUILD_TYPE=RelWithDebInfo
  BUILD_ALWAYS ON
  INSTALL_COMMAND ""
  BUILD_BYPRODUCTS ${clang_build}/tests/fuzz/fuzz-projectfile ${clang_build}/tests/fuzz/fuzz-octree
    ${clang_build}/tests/fuzz/fuzz-meshimport
  USES_TERMINAL_CONFIGURE ON
  USES_TERMINAL_BUILD ON)

foreach(name IN LISTS voxtree_fuzz_targets)
  voxtree_add_fuzz_run(${name} ${clang_build}/tests/fuzz/fuzz-${name})
endforeach()
