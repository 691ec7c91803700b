// Plugin discovery: explicit paths, then $ILP_PLUGIN_PATH, then the folder beside libilp.
// Every file considered ends up in records() — usable, or refused with the reason a user needs
// to fix it (Vulkan-loader style); nothing a plugin file contains may crash discovery short of
// code that crashes when run.
#include <algorithm>
#include <cstddef>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include <dlfcn.h>

#include "estimator/plugin_call_tracker.hpp"
#include "estimator/plugin_exit_guard.hpp"
#include "estimator/plugin_file_check.hpp"
#include "estimator/plugin_module.hpp"
#include "ilp/error.hpp"
#include "ilp/estimator.hpp"

#ifndef ILP_PLUGIN_SUBDIR
#define ILP_PLUGIN_SUBDIR "ilp/plugins"
#endif

namespace ilp {

namespace fs = std::filesystem;

namespace {

// The smallest table ABI 1 accepts: its first release's fields, through `estimate`. Fields
// appended later are read only where struct_size covers them, so comparing with the current
// sizeof(ilp_plugin_table) would refuse every plugin built before an append (docs/plugin-abi.md).
constexpr size_t kAbi1TableSize = offsetof(ilp_plugin_table, estimate) + sizeof(ilp_plugin_table::estimate);
static_assert(kAbi1TableSize <= sizeof(ilp_plugin_table), "ABI 1 fields must stay a prefix of the table");

}  // namespace

namespace estimator {

PluginModule::~PluginModule() {
    if (handle) dlclose(handle);
}

}  // namespace estimator

// ILP_NO_EXPORT: a nested type takes the visibility of its exported class; its members are
// internals, not API.
struct ILP_NO_EXPORT PluginRegistry::Impl {
    std::vector<PluginRecord> records;
    std::vector<std::string> folders;
    std::vector<std::shared_ptr<const ilp::estimator::PluginModule>> modules;  // usable ones, by name order of discovery
    std::set<std::string> seen_files;                                  // canonical paths already considered

    void consider_path(const std::string& path, bool explicit_path);
    void consider_folder(const std::string& folder);
    void consider_file(const std::string& path);
    void refuse(const std::string& path, std::string reason, EstimatorInfo info = {}) {
        PluginRecord r;
        r.path = path;
        r.usable = false;
        r.reason = std::move(reason);
        r.info = std::move(info);
        records.push_back(std::move(r));
    }
};

static std::string canonical_or_same(const std::string& path) {
    std::error_code ec;
    fs::path p = fs::weakly_canonical(fs::path(path), ec);
    return ec ? path : p.string();
}

void PluginRegistry::Impl::consider_path(const std::string& path, bool explicit_path) {
    if (path.empty()) return;
    std::error_code ec;
    if (fs::is_directory(path, ec)) {
        consider_folder(path);
    } else if (fs::exists(path, ec)) {
        consider_file(path);
    } else if (explicit_path) {
        refuse(path, "no such file or folder");
    } else {
        // Environment / default folders that do not exist are normal (e.g. nothing installed);
        // they are still listed as searched so a user sees where we looked.
        folders.push_back(path);
    }
}

void PluginRegistry::Impl::consider_folder(const std::string& folder) {
    const std::string key = canonical_or_same(folder);
    for (const auto& f : folders)
        if (canonical_or_same(f) == key) return;  // e.g. --plugin-path naming the default folder
    folders.push_back(folder);
    std::vector<std::string> files;
    std::error_code ec;
    for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
        const fs::path& p = it->path();
        if (p.extension() != ".so") continue;
        files.push_back(p.string());  // folders named *.so too: refused with a reason, not skipped
    }
    if (ec) {
        refuse(folder, "cannot list folder: " + ec.message());
        return;
    }
    // Sorted, so that which duplicate wins does not depend on the file system's order.
    std::sort(files.begin(), files.end());
    for (const auto& f : files) consider_file(f);
}

void PluginRegistry::Impl::consider_file(const std::string& path) {
    if (!seen_files.insert(canonical_or_same(path)).second) return;  // same file via two routes
    const std::string problem = ilp::estimator::plugin_file_problem(path);
    if (!problem.empty()) {
        refuse(path, problem);
        return;
    }
    // Its constructors, entry and describe() run below.
    const ilp::estimator::PluginExitGuard exit_guard(path, "while it was being loaded");

    dlerror();
    ilp::estimator::note_plugin_call("loading (its constructors)");
    void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
        const char* err = dlerror();
        refuse(path, std::string("not a loadable shared library: ") + (err ? err : "dlopen failed"));
        return;
    }
    auto module = std::make_shared<ilp::estimator::PluginModule>();
    module->handle = handle;  // closed by ~PluginModule on every refusal below

    dlerror();
    void* sym = dlsym(handle, ILP_PLUGIN_ENTRY_SYMBOL);
    if (!sym) {
        refuse(path, "no " ILP_PLUGIN_ENTRY_SYMBOL " symbol: not an ilp estimator plugin");
        return;
    }
    auto entry = reinterpret_cast<ilp_plugin_entry_fn>(sym);
    ilp::estimator::note_plugin_call(ILP_PLUGIN_ENTRY_SYMBOL "()");
    const ilp_plugin_table* table = entry(ILP_PLUGIN_ABI_VERSION);
    if (!table) {
        refuse(path, "the plugin declined ABI version " + std::to_string(ILP_PLUGIN_ABI_VERSION) +
                         " (its " ILP_PLUGIN_ENTRY_SYMBOL " returned NULL)");
        return;
    }
    // Only struct_size and abi_version are trusted before the version is known to match: a
    // table of another ABI may lay out everything after them differently.
    constexpr size_t version_end = offsetof(ilp_plugin_table, abi_version) + sizeof(uint32_t);
    if (table->struct_size < version_end) {
        refuse(path, "entry table is " + std::to_string(table->struct_size) +
                         " bytes, too small to hold an ABI version");
        return;
    }
    EstimatorInfo info;
    info.abi_version = table->abi_version;
    info.path = path;
    if (table->abi_version != ILP_PLUGIN_ABI_VERSION) {
        refuse(path, "built against plugin ABI " + std::to_string(table->abi_version) +
                         ", this libilp speaks " + std::to_string(ILP_PLUGIN_ABI_VERSION),
               info);
        return;
    }
    if (table->struct_size < kAbi1TableSize) {
        refuse(path, "entry table is " + std::to_string(table->struct_size) + " bytes, ABI " +
                         std::to_string(ILP_PLUGIN_ABI_VERSION) + " needs " + std::to_string(kAbi1TableSize),
               info);
        return;
    }
    std::vector<std::string> missing;
    if (!table->name || !*table->name) missing.push_back("name");
    if (!table->create) missing.push_back("create");
    if (!table->destroy) missing.push_back("destroy");
    if (!table->set_scene) missing.push_back("set_scene");
    if (!table->set_sensors) missing.push_back("set_sensors");
    if (!table->estimate) missing.push_back("estimate");
    if (table->name) info.name = table->name;
    info.version = table->version ? table->version : "";
    info.description = table->description ? table->description : "";
    info.capabilities = table->capabilities;
    if (!missing.empty()) {
        std::string list;
        for (const auto& m : missing) list += (list.empty() ? "" : ", ") + m;
        refuse(path, "entry table has NULL or empty fields: " + list, info);
        return;
    }
    for (const auto& r : records) {
        if (r.usable && r.info.name == info.name) {
            refuse(path, "duplicate plugin name '" + info.name + "' (already provided by " +
                             r.path + ")",
                   info);
            return;
        }
    }
    if (table->describe) {
        char buf[4096] = {0};
        ilp::estimator::note_plugin_call("describe()");
        ilp_status st = table->describe(buf, sizeof buf);
        buf[sizeof buf - 1] = '\0';
        info.details = st == ILP_STATUS_OK ? buf : std::string("describe() failed: ") + buf;
        while (!info.details.empty() && info.details.back() == '\n') info.details.pop_back();
    }
    module->table = table;
    module->info = info;
    PluginRecord rec;
    rec.path = path;
    rec.usable = true;
    rec.info = info;
    records.push_back(std::move(rec));
    modules.push_back(std::move(module));
}

PluginRegistry::PluginRegistry(const std::vector<std::string>& explicit_paths,
                               bool use_environment, bool use_default_folder)
    : impl_(std::make_unique<Impl>()) {
    for (const auto& p : explicit_paths) impl_->consider_path(p, true);
    if (use_environment) {
        if (const char* env = std::getenv("ILP_PLUGIN_PATH")) {
            std::stringstream ss(env);
            std::string part;
            while (std::getline(ss, part, ':')) impl_->consider_path(part, false);
        }
    }
    if (use_default_folder) {
        std::string folder = default_plugin_folder();
        if (!folder.empty()) impl_->consider_path(folder, false);
    }
}

PluginRegistry::~PluginRegistry() = default;

const std::vector<PluginRecord>& PluginRegistry::records() const { return impl_->records; }

const std::vector<std::string>& PluginRegistry::searched_folders() const { return impl_->folders; }

std::unique_ptr<RadianceEstimator> PluginRegistry::create(const std::string& name,
                                                          const EstimatorOptions& options) const {
    for (const auto& m : impl_->modules)
        if (m->info.name == name) return ilp::estimator::make_plugin_estimator(m, options);

    std::string usable, refused;
    for (const auto& r : impl_->records) {
        if (r.usable)
            usable += "\n  " + r.info.name + "  (" + r.path + ")";
        else
            refused += "\n  " + r.path + ": " + r.reason;
    }
    std::string folders;
    for (const auto& f : impl_->folders) folders += (folders.empty() ? "" : ", ") + f;
    std::string msg = "no usable estimator plugin named '" + name + "'";
    msg += usable.empty() ? std::string("; no usable plugins were found") : "; usable plugins:" + usable;
    if (!refused.empty()) msg += "\nrefused plugin files:" + refused;
    msg += "\nsearched: " + (folders.empty() ? std::string("(no folders)") : folders) +
           " (add folders with --plugin-path or ILP_PLUGIN_PATH)";
    throw Error(msg);
}

// Any function of libilp gives dladdr the file libilp was loaded from. A program that carries
// libilp's objects itself (ilp_tests_internal, the benchmarks of internal stages: built in the
// build tree's bin folder, never installed) gets its own file instead, and looks in the build
// tree's plugin folder relative to it (ILP_PLUGIN_DIR_FROM_PROGRAM, e.g. ../lib/ilp/plugins).
std::string PluginRegistry::default_plugin_folder() {
    Dl_info dl{};
    if (!dladdr(reinterpret_cast<void*>(&PluginRegistry::default_plugin_folder), &dl) ||
        !dl.dli_fname || !*dl.dli_fname)
        return "";
    fs::path lib(dl.dli_fname);
    std::error_code ec;
    fs::path abs = fs::absolute(lib, ec);
    if (!ec) lib = abs;
    if (fs::equivalent(lib, "/proc/self/exe", ec))
        return (lib.parent_path() / ILP_PLUGIN_DIR_FROM_PROGRAM).lexically_normal().string();
    return (lib.parent_path() / ILP_PLUGIN_SUBDIR).string();
}

}  // namespace ilp
