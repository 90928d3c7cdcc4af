#include "Arguments.h"

#include <voxtree/Error.h>

#include <charconv>
#include <cmath>

namespace voxtree::cli {

namespace {

[[noreturn]] void usage(const std::string& command, const std::string& why)
{
    throw Error(Error::Kind::InvalidArgument, command + ": " + why + " (see 'voxtree --help')");
}

bool looksLikeOption(const std::string& a)
{
    // "-5" and "-0.5" are numbers, not options.
    return a.size() > 1 && a[0] == '-' && !(std::isdigit(static_cast<unsigned char>(a[1])) || a[1] == '.');
}

} // namespace

Arguments::Arguments(const std::string& command, const std::vector<std::string>& args,
                     const std::map<std::string, int>& arity)
    : mCommand(command)
{
    bool optionsEnded = false; // after "--", everything is positional
    for (std::size_t i = 0; i < args.size(); ++i) {
        const std::string& a = args[i];
        if (!optionsEnded && a == "--") {
            optionsEnded = true;
            continue;
        }
        if (optionsEnded || !looksLikeOption(a)) {
            mPositional.push_back(a);
            continue;
        }
        const auto it = arity.find(a);
        if (it == arity.end())
            usage(command, "unknown option '" + a + "'" +
                               (a.size() > 2 && a[1] != '-' ? " (a file name starting with '-' goes after '--')" : ""));
        if (mOptions.count(a))
            usage(command, "option '" + a + "' is given twice");
        std::vector<std::string>& values = mOptions[a];
        for (int k = 0; k < it->second; ++k) {
            if (i + 1 >= args.size())
                usage(command, "option '" + a + "' needs " + std::to_string(it->second) + " value(s)");
            values.push_back(args[++i]);
        }
    }
}

const std::string& Arguments::option(const std::string& option, std::size_t i) const
{
    const auto it = mOptions.find(option);
    if (it == mOptions.end() || i >= it->second.size())
        usage(mCommand, "option '" + option + "' is required");
    return it->second[i];
}

void Arguments::expectPositional(std::size_t n, const std::string& names) const
{
    if (mPositional.size() != n)
        usage(mCommand, "expected " + names + ", got " + std::to_string(mPositional.size()) + " argument(s)");
}

std::int64_t Arguments::toInt(const std::string& text, const std::string& what) const
{
    std::int64_t v = 0;
    const char* begin = text.data() + (text.size() > 1 && text[0] == '+' ? 1 : 0);
    const auto r = std::from_chars(begin, text.data() + text.size(), v);
    if (r.ec == std::errc::result_out_of_range)
        usage(mCommand, what + " '" + text + "' is out of range");
    if (r.ec != std::errc() || r.ptr != text.data() + text.size())
        usage(mCommand, what + " must be an integer, not '" + text + "'");
    return v;
}

double Arguments::toDouble(const std::string& text, const std::string& what) const
{
    double v = 0;
    const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
    if (r.ec != std::errc() || r.ptr != text.data() + text.size() || !std::isfinite(v))
        usage(mCommand, what + " must be a finite number, not '" + text + "'");
    return v;
}

} // namespace voxtree::cli
