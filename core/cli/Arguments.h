#pragma once
// Command-line arguments of one subcommand: options (with a fixed number
// of values each, declared up front) and positional values, with strict
// number parsing and messages that name the offending argument. As in
// POSIX tools, "--" ends the options: what follows is positional, so file
// names starting with '-' can be given (`voxtree info -- -scene.vxt`).

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace voxtree::cli {

class Arguments {
public:
    /// `arity` maps each accepted option (e.g. "--levels") to its value count.
    /// @throw voxtree::Error(InvalidArgument) for an unknown option or missing values.
    Arguments(const std::string& command, const std::vector<std::string>& args,
              const std::map<std::string, int>& arity);

    bool has(const std::string& option) const { return mOptions.count(option) != 0; }
    /// The option's i-th value; throws when the option is absent.
    const std::string& option(const std::string& option, std::size_t i = 0) const;
    const std::vector<std::string>& positional() const { return mPositional; }
    /// Throws unless there are exactly n positional arguments, naming them.
    void expectPositional(std::size_t n, const std::string& names) const;

    std::int64_t toInt(const std::string& text, const std::string& what) const;
    double toDouble(const std::string& text, const std::string& what) const;

private:
    std::string mCommand;
    std::map<std::string, std::vector<std::string>> mOptions;
    std::vector<std::string> mPositional;
};

} // namespace voxtree::cli
