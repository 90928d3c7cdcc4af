find_package(glm REQUIRED)

add_library(voxtree
  src/AtomicFile.cpp
  src/Crc32.cpp
  src/GridFrame.cpp
  src/NodePool.cpp
  src/Octree.cpp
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
