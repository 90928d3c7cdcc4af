# voxtree-editor: the Qt 6 Widgets + VTK application (issue 5).
#
# The app's code is the static library voxtree-editor-lib, so the GUI tests
# in tests/editor/ link it and drive the real MainWindow; the executable is
# main.cpp alone. The editor reaches the core only through <voxtree/...>.
# VTK stays PRIVATE to the library: no editor header includes a VTK header
# (VtkView and VoxelScene keep VTK behind a pimpl or forward declarations),
# so the tests build with Qt and the core alone.
#
# Debian traps (see /work/shared/QT6-VTK-NOTES.md): VTK's exported VTK::mpi
# target names MPI::MPI_C, so MPI must be found (which needs the C language)
# before VTK; never link VTK's GUISupportQt (Qt 5). GLOBAL makes the imported
# targets visible to tests/editor, which links this library.

enable_language(C)
find_package(Qt6 REQUIRED COMPONENTS Widgets OpenGL OpenGLWidgets GLOBAL)
find_package(MPI REQUIRED COMPONENTS C GLOBAL)
set(VOXTREE_VTK_MODULES
  CommonCore
  CommonDataModel
  CommonMath
  CommonTransforms
  FiltersSources
  InteractionStyle
  RenderingCore
  RenderingOpenGL2
  RenderingUI
)
find_package(VTK 9.1 REQUIRED COMPONENTS ${VOXTREE_VTK_MODULES} GLOBAL)
list(TRANSFORM VOXTREE_VTK_MODULES PREPEND VTK:: OUTPUT_VARIABLE VOXTREE_VTK_TARGETS)

add_library(voxtree-editor-lib STATIC
  src/AoShading.cpp
  src/AoShading.h
  src/BackgroundTask.cpp
  src/BackgroundTask.h
  src/Brush.cpp
  src/Brush.h
  src/ChunkMesher.cpp
  src/ChunkMesher.h
  src/Document.cpp
  src/Document.h
  src/EraseTool.cpp
  src/EraseTool.h
  src/ImportCommand.cpp
  src/ImportCommand.h
  src/LevelOverlay.cpp
  src/LevelOverlay.h
  src/MainWindow.cpp
  src/MainWindow.h
  src/OctreePanel.cpp
  src/OctreePanel.h
  src/PaintTool.cpp
  src/PaintTool.h
  src/RecentFiles.cpp
  src/RecentFiles.h
  src/SampleScene.cpp
  src/SampleScene.h
  src/SourceMeshLayer.cpp
  src/SourceMeshLayer.h
  src/StrokeCommand.cpp
  src/StrokeCommand.h
  src/Tool.h
  src/ToolController.cpp
  src/ToolController.h
  src/Tools.cpp
  src/Tools.h
  src/VoxelScene.cpp
  src/VoxelScene.h
  src/VoxelizeDialog.cpp
  src/VoxelizeDialog.h
  src/VtkView.cpp
  src/VtkView.h
)
add_library(Voxtree::editor ALIAS voxtree-editor-lib)
set_target_properties(voxtree-editor-lib PROPERTIES AUTOMOC ON)
target_include_directories(voxtree-editor-lib PUBLIC src)
target_link_libraries(voxtree-editor-lib
  PUBLIC Voxtree::core Qt6::Widgets Qt6::OpenGL Qt6::OpenGLWidgets
  PRIVATE ${VOXTREE_VTK_TARGETS})
# Where the bundled sample scene lives in the source tree (SampleScene.cpp
# also looks next to the executable, for an installed or copied build).
target_compile_definitions(voxtree-editor-lib PRIVATE VOXTREE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Without autoinit no VTK object factory registers the OpenGL classes and
# nothing draws.
vtk_module_autoinit(TARGETS voxtree-editor-lib MODULES ${VOXTREE_VTK_TARGETS})

add_executable(voxtree-editor src/main.cpp)
target_link_libraries(voxtree-editor PRIVATE voxtree-editor-lib)
set_target_properties(voxtree-editor PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_compile_definitions(voxtree-editor PRIVATE VOXTREE_VERSION="${PROJECT_VERSION}")
