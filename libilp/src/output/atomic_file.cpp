#include <cerrno>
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
    fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
    if (!fs::is_directory(dir, ec)) throw Error(path, 0, "output folder does not exist");
}

void write_file_atomic(const std::string& path, const std::string& content,
                       const std::vector<std::string>& protected_inputs) {
    check_output_path(path, protected_inputs);
    fs::path target(path);
    fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");

    std::string tmpl = (dir / ("." + target.filename().string() + ".tmp.XXXXXX")).string();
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
