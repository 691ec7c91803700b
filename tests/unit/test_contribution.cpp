// The contribution matrix: tiling is invisible in the result, memory is checked before it is
// spent, progress and cancellation happen between blocks.
#include <doctest/doctest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "ilp/candidates.hpp"
#include "ilp/contribution.hpp"
#include "ilp/error.hpp"
#include "ilp/estimator.hpp"
#include "ilp/output.hpp"
#include "ilp/scene.hpp"

namespace {

ilp::Scene box_room(bool with_table = true) {
    // Floor [-3,3]^2 at y=0 with a 1 x 1 table top at y=0.8: candidates above and below it.
    std::vector<ilp::Vec3> p = {{-3, 0, -3}, {3, 0, -3}, {3, 0, 3}, {-3, 0, 3},
                                {-0.5f, 0.8f, -0.5f}, {0.5f, 0.8f, -0.5f}, {0.5f, 0.8f, 0.5f}, {-0.5f, 0.8f, 0.5f}};
    std::vector<ilp::Triangle> t = {{{0, 2, 1}, 0, 0}, {{0, 3, 2}, 0, 0}};
    if (with_table) t.insert(t.end(), {{{4, 6, 5}, 0, 0}, {{4, 7, 6}, 0, 0}});
    return ilp::Scene::from_triangles(p, t, {}, {});
}

ilp::SensorSet floor_sensors(int n) {
    ilp::SensorSet s;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
            ilp::Sensor x;
            x.position = {-2.9f + 5.8f * i / (n - 1), 1e-3f, -2.9f + 5.8f * j / (n - 1)};
            x.normal = {0, 1, 0};
            x.target = ilp::Rgb(1.0f);
            x.triangle = 0;
            s.push_back(x);
        }
    return s;
}

ilp::CandidateSet grid_candidates(int n, float y0, float y1) {
    std::vector<ilp::Vec3> pos;
    ilp::Bounds b;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
            const float y = (i + j) % 2 ? y0 : y1;
            pos.push_back({-2.5f + 5.0f * i / (n - 1), y, -2.5f + 5.0f * j / (n - 1)});
            b.extend(pos.back());
        }
    return ilp::CandidateSet::from_positions(pos, b);
}

}  // namespace

TEST_CASE("contribution: memory estimate is exact and saturates instead of wrapping") {
    CHECK(ilp::contribution_memory_bytes(10, 20, false) == 10 * 20 * 3 * 4);
    CHECK(ilp::contribution_memory_bytes(10, 20, true) == 2 * 10 * 20 * 3 * 4);
    CHECK(ilp::contribution_memory_bytes(0, 20, true) == 0);
    const size_t huge = std::numeric_limits<size_t>::max() / 4;
    CHECK(ilp::contribution_memory_bytes(huge, huge, false) == std::numeric_limits<size_t>::max());
    ilp::ContributionMatrix m(7, 5, true);
    CHECK(m.memory_bytes() == ilp::contribution_memory_bytes(7, 5, true));
    CHECK(m.column_size() == 15);
    CHECK(m.nonzeros() == 0);
    CHECK(m.sparsity() == 1.0);
}

TEST_CASE("contribution: block tiling gives identical matrices") {
    ilp::PluginRegistry reg({ILP_PLUGIN_DIR}, false, false);
    auto est = reg.create("direct");
    const ilp::Scene scene = box_room();
    est->set_scene(scene);
    const auto sensors = floor_sensors(23);           // 529 sensors
    const auto cands = grid_candidates(17, 0.4f, 2.2f);  // 289 candidates, some under the table
    std::vector<ilp::ContributionMatrix> ms;
    for (auto [bl, bs] : std::vector<std::pair<size_t, size_t>>{{256, 4096}, {7, 13}, {1, 529}, {289, 1}, {1000, 100}}) {
        ilp::ContributionOptions o;
        o.block_lights = bl;
        o.block_sensors = bs;
        ms.push_back(ilp::compute_contributions(*est, cands, sensors, o));
    }
    const auto& ref = ms[0];
    REQUIRE(ref.candidates() == 289);
    REQUIRE(ref.sensors() == 529);
    for (size_t k = 1; k < ms.size(); ++k)
        for (size_t j = 0; j < ref.candidates(); ++j)
            REQUIRE(std::equal(ref.column(j), ref.column(j) + ref.column_size(), ms[k].column(j)));
    // An entry of the matrix is what the estimator returns for that pair called on its own.
    float e[3];
    est->set_sensors({{sensors[100].position, sensors[100].normal}});
    est->estimate(&cands.positions()[1], 1, 0, 1, e, nullptr);
    CHECK(ref.at(1, 100, 0) == e[0]);
    CHECK(ref.at(1, 100, 2) == e[2]);
    // The table shadows some entries, the rest are lit: sparsity strictly between 0 and 1.
    CHECK(ref.nonzeros() > ref.candidates() * ref.column_size() / 2);
    CHECK(ref.sparsity() > 0.0);
    CHECK(ref.sparsity() == doctest::Approx(1.0 - double(ref.nonzeros()) / (289.0 * 529 * 3)));
}

TEST_CASE("contribution: lights below the floor give exactly half the entries zero") {
    ilp::PluginRegistry reg({ILP_PLUGIN_DIR}, false, false);
    auto est = reg.create("direct");
    est->set_scene(box_room(false));
    const auto sensors = floor_sensors(10);
    // Alternate candidates above the floor (y = 2) and below it (y = -1): the floor hides these.
    std::vector<ilp::Vec3> pos;
    for (int i = 0; i < 20; ++i) pos.push_back({-2.0f + 0.2f * i, i % 2 ? -1.0f : 2.0f, 2.0f});
    ilp::Bounds b;
    for (auto p : pos) b.extend(p);
    const auto m = ilp::compute_contributions(*est, ilp::CandidateSet::from_positions(pos, b), sensors);
    CHECK(m.nonzeros() == 10 * 100 * 3);
    CHECK(m.sparsity() == doctest::Approx(0.5));
    for (size_t i = 0; i < 100; ++i) CHECK(m.at(1, i, 0) == 0.0f);
}

TEST_CASE("contribution: the memory budget is checked before anything is computed") {
    ilp::PluginRegistry reg({ILP_PLUGIN_DIR}, false, false);
    auto est = reg.create("direct");
    est->set_scene(box_room());
    ilp::ContributionOptions o;
    o.memory_budget_bytes = 1000;
    bool called = false;
    ilp::Progress p;
    p.callback = [&](const std::string&, double) { return called = true; };
    try {
        ilp::compute_contributions(*est, grid_candidates(10, 1, 2), floor_sensors(10), o, p);
        FAIL("no error");
    } catch (const ilp::Error& e) {
        const std::string msg = e.what();
        CHECK(msg.find("100 candidates x 100 sensors needs 0.000112 GiB") != std::string::npos);
        CHECK(msg.find("fewer candidates") != std::string::npos);
        CHECK(msg.find("fewer sensors") != std::string::npos);
        CHECK(msg.find("memory_budget_bytes") != std::string::npos);
    }
    CHECK_FALSE(called);
    o.block_lights = 0;
    o.memory_budget_bytes = size_t(1) << 30;
    CHECK_THROWS_AS(ilp::compute_contributions(*est, grid_candidates(3, 1, 2), floor_sensors(3), o), ilp::Error);
}

TEST_CASE("contribution: progress is monotone and cancellation stops between blocks") {
    ilp::PluginRegistry reg({ILP_PLUGIN_DIR}, false, false);
    auto est = reg.create("direct");
    est->set_scene(box_room());
    ilp::ContributionOptions o;
    o.block_lights = 10;
    o.block_sensors = 50;  // 10 x 2 = 20 blocks
    std::vector<double> seen;
    ilp::Progress p;
    p.callback = [&](const std::string& stage, double f) {
        CHECK(stage == "contributions");
        seen.push_back(f);
        return true;
    };
    ilp::compute_contributions(*est, grid_candidates(10, 1, 2), floor_sensors(10), o, p);
    REQUIRE(seen.size() == 21);
    CHECK(seen.front() == 0.0);
    CHECK(seen.back() == 1.0);
    for (size_t i = 1; i < seen.size(); ++i) CHECK(seen[i] > seen[i - 1]);

    int calls = 0;
    p.callback = [&](const std::string&, double) { return ++calls < 4; };
    CHECK_THROWS_AS(ilp::compute_contributions(*est, grid_candidates(10, 1, 2), floor_sensors(10), o, p),
                    ilp::Cancelled);
    CHECK(calls == 4);
    ilp::CancelToken token;
    token.cancel();
    p.callback = nullptr;
    p.cancel = &token;
    CHECK_THROWS_AS(ilp::compute_contributions(*est, grid_candidates(10, 1, 2), floor_sensors(10), o, p),
                    ilp::Cancelled);
}

TEST_CASE("contribution: sensor points and the sensors PLY") {
    auto sensors = floor_sensors(2);
    const auto points = ilp::sensor_points(sensors);
    REQUIRE(points.size() == 4);
    CHECK(points[3].position == sensors[3].position);
    CHECK(points[3].normal == sensors[3].normal);

    const std::string path = (std::filesystem::temp_directory_path() /
                              ("ilp_sensors_" + std::to_string(getpid()) + ".ply")).string();
    std::vector<ilp::Rgb> values = {{0, 0, 0}, {2, 1, 0}, {4, 4, 4}, {8, 0, 2}};
    ilp::write_sensors_ply(path, sensors, values, 4.0f);
    std::ifstream in(path);
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string text = ss.str();
    std::remove(path.c_str());
    CHECK(text.rfind("ply\nformat ascii 1.0\n", 0) == 0);
    CHECK(text.find("element vertex 4\n") != std::string::npos);
    CHECK(text.find(" 0 1 0 128 64 0\n") != std::string::npos);     // 2/4, 1/4 of 255
    CHECK(text.find(" 0 1 0 255 0 128\n") != std::string::npos);    // 8/4 clamps to 255
    CHECK(text.find(" 0 1 0 255 255 255\n") != std::string::npos);
    CHECK_THROWS_AS(ilp::write_sensors_ply(path, sensors, {{1, 1, 1}}), ilp::Error);
    values[0].r = NAN;
    CHECK_THROWS_AS(ilp::write_sensors_ply(path, sensors, values), ilp::Error);
}
