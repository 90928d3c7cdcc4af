#include <voxtree/AtomicFile.h>
#include <voxtree/Error.h>

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <string>
#include <sys/stat.h>
#include <unistd.h>

namespace voxtree {

namespace {

std::string reason()
{
    return std::strerror(errno);
}

} // namespace

void AtomicFile::write(const std::filesystem::path& requested, std::span<const std::uint8_t> bytes,
                       const ProgressFn& progress)
{
    // Saving through a symbolic link updates the file it points to, not the link.
    std::error_code ec;
    std::filesystem::path path = requested;
    if (std::filesystem::is_symlink(requested, ec)) {
        const std::filesystem::path target = std::filesystem::weakly_canonical(requested, ec);
        if (!ec)
            path = target;
    }
    const std::filesystem::path dir = path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
    std::string hidden(1, '.'); // built in steps: GCC 12 warns falsely (-Wrestrict) on "." + string
    hidden += path.filename().string();
    hidden += ".tmp-XXXXXX";
    std::string tmpl = (dir / hidden).string();
    const int fd = ::mkstemp(tmpl.data());
    if (fd < 0)
        throw Error(Error::Kind::Io,
                    "cannot save '" + path.string() + "': cannot create a file in '" + dir.string() + "': " + reason());
    const auto fail = [&](const std::string& why, Error::Kind kind = Error::Kind::Io) {
        ::close(fd);
        ::unlink(tmpl.c_str());
        throw Error(kind, "cannot save '" + path.string() + "': " + why + " (the previous file is unchanged)");
    };

    // Keep the permissions of the file being replaced; new files get the
    // usual 0666 minus the umask rather than mkstemp's 0600.
    struct stat st {};
    mode_t mode = 0;
    if (::stat(path.c_str(), &st) == 0) {
        mode = st.st_mode & 07777;
    } else {
        const mode_t mask = ::umask(0);
        ::umask(mask);
        mode = 0666 & ~mask;
    }
    if (::fchmod(fd, mode) != 0)
        fail(reason());

    constexpr std::size_t kChunk = std::size_t{8} << 20;
    std::size_t done = 0;
    while (done < bytes.size()) {
        const std::size_t n = std::min(kChunk, bytes.size() - done);
        const ssize_t w = ::write(fd, bytes.data() + done, n);
        if (w < 0) {
            if (errno == EINTR)
                continue;
            fail(reason());
        }
        done += std::size_t(w);
        if (progress && !progress(double(done) / double(bytes.size())))
            fail("cancelled", Error::Kind::Cancelled);
    }
    if (::fsync(fd) != 0)
        fail(reason());
    if (::close(fd) != 0) {
        const std::string why = reason();
        ::unlink(tmpl.c_str());
        throw Error(Error::Kind::Io,
                    "cannot save '" + path.string() + "': " + why + " (the previous file is unchanged)");
    }
    if (::rename(tmpl.c_str(), path.c_str()) != 0) {
        const std::string why = reason();
        ::unlink(tmpl.c_str());
        throw Error(Error::Kind::Io,
                    "cannot save '" + path.string() + "': " + why + " (the previous file is unchanged)");
    }
    // Make the rename itself durable.
    if (const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY); dfd >= 0) {
        ::fsync(dfd);
        ::close(dfd);
    }
}

} // namespace voxtree
