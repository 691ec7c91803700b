// Hostile outputs and options, round two (issue #18): --out onto any input the run read (MTL
// libraries, plugin files), onto a FIFO or device, into a folder that cannot be written; a
// render folder written as one unit (never two runs mixed, never a user's files deleted, the
// design inside it kept); negative counts, negative --box numbers, --lights beyond the
// candidates, --memory-budget beyond size_t; options recorded in the design and honoured by
// `ilp render`; a plugin whose values overflow the fluxes; MTL typos; OpenMesh chatter; NUL bytes.
#include <doctest/doctest.h>

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <string>
#include <vector>

#include "hostile/hostile_support.hpp"

using namespace ilp::hostile;

namespace {

const std::string kQuick = " --candidates 300 --sensors 20 --min-distance-goal 0.3 --sweeps 1";
// Pictures of a solve --render at thumbnail size: these tests check the folder, not the pictures.
const std::string kThumbs = " --render-size 32x24 --render-plan-width 32";
const std::string kFixtures = std::string(" --plugin-path ") + ILP_TEST_PLUGIN_DIR;

}  // namespace

TEST_CASE("hostile: --out never replaces a material library or a plugin file the run read") {
    Room d;
    const std::string mtl = slurp(d.file("room.mtl"));
    CliResult r = run_cli(d.path, "solve " + d.sg() + kQuick + " --out room.mtl");
    CHECK(r.status == 1);
    CHECK(has(r.err, "room.mtl: refusing to overwrite an input file with an output"));
    CHECK(!has(r.err, "candidates (cell"));  // before the matrix
    r = run_cli(d.path, "sensors " + d.sg() + " --out room.mtl");
    CHECK(r.status == 1);
    CHECK(has(r.err, "room.mtl: refusing to overwrite an input file with an output"));
    CHECK(slurp(d.file("room.mtl")) == mtl);
    // A plugin file found through --plugin-path is an input too.
    fs::copy_file(std::string(ILP_TEST_PLUGIN_DIR) + "/nan_output.so", d.file("nan_output.so"));
    const std::string plugin = slurp(d.file("nan_output.so"));
    r = run_cli(d.path, "solve " + d.sg() + kQuick + " --plugin-path nan_output.so --out nan_output.so");
    CHECK(r.status == 1);
    CHECK(has(r.err, "nan_output.so: refusing to overwrite an input file with an output"));
    CHECK(slurp(d.file("nan_output.so")) == plugin);
}

TEST_CASE("hostile: --out onto a FIFO or device is refused, the node kept") {
    Room d;
    REQUIRE(::mkfifo(d.file("pipe").c_str(), 0600) == 0);
    CliResult r = run_cli(d.path, "solve " + d.sg() + kQuick + " --out pipe");
    CHECK(r.status == 1);
    CHECK(has(r.err, "pipe: output path exists and is not a regular file (a device, FIFO or socket); refusing to replace it"));
    struct stat st {};
    REQUIRE(::lstat(d.file("pipe").c_str(), &st) == 0);
    CHECK(S_ISFIFO(st.st_mode));
    // /dev/null as root was replaced by a regular file; as anyone it is refused before the work.
    r = run_cli(d.path, "sensors " + d.sg() + " --out /dev/null");
    CHECK(r.status == 1);
    CHECK(has(r.err, "/dev/null: output path exists and is not a regular file"));
    REQUIRE(::stat("/dev/null", &st) == 0);
    CHECK(S_ISCHR(st.st_mode));
}

TEST_CASE("hostile: an unwritable output folder is found before the solve") {
    Room d;
    fs::create_directories(d.file("ro"));
    // Root ignores permissions: as root the run is made as the unprivileged user 65534.
    const bool root = ::geteuid() == 0;
    if (root) fs::permissions(d.path, fs::perms::all);
    for (const char* f : {"room.obj", "room.mtl", "goal.json"})
        fs::permissions(d.file(f), fs::perms::owner_read | fs::perms::group_read | fs::perms::others_read);
    fs::permissions(d.file("ro"), fs::perms::owner_read | fs::perms::owner_exec | fs::perms::group_read |
                                      fs::perms::group_exec | fs::perms::others_read | fs::perms::others_exec);
    const std::string cmd = "cd '" + d.path + "' && env -u ILP_PLUGIN_PATH " + std::string(ILP_CLI_PATH) + " solve " +
                            d.sg() + kQuick + " --out ro/result.json 2> '" + d.path + "/err.txt'";
    int status = -1;
    const pid_t pid = ::fork();
    REQUIRE(pid >= 0);
    if (pid == 0) {
        if (root && (::setgid(65534) != 0 || ::setuid(65534) != 0)) ::_exit(99);
        ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
        ::_exit(98);
    }
    REQUIRE(::waitpid(pid, &status, 0) == pid);
    fs::permissions(d.file("ro"), fs::perms::owner_all);
    REQUIRE(WIFEXITED(status));
    CHECK(WEXITSTATUS(status) == 1);
    const std::string err = slurp(d.file("err.txt"));
    CHECK(has(err, "ro/result.json: cannot write into the output folder: Permission denied"));
    CHECK(!has(err, "candidates (cell"));  // before the work, not after it
    CHECK(!fs::exists(d.file("ro/result.json")));
}

TEST_CASE("hostile: a render folder is written as one unit and never mixes two runs") {
    Room d;
    // --out inside the render folder: the design is one of the run's files, kept by the render.
    CliResult r = run_cli(d.path, "solve " + d.sg() + kQuick + kThumbs + " --out R/result.json --render R");
    REQUIRE(r.status == 0);
    CHECK(fs::exists(d.file("R/result.json")));
    CHECK(fs::exists(d.file("R/report.json")));
    CHECK(fs::exists(d.file("R/.ilp-output")));
    CHECK(slurp(d.file("R/result.json")).find("\"format\": \"ilp-design\"") != std::string::npos);
    // --out onto a file the render writes itself: refused before the work (the design was
    // replaced by the render's report while stdout said "wrote R/report.json").
    r = run_cli(d.path, "solve " + d.sg() + kQuick + " --out R/report.json --render R");
    CHECK(r.status == 1);
    CHECK(has(r.err, "R/report.json: is a file the render writes itself; write the design under another name"));
    CHECK(!has(r.err, "candidates (cell"));
    // --out in a subfolder of the render folder, or the folder itself: usage errors.
    r = run_cli(d.path, "solve " + d.sg() + kQuick + " --out R/sub/r.json --render R");
    CHECK(r.status == 2);
    CHECK(has(r.err, "--out R/sub/r.json lies in a subfolder of the --render folder R"));
    r = run_cli(d.path, "solve " + d.sg() + kQuick + " --out R --render R");
    CHECK(r.status == 2);
    CHECK(has(r.err, "--out R names the --render folder itself: give the design a file name, e.g. R/result.json"));
    // A failed render (the estimator returns NaN) leaves the previous folder exactly as it was,
    // and no staging folder behind.
    const std::string design = slurp(d.file("R/result.json")), report = slurp(d.file("R/report.json"));
    r = run_cli(d.path, "render " + d.sg() + " --design R/result.json --out R" + kFixtures + " --estimator test_nan");
    CHECK(r.status == 1);
    CHECK(has(r.err, "holds R/result.json, an input of this run"));
    fs::copy_file(d.file("R/result.json"), d.file("design.json"));
    r = run_cli(d.path, "render " + d.sg() + " --design design.json --out R" + kFixtures + " --estimator test_nan");
    CHECK(r.status == 1);
    CHECK(has(r.err, "estimator test_nan: returned"));
    CHECK(slurp(d.file("R/result.json")) == design);
    CHECK(slurp(d.file("R/report.json")) == report);
    std::vector<std::string> expected = {"R", "design.json", "goal.json", "room.mtl", "room.obj"};
    CHECK(d.entries() == expected);
    // A successful render replaces the whole folder: the old run's design is gone, not mixed in.
    r = run_cli(d.path, "render " + d.sg() + " --design design.json --out R --size 32x24 --plan-width 32");
    REQUIRE(r.status == 0);
    CHECK(!fs::exists(d.file("R/result.json")));
    CHECK(fs::exists(d.file("R/result.png")));
    CHECK(d.entries() == expected);
}

TEST_CASE("hostile: a render never deletes a folder it did not write, and cleans up after killed runs") {
    Room d;
    fs::create_directories(d.file("mine"));
    d.write("mine/notes.txt", "my notes\n");
    CliResult r = run_cli(d.path, "solve " + d.sg() + kQuick + kThumbs + " --render mine");
    CHECK(r.status == 1);
    CHECK(has(r.err, "mine: the folder holds files that no ilp run wrote (it has no .ilp-output marker)"));
    CHECK(!has(r.err, "candidates (cell"));
    CHECK(slurp(d.file("mine/notes.txt")) == "my notes\n");
    // A folder holding an input is refused too (replacing it would delete the scene).
    r = run_cli(d.path, "solve " + d.sg() + kQuick + kThumbs + " --render .");
    CHECK(r.status == 1);
    CHECK(has(r.err, "an input of this run; the output folder is replaced as a whole"));
    // The current folder itself (empty or not) is never replaced under the user's shell.
    fs::create_directories(d.file("empty"));
    r = run_cli(d.file("empty"), "solve --scene ../room.obj --goal ../goal.json" + kQuick + kThumbs + " --render .");
    CHECK(r.status == 1);
    CHECK(has(r.err, ".: is the current folder or holds it"));
    fs::remove(d.file("empty"));
    // Leftovers of a killed run (a process id that no longer runs) are removed by the next run.
    fs::create_directories(d.file(".R.ilp-staging.999999999.abcdef"));
    d.write(".r.json.tmp.999999999.abcdef", "half a design");
    r = run_cli(d.path, "solve " + d.sg() + kQuick + kThumbs + " --render R --out r.json");
    REQUIRE(r.status == 0);
    std::vector<std::string> expected = {"R", "goal.json", "mine", "r.json", "room.mtl", "room.obj"};
    CHECK(d.entries() == expected);
    // A file added to a previous run's folder is not deleted with it.
    d.write("R/notes.txt", "added later\n");
    r = run_cli(d.path, "solve " + d.sg() + kQuick + kThumbs + " --render R");
    CHECK(r.status == 1);
    CHECK(has(r.err, "R: holds 'notes.txt', which no ilp run wrote there"));
    CHECK(slurp(d.file("R/notes.txt")) == "added later\n");
    fs::remove(d.file("R/notes.txt"));
    // A folder whose parents do not exist yet is created with them, as before.
    r = run_cli(d.path, "render " + d.sg() + " --design r.json --out new/deeper/R --size 32x24 --plan-width 32");
    CHECK(r.status == 0);
    CHECK(fs::exists(d.file("new/deeper/R/report.json")));
    CHECK(fs::exists(d.file("new/deeper/R/.ilp-output")));
}

TEST_CASE("hostile: negative counts are usage errors, not huge numbers") {
    Room d;
    for (const char* option : {"--candidates -5", "--seed -1", "--max-lights -1", "--iterations -1",
                               "--mutation-candidates -1", "--lights -1", "--threads -1", "--patience -2",
                               "--sweeps -1", "--lights 2.5"}) {
        CAPTURE(option);
        const CliResult r = run_cli(d.path, "solve " + d.sg() + " " + option);
        CHECK(r.status == 2);
        const std::string name = std::string(option).substr(0, std::string(option).find(' '));
        CHECK(has(r.err, "for option '" + name + "' must be a whole number >= 0"));
    }
    CliResult r = run_cli(d.path, "contributions " + d.sg() + " --block-lights -1");
    CHECK(r.status == 2);
    CHECK(has(r.err, "for option '--block-lights' must be a whole number >= 0"));
    // -1 means "as the goal file says"; anything below was ignored silently.
    r = run_cli(d.path, "sensors " + d.sg() + " --sensor-seed -5");
    CHECK(r.status == 2);
    CHECK(has(r.err, "--sensor-seed must be >= 0 (or -1: as the goal file says)"));
    // --threads -1 ended in "internal error: std::bad_alloc", exit 3; huge counts run for days.
    const struct {
        const char* option;
        const char* says;
    } bounds[] = {{"--threads 100000", "--threads must lie in 0 .. 1024"},
                  {"--iterations 1000000000", "--iterations must lie in 0 .. 1000000"},
                  {"--sweeps 1000000000", "--sweeps must lie in 0 .. 1000"}};
    for (const auto& b : bounds) {
        CAPTURE(b.option);
        r = run_cli(d.path, "solve " + d.sg() + " " + b.option);
        CHECK(r.status == 2);
        CHECK(has(r.err, b.says));
    }
}

TEST_CASE("hostile: --box takes negative numbers in the natural spelling") {
    Room d;
    // "unrecognised option '-32'" before; the box here is the room's, shifted to negative x.
    d.write("shifted.obj", "mtllib room.mtl\n"
                           "v -4 0 0\nv 0 0 0\nv 0 0 4\nv -4 0 4\nv -4 3 0\nv 0 3 0\nv 0 3 4\nv -4 3 4\n"
                           "g floor\nusemtl floor\nf 1 4 3 2\ng ceiling\nusemtl white\nf 5 6 7 8\n"
                           "g walls\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n");
    CliResult r = run_cli(d.path, "solve --scene shifted.obj --goal goal.json" + kQuick + " --box -3.5 1 0.5 -0.5 2.9 3.5 --out r.json");
    CHECK(r.status == 0);
    CHECK(has(slurp(d.file("r.json")), "\"box\": \"-3.5 1 0.5 -0.5 2.9000001 3.5\""));
    r = run_cli(d.path, "solve --scene shifted.obj --goal goal.json" + kQuick + " --box -3.5 1 0.5 -0.5");
    CHECK(r.status == 2);
    CHECK(has(r.err, "--box needs 6 numbers"));
}

TEST_CASE("hostile: --lights beyond the candidates and --memory-budget beyond size_t") {
    Room d;
    // Refused only after 180 s before: now right after the candidates, before the matrix.
    CliResult r = run_cli(d.path, "solve " + d.sg() + kQuick + " --lights 100000");
    CHECK(r.status == 2);
    CHECK(has(r.err, "--lights 100000 exceeds the "));
    CHECK(has(r.err, " candidate positions"));
    CHECK(!has(r.err, "contributions:"));
    // 1e300 GiB was reported as "a budget of 0 GiB": now it is no limit.
    r = run_cli(d.path, "solve " + d.sg() + kQuick + " --memory-budget 1e300 --lights 2");
    CHECK(r.status == 0);
    CHECK(!has(r.err, "over the memory budget"));
}

TEST_CASE("hostile: the design records every option that changes it, and ilp render honours them") {
    Room d;
    CliResult r = run_cli(d.path, "solve " + d.sg() + kQuick + " --scale 0.5 --up y --lights 2 --out r.json");
    REQUIRE(r.status == 0);
    const std::string design = slurp(d.file("r.json"));
    for (const char* key : {"\"scale\": \"0.5\"", "\"up\": \"y\"", "\"estimator\": \"direct\"", "\"estimator_options\": \"\"",
                            "\"candidates\": \"300\"", "\"sensors\": \"20\"", "\"min_distance_goal\": \"0.300000012\"",
                            "\"min_distance_geometry\"", "\"near_geometry\""}) {
        CAPTURE(key);
        CHECK(has(design, key));
    }
    // Rendering at another scale reported 645.54 % with exit 0; now it is refused...
    r = run_cli(d.path, "render " + d.sg() + " --design r.json --out R --scale 1");
    CHECK(r.status == 2);
    CHECK(has(r.err, "--scale 1 differs from the scale 0.5 the design r.json was solved with"));
    CHECK(!fs::exists(d.file("R")));
    r = run_cli(d.path, "render " + d.sg() + " --design r.json --out R --up z");
    CHECK(r.status == 2);
    CHECK(has(r.err, "--up z differs from the up axis 'y'"));
    // Another scene file than the solve's is rendered, with a warning.
    fs::copy_file(d.file("room.obj"), d.file("other.obj"));
    r = run_cli(d.path, "render --scene other.obj --goal goal.json --design r.json --out R2 --size 32x24 --plan-width 32");
    CHECK(r.status == 0);
    CHECK(has(r.err, "warning: the design r.json was solved for the scene room.obj; rendering it with other.obj"));
    // A camera far outside the scene asserted inside Embree (SIGABRT): a usage error now.
    r = run_cli(d.path, "render " + d.sg() + " --design r.json --out R3 --camera 1e30,1,1,0,0,0,60");
    CHECK(r.status == 2);
    CHECK(has(r.err, "--camera: field 1 (1e+30) lies beyond +-1e18 scene units"));
    CHECK(!fs::exists(d.file("R3")));
    // ...and without --scale the recorded one is used: the report's error is the solve's.
    r = run_cli(d.path, "render " + d.sg() + " --design r.json --out R --size 32x24 --plan-width 32");
    REQUIRE(r.status == 0);
    const std::string report = slurp(d.file("R/report.json"));
    const size_t at = report.find("\"error_percent\": ");
    REQUIRE(at != std::string::npos);
    CHECK(std::stod(report.substr(at + 17)) < 100.0);
}

TEST_CASE("hostile: a plugin whose values overflow the fluxes gives an error, never null in the design") {
    Room d;
    // Valid denormals (1e-44) make the fluxes inf: the design said 10,204 nulls with exit 0.
    const CliResult r = run_cli(d.path, "solve " + d.sg() + kQuick + kFixtures +
                                            " --estimator test_misbehaving --estimator-option mode=tiny --out r.json");
    CHECK(r.status == 1);
    CHECK(has(r.err, "ilp solve: error: design: "));
    CHECK(has(r.err, "is +inf, not a finite number: the computation overflowed single precision"));
    CHECK(!fs::exists(d.file("r.json")));
}

TEST_CASE("hostile: a hand-made design cannot bring in non-finite or absurd lights") {
    Room d;
    const std::string head = "{\"format\": \"ilp-design\", \"version\": 1, \"error_percent\": 1, \"lights\": [";
    d.write("inf.json", head + "{\"position\": [1, 1, 1], \"flux\": [1e39, 1, 1]}]}");
    d.write("far.json", head + "{\"position\": [1e30, 1, 1], \"flux\": [1, 1, 1]}]}");
    d.write("dup.json", head + "{\"position\": [1, 1, 1], \"flux\": [1, 1, 1], \"flux\": [2, 2, 2]}]}");
    struct Case {
        std::string design, says;
    };
    const Case cases[] = {
        {"inf.json", "inf.json: field 'lights[0].flux': expected fluxes in 0 .. 1e15"},
        {"far.json", "far.json: field 'lights[0].position': expected finite coordinates within +-1e18 scene units"},
        {"dup.json", "dup.json:1: lights[0].flux: duplicate key"},
    };
    for (const Case& c : cases) {
        CAPTURE(c.design);
        const CliResult r = run_cli(d.path, "render " + d.sg() + " --design " + c.design + " --out R");
        CHECK(r.status == 1);
        CHECK(has(r.err, "ilp render: error: " + c.says));
        CHECK(!fs::exists(d.file("R")));
    }
}

TEST_CASE("hostile: MTL typos are warned about with file:line") {
    Room d;
    d.write("room.mtl", "newmtl floor\nkd 0.1 0.1 0.1\nnewmtl white\nKd0.1\nNs 10\nmap_Kd x.png\n");
    const CliResult r = run_cli(d.path, "sensors " + d.sg());
    CHECK(r.status == 0);
    CHECK(has(r.err, "warning: room.mtl:2: unknown MTL statement 'kd' ignored (did you mean 'Kd'?); material 'floor' keeps its albedo"));
    CHECK(has(r.err, "warning: room.mtl:4: unknown MTL statement 'Kd0.1' ignored (did you mean 'Kd 0.1'?)"));
    CHECK(!has(r.err, "'Ns'"));
    CHECK(!has(r.err, "'map_Kd'"));
    // A file that is no MTL at all gives a few lines and a count, not a line per line.
    std::string junk;
    for (int i = 0; i < 1000; ++i) junk += "v 0 0 0\n";
    d.write("room.mtl", junk);
    const CliResult j = run_cli(d.path, "sensors " + d.sg());
    CHECK(j.status == 0);
    CHECK(has(j.err, "room.mtl: 995 more unknown MTL statements ignored (is it an MTL file?)"));
    CHECK(std::count(j.err.begin(), j.err.end(), '\n') < 12);
    // A material library that is a FIFO is not read (it would block), and the warning says why.
    fs::remove(d.file("room.mtl"));
    REQUIRE(::mkfifo(d.file("room.mtl").c_str(), 0600) == 0);
    const CliResult f = run_cli(d.path, "sensors " + d.sg());
    CHECK(f.status == 0);
    CHECK(has(f.err, "room.obj: material library 'room.mtl' is not a readable plain file (a folder, FIFO or device?); its "
                     "materials get albedo 0.8"));
}

TEST_CASE("hostile: messages show control bytes instead of being cut, and OpenMesh stays quiet") {
    Room d;
    d.write("nul.json", std::string("{\"regions\": [{\"group\": \"fl\\u0000oor\", \"target\": 1}]}"));
    CliResult r = run_cli(d.path, "sensors --scene room.obj --goal nul.json");
    CHECK(r.status == 1);
    CHECK(has(r.err, "unknown group 'fl\\x00oor'"));
    CHECK(has(r.err, "room.obj has 3 groups"));  // the message goes on past the NUL
    // OpenMesh printed "1The reader encountered invalid faces…" as the first line.
    d.write("range.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                         "element face 2\nproperty list uchar int vertex_indices\nend_header\n"
                         "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 1 7\n");
    r = run_cli(d.path, "sensors --scene range.ply --goal goal.json");
    CHECK(r.status == 1);
    CHECK(r.err.rfind("ilp sensors: error: range.ply: 1 of 2 faces could not be read", 0) == 0);
}

TEST_CASE("hostile: running out of memory is an error of the run (exit 1), not an internal error") {
    if (ilp_test_paths::programs_sanitized()) {
        MESSAGE("AddressSanitizer build: an address-space limit would stop the sanitizer itself; skipped");
        return;
    }
    Room d;
    // 10 M sensors need about 0.5 GB; the address space is limited to 400 MB. (--threads -1 used
    // to end in "internal error: std::bad_alloc", exit 3.)
    const std::string cmd = "cd '" + d.path + "' && ulimit -v 400000 && " + std::string(ILP_CLI_PATH) +
                            " sensors " + d.sg() + " --sensors 10000000 > out.txt 2> err.txt";
    const int rc = std::system(cmd.c_str());
    REQUIRE(WIFEXITED(rc));
    CHECK(WEXITSTATUS(rc) == 1);
    const std::string err = slurp(d.file("err.txt"));
    CHECK(has(err, "ilp sensors: error: out of memory: the scene, goal and options ask for more than this machine allows"));
    CHECK(!has(err, "internal error"));
}
