#include <voxtree/AtomicFile.h>
#include <voxtree/Crc32.h>
#include <voxtree/Error.h>
#include <voxtree/ProjectFile.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cstring>
#include <fstream>
#include <optional>

namespace voxtree {

namespace {

constexpr std::array<std::uint8_t, 8> kMagic{0x89, 'V', 'X', 'T', 0x0D, 0x0A, 0x1A, 0x0A};
constexpr std::uint32_t kRequired = 1u;

using Tag = std::array<char, 4>;
constexpr Tag kFrame{'F', 'R', 'A', 'M'};
constexpr Tag kTree{'T', 'R', 'E', 'E'};
constexpr Tag kMeta{'M', 'E', 'T', 'A'};
constexpr Tag kAo{AmbientOcclusion::kSectionTag[0], AmbientOcclusion::kSectionTag[1], AmbientOcclusion::kSectionTag[2],
                  AmbientOcclusion::kSectionTag[3]};

[[noreturn]] void bad(const std::string& why)
{
    throw Error(Error::Kind::Format, why);
}

class Writer {
public:
    std::vector<std::uint8_t> bytes;
    void u32(std::uint32_t v) { putLe(v, 4); }
    void u64(std::uint64_t v) { putLe(v, 8); }
    void i64(std::int64_t v) { putLe(std::uint64_t(v), 8); }
    void f64(double v) { putLe(std::bit_cast<std::uint64_t>(v), 8); }
    void raw(std::span<const std::uint8_t> b) { bytes.insert(bytes.end(), b.begin(), b.end()); }
    void str(const std::string& s)
    {
        u32(std::uint32_t(s.size()));
        bytes.insert(bytes.end(), s.begin(), s.end());
    }

private:
    void putLe(std::uint64_t v, int n)
    {
        for (int i = 0; i < n; ++i)
            bytes.push_back(std::uint8_t(v >> (8 * i)));
    }
};

/// Bounds-checked little-endian reader over one section.
class Reader {
public:
    Reader(std::span<const std::uint8_t> b, const char* what) : mBytes(b), mWhat(what) {}
    std::uint32_t u32() { return std::uint32_t(getLe(4)); }
    std::uint64_t u64() { return getLe(8); }
    std::int64_t i64() { return std::int64_t(getLe(8)); }
    double f64() { return std::bit_cast<double>(getLe(8)); }
    std::span<const std::uint8_t> take(std::size_t n)
    {
        need(n);
        const auto s = mBytes.subspan(mAt, n);
        mAt += n;
        return s;
    }
    std::size_t remaining() const { return mBytes.size() - mAt; }

private:
    void need(std::size_t n) const
    {
        if (remaining() < n)
            bad(std::string("the ") + mWhat + " is truncated");
    }
    std::uint64_t getLe(int n)
    {
        need(std::size_t(n));
        std::uint64_t v = 0;
        for (int i = 0; i < n; ++i)
            v |= std::uint64_t(mBytes[mAt + std::size_t(i)]) << (8 * i);
        mAt += std::size_t(n);
        return v;
    }
    std::span<const std::uint8_t> mBytes;
    std::size_t mAt = 0;
    const char* mWhat;
};

struct Section {
    Tag tag{};
    std::uint32_t flags = 0;
    std::uint64_t offset = 0;
    std::uint64_t length = 0;
    std::uint32_t crc = 0;
};

std::string tagName(const Tag& t)
{
    std::string s;
    for (char c : t)
        s += (c >= 32 && c < 127) ? c : '?';
    return s;
}

std::vector<std::uint8_t> encodeFrame(const VoxelGrid& grid)
{
    Writer w;
    w.u32(std::uint32_t(grid.levels()));
    w.f64(grid.frame().voxelSize());
    w.i64(grid.frame().origin().x);
    w.i64(grid.frame().origin().y);
    w.i64(grid.frame().origin().z);
    return std::move(w.bytes);
}

std::vector<std::uint8_t> encodeMeta(const std::map<std::string, std::string>& meta)
{
    Writer w;
    w.u32(std::uint32_t(meta.size()));
    for (const auto& [k, v] : meta) {
        w.str(k);
        w.str(v);
    }
    return std::move(w.bytes);
}

std::map<std::string, std::string> decodeMeta(std::span<const std::uint8_t> bytes)
{
    Reader r(bytes, "metadata section");
    const std::uint32_t count = r.u32();
    // Every entry takes at least 9 bytes, so a count the section cannot hold is refused up front.
    if (count > r.remaining() / 9)
        bad("the metadata section claims " + std::to_string(count) + " entries but holds at most " +
            std::to_string(r.remaining() / 9));
    std::map<std::string, std::string> meta;
    for (std::uint32_t i = 0; i < count; ++i) {
        const std::uint32_t klen = r.u32();
        if (klen == 0 || klen > ProjectFile::kMaxKeyBytes)
            bad("metadata key " + std::to_string(i) + " has length " + std::to_string(klen));
        const auto k = r.take(klen);
        const std::uint32_t vlen = r.u32();
        const auto v = r.take(vlen);
        std::string key(k.begin(), k.end());
        if (!meta.emplace(std::move(key), std::string(v.begin(), v.end())).second)
            bad("metadata key " + std::to_string(i) + " appears twice");
    }
    if (r.remaining() != 0)
        bad("the metadata section has unexpected bytes at its end");
    return meta;
}

VoxelGrid decodeFrameAndTree(std::span<const std::uint8_t> frame, std::span<const std::uint8_t> tree)
{
    Reader r(frame, "frame section");
    const std::uint32_t levels = r.u32();
    const double voxelSize = r.f64();
    const Index3 origin{r.i64(), r.i64(), r.i64()};
    if (r.remaining() != 0)
        bad("the frame section has " + std::to_string(r.remaining()) + " unexpected bytes");
    if (levels < std::uint32_t(kMinLevels) || levels > std::uint32_t(kMaxLevels))
        bad("the octree has " + std::to_string(levels) + " levels (supported: " + std::to_string(kMinLevels) + " to " +
            std::to_string(kMaxLevels) + ")");
    std::optional<GridFrame> f;
    try {
        f.emplace(voxelSize, origin);
    } catch (const Error& e) {
        bad(std::string("the frame is invalid: ") + e.what());
    }
    VoxelGrid grid(int(levels), *f);
    grid.tree() = Octree::decode(int(levels), tree);
    return grid;
}

bool sameAo(const AmbientOcclusion& a, const AmbientOcclusion& b)
{
    AoSettings sa = a.settings(), sb = b.settings();
    sa.threads = sb.threads = 0;
    return sa == sb && a.levels() == b.levels() && std::ranges::equal(a.faces(), b.faces());
}

} // namespace

bool operator==(const Project& a, const Project& b)
{
    return a.grid == b.grid && a.metadata == b.metadata && a.ao.has_value() == b.ao.has_value() &&
           (!a.ao || sameAo(*a.ao, *b.ao));
}

std::vector<std::uint8_t> ProjectFile::encode(const Project& project)
{
    if (project.ao && !project.ao->matches(project.grid.tree()))
        throw Error(Error::Kind::InvalidArgument,
                    project.ao->levels() == 0
                        ? std::string("the project's ambient occlusion was never computed")
                        : "the project's ambient occlusion (" + std::to_string(project.ao->faceCount()) + " faces, " +
                              std::to_string(project.ao->levels()) +
                              " levels) was computed for other voxels than the project's (" +
                              std::to_string(project.grid.levels()) +
                              " levels); update or compute it again, or drop it");
    std::vector<std::vector<std::uint8_t>> payloads;
    payloads.push_back(encodeFrame(project.grid));
    payloads.push_back(project.grid.tree().encode());
    payloads.push_back(encodeMeta(project.metadata));
    std::vector<Tag> tags = {kFrame, kTree, kMeta};
    std::vector<std::uint32_t> flags = {kRequired, kRequired, 0};
    if (project.ao) {
        payloads.push_back(project.ao->encode());
        tags.push_back(kAo);
        flags.push_back(0);
    }
    const std::uint32_t count = std::uint32_t(payloads.size());

    Writer table;
    std::uint64_t offset = kHeaderSize + count * kSectionEntrySize;
    for (std::size_t i = 0; i < count; ++i) {
        table.raw(std::span(reinterpret_cast<const std::uint8_t*>(tags[i].data()), 4));
        table.u32(flags[i]);
        table.u64(offset);
        table.u64(payloads[i].size());
        table.u32(Crc32::of(payloads[i]));
        table.u32(0);
        offset += payloads[i].size();
    }
    Writer head;
    head.raw(kMagic);
    head.u32(kVersion);
    head.u32(count);
    head.u64(offset);
    Crc32 crc;
    crc.update(head.bytes);
    crc.update(table.bytes);
    head.u32(crc.value());
    head.u32(0);

    Writer out;
    out.bytes.reserve(offset);
    out.raw(head.bytes);
    out.raw(table.bytes);
    for (const auto& p : payloads)
        out.raw(p);
    return std::move(out.bytes);
}

Project ProjectFile::decode(std::span<const std::uint8_t> bytes)
{
    if (bytes.size() < kHeaderSize)
        bad(bytes.empty() ? "the file is empty" : "the file is too short to be a Voxtree project");
    if (!std::equal(kMagic.begin(), kMagic.end(), bytes.begin()))
        bad("this is not a Voxtree project file (wrong signature)");
    Reader h(bytes.first(kHeaderSize), "header");
    h.take(8);
    const std::uint32_t version = h.u32();
    const std::uint32_t count = h.u32();
    const std::uint64_t size = h.u64();
    const std::uint32_t headerCrc = h.u32();
    const std::uint32_t reserved = h.u32();
    if (version == 0 || version > kVersion)
        bad("the file has format version " + std::to_string(version) + "; this Voxtree reads versions 1 to " +
            std::to_string(kVersion) + (version > kVersion ? ": update Voxtree to open it" : ""));
    if (size != bytes.size())
        bad("the file is " + std::to_string(bytes.size()) + " bytes but its header says " + std::to_string(size) +
            (bytes.size() < size ? ": it is truncated" : ""));
    if (reserved != 0)
        bad("the header's reserved field is not zero");
    if (count == 0 || count > kMaxSections)
        bad("the header lists " + std::to_string(count) + " sections");
    const std::uint64_t tableEnd = kHeaderSize + std::uint64_t(count) * kSectionEntrySize;
    if (tableEnd > bytes.size())
        bad("the section table is truncated");
    Crc32 crc;
    crc.update(bytes.first(24));
    crc.update(bytes.subspan(kHeaderSize, tableEnd - kHeaderSize));
    if (crc.value() != headerCrc)
        bad("the header is corrupted (checksum mismatch)");

    Reader t(bytes.subspan(kHeaderSize, tableEnd - kHeaderSize), "section table");
    std::vector<Section> sections(count);
    for (Section& s : sections) {
        const auto tag = t.take(4);
        std::memcpy(s.tag.data(), tag.data(), 4);
        s.flags = t.u32();
        s.offset = t.u64();
        s.length = t.u64();
        s.crc = t.u32();
        if (t.u32() != 0 || (s.flags & ~kRequired) != 0)
            bad("section " + tagName(s.tag) + " has unknown flags");
        if (s.offset < tableEnd || s.offset > bytes.size() || s.length > bytes.size() - s.offset)
            bad("section " + tagName(s.tag) + " lies outside the file");
    }
    for (std::size_t i = 0; i < sections.size(); ++i)
        for (std::size_t j = i + 1; j < sections.size(); ++j) {
            const Section &a = sections[i], &b = sections[j];
            if (a.tag == b.tag)
                bad("section " + tagName(a.tag) + " appears twice");
            if (a.offset < b.offset + b.length && b.offset < a.offset + a.length)
                bad("sections " + tagName(a.tag) + " and " + tagName(b.tag) + " overlap");
        }

    std::optional<std::span<const std::uint8_t>> frame, tree, meta, ao;
    for (const Section& s : sections) {
        const auto payload = bytes.subspan(s.offset, s.length);
        if (Crc32::of(payload) != s.crc)
            bad("section " + tagName(s.tag) + " is corrupted (checksum mismatch)");
        if (s.tag == kFrame)
            frame = payload;
        else if (s.tag == kTree)
            tree = payload;
        else if (s.tag == kMeta)
            meta = payload;
        else if (s.tag == kAo)
            ao = payload;
        else if (s.flags & kRequired)
            bad("the file needs a newer Voxtree (it has a required section " + tagName(s.tag) + ")");
    }
    if (!frame)
        bad("the file has no frame section");
    if (!tree)
        bad("the file has no octree section");
    Project p{decodeFrameAndTree(*frame, *tree), {}};
    if (meta)
        p.metadata = decodeMeta(*meta);
    if (ao && AmbientOcclusion::isCurrent(*ao))
        p.ao = AmbientOcclusion::decode(*ao, p.grid.tree());
    return p;
}

void ProjectFile::save(const std::filesystem::path& path, const Project& project, const ProgressFn& progress)
{
    if (progress && !progress(0.0))
        throw Error(Error::Kind::Cancelled, "saving '" + path.string() + "' was cancelled");
    std::vector<std::uint8_t> bytes;
    try {
        bytes = encode(project);
    } catch (const Error& e) {
        throw Error(e.kind(), "cannot save '" + path.string() + "': " + e.what());
    }
    AtomicFile::write(path, bytes,
                      progress ? ProgressFn([&](double f) { return progress(0.1 + 0.9 * f); }) : ProgressFn());
}

Project ProjectFile::load(const std::filesystem::path& path, const ProgressFn& progress)
{
    const auto fail = [&](Error::Kind kind, const std::string& why) {
        throw Error(kind, "cannot open '" + path.string() + "': " + why);
    };
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec))
        fail(Error::Kind::Io, "it is a directory");
    const std::uintmax_t size = std::filesystem::file_size(path, ec);
    if (ec)
        fail(Error::Kind::Io, ec.message());
    std::ifstream in(path, std::ios::binary);
    if (!in)
        fail(Error::Kind::Io, "it cannot be read");
    // Check the header against the real size before reading (and allocating) the rest.
    std::array<std::uint8_t, kHeaderSize> head{};
    in.read(reinterpret_cast<char*>(head.data()), std::streamsize(std::min<std::uintmax_t>(size, kHeaderSize)));
    if (size >= kHeaderSize) {
        std::uint64_t declared = 0;
        for (int i = 0; i < 8; ++i)
            declared |= std::uint64_t(head[16 + std::size_t(i)]) << (8 * i);
        if (std::equal(kMagic.begin(), kMagic.end(), head.begin()) && declared != size)
            fail(Error::Kind::Format, "the file is " + std::to_string(size) + " bytes but its header says " +
                                          std::to_string(declared) + (size < declared ? ": it is truncated" : ""));
    }
    std::vector<std::uint8_t> bytes;
    try {
        bytes.resize(std::size_t(size));
    } catch (const std::bad_alloc&) {
        fail(Error::Kind::Budget, "not enough memory to read " + std::to_string(size) + " bytes");
    }
    std::copy(head.begin(), head.begin() + std::ptrdiff_t(std::min<std::uintmax_t>(size, kHeaderSize)), bytes.begin());
    constexpr std::size_t kChunk = std::size_t{8} << 20;
    for (std::size_t done = std::min<std::size_t>(bytes.size(), kHeaderSize); done < bytes.size();) {
        const std::size_t n = std::min(kChunk, bytes.size() - done);
        in.read(reinterpret_cast<char*>(bytes.data() + done), std::streamsize(n));
        if (std::size_t(in.gcount()) != n)
            fail(Error::Kind::Io, "reading stopped early");
        done += n;
        if (progress && !progress(0.8 * double(done) / double(bytes.size())))
            fail(Error::Kind::Cancelled, "loading was cancelled");
    }
    try {
        Project p = decode(bytes);
        if (progress)
            progress(1.0);
        return p;
    } catch (const Error& e) {
        fail(e.kind(), e.what());
    }
    throw Error(Error::Kind::Format, "unreachable");
}

} // namespace voxtree
