#include "core/input_file.hpp"

#include <cerrno>
#include <cstring>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "ilp/error.hpp"

namespace ilp::core {

namespace {


void refuse_unless_plain(const struct stat& st, const std::string& path, const std::string& what) {
    if (!S_ISREG(st.st_mode))
        throw Error(path, 0, "is " + file_kind(st.st_mode) + ", not a " + what + " (give a plain file)");
}

struct Fd {
    int fd;
    ~Fd() {
        if (fd >= 0) ::close(fd);
    }
};

}  // namespace

std::string file_kind(mode_t mode) {
    if (S_ISDIR(mode)) return "a folder";
    if (S_ISFIFO(mode)) return "a FIFO (named pipe)";
    if (S_ISCHR(mode)) return "a character device";
    if (S_ISBLK(mode)) return "a block device";
    if (S_ISSOCK(mode)) return "a socket";
    return "not a regular file";
}

void check_plain_input_file(const std::string& path, const std::string& what) {
    if (path.empty()) throw Error("the " + what + " path is empty");
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0)
        throw Error(path, 0, "cannot open the " + what + ": " + std::strerror(errno));
    refuse_unless_plain(st, path, what);
}

std::string read_input_file(const std::string& path, const std::string& what, size_t max_bytes) {
    if (path.empty()) throw Error("the " + what + " path is empty");
    // O_NONBLOCK: opening a FIFO for reading would otherwise wait for a writer.
    Fd f{::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC)};
    if (f.fd < 0) {
        const int err = errno;
        if (err == ENOENT) throw Error(path, 0, "cannot open the " + what + ": no such file");
        throw Error(path, 0, "cannot open the " + what + ": " + std::strerror(err));
    }
    struct stat st {};
    if (::fstat(f.fd, &st) != 0) throw Error(path, 0, "cannot read the " + what + ": " + std::strerror(errno));
    refuse_unless_plain(st, path, what);
    if (size_t(st.st_size) > max_bytes)
        throw Error(path, 0, "the " + what + " is " + std::to_string(st.st_size) + " bytes; at most " +
                                 std::to_string(max_bytes >> 20) + " MiB are accepted");
    const int flags = ::fcntl(f.fd, F_GETFL);
    if (flags >= 0) ::fcntl(f.fd, F_SETFL, flags & ~O_NONBLOCK);
    std::string data;
    data.reserve(size_t(st.st_size));
    char buffer[1 << 16];
    for (;;) {
        const ssize_t n = ::read(f.fd, buffer, sizeof buffer);
        if (n < 0) {
            if (errno == EINTR) continue;
            throw Error(path, 0, "cannot read the " + what + ": " + std::strerror(errno));
        }
        if (n == 0) break;
        data.append(buffer, size_t(n));
        if (data.size() > max_bytes)  // the file grew while we read it
            throw Error(path, 0, "the " + what + " is more than " + std::to_string(max_bytes >> 20) +
                                     " MiB; at most that is accepted");
    }
    return data;
}

}  // namespace ilp::core
