// Output safety: every result goes through write_file_atomic (temporary file beside the target,
// then rename). When a write fails — the file system refuses the bytes, the folder is missing,
// the serialiser throws — the previous output is intact and no temporary file is left; an
// output path that names an input (by any spelling) is refused and the input is unchanged.
#include <doctest/doctest.h>

#include <signal.h>
#include <sys/resource.h>

#include <string>
#include <vector>

#include "hostile/hostile_support.hpp"
#include "ilp/design.hpp"
#include "ilp/output.hpp"

using namespace ilp::hostile;

namespace {

// Lowers the file-size limit for the scope, so that write() fails with EFBIG even as root (a
// read-only folder does not stop root). SIGXFSZ would kill the process instead; ignore it.
struct FileSizeLimit {
    rlimit saved{};
    void (*saved_handler)(int) = nullptr;
    explicit FileSizeLimit(rlim_t bytes) {
        REQUIRE(getrlimit(RLIMIT_FSIZE, &saved) == 0);
        saved_handler = signal(SIGXFSZ, SIG_IGN);
        rlimit l = saved;
        l.rlim_cur = bytes;
        REQUIRE(setrlimit(RLIMIT_FSIZE, &l) == 0);
    }
    ~FileSizeLimit() {
        setrlimit(RLIMIT_FSIZE, &saved);
        signal(SIGXFSZ, saved_handler);
    }
};

ilp::LightDesign small_design() {
    ilp::LightDesign d;
    d.lights.push_back({{1, 2, 3}, ilp::Rgb(100, 200, 300), 7});
    d.error = 4.5;
    d.goal_unit = "lx";
    d.flux_unit = "lm";
    d.estimator = "direct";
    return d;
}

}  // namespace

TEST_CASE("hostile: a write the file system refuses leaves the old output and no temporary") {
    TempDir d;
    const std::string path = d.write("result.json", "old result\n");
    const std::string big(64 * 1024, 'x');
    std::string e;
    {
        FileSizeLimit limit(4096);
        e = hostile_error([&] { ilp::write_file_atomic(path, big); });
    }
    CHECK(has(e, path + ": write failed: File too large"));
    CHECK(slurp(path) == "old result\n");
    CHECK(d.entries() == std::vector<std::string>{"result.json"});
    // The same through the design writer.
    {
        FileSizeLimit limit(64);
        e = hostile_error([&] { ilp::write_design_json(path, small_design()); });
    }
    CHECK(has(e, path + ": write failed: File too large"));
    CHECK(slurp(path) == "old result\n");
    CHECK(d.entries() == std::vector<std::string>{"result.json"});
    // And it succeeds, replacing the file whole, once the file system allows it.
    ilp::write_design_json(path, small_design());
    CHECK(ilp::read_design_json(path).lights.size() == 1);
    CHECK(d.entries() == std::vector<std::string>{"result.json"});
}

TEST_CASE("hostile: output paths that cannot be written are named, nothing is created") {
    TempDir d;
    fs::create_directories(d.file("folder"));
    CHECK(has(hostile_error([&] { ilp::write_file_atomic(d.file("folder"), "x"); }), "folder: output path is a directory"));
    CHECK(has(hostile_error([&] { ilp::write_file_atomic(d.file("missing/out.json"), "x"); }),
              "missing/out.json: output folder does not exist"));
    d.write("plain", "a file\n");
    CHECK(has(hostile_error([&] { ilp::write_file_atomic(d.file("plain/out.json"), "x"); }),
              "plain/out.json: output folder does not exist"));
    CHECK(has(hostile_error([&] { ilp::write_file_atomic("", "x"); }), "output path is empty"));
    CHECK(slurp(d.file("plain")) == "a file\n");
    CHECK(d.entries() == (std::vector<std::string>{"folder", "plain"}));
    CHECK(fs::is_empty(d.file("folder")));
}

TEST_CASE("hostile: an output naming an input is refused by any spelling, the input unchanged") {
    TempDir d;
    const std::string input = d.write("scene.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    fs::create_directories(d.file("sub"));
    fs::create_symlink(input, d.file("alias.obj"));
    fs::create_hard_link(input, d.file("hard.obj"));
    const std::vector<std::string> inputs = {input};
    for (const std::string& out : {input, d.file("./scene.obj"), d.file("sub/../scene.obj"), d.file("alias.obj"),
                                   d.file("hard.obj")}) {
        CAPTURE(out);
        CHECK(has(hostile_error([&] { ilp::write_design_json(out, small_design(), inputs); }),
                  "refusing to overwrite an input file with an output"));
    }
    CHECK(slurp(input) == "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    CHECK(fs::is_symlink(d.file("alias.obj")));
    CHECK(d.entries() == (std::vector<std::string>{"alias.obj", "hard.obj", "scene.obj", "sub"}));
}

TEST_CASE("hostile: a serialiser that throws leaves the old output and no temporary") {
    TempDir d;
    const std::string path = d.write("result.json", "old result\n");
    // Names reach the design from the command line and the plugin (a scene path in Latin-1,
    // say); JSON needs UTF-8, so the serialiser throws before a byte is written.
    ilp::LightDesign bad = small_design();
    bad.options.emplace_back("scene", "/data/r\xe9sidence.obj");
    bool threw = false;
    try {
        ilp::write_design_json(path, bad);
    } catch (const std::exception&) {
        threw = true;
    }
    CHECK(threw);
    CHECK(slurp(path) == "old result\n");
    CHECK(d.entries() == std::vector<std::string>{"result.json"});
}

TEST_CASE("hostile: a non-UTF-8 name in a design is refused as an ilp::Error naming the field") {
    TempDir d;
    ilp::LightDesign bad = small_design();
    bad.options.emplace_back("scene", "/data/r\xe9sidence.obj");
    CHECK(has(hostile_error([&] { ilp::write_design_json(d.file("r.json"), bad); }),
              "design: options.scene is not valid UTF-8 (byte 0xE9 at offset 7)"));
    CHECK(d.entries().empty());
    // Valid multi-byte UTF-8 passes through; overlong and surrogate encodings do not.
    ilp::LightDesign good = small_design();
    good.options.emplace_back("scene", "/data/r\xc3\xa9sidence \xe2\x82\xac \xf0\x9f\x92\xa1.obj");
    ilp::write_design_json(d.file("ok.json"), good);
    CHECK(has(slurp(d.file("ok.json")), "/data/r\xc3\xa9sidence"));
    for (const char* s : {"\xc0\xaf", "\xed\xa0\x80", "\xf4\x90\x80\x80", "abc\xe2\x82"}) {
        ilp::LightDesign b2 = small_design();
        b2.method = s;
        CHECK(has(hostile_error([&] { ilp::design_to_json(b2); }), "design: method is not valid UTF-8"));
    }
}
