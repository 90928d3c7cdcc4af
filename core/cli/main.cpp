// voxtree: the command line for batch users and scripts. Exit status 0 on
// success, 1 on a user error (one line on stderr); anything else is a bug.
#include "Command.h"

#include <voxtree/Error.h>

#include <cerrno>
#include <cstring>
#include <iostream>

namespace {

void printUsage(std::ostream& out)
{
    out << "usage: voxtree COMMAND [ARGS] [--json]\n\ncommands:\n";
    for (const auto& c : voxtree::cli::commands())
        out << "  " << c.synopsis << "\n";
    out << "\nWith --json a command prints one JSON object on stdout.\n"
           "After --, every argument is positional (file names that start with '-').\n";
}

} // namespace

int main(int argc, char** argv)
{
    if (argc < 2) {
        printUsage(std::cerr);
        return 1;
    }
    const std::string name = argv[1];
    if (name == "--help" || name == "-h" || name == "help") {
        printUsage(std::cout);
        std::cout.flush();
        if (std::cout)
            return 0;
        std::cerr << "voxtree: --help: cannot write the output (" << std::strerror(errno) << ")\n";
        return 1;
    }
    const std::vector<std::string> args(argv + 2, argv + argc);
    for (const auto& c : voxtree::cli::commands()) {
        if (name != c.name)
            continue;
        try {
            const int status = c.run(args);
            std::cout.flush();
            if (!std::cout) {
                std::cerr << "voxtree: " << name << ": cannot write the output (" << std::strerror(errno) << ")\n";
                return 1;
            }
            return status;
        } catch (const voxtree::Error& e) {
            std::cerr << "voxtree: " << e.what() << "\n";
            return 1;
        } catch (const std::bad_alloc&) {
            std::cerr << "voxtree: " << name << ": out of memory; try fewer levels or a coarser voxel size\n";
            return 1;
        } catch (const std::exception& e) {
            // Not expected, but a message beats an abort.
            std::cerr << "voxtree: " << name << ": " << e.what() << "\n";
            return 1;
        }
    }
    std::cerr << "voxtree: unknown command '" << name << "' (see 'voxtree --help')\n";
    return 1;
}
