# Google Benchmark binaries. They are NEVER registered with CTest (they take
# minutes and their numbers depend on the machine): run them by hand, e.g.
#   tests/bench/run-octree-bench.sh --repetitions 3
#
# voxtree-bench-octree compares the Octree with a dense bitset and, when they
# are installed, with OpenVDB (MaskGrid) and OctoMap (OcTree). Both peers are
# optional: without them the binary still builds and says which systems it
# has. Turn one off on purpose with -DVOXTREE_BENCH_WITH_OPENVDB=OFF or
# -DVOXTREE_BENCH_WITH_OCTOMAP=OFF.

find_package(benchmark QUIET)
if(NOT benchmark_FOUND)
  message(WARNING "Google Benchmark (libbenchmark-dev) not found: the benchmark binaries are not built")
  return()
endif()

option(VOXTREE_BENCH_WITH_OPENVDB "Compare against OpenVDB in voxtree-bench-octree when it is installed" ON)
option(VOXTREE_BENCH_WITH_OCTOMAP "Compare against OctoMap in voxtree-bench-octree when it is installed" ON)

add_executable(voxtree-bench-octree BenchOctree.cpp)
target_link_libraries(voxtree-bench-octree PRIVATE Voxtree::core benchmark::benchmark)
set_target_properties(voxtree-bench-octree PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)

# ------------------------------------------------------------------ OctoMap
set(_voxtree_bench_octomap OFF)
if(VOXTREE_BENCH_WITH_OCTOMAP)
  find_package(octomap QUIET)
  if(octomap_FOUND)
    # SYSTEM: warnings inside OctoMap's headers are not ours to fix.
    target_include_directories(voxtree-bench-octree SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
    target_link_libraries(voxtree-bench-octree PRIVATE ${OCTOMAP_LIBRARIES})
    target_compile_definitions(voxtree-bench-octree PRIVATE VOXTREE_BENCH_HAVE_OCTOMAP=1
                                                            "VOXTREE_BENCH_OCTOMAP_VERSION=\"${OCTOMAP_VERSION}\"")
    set(_voxtree_bench_octomap ON)
    set(_voxtree_bench_octomap_how "${OCTOMAP_VERSION}")
  else()
    set(_voxtree_bench_octomap_how "not found (install liboctomap-dev)")
  endif()
else()
  set(_voxtree_bench_octomap_how "disabled by VOXTREE_BENCH_WITH_OCTOMAP=OFF")
endif()

# ------------------------------------------------------------------ OpenVDB
# OpenVDB ships FindOpenVDB.cmake rather than a config file. That module
# stops the configure step with a hard error when Boost.Iostreams' CMake
# files (libboost-iostreams-dev) are missing, even though nothing we use needs
# them, and Debian's libopenvdb-dev does not pull that package in. So: use the
# module when its prerequisites are there, else fall back to importing
# libopenvdb directly (the shared library links its own dependencies; its
# headers need TBB and Imath, which the -dev package does pull in).
set(_voxtree_bench_openvdb OFF)
if(VOXTREE_BENCH_WITH_OPENVDB)
  find_path(VOXTREE_OPENVDB_MODULE_DIR FindOpenVDB.cmake
    PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/OpenVDB /usr/local/lib/cmake/OpenVDB /usr/lib/cmake/OpenVDB
    NO_DEFAULT_PATH
    DOC "Directory holding OpenVDB's FindOpenVDB.cmake")
  find_path(VOXTREE_OPENVDB_INCLUDE_DIR openvdb/openvdb.h DOC "Include directory of OpenVDB")
  find_path(VOXTREE_TBB_INCLUDE_DIR tbb/tbb.h DOC "Include directory of TBB (OpenVDB's headers need it)")
  if(VOXTREE_OPENVDB_INCLUDE_DIR AND VOXTREE_TBB_INCLUDE_DIR)
    find_package(Boost QUIET COMPONENTS iostreams)
    if(VOXTREE_OPENVDB_MODULE_DIR AND Boost_FOUND)
      list(APPEND CMAKE_MODULE_PATH ${VOXTREE_OPENVDB_MODULE_DIR})
      find_package(OpenVDB QUIET)
      if(TARGET OpenVDB::openvdb)
        set(_voxtree_bench_openvdb_how "${OpenVDB_VERSION} via FindOpenVDB.cmake")
      endif()
    endif()
    if(NOT TARGET OpenVDB::openvdb)
      find_library(VOXTREE_OPENVDB_LIBRARY openvdb DOC "The OpenVDB shared library")
      find_library(VOXTREE_TBB_LIBRARY tbb DOC "The TBB library (OpenVDB's headers call into it)")
      find_library(VOXTREE_IMATH_LIBRARY NAMES Imath Imath-3_1 DOC "The Imath library (OpenVDB's half type)")
      find_package(Threads QUIET)
      if(VOXTREE_OPENVDB_LIBRARY AND VOXTREE_TBB_LIBRARY AND Threads_FOUND)
        add_library(OpenVDB::openvdb UNKNOWN IMPORTED)
        set(_voxtree_openvdb_deps ${VOXTREE_TBB_LIBRARY} Threads::Threads)
        if(VOXTREE_IMATH_LIBRARY)
          list(APPEND _voxtree_openvdb_deps ${VOXTREE_IMATH_LIBRARY})
        endif()
        set_target_properties(OpenVDB::openvdb PROPERTIES
          IMPORTED_LOCATION "${VOXTREE_OPENVDB_LIBRARY}"
          INTERFACE_INCLUDE_DIRECTORIES "${VOXTREE_OPENVDB_INCLUDE_DIR};${VOXTREE_TBB_INCLUDE_DIR}"
          INTERFACE_LINK_LIBRARIES "${_voxtree_openvdb_deps}")
        set(_voxtree_bench_openvdb_how "${VOXTREE_OPENVDB_LIBRARY} (imported directly: FindOpenVDB.cmake needs libboost-iostreams-dev)")
      endif()
    endif()
  endif()
  if(TARGET OpenVDB::openvdb)
    # Imported targets' include directories are SYSTEM includes already.
    target_link_libraries(voxtree-bench-octree PRIVATE OpenVDB::openvdb)
    target_compile_definitions(voxtree-bench-octree PRIVATE VOXTREE_BENCH_HAVE_OPENVDB=1)
    set(_voxtree_bench_openvdb ON)
  else()
    set(_voxtree_bench_openvdb_how "not found (install libopenvdb-dev)")
  endif()
else()
  set(_voxtree_bench_openvdb_how "disabled by VOXTREE_BENCH_WITH_OPENVDB=OFF")
endif()

message(STATUS "voxtree-bench-octree: Voxtree and dense bitset; "
               "OpenVDB: ${_voxtree_bench_openvdb_how}; OctoMap: ${_voxtree_bench_octomap_how}")

# Mesh voxelization (issue 3): Voxtree's voxelizer vs a plain SAT loop and
# OpenVDB's meshToLevelSet on the bunny and a generated sphere.
add_executable(voxtree-bench-voxelize BenchVoxelize.cpp)
target_link_libraries(voxtree-bench-voxelize PRIVATE Voxtree::core benchmark::benchmark)
target_include_directories(voxtree-bench-voxelize PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(voxtree-bench-voxelize PRIVATE VOXTREE_BUNNY_OBJ="${PROJECT_SOURCE_DIR}/resources/meshes/bunny.obj")
set_target_properties(voxtree-bench-voxelize PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
if(TARGET OpenVDB::openvdb)
  target_link_libraries(voxtree-bench-voxelize PRIVATE OpenVDB::openvdb)
  target_compile_definitions(voxtree-bench-voxelize PRIVATE VOXTREE_BENCH_HAVE_OPENVDB=1)
endif()

# Ray casting (issue 4): rays per second against OpenVDB's DDA and
# VolumeRayIntersector and OctoMap's castRay; ambient occlusion per mode.
add_executable(voxtree-bench-raycast BenchRaycast.cpp)
target_link_libraries(voxtree-bench-raycast PRIVATE Voxtree::core benchmark::benchmark)
if(_voxtree_bench_openvdb)
  target_link_libraries(voxtree-bench-raycast PRIVATE OpenVDB::openvdb)
  target_compile_definitions(voxtree-bench-raycast PRIVATE VOXTREE_BENCH_HAVE_OPENVDB=1)
endif()
if(_voxtree_bench_octomap)
  target_include_directories(voxtree-bench-raycast SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
  target_link_libraries(voxtree-bench-raycast PRIVATE ${OCTOMAP_LIBRARIES})
  target_compile_definitions(voxtree-bench-raycast PRIVATE VOXTREE_BENCH_HAVE_OCTOMAP=1)
endif()
add_executable(voxtree-bench-ao BenchAo.cpp)
target_link_libraries(voxtree-bench-ao PRIVATE Voxtree::core)
set_target_properties(voxtree-bench-raycast voxtree-bench-ao PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)

# The voxelization and ambient occlusion trades (issues 3 and 4) as tables and
# plots: tests/bench/run-voxelize-trade.sh and run-ao-trade.sh run these and
# write tests/bench/results/. Plain programs (no Google Benchmark): each
# point is one long run, measured as a median of a few.
add_executable(voxtree-voxelize-trade VoxelizeTrade.cpp)
target_link_libraries(voxtree-voxelize-trade PRIVATE Voxtree::core)
target_compile_definitions(voxtree-voxelize-trade PRIVATE VOXTREE_BUNNY_OBJ="${PROJECT_SOURCE_DIR}/resources/meshes/bunny.obj")
set_target_properties(voxtree-voxelize-trade PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)

# The editor's geometry (issue 5): full chunk build of the bunny at 512, and
# the scene update after one paint click. Links the editor library, so it
# exists only when the editor is built.
if(TARGET voxtree-editor-lib)
  add_executable(voxtree-bench-editor BenchEditor.cpp)
  target_link_libraries(voxtree-bench-editor PRIVATE voxtree-editor-lib benchmark::benchmark)
  target_compile_definitions(voxtree-bench-editor PRIVATE VOXTREE_BUNNY_OBJ="${PROJECT_SOURCE_DIR}/resources/meshes/bunny.obj")
  set_target_properties(voxtree-bench-editor PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
endif()
