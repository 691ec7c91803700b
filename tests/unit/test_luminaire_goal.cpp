// "luminaires" in goal files: every field parsed (paths relative to the goal file, defaults from
// the photometric file), ground-truth lights naming a fixture, and errors naming the field.
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include "ilp/error.hpp"
#include "ilp/goal.hpp"
#include "test_strings.hpp"

using namespace ilp;

namespace {

namespace fs = std::filesystem;

// A fresh folder holding a copy of the demo's downlight.ies and spot30.ldt.
fs::path lum_goal_folder() {
    const fs::path dir = fs::temp_directory_path() / ("ilp-lum-goal-" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir / "photometry");
    const fs::path demo = fs::path(ILP_SOURCE_DIR) / "demo";
    fs::copy_file(demo / "downlight.ies", dir / "photometry" / "downlight.ies");
    fs::copy_file(demo / "spot30.ldt", dir / "photometry" / "spot30.ldt");
    return dir;
}

Goal lum_load(const fs::path& dir, const std::string& text) {
    const fs::path p = dir / "goal.json";
    std::ofstream(p) << text;
    return Goal::load(p.string());
}

std::string lum_error(const fs::path& dir, const std::string& text) {
    try {
        lum_load(dir, text);
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

const char* const kLumRegions = R"("regions": [{"material": "floor", "target": 300}])";

}  // namespace

TEST_CASE("luminaire goal: every field, defaults from the file, paths beside the goal") {
    const fs::path dir = lum_goal_folder();
    const Goal g = lum_load(dir, std::string(R"({"unit": "lx", "luminaires": [
        {"name": "downlight", "photometry": "photometry/downlight.ies",
         "mount": {"material": "ceiling", "facing": "down", "offset": 0.02}},
        {"name": "spot", "photometry": "photometry/spot30.ldt", "flux_max": 700, "flux_min": 100, "watts": 8,
         "aim": [0, -2, 0], "max_count": 4}], )") + kLumRegions + "}");
    REQUIRE(g.luminaires.size() == 2);
    const Luminaire& d = g.luminaires[0];
    CHECK(d.name == "downlight");
    CHECK(fs::equivalent(d.photometry_path, dir / "photometry" / "downlight.ies"));
    CHECK(d.flux_max == doctest::Approx(d.photometry.flux));       // default: the file's flux
    CHECK(d.photometry.flux == doctest::Approx(1200).epsilon(0.01));  // what the demo file rates
    CHECK(d.watts == doctest::Approx(d.photometry.input_watts));   // default: the file's watts
    CHECK(d.aim == AimRule::Down);
    REQUIRE(d.mount.has_value());
    CHECK(d.mount->materials == std::vector<std::string>{"ceiling"});
    CHECK(d.mount->facing == "down");
    CHECK(d.mount_offset == doctest::Approx(0.02f));
    CHECK(d.max_count == 0);
    const Luminaire& s = g.luminaires[1];
    CHECK(s.flux_max == 700);
    CHECK(s.flux_min == 100);
    CHECK(s.watts == 8);
    CHECK(s.aim == AimRule::Vector);
    CHECK(s.aim_vector.y == doctest::Approx(-1.0f));  // normalised
    CHECK(s.max_count == 4);
    CHECK_FALSE(s.mount.has_value());
    CHECK(luminaire_aim(d, Vec3(0, 0, 1)).z == doctest::Approx(-1.0f));  // down is -up
    fs::remove_all(dir);
}

TEST_CASE("luminaire goal: ground-truth lights name their fixture and may be aimed") {
    const fs::path dir = lum_goal_folder();
    const Goal g = lum_load(dir, R"({"type": "ground_truth", "luminaires": [
        {"name": "downlight", "photometry": "photometry/downlight.ies", "flux_max": 1000}],
        "lights": [{"position": [1, 2, 3], "flux": 900, "luminaire": "downlight"},
                   {"position": [2, 2, 3], "flux": 500, "luminaire": "downlight", "aim": [1, -1, 0]},
                   {"position": [3, 2, 3], "flux": 5000}]})");
    REQUIRE(g.lights.size() == 3);
    CHECK(g.lights[0].luminaire == 0);
    CHECK_FALSE(g.lights[0].aim.has_value());
    REQUIRE(g.lights[1].aim.has_value());
    CHECK(g.lights[1].aim->x == doctest::Approx(std::sqrt(0.5f)));
    CHECK(g.lights[2].luminaire == -1);  // an isotropic point, unbounded as before
    fs::remove_all(dir);
}

TEST_CASE("luminaire goal: mistakes are refused naming the field") {
    const fs::path dir = lum_goal_folder();
    const std::string r = kLumRegions;
    auto goal = [&](const std::string& luminaire) {
        return R"({"luminaires": [)" + luminaire + "], " + r + "}";
    };
    CHECK(ilp_test_strings::contains(lum_error(dir, goal(R"({"photometry": "photometry/downlight.ies"})")), "luminaires[0]: missing \"name\""));
    CHECK(ilp_test_strings::contains(lum_error(dir, goal(R"({"name": "a"})")), "luminaires[0]: missing \"photometry\""));
    CHECK(ilp_test_strings::contains(lum_error(dir, goal(R"({"name": "a", "photometry": "nope.ies"})")), "luminaires[0].photometry"));
    CHECK(ilp_test_strings::contains(lum_error(dir, goal(R"({"name": "a", "photometry": "photometry/downlight.ies", "flux_max": -1})")),
                        "luminaires[0].flux_max: must be > 0"));
    CHECK(ilp_test_strings::contains(lum_error(dir, goal(R"({"name": "a", "photometry": "photometry/downlight.ies", "flux_max": 100, "flux_min": 200})")),
                        "luminaires[0].flux_min: exceeds flux_max"));
    CHECK(ilp_test_strings::contains(lum_error(dir, goal(R"({"name": "a", "photometry": "photometry/downlight.ies", "aim": "sideways"})")),
                        "luminaires[0].aim: unknown aim"));
    CHECK(ilp_test_strings::contains(lum_error(dir, goal(R"({"name": "a", "photometry": "photometry/downlight.ies", "aim": [0, 0, 0]})")),
                        "luminaires[0].aim: the direction has zero length"));
    CHECK(ilp_test_strings::contains(lum_error(dir, goal(R"({"name": "a", "photometry": "photometry/downlight.ies", "max_tilt": 30})")),
                        "luminaires[0].max_tilt: only a luminaire with \"aim\": \"free\""));
    CHECK(ilp_test_strings::contains(lum_error(dir, goal(R"({"name": "a", "photometry": "photometry/spot30.ldt", "aim": "free", "max_tilt": -5})")),
                        "luminaires[0].max_tilt: must lie in [0, 90] degrees"));
    CHECK(ilp_test_strings::contains(lum_error(dir, goal(R"({"name": "a", "photometry": "photometry/spot30.ldt", "aim": "free", "max_tilt": 95})")),
                        "luminaires[0].max_tilt: must lie in [0, 90] degrees"));
    CHECK(ilp_test_strings::contains(lum_error(dir, goal(R"({"name": "a", "photometry": "photometry/spot30.ldt", "aim": [0, 0, -1], "max_tilt": 20})")),
                        "luminaires[0].max_tilt: only a luminaire with \"aim\": \"free\""));
    CHECK(ilp_test_strings::contains(lum_error(dir, goal(R"({"name": "a", "photometry": "photometry/spot30.ldt", "aim": "free", "max_tilt": "steep"})")),
                        "luminaires[0].max_tilt"));
    {
        // TILT=INCLUDE factors that vary with tilt are not applied: such a file may only be aimed
        // down (as photometered); aimed free or along a vector it is refused, naming the TILT line.
        std::ifstream in(fs::path(ILP_SOURCE_DIR) / "demo" / "downlight.ies");
        std::ofstream out(dir / "photometry" / "tilted.ies");
        for (std::string line; std::getline(in, line);)
            out << (line == "TILT=NONE" ? std::string("TILT=INCLUDE\n1\n3\n0 45 90\n1 0.95 0.9") : line) << "\n";
    }
    CHECK(lum_load(dir, goal(R"({"name": "a", "photometry": "photometry/tilted.ies"})")).luminaires.size() == 1);
    for (const char* aim : {R"("free")", "[0.3, -1, 0]"}) {
        const std::string e = lum_error(dir, goal(std::string(R"({"name": "a", "photometry": "photometry/tilted.ies", "aim": )") + aim + "}"));
        CHECK(ilp_test_strings::contains(e, "luminaires[0].aim"));
        CHECK(ilp_test_strings::contains(e, "tilted.ies:6: TILT=INCLUDE factors"));
    }
    CHECK(ilp_test_strings::contains(lum_error(dir, goal(R"({"name": "a", "photometry": "photometry/downlight.ies", "colour": 1})")),
                        "luminaires[0].colour: unknown key"));
    CHECK(ilp_test_strings::contains(lum_error(dir, goal(R"({"name": "a", "photometry": "photometry/downlight.ies"}, {"name": "a", "photometry": "photometry/spot30.ldt"})")),
                        "luminaires[1].name: duplicate luminaire name 'a'"));
    CHECK(ilp_test_strings::contains(lum_error(dir, goal(R"({"name": "a", "photometry": "photometry/downlight.ies", "mount": {"offset": 0}})")),
                        "luminaires[0].mount.offset: must be > 0"));
    CHECK(ilp_test_strings::contains(lum_error(dir, R"({"luminaires": [], )" + r + "}"), "luminaires: expected a non-empty array"));
    const std::string lum = R"("luminaires": [{"name": "dl", "photometry": "photometry/downlight.ies", "flux_max": 1000}])";
    CHECK(ilp_test_strings::contains(lum_error(dir, R"({"type": "ground_truth", )" + lum +
                                           R"(, "lights": [{"position": [1, 2, 3], "flux": 900, "luminaire": "spot"}]})"),
                        "lights[0].luminaire: no luminaire called 'spot'"));
    CHECK(ilp_test_strings::contains(lum_error(dir, R"({"type": "ground_truth", )" + lum +
                                           R"(, "lights": [{"position": [1, 2, 3], "flux": 1500, "luminaire": "dl"}]})"),
                        "lights[0].flux: exceeds the flux_max"));
    CHECK(ilp_test_strings::contains(lum_error(dir, R"({"type": "ground_truth", )" + lum +
                                           R"(, "lights": [{"position": [1, 2, 3], "flux": 500, "aim": "down"}]})"),
                        "lights[0].aim: only a light that names its \"luminaire\""));
    // The line of the field is named too.
    CHECK(ilp_test_strings::contains(lum_error(dir, "{\n\"luminaires\": [\n{\"name\": \"a\",\n\"photometry\": \"photometry/downlight.ies\",\n\"flux_max\": \"x\"}],\n" + r + "}"),
                        ":5:"));
    fs::remove_all(dir);
}
