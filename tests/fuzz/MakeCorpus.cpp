// Writes the seed corpora of the fuzz targets:
//   <dir>/projectfile/*.vxt  small valid project files and a few broken ones
//   <dir>/octree/*.bin       one level byte (levels - 1) + Octree::encode()
//   <dir>/meshimport/*       the mesh test fixtures (tests/data/meshes), each
//                            after one byte: its extension's index in
//                            MeshImporter::extensions()
// Usage: fuzz-make-corpus <dir> <mesh fixtures dir>  (the build's
// `fuzz-corpus` target runs it on tests/fuzz/corpus and tests/data/meshes).
// Output is deterministic; every file stays under 4 KiB.
// Each seed is checked on the way: valid ones must decode back to what was
// written, broken ones must be refused with a voxtree::Error.
#include <voxtree/AmbientOcclusion.h>
#include <voxtree/Crc32.h>
#include <voxtree/Error.h>
#include <voxtree/MeshImporter.h>
#include <voxtree/ProjectFile.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

using namespace voxtree;
namespace fs = std::filesystem;

namespace {

using Bytes = std::vector<std::uint8_t>;
constexpr std::size_t kMaxSeedBytes = 4096;

[[noreturn]] void die(const std::string& why)
{
    std::fprintf(stderr, "fuzz-make-corpus: %s\n", why.c_str());
    std::exit(1);
}

void write(const fs::path& path, const Bytes& bytes)
{
    if (bytes.size() >= kMaxSeedBytes)
        die(path.string() + " would be " + std::to_string(bytes.size()) + " bytes (limit " +
            std::to_string(kMaxSeedBytes) + ")");
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
    if (!out.flush())
        die("cannot write " + path.string());
    std::printf("%s (%zu bytes)\n", path.string().c_str(), bytes.size());
}

void putLe(Bytes& b, std::size_t at, std::uint64_t v, int n)
{
    for (int i = 0; i < n; ++i)
        b[at + std::size_t(i)] = std::uint8_t(v >> (8 * i));
}

void appendLe(Bytes& b, std::uint64_t v, int n)
{
    for (int i = 0; i < n; ++i)
        b.push_back(std::uint8_t(v >> (8 * i)));
}

/// Recomputes the header checksum after a header or table edit.
void fixHeaderCrc(Bytes& b)
{
    const std::size_t count = std::size_t(b[12]) | std::size_t(b[13]) << 8;
    Crc32 crc;
    crc.update(std::span(b).first(24));
    crc.update(std::span(b).subspan(ProjectFile::kHeaderSize, count * ProjectFile::kSectionEntrySize));
    putLe(b, 24, crc.value(), 4);
}

struct RawSection {
    std::string tag;
    std::uint32_t flags;
    Bytes payload;
};

/// Assembles a file from sections in the given order, independently of
/// ProjectFile::encode, to get valid layouts encode never writes.
Bytes assemble(const std::vector<RawSection>& sections)
{
    Bytes b = {0x89, 'V', 'X', 'T', 0x0D, 0x0A, 0x1A, 0x0A};
    appendLe(b, ProjectFile::kVersion, 4);
    appendLe(b, sections.size(), 4);
    appendLe(b, 0, 8); // size, below
    appendLe(b, 0, 8); // crc and reserved, below
    std::uint64_t offset = ProjectFile::kHeaderSize + sections.size() * ProjectFile::kSectionEntrySize;
    for (const RawSection& s : sections) {
        b.insert(b.end(), s.tag.begin(), s.tag.end());
        appendLe(b, s.flags, 4);
        appendLe(b, offset, 8);
        appendLe(b, s.payload.size(), 8);
        appendLe(b, Crc32::of(s.payload), 4);
        appendLe(b, 0, 4);
        offset += s.payload.size();
    }
    for (const RawSection& s : sections)
        b.insert(b.end(), s.payload.begin(), s.payload.end());
    putLe(b, 16, b.size(), 8);
    fixHeaderCrc(b);
    return b;
}

/// The payload of section `index` (in table order) of a file.
Bytes sectionPayload(const Bytes& file, std::size_t index)
{
    const std::size_t e = ProjectFile::kHeaderSize + index * ProjectFile::kSectionEntrySize;
    std::uint64_t offset = 0, length = 0;
    for (int i = 0; i < 8; ++i) {
        offset |= std::uint64_t(file[e + 8 + std::size_t(i)]) << (8 * i);
        length |= std::uint64_t(file[e + 16 + std::size_t(i)]) << (8 * i);
    }
    return Bytes(file.begin() + std::ptrdiff_t(offset), file.begin() + std::ptrdiff_t(offset + length));
}

Project makeProject(int levels, double voxelSize, Index3 origin)
{
    return Project{VoxelGrid(levels, GridFrame(voxelSize, origin)), {}};
}

void writeValidProject(const fs::path& dir, const std::string& name, const Project& p, Bytes bytes = {})
{
    if (bytes.empty())
        bytes = ProjectFile::encode(p);
    try {
        if (!(ProjectFile::decode(bytes) == p))
            die(name + " does not decode to the project it was made from");
    } catch (const Error& e) {
        die(name + " is refused: " + e.what());
    }
    write(dir / name, bytes);
}

void writeBrokenProject(const fs::path& dir, const std::string& name, const Bytes& bytes)
{
    try {
        ProjectFile::decode(bytes);
    } catch (const Error&) {
        write(dir / name, bytes);
        return;
    }
    die(name + " was meant to be refused but decodes");
}

void writeTree(const fs::path& dir, const std::string& name, const Octree& tree)
{
    Bytes b{std::uint8_t(tree.levels() - kMinLevels)};
    const Bytes data = tree.encode();
    b.insert(b.end(), data.begin(), data.end());
    if (!(Octree::decode(tree.levels(), data) == tree))
        die(name + " does not round-trip");
    write(dir / name, b);
}

void writeBrokenTree(const fs::path& dir, const std::string& name, int levels, const Bytes& data)
{
    try {
        Octree::decode(levels, data);
    } catch (const Error&) {
        Bytes b{std::uint8_t(levels - kMinLevels)};
        b.insert(b.end(), data.begin(), data.end());
        write(dir / name, b);
        return;
    }
    die(name + " was meant to be refused but decodes");
}

/// A few voxels on the corners, the centre and a diagonal of the grid.
void scatter(Octree& t)
{
    const std::int64_t m = t.size() - 1;
    t.setSolid(0, 0, 0, true);
    t.setSolid(m, m, m, true);
    t.setSolid(m, 0, m / 2, true);
    t.setSolid(m / 2, m / 2, m / 2, true);
    for (std::int64_t i = 0; i <= std::min<std::int64_t>(m, 5); ++i)
        t.setSolid(i, m - i, i, true);
}

void makeProjects(const fs::path& dir)
{
    writeValidProject(dir, "empty.vxt", Project{});

    Project few = makeProject(6, 0.05, {-100, 5, 3});
    few.grid.tree().setSolid(1, 2, 3, true);
    few.grid.tree().setSolid(1, 2, 4, true);
    few.grid.tree().setSolid(40, 63, 0, true);
    writeValidProject(dir, "few-voxels.vxt", few);

    Project box = makeProject(5, 0.1, {0, 0, 0});
    box.grid.tree().fillBox({{3, 2, 1}, {20, 17, 12}});
    writeValidProject(dir, "filled-box.vxt", box);

    for (int levels : {1, 2, 3, 10, 21}) {
        Project p = makeProject(levels, 0.001 * levels, {levels, -levels, 7});
        scatter(p.grid.tree());
        writeValidProject(dir, "levels-" + std::to_string(levels) + ".vxt", p);
    }
    for (int levels : {1, 2, 3, 21}) {
        Project p = makeProject(levels, 1.0, {});
        p.grid.tree().fillBox(p.grid.tree().bounds());
        writeValidProject(dir, "full-levels-" + std::to_string(levels) + ".vxt", p);
    }
    Project big = makeProject(21, 1e-6, {-(std::int64_t{1} << 40), 0, 123456789});
    big.grid.tree().fillBox({{0, 0, 0}, {(1 << 20) - 1, (1 << 20) - 1, (1 << 20) - 1}}); // one full octant
    big.grid.tree().fillBox({{(1 << 20) + 3, 5, 9}, {(1 << 20) + 6, 12, 10}});
    writeValidProject(dir, "octant-levels-21.vxt", big);

    Project meta = makeProject(4, 0.25, {2, 3, 4});
    meta.grid.tree().fillBox({{1, 1, 1}, {2, 3, 5}});
    meta.metadata = {{"camera", "eye 1 2 3; centre 0 0 0; up 0 0 1"},
                     {"source", "/home/user/meshes/bunny.obj"},
                     {"empty", ""},
                     {"utf-8 \xc3\xa4\xe2\x9c\x93", "\xe2\x88\x9a"
                                                    "2"}};
    writeValidProject(dir, "metadata.vxt", meta);

    // Valid layouts ProjectFile::encode never writes: other section orders, an
    // unknown optional section, no metadata section.
    const Bytes canonical = ProjectFile::encode(meta);
    const RawSection fram{"FRAM", 1, sectionPayload(canonical, 0)}, tree{"TREE", 1, sectionPayload(canonical, 1)},
        mdat{"META", 0, sectionPayload(canonical, 2)}, extra{"XTRA", 0, {1, 2, 3, 4}};
    writeValidProject(dir, "reordered-sections.vxt", meta, assemble({mdat, tree, extra, fram}));
    Project noMeta = meta;
    noMeta.metadata.clear();
    writeValidProject(dir, "no-metadata-section.vxt", noMeta, assemble({fram, tree}));

    // Broken files.
    writeBrokenProject(dir, "unknown-required-section.vxt", assemble({fram, tree, {"NEWS", 1, {9, 9}}}));
    writeBrokenProject(dir, "no-tree-section.vxt", assemble({fram, mdat}));
    const Bytes good = ProjectFile::encode(few);
    writeBrokenProject(dir, "truncated.vxt", Bytes(good.begin(), good.begin() + std::ptrdiff_t(good.size() * 2 / 3)));
    writeBrokenProject(dir, "truncated-header.vxt", Bytes(good.begin(), good.begin() + 20));
    Bytes textMode = good; // a text-mode transfer turned CR LF into LF
    textMode.erase(textMode.begin() + 4);
    writeBrokenProject(dir, "bad-magic.vxt", textMode);
    Bytes future = good;
    putLe(future, 8, ProjectFile::kVersion + 1, 4);
    fixHeaderCrc(future);
    writeBrokenProject(dir, "future-version.vxt", future);
    Bytes corrupt = good;
    corrupt[corrupt.size() - 10] ^= 0x10; // inside the TREE payload, checksums left alone
    writeBrokenProject(dir, "bad-checksum.vxt", corrupt);
    Bytes badHeader = good;
    badHeader[ProjectFile::kHeaderSize + 20] ^= 0x01; // a section length, header checksum left alone
    writeBrokenProject(dir, "bad-header-checksum.vxt", badHeader);
    // A metadata key repeated, checksums fixed.
    Bytes twice = {2, 0, 0, 0, 1, 0, 0, 0, 'k', 1, 0, 0, 0, 'a', 1, 0, 0, 0, 'k', 1, 0, 0, 0, 'b'};
    writeBrokenProject(dir, "duplicate-metadata-key.vxt", assemble({fram, tree, {"META", 0, twice}}));

    // Ambient occlusion (AOCC): one per mode, then sections that do not fit the tree.
    Project small = makeProject(4, 0.1, {-3, 0, 2});
    small.grid.tree().fillBox({{2, 2, 2}, {6, 5, 4}});
    small.grid.tree().setSolid(9, 1, 12, true);
    for (AoMode mode : {AoMode::Sky, AoMode::Rays, AoMode::Cones}) {
        Project withAo = small;
        withAo.grid.tree().setSolid(4, 6, 3, true);
        AoSettings s;
        s.mode = mode;
        s.rays = 4;
        s.cones = 3;
        s.distance = 8.0;
        withAo.ao.emplace(s);
        withAo.ao->compute(withAo.grid.tree());
        writeValidProject(dir, std::string("ao-") + modeName(mode) + ".vxt", withAo);
    }
    Project aoBox = small;
    aoBox.ao.emplace();
    aoBox.ao->compute(aoBox.grid.tree());
    const Bytes aoFile = ProjectFile::encode(aoBox);
    const RawSection boxFram{"FRAM", 1, sectionPayload(aoFile, 0)}, boxTree{"TREE", 1, sectionPayload(aoFile, 1)};
    const Bytes aocc = sectionPayload(aoFile, 3);
    AmbientOcclusion fewAo;
    fewAo.compute(few.grid.tree()); // other levels and faces
    writeBrokenProject(dir, "ao-other-tree.vxt", assemble({boxFram, boxTree, {"AOCC", 0, fewAo.encode()}}));
    writeBrokenProject(dir, "ao-truncated.vxt",
                       assemble({boxFram, boxTree, {"AOCC", 0, Bytes(aocc.begin(), aocc.end() - 4)}}));
    Bytes aoBadValue = aocc;
    aoBadValue.back() = 0xFF; // the last value NaN
    writeBrokenProject(dir, "ao-bad-value.vxt", assemble({boxFram, boxTree, {"AOCC", 0, aoBadValue}}));
}

void makeTrees(const fs::path& dir)
{
    for (int levels : {1, 3, 21})
        writeTree(dir, "empty-levels-" + std::to_string(levels) + ".bin", Octree(levels));
    for (int levels : {1, 2, 3, 4, 7, 10, 21}) {
        Octree t(levels);
        scatter(t);
        writeTree(dir, "scatter-levels-" + std::to_string(levels) + ".bin", t);
    }
    for (int levels : {1, 2, 3, 21}) {
        Octree t(levels);
        t.fillBox(t.bounds());
        writeTree(dir, "full-levels-" + std::to_string(levels) + ".bin", t);
    }
    {
        Octree t(5);
        t.fillBox({{3, 2, 1}, {20, 17, 12}});
        writeTree(dir, "box-levels-5.bin", t);
    }
    {
        Octree t(6); // one brick of every other voxel, and a full 8^3 node
        for (int x = 0; x < 4; ++x)
            for (int y = 0; y < 4; ++y)
                for (int z = 0; z < 4; ++z)
                    if ((x + y + z) % 2 == 0)
                        t.setSolid(x + 32, y, z + 16, true);
        t.fillBox({{8, 8, 8}, {15, 15, 15}});
        writeTree(dir, "checker-levels-6.bin", t);
    }
    {
        Octree t(3);
        scatter(t);
        Bytes data = t.encode();
        writeBrokenTree(dir, "truncated-levels-3.bin", 3, Bytes(data.begin(), data.end() - 3));
        data.push_back(0);
        writeBrokenTree(dir, "trailing-byte-levels-3.bin", 3, data);
        writeBrokenTree(dir, "full-and-partial-levels-3.bin", 3, {0x01, 0x01, 1, 0, 0, 0, 0, 0, 0, 0});
        writeBrokenTree(dir, "full-brick-levels-3.bin", 3,
                        {0x01, 0x00, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF});
        writeBrokenTree(dir, "outside-grid-levels-1.bin", 1, {0x01, 0x00, 0x04, 0, 0, 0, 0, 0, 0, 0});
    }
}

/// The mesh fixtures, good and bad, as fuzz-meshimport inputs (in name
/// order, so the output is deterministic).
void makeMeshes(const fs::path& dir, const fs::path& fixtures)
{
    const auto& extensions = MeshImporter::extensions();
    std::vector<fs::path> files;
    for (const fs::directory_entry& e : fs::directory_iterator(fixtures))
        if (e.is_regular_file())
            files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (const fs::path& file : files) {
        const auto ext = std::find(extensions.begin(), extensions.end(), file.extension().string());
        if (ext == extensions.end())
            continue; // README.md, generate.py
        std::ifstream in(file, std::ios::binary);
        Bytes bytes{std::uint8_t(ext - extensions.begin())};
        bytes.insert(bytes.end(), std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
        if (!in.eof() && in.fail())
            die("cannot read " + file.string());
        write(dir / file.filename(), bytes);
    }
}

} // namespace

int main(int argc, char** argv)
{
    if (argc != 3) {
        std::fprintf(stderr, "usage: %s OUTPUT-DIRECTORY MESH-FIXTURES-DIRECTORY\n", argv[0]);
        return 2;
    }
    const fs::path out(argv[1]);
    try {
        fs::create_directories(out / "projectfile");
        fs::create_directories(out / "octree");
        fs::create_directories(out / "meshimport");
        makeProjects(out / "projectfile");
        makeTrees(out / "octree");
        makeMeshes(out / "meshimport", argv[2]);
    } catch (const std::exception& e) {
        die(e.what());
    }
    return 0;
}
