#pragma once
// CRC-32 (IEEE 802.3, polynomial 0xEDB88320, as zlib and PNG use), the
// checksum of every project-file section.

#include <cstdint>
#include <span>

namespace voxtree {

class Crc32 {
public:
    void update(std::span<const std::uint8_t> bytes);
    std::uint32_t value() const { return ~mState; }

    static std::uint32_t of(std::span<const std::uint8_t> bytes)
    {
        Crc32 c;
        c.update(bytes);
        return c.value();
    }

private:
    std::uint32_t mState = 0xFFFFFFFFu;
};

} // namespace voxtree
