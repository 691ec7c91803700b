// Which surfaces a goal region (or a mounting constraint) refers to.
#pragma once
#include "ilp/export.hpp"
#include <optional>
#include <string>
#include <vector>

#include "ilp/math.hpp"

namespace ilp {

class Scene;

// How the measured side of a selected triangle is chosen. Real scenes have inconsistent
// winding, so the geometric normal alone is not trusted unless asked for.
enum class SideRule {
    Auto,    // `facing` when given, else the side that faces enclosed space ("open" test by rays)
    Front,   // the winding's normal
    Back,    // the opposite of the winding's normal
};

struct ILP_API Selector {
    std::vector<std::string> materials;  // OR over names; empty = any
    std::vector<std::string> groups;     // OR over names; empty = any
    std::optional<Bounds> box;           // triangle centroid must lie inside
    // "" (any), "up", "down" (relative to Scene::up()), "+x", "-z", ... or "x,y,z": the
    // unoriented normal must lie within `facing_tolerance_deg` of it, and the measured side is
    // then the one along it. "horizontal" selects walls (normal within tolerance of ⟂ up).
    std::string facing;
    float facing_tolerance_deg = 30.0f;
    SideRule side = SideRule::Auto;

    // Triangles of `scene` that this selector picks (all criteria ANDed). Throws ilp::Error when
    // a material or group name does not exist (the message lists the names that do).
    std::vector<uint32_t> select(const Scene& scene, const std::string& context) const;
};

// Resolves a direction name ("up", "down", "+x", "-y", "x,y,z") against a scene's up vector.
// Throws ilp::Error for anything else.
ILP_API Vec3 resolve_direction(const std::string& text, const Scene& scene);

}  // namespace ilp
