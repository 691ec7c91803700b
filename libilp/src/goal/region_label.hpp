// How messages name a goal region: "regions[3]", with its name when it has one.
#pragma once
#include <cstddef>
#include <string>

#include "ilp/goal.hpp"

namespace ilp::goal {

inline std::string region_label(const Goal& goal, size_t r) {
    std::string label = "regions[" + std::to_string(r) + "]";
    const std::string& name = goal.regions[r].name;
    if (!name.empty() && name != label) label += " \"" + name + "\"";
    return label;
}

}  // namespace ilp::goal
