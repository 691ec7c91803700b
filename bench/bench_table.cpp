// bench_table: the paper's Table 1 on our scenes. For every goal file in bench/goals (scenes in
// ../shared/scenes and the demo apartment; absent scenes are skipped with a message), the
// methods — coverage, hld (Lin et al. 2013), nnls-threshold, greedy, greedy+refine — run on the same sensors,
// candidates, contribution matrix and estimator, and one Markdown table is printed: error, lights,
// time, and the coverage solver's ratios to each baseline. Ground-truth goals run with `direct`
// and with `pathtrace` (bounces=2). Every error in the table is the design's own, and was checked
// against design_error recomputed through the estimator (a mismatch is printed).
//
// usage: bench_table [--quick] [--requirements] [--only TEXT] [--out table.md] [--sensors N] [--cells N]
//   --quick   250 sensors, ~4,000 candidates (GI: 120 sensors, ~2,000 candidates, 8 samples)
//   Candidate counts are after the filters (CandidateSet::build_admissible, the rule of `ilp solve --candidates`).
//   --only    run only problems whose "<scene> <goal>" contains TEXT
//   --requirements   only the requirement rows: every <scene>-requirements.json here and the demo's
//             apartment-requirements.json, the LP search against the lumen-method grid (direct light)
#include <sys/utsname.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <iostream>

#include "requirements_rows.hpp"
#include "table_runner.hpp"

namespace {

std::string machine() {
    std::string cpu = "unknown CPU";
    std::ifstream f("/proc/cpuinfo");
    for (std::string line; std::getline(f, line);)
        if (line.rfind("model name", 0) == 0) {
            cpu = line.substr(line.find(':') + 2);
            break;
        }
    utsname u{};
    uname(&u);
    return cpu + ", " + std::to_string(sysconf(_SC_NPROCESSORS_ONLN)) + " logical CPUs, " + u.sysname + " " + u.release;
}

}  // namespace

int main(int argc, char** argv) {
    ilp::bench::BenchSettings s;
    std::string only, out;
    bool requirements_only = false;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto value = [&]() -> std::string {
            if (i + 1 >= argc) {
                std::cerr << "bench_table: " << a << " needs a value\n";
                std::exit(2);
            }
            return argv[++i];
        };
        if (a == "--quick") {
            s.sensors = 250;
            s.cells = 4000;
            s.gi_sensors = 120;
            s.gi_cells = 2000;
            s.gi_samples = 8;
        } else if (a == "--requirements") {
            requirements_only = true;
        } else if (a == "--only") {
            only = value();
        } else if (a == "--out") {
            out = value();
        } else if (a == "--sensors") {
            s.sensors = std::atoi(value().c_str());
        } else if (a == "--cells") {
            s.cells = size_t(std::atol(value().c_str()));
        } else {
            std::cerr << "usage: bench_table [--quick] [--requirements] [--only TEXT] [--out table.md] [--sensors N] [--cells N]\n";
            return 2;
        }
    }
    const std::string src = ILP_SOURCE_DIR, shared = ILP_SHARED_SCENES;
    std::vector<std::string> messages;
    std::vector<ilp::bench::ProblemSpec> problems;
    try {
        problems = ilp::bench::discover_problems(src + "/bench/goals", src, shared, s, messages);
    } catch (const ilp::Error& e) {
        std::cerr << "bench_table: " << e.what() << "\n";
        return 1;
    }
    for (const std::string& m : messages) std::printf("# %s\n", m.c_str());
    ilp::PluginRegistry registry;
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<ilp::bench::ProblemResult> results;
    for (const auto& p : problems) {
        if (requirements_only) break;
        if (!only.empty() && (p.scene_key + " " + p.goal_name).find(only) == std::string::npos) continue;
        results.push_back(ilp::bench::run_problem(registry, p, ilp::bench::all_methods(), s, stdout));
    }
    // Requirement rows: the demo's brief and every <scene>-requirements.json of bench/goals.
    std::vector<ilp::bench::RequirementRow> req_rows;
    {
        namespace fs = std::filesystem;
        std::vector<std::pair<std::string, std::string>> briefs = {{"apartment", src + "/demo/apartment-requirements.json"}};
        std::vector<std::string> files;
        for (const auto& e : fs::directory_iterator(src + "/bench/goals")) {
            const std::string name = e.path().filename().string();
            const std::string tail = "-requirements.json";
            if (name.size() > tail.size() && name.compare(name.size() - tail.size(), tail.size(), tail) == 0)
                files.push_back(e.path().string());
        }
        std::sort(files.begin(), files.end());
        for (const std::string& f : files) {
            const std::string stem = fs::path(f).filename().string();
            briefs.emplace_back(stem.substr(0, stem.size() - std::string("-requirements.json").size()), f);
        }
        for (const auto& [key, goal] : briefs) {
            if (!only.empty() && (key + " requirements").find(only) == std::string::npos) continue;
            const std::string scene = ilp::bench::scene_path_for(key, src, shared);
            if (scene.empty()) {
                std::printf("# scene '%s' not found (looked in %s): skipping %s\n", key.c_str(), shared.c_str(), goal.c_str());
                ilp::bench::RequirementRow r;
                r.scene_key = key;
                r.goal_path = goal;
                r.skipped = true;
                r.reason = "scene not found in " + shared;
                req_rows.push_back(r);
                continue;
            }
            std::printf("# %s / requirements\n", key.c_str());
            req_rows.push_back(ilp::bench::run_requirement_brief(registry, key, scene, goal, stdout));
        }
    }
    const double total = ilp::bench::seconds_since(t0);

    std::time_t now = std::time(nullptr);
    char date[64];
    std::strftime(date, sizeof date, "%Y-%m-%d %H:%M UTC", std::gmtime(&now));
    std::ostringstream doc;
    if (!requirements_only)
    doc << "## Table 1 on our scenes (" << date << ")\n\n"
        << "Machine: " << machine() << ". Solver threads: all cores. Times exclude the contribution matrix "
        << "(shared by every method, its own column). Direct rows: " << s.sensors << " sensors, ~" << s.cells
        << " candidates (after filtering); GI rows (pathtrace): " << s.gi_sensors << " sensors, ~" << s.gi_cells
        << " candidates (after filtering), samples=" << s.gi_samples << ", bounces=" << s.gi_bounces << ". Whole run " << ilp::bench::fixed(total, 0)
        << " s.\n\n"
        << ilp::bench::markdown_table(results) << "\n"
        << ilp::bench::verdicts(results);
    const std::string luminaires = ilp::bench::luminaire_table(results);
    if (std::count(luminaires.begin(), luminaires.end(), '\n') > 2)  // rows beyond the header
        doc << "\n### Luminaire goals (solve_luminaires, direct; N_L is the candidates of all types together)\n\n"
            << luminaires;
    if (!req_rows.empty())
        doc << "\n## Requirement goals: the LP search against the lumen-method grid (direct light)\n\n"
            << "Installed W and luminaire count of each design; compliance at the independent check sensors "
               "(another seed, 4x the sensors); CPU = process CPU seconds of the solve (all threads).\n\n"
            << ilp::bench::requirement_table(req_rows);
    int mismatches = 0;
    for (const auto& r : results)
        if (r.luminaires && r.lum.ok && std::fabs(r.lum.error - r.lum.recheck) > 2e-2 * std::max(1.0, r.lum.recheck)) {
            doc << "- MISMATCH " << r.spec.scene_key << " / " << r.spec.goal_name << " / luminaires: reported "
                << r.lum.error << " %, recomputed " << r.lum.recheck << " %\n";
            ++mismatches;
        }
    for (const auto& r : results)
        for (const auto& m : r.runs)
            if (m.ok && std::fabs(m.error - m.recheck) > 1e-3 * std::max(1.0, m.recheck)) {
                doc << "- MISMATCH " << r.spec.scene_key << " / " << r.spec.goal_name << " / " << m.method
                    << ": reported " << m.error << " %, recomputed " << m.recheck << " %\n";
                ++mismatches;
            }
    std::printf("%s", doc.str().c_str());
    if (!out.empty()) {
        std::ofstream f(out);
        f << doc.str();
        if (!f) {
            std::cerr << "bench_table: cannot write " << out << "\n";
            return 1;
        }
    }
    return mismatches ? 1 : 0;
}
