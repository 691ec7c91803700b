// Luminaire helpers (luminaire.hpp): the aim of a type and the profiles estimators take.
#include "ilp/luminaire.hpp"

#include <algorithm>

#include "ilp/error.hpp"

namespace ilp {

Vec3 luminaire_aim(const Luminaire& luminaire, Vec3 up) {
    switch (luminaire.aim) {
        case AimRule::Down: return up * -1.0f;
        case AimRule::Vector: return luminaire.aim_vector;
        case AimRule::Free: break;
    }
    throw Error("luminaire '" + luminaire.name +
                "': \"aim\": \"free\" has no single aim (the luminaire solver aims each light within max_tilt of "
                "down)");
}

std::vector<EmissionProfile> luminaire_profiles(const std::vector<Luminaire>& luminaires) {
    std::vector<EmissionProfile> out;
    out.reserve(luminaires.size());
    for (const Luminaire& l : luminaires) out.push_back(l.photometry.profile());
    return out;
}

int find_luminaire(const std::vector<Luminaire>& luminaires, const std::string& name) {
    for (size_t i = 0; i < luminaires.size(); ++i)
        if (luminaires[i].name == name) return int(i);
    return -1;
}

std::vector<LightEmission> design_emission(const std::vector<Light>& lights, const std::vector<Luminaire>& luminaires) {
    std::vector<LightEmission> out;
    out.reserve(lights.size());
    for (size_t l = 0; l < lights.size(); ++l) {
        const Light& light = lights[l];
        if (light.luminaire.empty()) {
            out.push_back(LightEmission{});
            continue;
        }
        const int t = find_luminaire(luminaires, light.luminaire);
        if (t < 0)
            throw Error("light " + std::to_string(l + 1) + " is a '" + light.luminaire +
                        "', which the goal's \"luminaires\" do not name");
        const float len = length(light.aim);
        if (!(len > 0.5f && len < 1.5f))
            throw Error("light " + std::to_string(l + 1) + " (a '" + light.luminaire + "') has no unit aim");
        out.push_back(aimed_emission(uint32_t(t), light.aim * (1.0f / len)));
    }
    return out;
}

bool uses_luminaires(const std::vector<Light>& lights) {
    return std::any_of(lights.begin(), lights.end(), [](const Light& l) { return !l.luminaire.empty(); });
}

}  // namespace ilp
