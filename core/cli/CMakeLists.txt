add_executable(voxtree-cli main.cpp Arguments.cpp Commands.cpp JsonWriter.cpp ProjectCommands.cpp VoxelizeCommand.cpp)
set_target_properties(voxtree-cli PROPERTIES OUTPUT_NAME voxtree RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_link_libraries(voxtree-cli PRIVATE Voxtree::core)
target_sources(voxtree-cli PRIVATE RaycastCommand.cpp AoCommand.cpp)
