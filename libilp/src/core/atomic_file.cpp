#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstdio>
#include <cstring>
#include <vector>
#include <sys/stat.h>
#include <filesystem>
#include <string>

#include <fcntl.h>
#include <unistd.h>

#include "ilp/error.hpp"
#include "ilp/output.hpp"

namespace ilp {

namespace fs = std::filesystem;

static bool same_file(const std::string& a, const std::string& b) {
    std::error_code ec;
    if (fs::exists(a, ec) && fs::exists(b, ec)) return fs::equivalent(a, b, ec);
    return fs::weakly_canonical(a, ec) == fs::weakly_canonical(b, ec);
}

void check_output_path(const std::string& path, const std::vector<std::string>& protected_inputs) {
    if (path.empty()) throw Error("output path is empty");
    for (const auto& input : protected_inputs)
        if (!input.empty() && same_file(path, input))
            throw Error(path, 0, "refusing to overwrite an input file with an output");
    fs::path target(path);
    std::error_code ec;
    if (fs::is_directory(target, ec)) throw Error(path, 0, "output path is a directory");
    // rename() would replace a device node, FIFO or socket with a plain file (as root, /dev/null).
    const fs::file_status st = fs::symlink_status(target, ec);
    if (fs::exists(st) && !fs::is_regular_file(st) && !fs::is_symlink(st))
        throw Error(path, 0, "output path exists and is not a regular file (a device, FIFO or socket); refusing to replace it");
    if (fs::is_symlink(st) && fs::exists(target, ec) && !fs::is_regular_file(target, ec))
        throw Error(path, 0, "output path links to something that is not a regular file; refusing to replace it");
    fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
    if (!fs::is_directory(dir, ec)) throw Error(path, 0, "output folder does not exist");
    // Found now, not after an hour's solve (root passes; the write itself still checks).
    if (::access(dir.c_str(), W_OK | X_OK) != 0)
        throw Error(path, 0, std::string("cannot write into the output folder: ") + std::strerror(errno));
}

// Temporary files of processes that no longer run (killed before their rename): the next
// write of the same output removes them, so none stays forever.
static void remove_stale_temporaries(const fs::path& dir, const std::string& prefix) {
    std::error_code ec;
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
        const std::string name = it->path().filename().string();
        if (name.compare(0, prefix.size(), prefix) != 0) continue;
        const long pid = std::strtol(name.c_str() + prefix.size(), nullptr, 10);
        if (pid > 0 && ::kill(pid_t(pid), 0) != 0 && errno == ESRCH) {
            std::error_code e2;
            if (fs::is_regular_file(it->symlink_status(e2))) fs::remove(it->path(), e2);
        }
    }
}

void write_file_atomic(const std::string& path, const std::string& content,
                       const std::vector<std::string>& protected_inputs) {
    check_output_path(path, protected_inputs);
    fs::path target(path);
    fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");

    const std::string prefix = "." + target.filename().string() + ".tmp.";
    remove_stale_temporaries(dir, prefix);
    std::string tmpl = (dir / (prefix + std::to_string(::getpid()) + ".XXXXXX")).string();
    std::vector<char> name(tmpl.begin(), tmpl.end());
    name.push_back('\0');
    int fd = mkstemp(name.data());
    if (fd < 0) throw Error(path, 0, std::string("cannot create a temporary file: ") + std::strerror(errno));
    const char* p = content.data();
    size_t left = content.size();
    while (left > 0) {
        ssize_t n = ::write(fd, p, left);
        if (n < 0) {
            if (errno == EINTR) continue;
            int err = errno;
            ::close(fd);
            ::unlink(name.data());
            throw Error(path, 0, std::string("write failed: ") + std::strerror(err));
        }
        p += n;
        left -= static_cast<size_t>(n);
    }
    if (::fsync(fd) != 0 || ::close(fd) != 0) {
        int err = errno;
        ::unlink(name.data());
        throw Error(path, 0, std::string("write failed: ") + std::strerror(err));
    }
    ::chmod(name.data(), 0644);
    if (std::rename(name.data(), path.c_str()) != 0) {
        int err = errno;
        ::unlink(name.data());
        throw Error(path, 0, std::string("cannot rename the temporary file into place: ") + std::strerror(err));
    }
}

}  // namespace ilp
