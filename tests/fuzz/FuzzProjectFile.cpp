// libFuzzer target for the project loader: ProjectFile::decode must turn any
// bytes into either a Project or a voxtree::Error; anything else (another
// exception, a crash, a sanitizer report, a huge allocation, a hang) is a bug.
// A decoded project must survive encode -> decode unchanged, and its octree
// must satisfy its storage invariants.
//
// Every section and the header carry a CRC-32, so plain byte mutations almost
// never get past the checksums. When built for libFuzzer
// (VOXTREE_FUZZ_CUSTOM_MUTATOR), a custom mutator therefore mutates either
// the whole file or one section's payload and then, most of the time,
// repairs the size field and the checksums, so mutants reach the frame, tree,
// metadata and ambient occlusion decoders. fuzz-octree fuzzes the tree decoder directly as well.
#include "FuzzCheck.h"

#include <voxtree/ProjectFile.h>

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

using namespace voxtree;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    std::optional<Project> project;
    if (!fuzz::runExpectingOnlyVoxtreeErrors("ProjectFile::decode",
                                             [&] { project = ProjectFile::decode(std::span(data, size)); }))
        return 0; // rejected with a voxtree::Error: expected

    VOXTREE_FUZZ_CHECK(project->grid.tree().validate());
    VOXTREE_FUZZ_CHECK(project->grid.levels() == project->grid.tree().levels());
    VOXTREE_FUZZ_CHECK(!project->ao || project->ao->matches(project->grid.tree()));

    std::vector<std::uint8_t> encoded;
    std::optional<Project> again;
    fuzz::runExpectingNoThrow("re-encoding a decoded project", [&] { encoded = ProjectFile::encode(*project); });
    fuzz::runExpectingNoThrow("decoding a re-encoded project", [&] { again = ProjectFile::decode(encoded); });
    VOXTREE_FUZZ_CHECK(again->grid.tree().validate());
    VOXTREE_FUZZ_CHECK(again->grid.frame() == project->grid.frame());
    VOXTREE_FUZZ_CHECK(again->grid.tree() == project->grid.tree());
    VOXTREE_FUZZ_CHECK(again->grid.tree().solidVoxelCount() == project->grid.tree().solidVoxelCount());
    VOXTREE_FUZZ_CHECK(again->metadata == project->metadata);
    VOXTREE_FUZZ_CHECK(*again == *project);
    // The encoding is canonical: encoding the round-tripped project gives the same bytes.
    VOXTREE_FUZZ_CHECK(ProjectFile::encode(*again) == encoded);
    return 0;
}

#ifdef VOXTREE_FUZZ_CUSTOM_MUTATOR

#include <voxtree/Crc32.h>

#include <algorithm>
#include <cstring>
#include <random>

extern "C" std::size_t LLVMFuzzerMutate(std::uint8_t* data, std::size_t size, std::size_t maxSize);

namespace {

constexpr std::size_t kHeader = ProjectFile::kHeaderSize;
constexpr std::size_t kEntry = ProjectFile::kSectionEntrySize;

std::uint64_t getLe(const std::uint8_t* p, int n)
{
    std::uint64_t v = 0;
    for (int i = 0; i < n; ++i)
        v |= std::uint64_t(p[i]) << (8 * i);
    return v;
}

void putLe(std::uint8_t* p, std::uint64_t v, int n)
{
    for (int i = 0; i < n; ++i)
        p[i] = std::uint8_t(v >> (8 * i));
}

/// Number of table entries that fit in the file, or 0 when the header is unusable.
std::size_t tableEntries(const std::uint8_t* data, std::size_t size)
{
    if (size < kHeader)
        return 0;
    const std::uint64_t count = getLe(data + 12, 4);
    if (count == 0 || count > ProjectFile::kMaxSections || kHeader + count * kEntry > size)
        return 0;
    return std::size_t(count);
}

/// Makes the magic, the size field and every checksum consistent again.
void repair(std::uint8_t* data, std::size_t size)
{
    if (size < kHeader)
        return;
    static constexpr std::uint8_t kMagic[8] = {0x89, 'V', 'X', 'T', 0x0D, 0x0A, 0x1A, 0x0A};
    std::memcpy(data, kMagic, 8);
    putLe(data + 16, size, 8);
    const std::size_t n = tableEntries(data, size);
    if (n == 0)
        return;
    for (std::size_t i = 0; i < n; ++i) {
        std::uint8_t* e = data + kHeader + i * kEntry;
        const std::uint64_t offset = getLe(e + 8, 8), length = getLe(e + 16, 8);
        if (offset <= size && length <= size - offset)
            putLe(e + 24, Crc32::of(std::span<const std::uint8_t>(data + offset, std::size_t(length))), 4);
    }
    Crc32 crc;
    crc.update(std::span<const std::uint8_t>(data, 24));
    crc.update(std::span<const std::uint8_t>(data + kHeader, n * kEntry));
    putLe(data + 24, crc.value(), 4);
}

/// Mutates the payload of one section in place, shifting what follows it and
/// fixing the offsets and lengths in the table. Returns the new size, or 0
/// when the file has no section that can be mutated this way.
std::size_t mutateOneSection(std::uint8_t* data, std::size_t size, std::size_t maxSize, std::minstd_rand& rng)
{
    const std::size_t n = tableEntries(data, size);
    if (n == 0)
        return 0;
    const std::size_t pick = rng() % n;
    std::uint8_t* e = data + kHeader + pick * kEntry;
    const std::uint64_t offset = getLe(e + 8, 8), length = getLe(e + 16, 8);
    const std::size_t tableEnd = kHeader + n * kEntry;
    if (offset < tableEnd || offset > size || length > size - offset || size > maxSize)
        return 0;
    const std::size_t begin = std::size_t(offset), end = begin + std::size_t(length);
    std::vector<std::uint8_t> payload(data + begin, data + end);
    payload.resize(maxSize - (size - payload.size()));
    if (payload.empty())
        return 0;
    const std::size_t newLength = LLVMFuzzerMutate(payload.data(), std::size_t(length), payload.size());
    const std::size_t newSize = size - std::size_t(length) + newLength;
    std::memmove(data + begin + newLength, data + end, size - end);
    std::memcpy(data + begin, payload.data(), newLength);
    putLe(e + 16, newLength, 8);
    for (std::size_t i = 0; i < n; ++i) {
        std::uint8_t* other = data + kHeader + i * kEntry;
        const std::uint64_t o = getLe(other + 8, 8);
        if (i != pick && o >= end)
            putLe(other + 8, o - length + newLength, 8);
    }
    return newSize;
}

} // namespace

extern "C" std::size_t LLVMFuzzerCustomMutator(std::uint8_t* data, std::size_t size, std::size_t maxSize,
                                               unsigned int seed)
{
    std::minstd_rand rng(seed);
    std::size_t newSize = 0;
    if (rng() % 2 == 0)
        newSize = mutateOneSection(data, size, maxSize, rng);
    if (newSize == 0)
        newSize = LLVMFuzzerMutate(data, size, maxSize);
    // Leave one mutant in eight unrepaired so the checksum and size checks stay exercised.
    if (rng() % 8 != 0)
        repair(data, newSize);
    return newSize;
}

#endif // VOXTREE_FUZZ_CUSTOM_MUTATOR
