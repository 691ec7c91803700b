// check_estimator_isolated: the conformance check in a child process. Plugins run in-process
// (they are trusted code), so a plugin that segfaults, aborts, exits or sleeps would take
// `ilp check-estimator` with it; the check is exactly where an author meets a broken build.
// The child loads the plugins and runs the checks, sending the report back through a pipe; its
// standard output goes to a second pipe, so a plugin that prints there fails a check instead of
// corrupting the report. The parent waits at most the time limit, then kills the child.
#include <poll.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include "estimator/plugin_call_tracker.hpp"
#include "ilp/conformance.hpp"
#include "ilp/error.hpp"
#include "ilp/estimator.hpp"

namespace ilp {

namespace {

std::string escape(const std::string& s) {
    std::string r;
    for (char c : s) {
        if (c == '\\') r += "\\\\";
        else if (c == '\n') r += "\\n";
        else if (c == '\t') r += "\\t";
        else r += c;
    }
    return r;
}

std::string unescape(const std::string& s) {
    std::string r;
    for (size_t i = 0; i < s.size(); ++i) {
        if (s[i] == '\\' && i + 1 < s.size()) {
            ++i;
            r += s[i] == 'n' ? '\n' : s[i] == 't' ? '\t' : s[i];
        } else {
            r += s[i];
        }
    }
    return r;
}

std::vector<std::string> fields(const std::string& line) {
    std::vector<std::string> out;
    size_t start = 0;
    for (;;) {
        const size_t tab = line.find('\t', start);
        out.push_back(unescape(line.substr(start, tab == std::string::npos ? std::string::npos : tab - start)));
        if (tab == std::string::npos) return out;
        start = tab + 1;
    }
}

void write_all(int fd, const std::string& s) {
    const char* p = s.data();
    size_t left = s.size();
    while (left > 0) {
        const ssize_t n = ::write(fd, p, left);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) return;
        p += n;
        left -= size_t(n);
    }
}

[[noreturn]] void run_child(int result_fd, int stdout_fd, char* call, size_t call_size,
                            const std::vector<std::string>& plugin_paths, const std::string& name,
                            const ConformanceOptions& options) {
    ::dup2(stdout_fd, 1);
    ::close(stdout_fd);
    // The host's crash handlers (a test framework's, say) must not report the plugin's crash
    // as the host's own: the parent reads the signal from the child's exit status.
    for (int sig : {SIGSEGV, SIGBUS, SIGABRT, SIGFPE, SIGILL, SIGTRAP, SIGSYS, SIGTERM, SIGINT, SIGPIPE})
        ::signal(sig, SIG_DFL);
    ilp::estimator::track_plugin_calls(call, call_size);
    std::string out;
    try {
        PluginRegistry registry(plugin_paths);
        for (const auto& r : registry.records())
            if (!r.usable) out += "note\t" + escape("refused " + r.path + ": " + r.reason) + "\n";
        const ConformanceReport report = check_estimator(registry, name, options);
        const EstimatorInfo& i = report.info;
        out += "info\t" + escape(i.name) + "\t" + escape(i.version) + "\t" + std::to_string(i.abi_version) + "\t" +
               escape(i.path) + "\t" + std::to_string(i.capabilities) + "\n";
        for (const auto& c : report.checks)
            out += "check\t" + escape(c.name) + "\t" + (c.passed ? "1" : "0") + "\t" + escape(c.detail) + "\n";
        out += std::string("shadows\t") + (report.shadows ? "1" : "0") + "\n";
    } catch (const Error& e) {
        out += "error\t" + escape(e.what()) + "\n";
    } catch (const std::exception& e) {
        out += "error\t" + escape(std::string("internal error: ") + e.what()) + "\n";
    }
    ilp::estimator::note_plugin_call("");  // the checks are over: what follows is teardown
    std::fflush(stdout);
    write_all(result_fd, out + "done\n");
    ::_exit(0);
}

std::string signal_name(int sig) {
#if defined(__GLIBC__) && (__GLIBC__ > 2 || (__GLIBC__ == 2 && __GLIBC_MINOR__ >= 32))
    if (const char* abbrev = sigabbrev_np(sig)) return std::string("SIG") + abbrev;
#endif
    return "signal " + std::to_string(sig);
}

}  // namespace

ConformanceReport check_estimator_isolated(const std::vector<std::string>& plugin_paths, const std::string& name,
                                           const ConformanceOptions& options, double time_limit_seconds,
                                           std::vector<std::string>* notes) {
    if (!(time_limit_seconds > 0)) throw Error("check-estimator: the time limit must be a positive number of seconds");
    time_limit_seconds = std::min(time_limit_seconds, 1e7);  // about four months: "no limit"
    constexpr size_t kCallSize = 256;
    void* shared = ::mmap(nullptr, kCallSize, PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS, -1, 0);
    if (shared == MAP_FAILED) throw Error(std::string("check-estimator: mmap failed: ") + std::strerror(errno));
    char* call = static_cast<char*>(shared);
    call[0] = '\0';
    struct Unmap {
        void* p;
        ~Unmap() { ::munmap(p, kCallSize); }
    } unmap{shared};
    int result_pipe[2], stdout_pipe[2];
    if (::pipe(result_pipe) != 0) throw Error(std::string("check-estimator: pipe failed: ") + std::strerror(errno));
    if (::pipe(stdout_pipe) != 0) {
        ::close(result_pipe[0]);
        ::close(result_pipe[1]);
        throw Error(std::string("check-estimator: pipe failed: ") + std::strerror(errno));
    }
    std::fflush(nullptr);
    const pid_t pid = ::fork();
    if (pid < 0) throw Error(std::string("check-estimator: fork failed: ") + std::strerror(errno));
    if (pid == 0) {
        ::close(result_pipe[0]);
        ::close(stdout_pipe[0]);
        run_child(result_pipe[1], stdout_pipe[1], call, kCallSize, plugin_paths, name, options);
    }
    ::close(result_pipe[1]);
    ::close(stdout_pipe[1]);

    std::string result, printed;
    const auto deadline =
        std::chrono::steady_clock::now() + std::chrono::milliseconds(long(time_limit_seconds * 1000.0));
    bool timed_out = false;
    pollfd fds[2] = {{result_pipe[0], POLLIN, 0}, {stdout_pipe[0], POLLIN, 0}};
    int open_fds = 2;
    while (open_fds > 0) {
        const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
        if (left.count() <= 0) {
            timed_out = true;
            break;
        }
        const int n = ::poll(fds, 2, int(std::min<long long>(left.count(), 1000)));
        if (n < 0 && errno != EINTR) break;
        for (int k = 0; k < 2; ++k) {
            if (fds[k].fd < 0 || !(fds[k].revents & (POLLIN | POLLHUP | POLLERR))) continue;
            char buf[4096];
            const ssize_t got = ::read(fds[k].fd, buf, sizeof buf);
            if (got > 0) {
                std::string& into = k == 0 ? result : printed;
                if (into.size() < (size_t(1) << 24)) into.append(buf, size_t(got));
            } else if (got == 0 || errno != EINTR) {
                ::close(fds[k].fd);
                fds[k].fd = -1;
                --open_fds;
            }
        }
    }
    for (const pollfd& f : fds)
        if (f.fd >= 0) ::close(f.fd);
    if (timed_out) ::kill(pid, SIGKILL);
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {}
    const std::string where = call[0] ? std::string(" in ") + call : std::string();

    ConformanceReport report;
    bool done = false;
    std::istringstream lines(result);
    for (std::string line; std::getline(lines, line);) {
        const std::vector<std::string> f = fields(line);
        if (f[0] == "note" && f.size() >= 2 && notes) notes->push_back(f[1]);
        else if (f[0] == "error" && f.size() >= 2) throw Error(f[1]);
        else if (f[0] == "info" && f.size() >= 6) {
            report.info.name = f[1];
            report.info.version = f[2];
            report.info.abi_version = uint32_t(std::strtoul(f[3].c_str(), nullptr, 10));
            report.info.path = f[4];
            report.info.capabilities = std::strtoull(f[5].c_str(), nullptr, 10);
        } else if (f[0] == "check" && f.size() >= 4) {
            report.checks.push_back({f[1], f[2] == "1", f[3]});
        } else if (f[0] == "shadows" && f.size() >= 2) {
            report.shadows = f[1] == "1";
        } else if (f[0] == "done") {
            done = true;
        }
    }
    if (timed_out) {
        char secs[32];
        std::snprintf(secs, sizeof secs, "%g", time_limit_seconds);
        report.checks.push_back({"answers", false, std::string("no answer in ") + secs + " s" + where +
                                                       " (the child process running the plugin was killed)"});
    } else if (WIFSIGNALED(status)) {
        report.checks.push_back({"survives", false, "the plugin crashed with " + signal_name(WTERMSIG(status)) + where +
                                                        " (it ran in a child process, so only the check died)"});
    } else if (!done) {
        report.checks.push_back({"survives", false,
                                 "the plugin ended the process (exit status " +
                                     std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + ")" + where +
                                     " before the checks finished; a plugin must never exit"});
    }
    if (!printed.empty()) {
        std::string start = printed.substr(0, 60);
        for (char& c : start)
            if (c == '\n' || c == '\r' || c == '\t') c = ' ';
        report.checks.push_back({"quiet", false,
                                 "the plugin wrote " + std::to_string(printed.size()) + " bytes to standard output (\"" +
                                     start + "\"); stdout carries the program's results, a plugin must not write there"});
    }
    return report;
}

}  // namespace ilp
