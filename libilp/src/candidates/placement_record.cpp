// The placement options in force, as a design records them (result.json "options"): what
// `ilp render` and a re-solve need to place sensors and lights the same way.
#include <cstdio>

#include "ilp/candidates.hpp"
#include "core/number_text.hpp"

namespace ilp {

namespace {

std::string placement_number(double v) {
    return ::ilp::core::printf_number("%.9g", v);
}

std::string joined_names(const std::vector<std::string>& v) {
    std::string r;
    for (const auto& x : v) r += (r.empty() ? "" : " ") + x;
    return r;
}

}  // namespace

std::vector<std::pair<std::string, std::string>> placement_record(const CandidateOptions& o, bool keep_unreachable) {
    std::vector<std::pair<std::string, std::string>> out;
    if (o.box) {
        const Bounds& b = *o.box;
        out.emplace_back("box", placement_number(b.lo.x) + " " + placement_number(b.lo.y) + " " + placement_number(b.lo.z) +
                                    " " + placement_number(b.hi.x) + " " + placement_number(b.hi.y) + " " +
                                    placement_number(b.hi.z));
    }
    out.emplace_back("min_distance_geometry", placement_number(o.min_distance_geometry));
    out.emplace_back("min_distance_goal", placement_number(o.min_distance_goal));
    out.emplace_back("near_geometry", placement_number(o.near_geometry));
    if (o.mounting) {
        const Selector& m = *o.mounting;
        if (!m.materials.empty()) out.emplace_back("mount_material", joined_names(m.materials));
        if (!m.groups.empty()) out.emplace_back("mount_group", joined_names(m.groups));
        if (!m.facing.empty()) out.emplace_back("mount_facing", m.facing);
        out.emplace_back("mount_offset", placement_number(o.mounting_offset));
    }
    out.emplace_back("allow_outside", o.space_options.outside_allowed ? "true" : "false");
    out.emplace_back("keep_unreachable", keep_unreachable ? "true" : "false");
    out.emplace_back("admissible_air", o.admissible_air ? "true" : "false");
    return out;
}

}  // namespace ilp
