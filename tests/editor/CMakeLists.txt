# GUI tests of the editor: each drives the real MainWindow (voxtree-editor-lib)
# and needs an X server with OpenGL; ctest runs them under xvfb-run -a (see
# .ci/setup). One QtTest class per file, each its own CTest test.
set(VOXTREE_EDITOR_GUI_TESTS TestEditorStartup TestCameraControls TestPaintErase TestSaveOpen TestRenderBaseline
  TestImportMesh TestRecentFiles TestLevelOverlay TestAoShading)
foreach(t ${VOXTREE_EDITOR_GUI_TESTS})
  voxtree_add_qtest(${t} editor SOURCES ${t}.cpp EditorTestSupport.h FaceCount.h LIBS voxtree-editor-lib TIMEOUT 180)
  set_tests_properties(editor.${t} PROPERTIES LABELS "editor;render")
endforeach()
target_compile_definitions(TestRenderBaseline PRIVATE
  VOXTREE_BASELINE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/baselines"
  VOXTREE_FRAME_OUTPUT_DIR="${CMAKE_CURRENT_BINARY_DIR}")
target_compile_definitions(TestImportMesh PRIVATE VOXTREE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The chunk mesher is plain C++: no window, no display needed.
voxtree_add_qtest(TestChunkMesher editor SOURCES TestChunkMesher.cpp FaceCount.h LIBS voxtree-editor-lib)
voxtree_add_qtest(TestBrush editor SOURCES TestBrush.cpp LIBS voxtree-editor-lib)
# Widgets but no GL: runs under xvfb-run like the rest.
voxtree_add_qtest(TestBackgroundTask editor SOURCES TestBackgroundTask.cpp LIBS voxtree-editor-lib TIMEOUT 60)
voxtree_add_qtest(TestVoxelizeDialog editor SOURCES TestVoxelizeDialog.cpp LIBS voxtree-editor-lib TIMEOUT 120)
