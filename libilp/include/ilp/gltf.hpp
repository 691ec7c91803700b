// glTF 2.0 export of a design: the scene's triangles (flat normals, one primitive per material
// with its albedo as baseColorFactor, double-sided because real scenes have mixed winding) and
// the lights as KHR_lights_punctual point lights, so any glTF viewer or DCC tool shows both.
//
// Light convention (also written into the file's asset "extras"): an isotropic point light of
// flux Φ has intensity I = Φ / (4π). glTF wants one intensity and a colour, so
//   intensity = max over channels of Φ_c / (4π),  color = Φ / max_c Φ_c  (max channel = 1).
// With a photometric goal (flux in lm) the intensity is in candela, as KHR_lights_punctual
// specifies. With a radiometric goal (flux in W) it is radiant intensity in W/sr: viewers will
// read it as candela, so it is a relative brightness only (multiply by the source's luminous
// efficacy, e.g. 683 lm/W at 555 nm, for candela).
//
// Luminaires (lights with a luminaire name, GltfOptions::luminaires given): a KHR_lights_punctual
// spot light instead, pointing along the light's aim (the node's -Z turned onto it), intensity
// = the profile's peak candela at the light's flux, outerConeAngle where the profile falls below
// 1 % of its peak (at most 90 degrees), innerConeAngle where it falls to half; the light's
// extras name the luminaire and its photometric file.
//
// glTF is +Y up: when the scene's up is not +Y the scene sits under a root node whose rotation
// takes the scene's up to +Y; coordinates inside stay the scene's own.
#pragma once
#include "ilp/export.hpp"
#include <string>
#include <vector>

#include "ilp/design.hpp"
#include "ilp/luminaire.hpp"

namespace ilp {

class Scene;

struct GltfOptions {
    bool include_scene = true;  // false: the lights only (small files for large scenes)
    // The goal's luminaires, for designs made of them (null: every light a point light).
    const std::vector<Luminaire>* luminaires = nullptr;
};

// .gltf JSON with the buffer embedded as a base64 data URI.
ILP_API std::string design_to_gltf(const Scene& scene, const LightDesign& design, const GltfOptions& options = {});
// Binary .glb (JSON chunk + BIN chunk).
ILP_API std::string design_to_glb(const Scene& scene, const LightDesign& design, const GltfOptions& options = {});
// Chooses .glb (binary) or JSON by the path's extension; written with write_file_atomic.
ILP_API void write_design_gltf(const std::string& path, const Scene& scene, const LightDesign& design,
                       const GltfOptions& options = {}, const std::vector<std::string>& protected_inputs = {});

}  // namespace ilp
