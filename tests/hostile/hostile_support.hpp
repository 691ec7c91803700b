// Shared helpers of the hostile-input tests: a private temporary folder, file writers, the
// message of the ilp::Error a call throws, running the CLI with captured streams.
#pragma once
#include <doctest/doctest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "ilp/error.hpp"
#include "support/temp_dir.hpp"
#include "ilp/goal.hpp"

namespace ilp::hostile {

namespace fs = std::filesystem;

// A fresh folder per use (tests may run in parallel processes), removed afterwards.
struct TempDir : ilp::test::TempDir {
    TempDir() : ilp::test::TempDir("ilp_hostile") {}

    std::string write(const std::string& name, const std::string& contents) const {
        std::string p = path + "/" + name;
        std::ofstream f(p, std::ios::binary);
        f << contents;
        REQUIRE(f.good());
        return p;
    }
    std::string file(const std::string& name) const { return path + "/" + name; }
    // Every entry of the folder, for "nothing else was left behind" checks.
    std::vector<std::string> entries() const {
        std::vector<std::string> out;
        for (const auto& e : fs::directory_iterator(path)) out.push_back(e.path().filename().string());
        std::sort(out.begin(), out.end());
        return out;
    }
};

using ilp::test::has;
using ilp::test::slurp;

// The message of the ilp::Error that f throws; fails the test when it throws nothing or
// something that is not an ilp::Error (a std::length_error from an absurd size, say).
inline std::string hostile_error(const std::function<void()>& f) {
    try {
        f();
    } catch (const ilp::Error& e) {
        return e.what();
    } catch (const std::exception& e) {
        FAIL_CHECK("threw a non-ilp exception: " << e.what());
        return std::string("<non-ilp exception> ") + e.what();
    }
    FAIL_CHECK("no error was thrown");
    return "<no error>";
}

struct CliResult {
    int status = -1;
    std::string out, err;
};

// Runs `ilp <args>` from `dir` with a clean plugin environment, capturing both streams outside
// `dir` (so that checks of what the command wrote see only its own files).
inline CliResult run_cli(const std::string& dir, const std::string& args) {
    static int counter = 0;
    const std::string base = fs::temp_directory_path().string() + "/ilp_hostile_cli." + std::to_string(::getpid()) +
                             "." + std::to_string(counter++);
    const std::string out = base + ".out", err = base + ".err";
    const std::string cmd = "cd '" + dir + "' && env -u ILP_PLUGIN_PATH " + std::string(ILP_CLI_PATH) + " " + args +
                            " >" + out + " 2>" + err;
    CliResult r;
    const int rc = std::system(cmd.c_str());
    r.status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
    r.out = slurp(out);
    r.err = slurp(err);
    std::remove(out.c_str());
    std::remove(err.c_str());
    return r;
}

// A closed 4 x 3 x 4 box room: floor (group "floor", material "floor") and ceiling, with an MTL.
inline void write_room(const TempDir& d) {
    d.write("room.mtl", "newmtl floor\nKd 0.5 0.5 0.5\nnewmtl white\nKd 0.8 0.8 0.8\n");
    d.write("room.obj",
            "mtllib room.mtl\n"
            "v 0 0 0\nv 4 0 0\nv 4 0 4\nv 0 0 4\nv 0 3 0\nv 4 3 0\nv 4 3 4\nv 0 3 4\n"
            "g floor\nusemtl floor\nf 1 4 3 2\n"
            "g ceiling\nusemtl white\nf 5 6 7 8\n"
            "g walls\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n");
    d.write("goal.json", R"({"type": "regions", "unit": "lx", "sensors": 40, "seed": 3,
        "regions": [{"name": "floor", "group": "floor", "facing": "up", "target": 100}]})");
}

// A fresh temporary folder holding the small room of write_room(); sg() names its files.
struct Room : TempDir {
    Room() { write_room(*this); }
    std::string sg() const { return "--scene room.obj --goal goal.json"; }
};

// The message of Goal::parse on `text` (as file g.json), or "" when it parses.
inline std::string parse_error(const std::string& text) {
    return hostile_error([&] { ilp::Goal::parse(text, "g.json"); });
}

}  // namespace ilp::hostile
