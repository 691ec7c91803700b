#include "core/staged_folder.hpp"

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <set>
#include <sstream>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "core/input_file.hpp"
#include "ilp/error.hpp"
#include "ilp/output.hpp"

namespace ilp::core {

namespace fs = std::filesystem;

namespace {

fs::path resolved(const std::string& dir) {
    std::error_code ec;
    fs::path p = fs::weakly_canonical(fs::absolute(dir, ec), ec);
    return ec ? fs::path(dir) : p;
}

bool inside(const fs::path& file, const fs::path& folder) {
    auto f = file.begin();
    for (auto d = folder.begin(); d != folder.end(); ++d, ++f) {
        if (d->empty()) continue;  // a trailing separator
        if (f == file.end() || *f != *d) return false;
    }
    return true;
}

// "<prefix><pid>.XXXXXX" of a process that no longer runs.
bool stale(const std::string& name, const std::string& prefix) {
    if (name.compare(0, prefix.size(), prefix) != 0) return false;
    const long pid = std::strtol(name.c_str() + prefix.size(), nullptr, 10);
    if (pid <= 0) return false;
    return ::kill(pid_t(pid), 0) != 0 && errno == ESRCH;
}

}  // namespace

void check_replaceable_folder(const std::string& dir, const std::vector<std::string>& protected_inputs) {
    if (dir.empty()) throw Error("output folder is empty");
    const fs::path target = resolved(dir);
    for (const auto& input : protected_inputs)
        if (!input.empty() && inside(resolved(input), target))
            throw Error(dir, 0, "holds " + input + ", an input of this run; the output folder is replaced as a whole, "
                                "so write it elsewhere");
    std::error_code ec;
    const fs::path cwd = fs::current_path(ec);
    if (!ec && inside(resolved(cwd.string()), target))
        throw Error(dir, 0, "is the current folder or holds it; the output folder is replaced as a whole, so name a "
                            "folder of its own (e.g. out/render)");
    const fs::file_status st = fs::status(target, ec);
    if (!fs::exists(st)) {
        // Created with its missing parents: the nearest existing ancestor must be a writable folder.
        fs::path ancestor = target.parent_path();
        while (!ancestor.empty() && !fs::exists(fs::symlink_status(ancestor, ec)) && ancestor != ancestor.parent_path())
            ancestor = ancestor.parent_path();
        if (!fs::is_directory(ancestor, ec))
            throw Error(dir, 0, "cannot create the output folder: " + ancestor.string() + " is not a folder");
        if (::access(ancestor.c_str(), W_OK | X_OK) != 0)
            throw Error(dir, 0, std::string("cannot create the output folder: ") + std::strerror(errno));
        return;
    }
    if (!fs::is_directory(st)) throw Error(dir, 0, "exists and is not a folder");
    if (::access(target.parent_path().c_str(), W_OK | X_OK) != 0)
        throw Error(dir, 0, std::string("cannot replace the output folder (its parent): ") + std::strerror(errno));
    if (fs::exists(target / kMarkerName, ec)) {
        // A previous run's folder: replaceable when it holds only what that run wrote (a file a
        // user added since would be lost with it).
        std::set<std::string> written;
        const std::string marker = read_input_file((target / kMarkerName).string(), "output folder marker", 1 << 20);
        const size_t list = marker.find("\nfiles:\n");
        if (list != std::string::npos) {
            std::istringstream lines(marker.substr(list + 8));
            for (std::string line; std::getline(lines, line);)
                if (!line.empty()) written.insert(line);
        }
        for (fs::directory_iterator it(target, ec), end; !ec && it != end; it.increment(ec)) {
            const std::string name = it->path().filename().string();
            if (name != kMarkerName && !written.count(name))
                throw Error(dir, 0, "holds '" + name + "', which no ilp run wrote there (its " + kMarkerName +
                                        " lists the run's files); an output folder is replaced as a whole, so move "
                                        "that file out first or give another folder");
        }
        if (ec) throw Error(dir, 0, "cannot list the output folder: " + ec.message());
        return;
    }
    if (fs::directory_iterator(target, ec) == fs::directory_iterator()) {
        if (ec) throw Error(dir, 0, "cannot list the output folder: " + ec.message());
        return;  // empty
    }
    throw Error(dir, 0, std::string("the folder holds files that no ilp run wrote (it has no ") + kMarkerName +
                            " marker); an output folder is replaced as a whole, so give a new or empty folder");
}

StagedFolder::StagedFolder(const std::string& dir, const std::vector<std::string>& protected_inputs)
    : given_(dir), dir_(dir) {
    check_replaceable_folder(dir, protected_inputs);
    const fs::path target = resolved(dir);
    const fs::path parent = target.parent_path();
    const std::string base = "." + target.filename().string() + ".ilp-staging.";
    std::error_code ec;
    fs::create_directories(parent, ec);
    if (ec) throw Error(dir, 0, "cannot create the output folder's parent: " + ec.message());
    for (fs::directory_iterator it(parent, ec), end; !ec && it != end; it.increment(ec)) {
        const std::string name = it->path().filename().string();
        std::error_code e2;
        if (stale(name, base) && fs::is_directory(it->symlink_status(e2)))
            fs::remove_all(it->path(), e2);  // left by a killed run
    }
    std::string tmpl = (parent / (base + std::to_string(::getpid()) + ".XXXXXX")).string();
    std::vector<char> buf(tmpl.begin(), tmpl.end());
    buf.push_back('\0');
    if (!::mkdtemp(buf.data()))
        throw Error(dir, 0, std::string("cannot create a staging folder beside it: ") + std::strerror(errno));
    staging_ = buf.data();
    ::chmod(staging_.c_str(), 0755);
    dir_ = target.string();
}

StagedFolder::~StagedFolder() {
    if (committed_ || staging_.empty()) return;
    std::error_code ec;
    fs::remove_all(staging_, ec);
}

std::string StagedFolder::staging_path(const std::string& name) const { return (fs::path(staging_) / name).string(); }

std::string StagedFolder::final_path(const std::string& name) const { return (fs::path(given_) / name).string(); }

void StagedFolder::commit(const std::string& run) {
    std::vector<std::string> names;
    std::error_code ec;
    for (fs::directory_iterator it(staging_, ec), end; !ec && it != end; it.increment(ec))
        names.push_back(it->path().filename().string());
    if (ec) throw Error(given_, 0, "cannot list the staging folder: " + ec.message());
    std::sort(names.begin(), names.end());
    std::string marker = "This folder was written as one unit by one ilp run; the next run into it replaces it as a "
                         "whole (it refuses to when the folder holds files other than these).\n" + run + "\nfiles:\n";
    for (const auto& n : names) marker += n + "\n";
    write_file_atomic(staging_path(kMarkerName), marker);
    if (!fs::exists(fs::symlink_status(dir_, ec))) {
        if (std::rename(staging_.c_str(), dir_.c_str()) != 0)
            throw Error(given_, 0, std::string("cannot move the output folder into place: ") + std::strerror(errno));
        committed_ = true;
        return;
    }
#ifdef RENAME_EXCHANGE
    if (::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, dir_.c_str(), RENAME_EXCHANGE) == 0) {
        committed_ = true;
        fs::remove_all(staging_, ec);  // now the previous run's folder
        return;
    }
#endif
    // No atomic exchange here: move the old folder aside, then the new one in.
    const std::string old = staging_ + ".old";
    if (std::rename(dir_.c_str(), old.c_str()) != 0)
        throw Error(given_, 0, std::string("cannot replace the output folder: ") + std::strerror(errno));
    if (std::rename(staging_.c_str(), dir_.c_str()) != 0) {
        const int err = errno;
        std::rename(old.c_str(), dir_.c_str());
        throw Error(given_, 0, std::string("cannot move the output folder into place: ") + std::strerror(err));
    }
    committed_ = true;
    fs::remove_all(old, ec);
}

}  // namespace ilp::core
