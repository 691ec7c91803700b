// The orthonormal frame and pixel rays of a Camera, shared by the ray caster and the projection
// of markers so that both agree to the last bit.
#pragma once
#include <cmath>

#include "ilp/render.hpp"

namespace ilp {
namespace render {

struct CameraFrame {
    Vec3 forward, right, up;   // right = forward × up: x right, y up in the image
    float tan_half = 0;        // perspective: tan(fov/2)
    float aspect = 1;          // width / height

    explicit CameraFrame(const Camera& c);

    // Ray through the centre of pixel (px, py) (fractional pixel coordinates allowed).
    void ray(const Camera& c, float px, float py, Vec3& origin, Vec3& direction) const;
};

// The parameter interval of origin + t·direction that lies at or below the camera's cut.
// Returns false when none of the ray does.
bool cut_interval(const Camera& c, Vec3 origin, Vec3 direction, float& t_near, float& t_far);

}  // namespace render
}  // namespace ilp
