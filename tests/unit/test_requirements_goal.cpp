// Requirements goals: a lighting standard's numbers per region, parsed strictly (a typo in a
// requirement must not silently relax a design).
#include <doctest/doctest.h>

#include <string>

#include "ilp/error.hpp"
#include "ilp/goal.hpp"
#include "unit/test_strings.hpp"

using ilp::Goal;
using ilp::GoalKind;

namespace {

std::string requirement_parse_error(const std::string& text) {
    try {
        Goal::parse(text, "req.json");
    } catch (const ilp::Error& e) {
        return e.what();
    }
    return "";
}

}  // namespace

TEST_CASE("requirements goal: values, presets, and the user's numbers win") {
    const Goal g = Goal::parse(R"({
      "type": "requirements", "maintenance_factor": 0.7, "dark_level": 2,
      "regions": [
        {"name": "desk", "material": "floor", "maintained": 300, "uniformity": 0.5, "max": 900},
        {"name": "hall", "group": "hall", "activity": "corridor"},
        {"name": "study", "group": "study", "activity": "office", "uniformity": 0.7},
        {"name": "bed", "group": "bed", "dark": true}
      ]})", "r.json");
    CHECK(g.kind == GoalKind::Requirements);
    CHECK(g.unit == "lx");
    CHECK(g.maintenance_factor == doctest::Approx(0.7));
    CHECK(g.dark_level == doctest::Approx(2));
    REQUIRE(g.regions.size() == 4);
    REQUIRE(g.regions[0].requirement);
    CHECK(g.regions[0].requirement->maintained == doctest::Approx(300));
    CHECK(g.regions[0].requirement->uniformity == doctest::Approx(0.5));
    CHECK(*g.regions[0].requirement->max == doctest::Approx(900));
    // The sensors' target is the new-installation mean: Em / MF.
    CHECK(g.regions[0].target.r == doctest::Approx(300 / 0.7));
    CHECK(g.regions[1].requirement->maintained == doctest::Approx(100));
    CHECK(g.regions[1].requirement->uniformity == doctest::Approx(0.4));
    CHECK(g.regions[1].requirement->activity == "corridor");
    CHECK(g.regions[2].requirement->maintained == doctest::Approx(500));
    CHECK(g.regions[2].requirement->uniformity == doctest::Approx(0.7));  // the user's number
    CHECK(g.regions[3].requirement->dark);
    CHECK(g.regions[3].target.r == 0.0f);
    // Defaults.
    const Goal d = Goal::parse(R"({"type": "requirements", "regions": [{"activity": "bathroom"}]})");
    CHECK(d.maintenance_factor == doctest::Approx(0.8));
    CHECK(d.dark_level == doctest::Approx(5));
    CHECK(d.regions[0].requirement->maintained == doctest::Approx(200));
    for (const std::string& a : ilp::activity_names()) CHECK(ilp::activity_preset(a));
    CHECK(!ilp::activity_preset("ballroom"));
}

TEST_CASE("requirements goal: errors name the field") {
    using ilp_test_strings::contains;
    const std::string head = R"({"type": "requirements", "regions": [)";
    CHECK(contains(requirement_parse_error(head + R"({"activity": "ballroom"}]})"), "regions[0].activity"));
    CHECK(contains(requirement_parse_error(head + R"({"activity": "ballroom"}]})"), "corridor"));
    CHECK(contains(requirement_parse_error(head + R"({"maintained": -1}]})"), "regions[0].maintained"));
    CHECK(contains(requirement_parse_error(head + R"({"maintained": 100, "uniformity": 1.5}]})"), "regions[0].uniformity"));
    CHECK(contains(requirement_parse_error(head + R"({"uniformity": 0.4}]})"), "missing \"maintained\""));
    CHECK(contains(requirement_parse_error(head + R"({"maintained": 100, "dark": true}]})"), "regions[0].dark"));
    CHECK(contains(requirement_parse_error(head + R"({"maintained": 100, "target": 100}]})"), "regions[0].target"));
    // max below Em / MF (100 / 0.8 = 125) can never be met.
    CHECK(contains(requirement_parse_error(head + R"({"maintained": 100, "max": 120}]})"), "regions[0].max"));
    CHECK(requirement_parse_error(head + R"({"maintained": 100, "max": 130}]})").empty());
    CHECK(contains(requirement_parse_error(R"({"type": "requirements", "maintenance_factor": 0, "regions": [{"maintained": 1}]})"),
                   "maintenance_factor"));
    CHECK(contains(requirement_parse_error(R"({"type": "requirements", "unit": "W/m^2", "regions": [{"maintained": 1}]})"),
                   "unit"));
    CHECK(contains(requirement_parse_error(R"({"type": "requirements"})"), "at least one region"));
    CHECK(contains(requirement_parse_error(R"({"maintenance_factor": 0.8, "regions": [{"target": 1}]})"),
                   "maintenance_factor"));
}
