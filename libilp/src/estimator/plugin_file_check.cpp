#include "estimator/plugin_file_check.hpp"

#include "core/input_file.hpp"

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <vector>

#include <elf.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace ilp::estimator {

namespace {

#if defined(__x86_64__)
constexpr uint16_t kMachine = EM_X86_64;
#elif defined(__aarch64__)
constexpr uint16_t kMachine = EM_AARCH64;
#elif defined(__i386__)
constexpr uint16_t kMachine = EM_386;
#elif defined(__arm__)
constexpr uint16_t kMachine = EM_ARM;
#elif defined(__riscv)
constexpr uint16_t kMachine = EM_RISCV;
#elif defined(__powerpc64__)
constexpr uint16_t kMachine = EM_PPC64;
#else
constexpr uint16_t kMachine = EM_NONE;  // unknown host: the machine field is not compared
#endif

#if UINTPTR_MAX > 0xFFFFFFFFu
using Ehdr = Elf64_Ehdr;
using Phdr = Elf64_Phdr;
constexpr unsigned char kClass = ELFCLASS64;
#else
using Ehdr = Elf32_Ehdr;
using Phdr = Elf32_Phdr;
constexpr unsigned char kClass = ELFCLASS32;
#endif

#if __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
constexpr unsigned char kData = ELFDATA2LSB;
#else
constexpr unsigned char kData = ELFDATA2MSB;
#endif

struct Fd {
    int fd;
    ~Fd() {
        if (fd >= 0) ::close(fd);
    }
};

bool read_at(int fd, void* buf, size_t n, uint64_t offset) {
    auto* p = static_cast<char*>(buf);
    while (n > 0) {
        const ssize_t got = ::pread(fd, p, n, off_t(offset));
        if (got < 0 && errno == EINTR) continue;
        if (got <= 0) return false;
        p += got;
        n -= size_t(got);
        offset += uint64_t(got);
    }
    return true;
}

// a + b * c <= limit, without overflow.
bool fits(uint64_t a, uint64_t b, uint64_t c, uint64_t limit) {
    if (a > limit) return false;
    if (c != 0 && b > (limit - a) / c) return false;
    return true;
}


}  // namespace

std::string plugin_file_problem(const std::string& path) {
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) return std::string("cannot read: ") + std::strerror(errno);
    if (!S_ISREG(st.st_mode)) return std::string("is ") + core::file_kind(st.st_mode) + ", not a plugin file";
    // (a folder reaches this check only from inside a plugin folder: a named folder is searched)
    Fd f{::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC)};
    if (f.fd < 0) return std::string("cannot open: ") + std::strerror(errno);
    if (::fstat(f.fd, &st) != 0 || !S_ISREG(st.st_mode)) return "is not a regular file";
    const uint64_t size = uint64_t(st.st_size);
    const std::string bad = "not a loadable shared library: " + path + ": ";
    Ehdr h{};
    if (size < sizeof h || !read_at(f.fd, &h, sizeof h, 0))
        return bad + std::to_string(size) + " bytes, too short for an ELF header";
    if (std::memcmp(h.e_ident, ELFMAG, SELFMAG) != 0) return bad + "no ELF header";
    if (h.e_ident[EI_CLASS] != kClass || h.e_ident[EI_DATA] != kData)
        return bad + "an ELF file for another word size or byte order";
    if (h.e_type != ET_DYN) return bad + "the ELF file is not a shared object";
    if (kMachine != EM_NONE && h.e_machine != kMachine)
        return bad + "built for another processor (ELF machine " +
               std::to_string(h.e_machine) + ")";
    if (h.e_phnum == 0 || h.e_phentsize != sizeof(Phdr) || !fits(h.e_phoff, h.e_phnum, h.e_phentsize, size))
        return bad + "its program headers lie outside the file (truncated?)";
    if (h.e_shnum != 0 && !fits(h.e_shoff, h.e_shnum, h.e_shentsize, size))
        return bad + "the file is " + std::to_string(size) +
               " bytes but its section headers end beyond that (truncated file)";
    std::vector<Phdr> ph(h.e_phnum);
    if (!read_at(f.fd, ph.data(), ph.size() * sizeof(Phdr), h.e_phoff))
        return bad + "cannot read its program headers";
    for (const Phdr& p : ph)
        if (p.p_type == PT_LOAD && !fits(p.p_offset, 1, p.p_filesz, size))
            return bad + "the file is " + std::to_string(size) +
                   " bytes but a loadable segment ends at byte " + std::to_string(uint64_t(p.p_offset) + p.p_filesz) +
                   " (truncated file)";
    return "";
}

}  // namespace ilp::estimator
