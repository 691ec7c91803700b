// The first subcommands as a user meets them: exit status 0 / 1 (ilp::Error) / 2 (usage),
// messages on stderr naming what to fix.
#include <doctest/doctest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "support/temp_dir.hpp"

namespace fs = std::filesystem;

namespace {

struct Result {
    int status = -1;
    std::string out, err;
};

using ilp::test::slurp;

struct CliDir {
    std::string path;
    CliDir() {
        std::string tmpl = (fs::temp_directory_path() / "ilp_cli_test.XXXXXX").string();
        std::vector<char> buf(tmpl.begin(), tmpl.end());
        buf.push_back('\0');
        REQUIRE(mkdtemp(buf.data()) != nullptr);
        path = buf.data();
        // A 4 x 3 x 4 room: floor (group "floor") and ceiling, closed enough for candidates.
        std::ofstream(path + "/room.obj") << "v 0 0 0\nv 4 0 0\nv 4 0 4\nv 0 0 4\n"
                                             "v 0 3 0\nv 4 3 0\nv 4 3 4\nv 0 3 4\n"
                                             "g floor\nf 1 4 3 2\ng ceiling\nf 5 6 7 8\n";
        std::ofstream(path + "/goal.json")
            << R"({"type": "regions", "unit": "lx", "sensors": 50, "seed": 3,
                   "regions": [{"name": "floor", "group": "floor", "facing": "up", "target": 100}]})";
    }
    ~CliDir() {
        std::error_code ec;
        fs::remove_all(path, ec);
    }
    // Runs `ilp <args>` with a clean plugin environment, capturing both streams.
    Result ilp(const std::string& args) const {
        const std::string out = path + "/stdout.txt", err = path + "/stderr.txt";
        const std::string cmd = "env -u ILP_PLUGIN_PATH " + std::string(ILP_CLI_PATH) + " " + args +
                                " >" + out + " 2>" + err;
        Result r;
        const int rc = std::system(cmd.c_str());
        r.status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
        r.out = slurp(out);
        r.err = slurp(err);
        return r;
    }
    std::string scene_goal() const { return "--scene " + path + "/room.obj --goal " + path + "/goal.json"; }
};

using ilp::test::has;

}  // namespace

TEST_CASE("cli: ilp estimators lists the direct plugin beside libilp") {
    CliDir d;
    const Result r = d.ilp("estimators");
    CHECK(r.status == 0);
    CHECK(has(r.out, "  direct  1.0.0  ABI 1"));
    CHECK(has(r.out, "estimator_direct.so"));
    CHECK(has(r.out, ILP_PLUGIN_DIR));
    CHECK(r.err.empty());
}

TEST_CASE("cli: ilp estimators --plugin-path shows refused fixtures with reasons") {
    CliDir d;
    const Result r = d.ilp(std::string("estimators --plugin-path ") + ILP_TEST_PLUGIN_DIR);
    CHECK(r.status == 0);
    CHECK(has(r.out, "refused plugin files (4):"));
    CHECK(has(r.out, "short_table.so\n      entry table is "));
    CHECK(has(r.out, "abi_mismatch.so\n      built against plugin ABI 2, this libilp speaks 1"));
    CHECK(has(r.out, "null_entry.so\n      the plugin declined ABI version 1"));
    CHECK(has(r.out, "no_entry.so\n      no ilp_plugin_entry symbol"));
    CHECK(has(r.out, "test_failing"));
    CHECK(has(r.out, std::string("searched folders")));
    CHECK(has(r.out, std::string("  ") + ILP_TEST_PLUGIN_DIR + "\n"));
}

TEST_CASE("cli: usage errors exit 2 with the problem on stderr") {
    CliDir d;
    Result r = d.ilp("estimators --no-such-option");
    CHECK(r.status == 2);
    CHECK(has(r.err, "no-such-option"));
    CHECK(r.out.empty());
    r = d.ilp("sensors --goal " + d.path + "/goal.json");  // --scene is required
    CHECK(r.status == 2);
    CHECK(has(r.err, "scene"));
    r = d.ilp("contributions " + d.scene_goal() + " --estimator-option threads");
    CHECK(r.status == 2);
    CHECK(has(r.err, "key=value"));
    r = d.ilp("contributions " + d.scene_goal() + " --block-lights 0");
    CHECK(r.status == 2);
}

TEST_CASE("cli: a missing scene file exits 1 naming the file") {
    CliDir d;
    for (const char* cmd : {"sensors", "contributions"}) {
        const Result r = d.ilp(std::string(cmd) + " --scene " + d.path + "/absent.obj --goal " + d.path + "/goal.json");
        CHECK(r.status == 1);
        CHECK(has(r.err, "absent.obj"));
    }
}

TEST_CASE("cli: every subcommand of this area answers --help with exit 0") {
    CliDir d;
    for (const char* cmd : {"estimators", "sensors", "contributions"}) {
        const Result r = d.ilp(std::string(cmd) + " --help");
        CHECK(r.status == 0);
        CHECK(has(r.out, std::string("usage: ilp ") + cmd));
        CHECK(has(r.out, "--help"));
    }
}

TEST_CASE("cli: ilp sensors prints counts and area and writes the PLY") {
    CliDir d;
    const std::string ply = d.path + "/sensors.ply";
    const Result r = d.ilp("sensors " + d.scene_goal() + " --out " + ply);
    REQUIRE(r.status == 0);
    CHECK(has(r.out, "floor"));
    CHECK(has(r.out, "50"));
    CHECK(has(r.out, "16"));  // floor area 4 x 4
    const std::string text = slurp(ply);
    CHECK(text.rfind("ply\nformat ascii 1.0\n", 0) == 0);
    CHECK(has(text, "element vertex 50\n"));
    CHECK(has(text, " 255 255 255\n"));  // uniform target: every point at the maximum
    // Outputs never overwrite inputs.
    const Result again = d.ilp("sensors " + d.scene_goal() + " --out " + d.path + "/goal.json");
    CHECK(again.status == 1);
    CHECK(has(slurp(d.path + "/goal.json"), "regions"));
}

TEST_CASE("cli: ilp contributions reports the matrix, and estimator errors exit 1") {
    CliDir d;
    Result r = d.ilp("contributions " + d.scene_goal() + " --candidates 500 --min-distance-goal 0.3");
    REQUIRE(r.status == 0);
    CHECK(has(r.out, "x 50 sensors (N_L x N_s)"));
    CHECK(has(r.out, "nonzeros"));
    CHECK(has(r.out, "sparsity"));
    CHECK(has(r.out, "M light-sensor pairs/s"));
    CHECK(has(r.out, "M rays/s"));
    CHECK(has(r.err, "contributions"));  // the progress bar goes to stderr

    r = d.ilp("contributions " + d.scene_goal() + " --estimator nope");
    CHECK(r.status == 1);
    CHECK(has(r.err, "no usable estimator plugin named 'nope'"));
    CHECK(has(r.err, "direct"));
    r = d.ilp("contributions " + d.scene_goal() + " --estimator-option bounces=2");
    CHECK(r.status == 1);
    CHECK(has(r.err, "unknown option 'bounces'"));
    r = d.ilp("contributions " + d.scene_goal() + " --memory-budget 0.0000001");
    CHECK(r.status == 1);
    CHECK(has(r.err, "GiB"));
}
