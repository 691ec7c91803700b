// Sees-a-sensor, exactly as "every facing sensor by an Embree shadow ray", but cheaper:
//
// - Sensors are visited along a Morton curve, starting with the sensor the previous visible
//   point saw: visible points usually stop at the first ray.
// - A point that sees nothing must rule out every facing sensor. Most of those segments are
//   blocked by a triangle that also blocked a recent segment (the same wall or vault seen from
//   the same point towards a neighbouring sensor, or from the neighbouring cell towards the same
//   sensor), so the last blockers are kept and each segment is first tested against them in
//   double precision. Only a crossing that is unambiguous — well inside the triangle, well
//   inside the segment's (epsilon, length - epsilon) window, not grazing — settles the segment
//   as blocked; Embree, which tests the same triangle with errors far below that margin, would
//   report it blocked too. Everything else, and every "visible" answer, comes from Embree. So
//   the cache only skips rays whose answer is known; which points pass cannot change.
#include "candidates/sensor_visibility.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "random/random.hpp"
#include "ilp/scene.hpp"

namespace ilp {
namespace candidates {

namespace {

// 10 bits per axis, interleaved: sensors close in space get close codes.
uint32_t morton(Vec3 p, const Bounds& b) {
    uint32_t code = 0;
    uint32_t c[3];
    for (int a = 0; a < 3; ++a) {
        float ext = b.hi[a] - b.lo[a];
        float q = ext > 0 ? (p[a] - b.lo[a]) / ext : 0.0f;
        c[a] = uint32_t(std::clamp(q, 0.0f, 1.0f) * 1023.0f);
    }
    for (int bit = 9; bit >= 0; --bit)
        for (int a = 0; a < 3; ++a) code = (code << 1) | ((c[a] >> bit) & 1u);
    return code;
}

}  // namespace

SensorVisibility::SensorVisibility(const Scene& scene, const geometry::RayScene& rays, const SensorSet& sensors)
    : scene_(scene), rays_(rays), sensors_(sensors) {
    Bounds sb;
    for (const Sensor& s : sensors) sb.extend(s.position);
    std::vector<uint32_t> code(sensors.size());
    for (size_t i = 0; i < sensors.size(); ++i) code[i] = morton(sensors[i].position, sb);
    order_.resize(sensors.size());
    std::iota(order_.begin(), order_.end(), 0u);
    std::stable_sort(order_.begin(), order_.end(), [&](uint32_t a, uint32_t b) { return code[a] < code[b]; });

    // The margin dwarfs Embree's float error, which scales with the coordinates' magnitude and
    // with the scene's size (ray lengths): 1e-4 of either is some 800 float ulps.
    const Bounds& b = scene.bounds();
    double size = 1, mag = 0;
    if (!b.empty()) {
        size = double(length(b.extent()));
        for (int a = 0; a < 3; ++a) mag = std::max({mag, std::fabs(double(b.lo[a])), std::fabs(double(b.hi[a]))});
    }
    margin_ = 1e-4 * std::max({size, mag, 1e-3});
    // Embree built with back-face culling would pass through triangles the test counts.
    cache_ = !rays.culls_back_faces();
}

void SensorVisibility::prepare(uint32_t triangle, Blocker& b) const {
    b.valid = false;
    const auto& tri = scene_.triangles()[triangle];
    double v[3][3];
    for (int i = 0; i < 3; ++i) {
        Vec3 p = scene_.positions()[tri.v[i]];
        v[i][0] = p.x, v[i][1] = p.y, v[i][2] = p.z;
    }
    double e1[3], e2[3];
    for (int k = 0; k < 3; ++k) e1[k] = v[1][k] - v[0][k], e2[k] = v[2][k] - v[0][k];
    double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
    double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (!(len > 0) || !std::isfinite(len)) return;
    for (int k = 0; k < 3; ++k) b.n[k] = n[k] / len;
    b.offset = b.n[0] * v[0][0] + b.n[1] * v[0][1] + b.n[2] * v[0][2];
    for (int i = 0; i < 3; ++i) {
        const double* a = v[i];
        const double* c = v[(i + 1) % 3];
        double e[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
        // n × e points into the triangle for counter-clockwise (about n) vertices, which is
        // how n was built.
        double m[3] = {b.n[1] * e[2] - b.n[2] * e[1], b.n[2] * e[0] - b.n[0] * e[2], b.n[0] * e[1] - b.n[1] * e[0]};
        double ml = std::sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);
        if (!(ml > 0)) return;
        for (int k = 0; k < 3; ++k) b.edge_n[i][k] = m[k] / ml;
        b.edge_c[i] = b.edge_n[i][0] * a[0] + b.edge_n[i][1] * a[1] + b.edge_n[i][2] * a[2];
    }
    b.valid = true;
}

bool SensorVisibility::surely_blocks(const Blocker& b, const double p[3], Vec3 target, double length) const {
    if (!b.valid) return false;
    const double s[3] = {target.x, target.y, target.z};
    double dp = b.n[0] * p[0] + b.n[1] * p[1] + b.n[2] * p[2] - b.offset;
    double ds = b.n[0] * s[0] + b.n[1] * s[1] + b.n[2] * s[2] - b.offset;
    if ((dp > 0) == (ds > 0)) return false;
    double den = dp - ds;  // = length · sin(angle between segment and plane)
    if (!(std::fabs(den) >= 1e-2 * length)) return false;  // grazing: leave it to Embree
    double f = dp / den, t = f * length;
    const double eps = rays_.epsilon();
    if (!(t > eps + margin_ && t < length - eps - margin_)) return false;
    double x[3] = {p[0] + (s[0] - p[0]) * f, p[1] + (s[1] - p[1]) * f, p[2] + (s[2] - p[2]) * f};
    for (int i = 0; i < 3; ++i)
        if (!(b.edge_n[i][0] * x[0] + b.edge_n[i][1] * x[1] + b.edge_n[i][2] * x[2] - b.edge_c[i] > margin_)) return false;
    return true;
}

bool SensorVisibility::sees_any(Vec3 p, Walk& w) const {
    const size_t n = sensors_.size();
    if (n == 0) return false;
    const float eps = rays_.epsilon();
    const double pd[3] = {p.x, p.y, p.z};
    const uint32_t hint = w.hint_;
    for (size_t k = 0; k <= n; ++k) {
        uint32_t si;
        if (k == 0) {
            if (hint == Walk::kNone || hint >= n) continue;
            si = hint;
        } else {
            si = order_[k - 1];
            if (si == hint) continue;
        }
        const Sensor& s = sensors_[si];
        if (!(dot(s.normal, p - s.position) > 0)) continue;
        // The same segment RayScene::occluded_from() traces, so the same answer.
        Vec3 d = s.position - p;
        float len = length(d);
        if (!(len > 2 * eps)) {  // coincident points: nothing between them
            w.hint_ = si;
            return true;
        }
        if (cache_) {
            if (surely_blocks(w.recent_[0], pd, s.position, len)) continue;
            if (surely_blocks(w.recent_[1], pd, s.position, len)) {
                std::swap(w.recent_[0], w.recent_[1]);
                continue;
            }
            uint32_t m = w.memo_[si];
            if (m != Walk::kNone && surely_blocks(w.blockers_[m], pd, s.position, len)) {
                w.recent_[1] = w.blockers_[m];
                continue;
            }
        }
        auto hit = rays_.intersect(p, d / len, eps, len - eps);
        if (!hit) {
            w.hint_ = si;
            return true;
        }
        if (!cache_) continue;
        uint32_t& m = w.memo_[si];
        if (m == Walk::kNone) {
            m = uint32_t(w.blockers_.size());
            w.blockers_.emplace_back();
        }
        prepare(hit->triangle, w.blockers_[m]);
        w.recent_[1] = w.recent_[0];
        w.recent_[0] = w.blockers_[m];
    }
    return false;
}

bool SensorVisibility::sees_any_brute_force(Vec3 p, uint64_t salt) const {
    // Sensors are visited from a per-point start with a stride coprime to their count, so
    // neighbouring points probe different sensors first.
    const size_t n = sensors_.size();
    if (n == 0) return false;
    static const uint64_t primes[] = {7919, 104729, 1299709, 15485863, 32452843};
    uint64_t stride = 1;
    for (uint64_t q : primes)
        if (n % q != 0) {
            stride = q % n == 0 ? 1 : q;
            break;
        }
    uint64_t at = random::Random(salt).next() % n;
    const float eps = rays_.epsilon();
    Vec3 batch[geometry::RayScene::kPacket];
    int filled = 0;
    for (size_t k = 0; k < n; ++k, at = (at + stride) % n) {
        const Sensor& s = sensors_[at];
        if (!(dot(s.normal, p - s.position) > 0)) continue;
        batch[filled++] = s.position;
        if (filled == geometry::RayScene::kPacket) {
            if (rays_.occluded_from(p, batch, filled, eps) != (1u << filled) - 1) return true;
            filled = 0;
        }
    }
    return filled > 0 && rays_.occluded_from(p, batch, filled, eps) != (1u << filled) - 1;
}

}  // namespace candidates
}  // namespace ilp
