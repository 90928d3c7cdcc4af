# One QtTest class per core header, each its own CTest test (label core).
foreach(t TestCoord TestCrc32 TestGridFrame TestNodePool TestOctree TestOctreeBulk TestOctreeCodec TestVoxelGrid TestAtomicFile TestProjectFile)
  voxtree_add_qtest(${t} core SOURCES ${t}.cpp LIBS Voxtree::core)
endforeach()
# Mesh import and voxelization (issue 3); the meshes live in tests/data/meshes.
foreach(t TestTriangleMesh TestTriangleVoxelTest TestMeshImporter TestPolygonTriangulator TestVoxelizer)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${t}.cpp)
    voxtree_add_qtest(${t} core SOURCES ${t}.cpp LIBS Voxtree::core TIMEOUT 300)
    target_compile_definitions(${t} PRIVATE VOXTREE_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data")
  endif()
endforeach()
# The voxelizer's meshes are shared with its benchmark (tests/support).
if(TARGET TestVoxelizer)
  target_include_directories(TestVoxelizer PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
endif()
# The voxelizer once more without its AVX-512 small-triangle path, as CPUs
# without AVX-512 run it.
if(TARGET TestVoxelizer)
  add_test(NAME core.TestVoxelizerNoAvx512 COMMAND TestVoxelizer)
  set_tests_properties(core.TestVoxelizerNoAvx512 PROPERTIES LABELS core TIMEOUT 300
                                                             ENVIRONMENT VOXTREE_NO_AVX512=1)
endif()
# Ray casting and ambient occlusion (issue 4).
foreach(t TestLocalRay TestOctreeSnapshot TestRaycaster TestAmbientOcclusion)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${t}.cpp)
    voxtree_add_qtest(${t} core SOURCES ${t}.cpp LIBS Voxtree::core TIMEOUT 300)
  endif()
endforeach()
# The ray walks once more as plain x86-64 (without popcnt, lzcnt, BMI1 and
# BMI2), as CPUs without those instructions run them: the same hits.
if(TARGET TestRaycaster)
  get_test_property(core.TestRaycaster TIMEOUT timeout) # (scaled for the sanitizers)
  add_test(NAME core.TestRaycasterNoPopcnt COMMAND TestRaycaster)
  set_tests_properties(core.TestRaycasterNoPopcnt PROPERTIES LABELS core TIMEOUT ${timeout} ENVIRONMENT VOXTREE_NO_POPCNT=1)
endif()
