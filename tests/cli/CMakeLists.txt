# End-to-end tests of the `voxtree` command line: TestCli runs the real
# binary (through QProcess) in temporary directories.
voxtree_add_qtest(TestCli cli SOURCES TestCli.cpp LIBS Voxtree::core Qt6::Core TIMEOUT 300)
target_compile_definitions(TestCli PRIVATE VOXTREE_CLI_PATH="$<TARGET_FILE:voxtree-cli>"
  VOXTREE_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data"
  VOXTREE_BUNNY_OBJ="${PROJECT_SOURCE_DIR}/resources/meshes/bunny.obj")
add_dependencies(TestCli voxtree-cli)
