// libFuzzer target for the octree codec, which ProjectFile::decode only
// reaches past a valid header and checksums. Input: the first byte selects
// the number of levels (1 + byte % 21, so 1..21), the rest is the TREE
// section data handed to Octree::decode. A voxtree::Error is an expected
// rejection; anything else is a bug. A decoded tree must satisfy its storage
// invariants and re-encode to exactly the bytes it was decoded from (the
// encoding is canonical and decode validates everything).
#include "FuzzCheck.h"

#include <voxtree/Octree.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

using namespace voxtree;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    if (size < 1)
        return 0;
    const int levels = kMinLevels + int(data[0] % unsigned(kMaxLevels - kMinLevels + 1));
    const std::span<const std::uint8_t> bytes(data + 1, size - 1);

    std::optional<Octree> tree;
    if (!fuzz::runExpectingOnlyVoxtreeErrors("Octree::decode", [&] { tree.emplace(Octree::decode(levels, bytes)); }))
        return 0; // rejected with a voxtree::Error: expected

    VOXTREE_FUZZ_CHECK(tree->levels() == levels);
    VOXTREE_FUZZ_CHECK(tree->validate());
    VOXTREE_FUZZ_CHECK(tree->empty() == (tree->solidVoxelCount() == 0));

    std::vector<std::uint8_t> encoded;
    std::optional<Octree> again;
    fuzz::runExpectingNoThrow("re-encoding a decoded octree", [&] { encoded = tree->encode(); });
    VOXTREE_FUZZ_CHECK(std::equal(encoded.begin(), encoded.end(), bytes.begin(), bytes.end()));
    fuzz::runExpectingNoThrow("decoding a re-encoded octree", [&] { again.emplace(Octree::decode(levels, encoded)); });
    VOXTREE_FUZZ_CHECK(again->validate());
    VOXTREE_FUZZ_CHECK(*again == *tree);
    VOXTREE_FUZZ_CHECK(again->solidVoxelCount() == tree->solidVoxelCount());
    VOXTREE_FUZZ_CHECK(again->encode() == encoded);
    return 0;
}
