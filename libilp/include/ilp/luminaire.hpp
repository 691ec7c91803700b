// Luminaires: the catalogue side of a light fixture as a goal file states it ("luminaires"):
// a name, a measured intensity distribution (photometry.hpp), the rated output it may be dimmed
// within, its power draw, how it is aimed and where it is mounted. How an estimator sees one
// (a profile and an orientation frame) is emission.hpp.
#pragma once
#include "ilp/export.hpp"
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "ilp/design.hpp"
#include "ilp/emission.hpp"
#include "ilp/math.hpp"
#include "ilp/photometry.hpp"
#include "ilp/selector.hpp"

namespace ilp {

enum class AimRule {
    Down,    // along -up of the scene (a downlight)
    Vector,  // a fixed direction (Luminaire::aim_vector)
    Free     // the solver aims each light, within max_tilt of down (solve_luminaires)
};

struct Luminaire {
    std::string name;
    std::string photometry_path;   // as resolved (relative paths are relative to the goal file)
    Photometry photometry;         // loaded from photometry_path
    double flux_max = 0;           // rated flux, in the goal's flux unit (default: the file's flux)
    double flux_min = 0;           // > 0: a light is either off or in [flux_min, flux_max] (every channel)
    double watts = 0;              // power at flux_max (linear in dimming)
    AimRule aim = AimRule::Down;
    Vec3 aim_vector{0, 0, -1};     // AimRule::Vector: unit
    double max_tilt_deg = 45;      // AimRule::Free: the most a light tilts away from down
    std::optional<Selector> mount; // lights of this type sit on these surfaces ...
    float mount_offset = 0.05f;    // ... this far off them
    size_t max_count = 0;          // at most this many lights of this type (0: no limit)
};

// No two lights of a luminaire design stand closer than this, centre to centre, in scene units
// (metres for a goal in lx or W/m^2): about the housing of a recessed downlight or spot, so a
// design never asks for two fixtures in one place. Without it the solver could answer a patch
// that needs more than one fixture's rated flux with two lights a few centimetres apart.
inline constexpr float kMinLuminaireSpacing = 0.1f;

// The direction a light of this type points for a scene whose up is `up` (unit): -up, or the
// fixed vector. Throws ilp::Error for AimRule::Free (it has no single aim: solve_luminaires aims
// each such light itself).
ILP_API Vec3 luminaire_aim(const Luminaire& luminaire, Vec3 up);

// The per-unit-flux profiles of the luminaires, in order (what RadianceEstimator::set_profiles
// takes; profile index = luminaire index).
ILP_API std::vector<EmissionProfile> luminaire_profiles(const std::vector<Luminaire>& luminaires);

// Index of the luminaire called `name`, or -1.
ILP_API int find_luminaire(const std::vector<Luminaire>& luminaires, const std::string& name);

// Per light of a design, how it emits: isotropic for a light without a luminaire name, else the
// profile of that luminaire (its index in `luminaires`) in the frame of the light's aim. Throws
// ilp::Error for a name `luminaires` lacks or a light without a unit aim.
ILP_API std::vector<LightEmission> design_emission(const std::vector<Light>& lights, const std::vector<Luminaire>& luminaires);
// Whether any light of a design is a luminaire.
ILP_API bool uses_luminaires(const std::vector<Light>& lights);

}  // namespace ilp
