// Wavefront MTL: only what the lighting model uses (newmtl + Kd).
#pragma once
#include <string>
#include <unordered_map>

#include "ilp/math.hpp"

namespace ilp::scene {

// Material name -> Kd. Throws ilp::Error with file:line on a malformed Kd / newmtl line or an
// unreadable file; Kd outside [0, 1] is clamped with a warning (albedo must be physical).
std::unordered_map<std::string, Rgb> read_mtl(const std::string& path);

}  // namespace ilp::scene
