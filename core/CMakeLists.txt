find_package(glm REQUIRED)

add_library(voxtree
  src/AtomicFile.cpp
  src/Crc32.cpp
  src/GridFrame.cpp
  src/NodePool.cpp
  src/Octree.cpp
  src/OctreeBulk.cpp
  src/OctreeCodec.cpp
  src/ProjectFile.cpp
  src/VoxelGrid.cpp
)
add_library(Voxtree::core ALIAS voxtree)
target_include_directories(voxtree PUBLIC include PRIVATE src)
target_link_libraries(voxtree PUBLIC glm::glm)
target_compile_features(voxtree PUBLIC cxx_std_20)

if(NOT VOXTREE_FUZZ)
  add_subdirectory(cli)
endif()

# Mesh import (through OpenMesh, kept PRIVATE: no OpenMesh type reaches a
# public header) and voxelization.
find_package(OpenMesh REQUIRED)
find_package(Threads REQUIRED)
target_sources(voxtree PRIVATE
  src/BrickMap.cpp
  src/CpuFeatures.cpp
  src/MeshFileCheck.cpp
  src/MeshImporter.cpp
  src/PolygonTriangulator.cpp
  src/SolidFiller.cpp
  src/SurfaceRasterizer.cpp
  src/TriangleCollector.cpp
  src/TriangleMesh.cpp
  src/Voxelizer.cpp
)
target_link_libraries(voxtree PRIVATE OpenMeshCore Threads::Threads)
# The voxel tests must give the same answer wherever the compiler inlines
# them: no fused multiply-adds.
set_source_files_properties(src/SurfaceRasterizer.cpp src/SolidFiller.cpp src/Voxelizer.cpp
  PROPERTIES COMPILE_OPTIONS -ffp-contract=off)

# Ray casting and ambient occlusion (issue 4).
target_sources(voxtree PRIVATE
  src/AmbientOcclusion.cpp
  src/AoKernel.cpp
  src/AoNearField.cpp
  src/LocalRay.cpp
  src/OctreeSnapshot.cpp
  src/Raycaster.cpp
)
