// Hostile plugin files and plugins (issue #18): a truncated library (SIGBUS inside dlopen), a
// FIFO (dlopen blocked), a folder or device named as a plugin; a plugin that exits while it is
// loaded; and `ilp check-estimator` against plugins that crash, abort, hang, exit or print:
// each becomes a failed check with the reason, never the end of the checker.
#include <doctest/doctest.h>

#include <sys/stat.h>

#include <string>

#include "hostile/hostile_support.hpp"
#include "ilp/conformance.hpp"
#include "ilp/estimator.hpp"

using namespace ilp::hostile;

namespace {

const std::string kDirect = std::string(ILP_PLUGIN_DIR) + "/estimator_direct.so";
const std::string kMisbehaving = std::string(ILP_TEST_PLUGIN_DIR) + "/misbehaving.so";

const ilp::PluginRecord* record_of(const ilp::PluginRegistry& reg, const std::string& path) {
    for (const auto& r : reg.records())
        if (r.path == path) return &r;
    return nullptr;
}

}  // namespace

TEST_CASE("hostile: truncated, empty and foreign-ELF plugin files are refused before dlopen") {
    if (!fs::exists(kDirect)) {
        MESSAGE("direct plugin not built: skipping");
        return;
    }
    TempDir d;
    const std::string whole = slurp(kDirect);
    d.write("estimator_cut.so", whole.substr(0, 3000));                 // SIGBUS inside dlopen before
    d.write("estimator_half.so", whole.substr(0, whole.size() / 2));
    d.write("estimator_empty.so", "");
    std::string exe = whole;
    exe[16] = 2;  // e_type ET_EXEC (little-endian): an executable, not a library
    exe[17] = 0;
    d.write("estimator_exe.so", exe);
    std::string other = whole;
    other[4] = 1;  // ELFCLASS32
    d.write("estimator_class.so", other);
    ilp::PluginRegistry reg({d.path}, false, false);
    REQUIRE(reg.records().size() == 5);
    for (const auto& r : reg.records()) {
        CAPTURE(r.path);
        CHECK_FALSE(r.usable);
        CHECK(r.reason.rfind("not a loadable shared library: " + r.path + ": ", 0) == 0);
    }
    CHECK(has(record_of(reg, d.file("estimator_cut.so"))->reason,
              "the file is 3000 bytes but its section headers end beyond that (truncated file)"));
    CHECK(has(record_of(reg, d.file("estimator_half.so"))->reason, "(truncated file)"));
    CHECK(has(record_of(reg, d.file("estimator_empty.so"))->reason, "0 bytes, too short for an ELF header"));
    CHECK(has(record_of(reg, d.file("estimator_exe.so"))->reason, "the ELF file is not a shared object"));
    CHECK(has(record_of(reg, d.file("estimator_class.so"))->reason, "another word size or byte order"));
}

TEST_CASE("hostile: FIFOs, devices and folders as plugin files are refused without opening them") {
    TempDir d;
    REQUIRE(::mkfifo(d.file("estimator_fifo.so").c_str(), 0600) == 0);  // blocked dlopen forever
    fs::create_directories(d.file("plugins_dir"));
    ilp::PluginRegistry reg({d.file("estimator_fifo.so"), "/dev/zero"}, false, false);
    REQUIRE(reg.records().size() == 2);
    CHECK(reg.records()[0].reason == "is a FIFO (named pipe), not a plugin file");
    CHECK(reg.records()[1].reason == "is a character device, not a plugin file");
    // In a plugin folder too; and through ILP_PLUGIN_PATH for a solve that never uses it.
    if (!fs::exists(kDirect)) return;
    write_room(d);
    fs::create_directories(d.file("tp"));
    d.write("tp/estimator_x.so", slurp(kDirect).substr(0, 3000));
    REQUIRE(::mkfifo(d.file("tp/estimator_y.so").c_str(), 0600) == 0);
    const std::string cmd = "cd '" + d.path + "' && ILP_PLUGIN_PATH=tp " + std::string(ILP_CLI_PATH) +
                            " solve --scene room.obj --goal goal.json --candidates 300 --sensors 20 "
                            "--min-distance-goal 0.3 --sweeps 1 --lights 1 > out.txt 2> err.txt";
    const int rc = std::system(cmd.c_str());
    CHECK(WIFEXITED(rc));
    CHECK(WEXITSTATUS(rc) == 0);
    CliResult r = run_cli(d.path, "estimators --plugin-path tp");
    CHECK(r.status == 0);
    CHECK(has(r.out, "tp/estimator_x.so"));
    CHECK(has(r.out, "(truncated file)"));
    CHECK(has(r.out, "is a FIFO (named pipe), not a plugin file"));
    // A folder named like a plugin inside a plugin folder is listed with its reason, not skipped.
    fs::create_directories(d.file("tp/estimator_dir.so"));
    ilp::PluginRegistry folder({d.file("tp")}, false, false);
    const ilp::PluginRecord* rec = record_of(folder, d.file("tp/estimator_dir.so"));
    REQUIRE(rec != nullptr);
    CHECK(rec->reason == "is a folder, not a plugin file");
}

TEST_CASE("hostile: a plugin that calls exit() while it is loaded makes ilp exit 1, saying so") {
    TempDir d;
    const std::string cmd = "ILP_TEST_EXIT_ON_LOAD=1 " + std::string(ILP_CLI_PATH) + " estimators --plugin-path " +
                            kMisbehaving + " > " + d.file("out.txt") + " 2> " + d.file("err.txt");
    const int rc = std::system(cmd.c_str());
    REQUIRE(WIFEXITED(rc));
    CHECK(WEXITSTATUS(rc) == 1);  // printed nothing and exited 0 before
    CHECK(has(slurp(d.file("err.txt")), "error: plugin " + kMisbehaving +
                                            " called exit() while it was being loaded; a plugin must never end the program"));
}

TEST_CASE("hostile: a plugin that calls exit() during a solve makes ilp exit 1, naming the call") {
    TempDir d;
    write_room(d);
    const CliResult r = run_cli(d.path, "solve --scene room.obj --goal goal.json --candidates 300 --sensors 20 "
                                        "--min-distance-goal 0.3 --plugin-path " + kMisbehaving +
                                        " --estimator test_misbehaving --estimator-option mode=exit --out r.json");
    CHECK(r.status == 1);  // exit status 0 and no output before: a "successful" run with nothing written
    CHECK(has(r.err, "error: plugin " + kMisbehaving + " called exit() in estimate(); a plugin must never end the program"));
    CHECK(!fs::exists(d.file("r.json")));
}

TEST_CASE("hostile: check-estimator survives plugins that crash, abort, hang, exit or print") {
    TempDir d;
    struct Case {
        std::string mode, says;
    };
    const Case cases[] = {
        {"segv", "FAIL  survives         the plugin crashed with SIGSEGV in estimate()"},
        {"abort", "FAIL  survives         the plugin crashed with SIGABRT in estimate()"},
        {"sleep", "FAIL  answers          no answer in 2 s in estimate() (the child process running the plugin was killed)"},
        {"exit", "FAIL  survives         the plugin ended the process (exit status 1) in estimate() before the checks finished"},
        {"stdout", "FAIL  quiet            the plugin wrote "},
    };
    for (const Case& c : cases) {
        CAPTURE(c.mode);
        const CliResult r = run_cli(d.path, "check-estimator test_misbehaving --plugin-path " + kMisbehaving +
                                                " --estimator-option mode=" + c.mode + " --time-limit 2");
        CHECK(r.status == 1);
        if (ilp_test_paths::programs_sanitized() && c.mode == "segv") {
            // AddressSanitizer may keep its own SIGSEGV handler in the child: it reports and exits 1.
            CHECK(has(r.out, "FAIL  survives         the plugin "));
            CHECK(has(r.out, " in estimate()"));
        } else {
            CHECK(has(r.out, c.says));
        }
        CHECK(has(r.out, "result: FAIL"));
        if (c.mode == "stdout") {
            CHECK(has(r.out, "bytes to standard output (\"hello from a plugin"));
            CHECK(!has(r.out, "hello from a plugin\n"));  // not mixed into the report
        }
    }
    // The library call reports the same, for a host that checks plugins itself.
    ilp::ConformanceOptions o;
    o.estimator_options = {{"mode", "segv"}};
    const ilp::ConformanceReport report = ilp::check_estimator_isolated({kMisbehaving}, "test_misbehaving", o, 10);
    CHECK_FALSE(report.passed());
    REQUIRE_FALSE(report.checks.empty());
    CHECK(report.checks.back().name == "survives");
    // An unknown name is still an ilp::Error with the registry's message.
    CHECK(has(hostile_error([&] { ilp::check_estimator_isolated({kMisbehaving}, "no_such", o, 10); }),
              "no usable estimator plugin named 'no_such'"));
}
