#pragma once
// Errors a user can cause (bad files, out-of-range coordinates, requests
// that would exhaust memory) are reported as voxtree::Error with a message
// that says what went wrong and, where it helps, what to do about it.
// Programming errors are VOXTREE_ASSERTs, compiled out in release builds.

#include <cassert>
#include <stdexcept>
#include <string>

namespace voxtree {

class Error : public std::runtime_error {
public:
    enum class Kind { InvalidArgument, OutOfRange, Io, Format, Budget, Cancelled };

    Error(Kind kind, const std::string& message) : std::runtime_error(message), mKind(kind) {}
    Kind kind() const { return mKind; }

private:
    Kind mKind;
};

} // namespace voxtree

#ifdef NDEBUG
#define VOXTREE_ASSERT(cond) ((void)0)
#else
#define VOXTREE_ASSERT(cond) assert(cond)
#endif
