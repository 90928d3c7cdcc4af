#pragma once
// The `voxtree` subcommands: each is a name, a one-line synopsis and a run
// function, registered in one table (Commands.cpp). A run function returns
// the process exit status and reports user errors by throwing voxtree::Error.

#include <string>
#include <vector>

namespace voxtree::cli {

struct Command {
    const char* name;
    const char* synopsis;
    int (*run)(const std::vector<std::string>& args);
};

const std::vector<Command>& commands();

int runInfo(const std::vector<std::string>& args);
int runNew(const std::vector<std::string>& args);
int runFillBox(const std::vector<std::string>& args);
int runClearBox(const std::vector<std::string>& args);
int runVoxelize(const std::vector<std::string>& args);
int runRaycast(const std::vector<std::string>& args);
int runAo(const std::vector<std::string>& args);

} // namespace voxtree::cli
