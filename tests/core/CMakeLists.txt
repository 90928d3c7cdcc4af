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
# Ray casting and ambient occlusion (issue 4).
foreach(t TestLocalRay TestOctreeSnapshot TestRaycaster TestAmbientOcclusion)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${t}.cpp)
    voxtree_add_qtest(${t} core SOURCES ${t}.cpp LIBS Voxtree::core TIMEOUT 300)
  endif()
endforeach()
