#pragma once
// Shared helpers of the fuzz targets. A failed check prints what went wrong
// and aborts, so libFuzzer (or the replay driver) stops with a reproducer; it
// does not depend on NDEBUG.

#include <voxtree/Error.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <typeinfo>

namespace voxtree::fuzz {

[[noreturn]] inline void fail(const char* what, const char* file, int line)
{
    std::fprintf(stderr, "%s:%d: fuzz check failed: %s\n", file, line, what);
    std::fflush(stderr);
    std::abort();
}

/// Runs fn(); a voxtree::Error is an expected rejection and makes it return
/// false, any other exception is a bug and aborts.
template <class F> bool runExpectingOnlyVoxtreeErrors(const char* what, F&& fn)
{
    try {
        fn();
        return true;
    } catch (const Error&) {
        return false;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "%s threw %s (not voxtree::Error): %s\n", what, typeid(e).name(), e.what());
    } catch (...) {
        std::fprintf(stderr, "%s threw something that is not a std::exception\n", what);
    }
    std::fflush(stderr);
    std::abort();
}

/// Runs fn(), which must not throw at all (re-decoding our own encoding).
template <class F> void runExpectingNoThrow(const char* what, F&& fn)
{
    try {
        fn();
        return;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "%s threw %s: %s\n", what, typeid(e).name(), e.what());
    } catch (...) {
        std::fprintf(stderr, "%s threw something that is not a std::exception\n", what);
    }
    std::fflush(stderr);
    std::abort();
}

} // namespace voxtree::fuzz

#define VOXTREE_FUZZ_CHECK(cond) ((cond) ? (void)0 : ::voxtree::fuzz::fail(#cond, __FILE__, __LINE__))
