// How a light emits: isotropic (the paper's lights) or through a luminaire's measured intensity
// distribution, placed in the scene by an orientation frame. This is what an estimator needs to
// know about a luminaire; the catalogue side (names, rated flux, watts, mounts) lives in
// luminaire.hpp and the photometric files in photometry.hpp.
//
// Angles follow the photometric C-gamma system (IES LM-63 type C, EULUMDAT): gamma is measured
// from the luminaire's nadir (gamma = 0 along LightEmission::nadir, 180 opposite), C is the
// azimuth around the nadir axis from LightEmission::c0 (C = 0) towards
// cross(c0, nadir) (C = 90 degrees), i.e. counter-clockwise seen from above a luminaire aimed
// down. The emitted direction for (gamma, C) is
//     sin(gamma) * (cos(C) * c0 + sin(C) * cross(c0, nadir)) + cos(gamma) * nadir.
#pragma once
#include "ilp/export.hpp"
#include <cstdint>
#include <vector>

#include "ilp/math.hpp"

namespace ilp {

// A tabulated intensity distribution per unit flux: intensity(gamma, C) in W/sr per W (cd per
// lm), so that its integral over the sphere is 1 and an isotropic light is 1 / (4 pi)
// everywhere. Tables are complete: gamma covers [0, 180], C covers [0, 360] with the 360 row
// repeating the 0 row (any symmetry of the source file is already unfolded). Values between
// samples are bilinear in (gamma, C); a light's irradiance then scales with its flux exactly as
// an isotropic light's does.
struct ILP_API EmissionProfile {
    std::vector<float> gamma;      // degrees, strictly ascending, front() == 0, back() == 180
    std::vector<float> c_planes;   // degrees, strictly ascending, front() == 0, back() == 360
    std::vector<float> intensity;  // [c * gamma.size() + g], finite, >= 0

    // Bilinear lookup, angles in degrees (gamma clamped to [0, 180], C wrapped into [0, 360)).
    float at(float gamma_deg, float c_deg) const;
    // Lookup for a unit direction d leaving the light, in the frame (nadir, c0).
    float toward(Vec3 d, Vec3 nadir, Vec3 c0) const;
    // The integral of intensity over the sphere (1 for a valid profile, up to the table's
    // resolution); used by the checks.
    double integrated() const;
    // Throws ilp::Error naming `what` when a rule above is broken.
    void validate(const char* what) const;
};

// Per light: which profile it uses (an index into the list given to
// RadianceEstimator::set_profiles) and its orientation.
struct LightEmission {
    static constexpr uint32_t kIsotropic = 0xffffffffu;
    uint32_t profile = kIsotropic;
    Vec3 nadir{0, 0, -1};  // unit: direction of gamma = 0 (the aim)
    Vec3 c0{1, 0, 0};      // unit, orthogonal to nadir: direction of C = 0
};

// The (nadir, c0) frame for an aim direction: c0 is the projection of the scene's reference
// axis (x, or y when the aim is along x) onto the plane orthogonal to the aim, so a luminaire
// aimed down in a z-up scene has C = 0 along +x and C = 90 along +y.
ILP_API LightEmission aimed_emission(uint32_t profile, Vec3 aim);

}  // namespace ilp
