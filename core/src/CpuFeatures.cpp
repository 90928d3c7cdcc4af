#include "CpuFeatures.h"

#include <cstdlib>

#if defined(__x86_64__) && defined(__GNUC__)
#include <cpuid.h>
#endif

namespace voxtree {

namespace {

/// True when the environment variable `name` is set to anything but "" or "0".
bool forcedOff(const char* name)
{
    const char* off = std::getenv(name);
    return off && *off && *off != '0';
}

} // namespace

bool CpuFeatures::avx512()
{
#if defined(__x86_64__) && defined(__GNUC__)
    static const bool enabled = [] {
        __builtin_cpu_init();
        return __builtin_cpu_supports("avx512f") && !forcedOff("VOXTREE_NO_AVX512");
    }();
    return enabled;
#else
    return false;
#endif
}

bool CpuFeatures::bitInstructions()
{
#if defined(__x86_64__) && defined(__GNUC__)
    static const bool enabled = [] {
        // From cpuid itself (clang's __builtin_cpu_supports has no "lzcnt"):
        // popcnt is leaf 1 ecx bit 23, BMI1 and BMI2 leaf 7 ebx bits 3 and
        // 8, lzcnt (AMD's ABM) leaf 0x80000001 ecx bit 5.
        unsigned a = 0, b = 0, c = 0, d = 0;
        const bool popcnt = __get_cpuid(1, &a, &b, &c, &d) && (c >> 23 & 1u);
        const bool bmi = __get_cpuid_count(7, 0, &a, &b, &c, &d) && (b >> 3 & 1u) && (b >> 8 & 1u);
        const bool lzcnt = __get_cpuid(0x80000001u, &a, &b, &c, &d) && (c >> 5 & 1u);
        return popcnt && bmi && lzcnt && !forcedOff("VOXTREE_NO_POPCNT");
    }();
    return enabled;
#else
    return false;
#endif
}

} // namespace voxtree
