// The admissible space (see ilp/admissible_space.hpp): conservative voxelisation, 6-connected
// components of free voxels, and the rule that says which of them are rooms.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <string>

#include "candidates/admissible_space_impl.hpp"
#include "parallel/parallel_for.hpp"
#include "geometry/triangle_box.hpp"
#include "ilp/error.hpp"
#include "ilp/scene.hpp"
#include "core/number_text.hpp"

namespace ilp {

namespace {

std::string number_text(double v) {
    return ::ilp::core::printf_number("%g", v);
}

// Extent along the scene's up direction of a box.
float height_along(Vec3 up, const Bounds& b) {
    Vec3 e = b.extent();
    return std::fabs(up.x) * e.x + std::fabs(up.y) * e.y + std::fabs(up.z) * e.z;
}

}  // namespace

int32_t AdmissibleSpace::Impl::faced_component(const Sensor& s) const {
    // Step off the surface along the measured side; at each step take the voxel there, or else
    // the nearest of its neighbours (a sensor beside a wall or a furniture face sits under voxels
    // that the face touches), provided a clear segment joins the sensor to its centre.
    const float eps = rays->epsilon();
    for (float t : {0.5f, 1.0f, 1.5f, 2.0f, 3.0f}) {
        Vec3 q = s.position + s.normal * (t * h);
        int64_t i, j, k;
        voxel_of(q, i, j, k);
        if (!inside(i, j, k)) return -1;
        int32_t c = label[index(i, j, k)];
        if (c >= 0) return rays->occluded(s.position, centre(i, j, k), eps) ? -1 : c;
        int32_t best = -1;
        float best_d = INFINITY;
        for (int64_t dz = -1; dz <= 1; ++dz)
            for (int64_t dy = -1; dy <= 1; ++dy)
                for (int64_t dx = -1; dx <= 1; ++dx) {
                    if (!inside(i + dx, j + dy, k + dz)) continue;
                    int32_t nc = label[index(i + dx, j + dy, k + dz)];
                    if (nc < 0) continue;
                    Vec3 cc = centre(i + dx, j + dy, k + dz);
                    if (!(dot(cc - s.position, s.normal) > 0)) continue;  // on the measured side
                    float d = length(cc - q);
                    if (d < best_d && !rays->occluded(s.position, cc, eps)) {
                        best_d = d;
                        best = nc;
                    }
                }
        if (best >= 0) return best;
    }
    return -1;
}

bool AdmissibleSpace::Impl::contains(Vec3 p) const {
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) return false;
    int64_t i, j, k;
    voxel_of(p, i, j, k);
    if (!inside(i, j, k)) return outside_admissible;
    int32_t c = label[index(i, j, k)];
    if (c >= 0) return admissible[size_t(c)] != 0;
    // A surface touches p's voxel: p is in admissible air when a clear segment joins it to the
    // centre of an admissible free neighbour (same open space, not behind that surface).
    const float eps = rays->epsilon();
    for (int64_t dz = -1; dz <= 1; ++dz)
        for (int64_t dy = -1; dy <= 1; ++dy)
            for (int64_t dx = -1; dx <= 1; ++dx) {
                int64_t a = i + dx, b = j + dy, e = k + dz;
                if (!inside(a, b, e)) {
                    if (outside_admissible && !rays->occluded(p, p + Vec3(float(dx), float(dy), float(dz)) * h, eps))
                        return true;
                    continue;
                }
                int32_t nc = label[index(a, b, e)];
                if (nc < 0 || !admissible[size_t(nc)]) continue;
                if (!rays->occluded(p, centre(a, b, e), eps)) return true;
            }
    return false;
}

AdmissibleSpace AdmissibleSpace::build(const Scene& scene, const SensorSet& seeds, const AdmissibleSpaceOptions& o) {
    auto bad = [&](const std::string& m) { throw Error(scene.source(), 0, "admissible space: " + m); };
    if (!(o.voxel_size >= 0) || !std::isfinite(o.voxel_size)) bad("voxel_size must be a finite number >= 0");
    if (o.voxel_budget < 64) bad("voxel_budget must be at least 64");
    if (!(o.min_height_fraction >= 0 && o.min_height_fraction <= 1)) bad("min_height_fraction must lie in [0, 1]");
    if (!(o.min_volume_fraction >= 0 && o.min_volume_fraction <= 1)) bad("min_volume_fraction must lie in [0, 1]");
    const Bounds sb = scene.bounds();
    if (sb.empty()) bad("the scene has no extent");

    auto impl = std::make_shared<Impl>();
    impl->rays = std::make_shared<geometry::RayScene>(scene);
    Vec3 ext = sb.extent();
    const float longest = std::max({ext.x, ext.y, ext.z});
    if (!(longest > 0) || !std::isfinite(longest)) bad("the scene has no extent");
    // Count with one voxel of margin on each side, so that the outside is one connected shell.
    auto count_for = [&](double h) {
        double c = 1;
        for (int a = 0; a < 3; ++a) c *= std::ceil(double(ext[a]) / h) + 2;
        return c;
    };
    double h = o.voxel_size;
    if (h == 0) {
        double vol = 1;
        for (int a = 0; a < 3; ++a) vol *= std::max(double(ext[a]), double(longest) * 1e-2);
        h = std::cbrt(vol / double(o.voxel_budget));
        while (count_for(h) > double(o.voxel_budget)) h *= 1.05;
    } else if (count_for(h) > 4.0 * double(o.voxel_budget)) {
        bad("a voxel size of " + number_text(h) + " gives " + number_text(count_for(h)) + " voxels (budget " +
            number_text(double(o.voxel_budget)) + "); use a larger voxel size");
    }
    impl->h = float(h);
    for (int a = 0; a < 3; ++a) {
        impl->n[a] = int64_t(std::ceil(double(ext[a]) / h)) + 2;
        impl->origin[a] = sb.lo[a] - impl->h;
    }
    const size_t total = size_t(impl->n[0] * impl->n[1] * impl->n[2]);

    // 1. Solid voxels: every voxel a triangle touches (slightly enlarged, so that a surface lying
    //    exactly on a voxel face closes both neighbours).
    std::vector<std::atomic<uint8_t>> solid(total);
    for (auto& s : solid) s.store(0, std::memory_order_relaxed);
    const auto& tris = scene.triangles();
    const auto& pos = scene.positions();
    const Vec3 half = Vec3(1, 1, 1) * (0.5f * impl->h * (1 + 1e-3f));
    parallel::parallel_chunks(tris.size(), 256, [&](size_t lo, size_t hi) {
        for (size_t t = lo; t < hi; ++t) {
            const Vec3 a = pos[tris[t].v[0]], b = pos[tris[t].v[1]], c = pos[tris[t].v[2]];
            int64_t i0[3], i1[3];
            for (int d = 0; d < 3; ++d) {
                float mn = std::min({a[d], b[d], c[d]}), mx = std::max({a[d], b[d], c[d]});
                i0[d] = std::max<int64_t>(0, int64_t(std::floor((mn - impl->origin[d]) / impl->h - 0.01f)));
                i1[d] = std::min<int64_t>(impl->n[d] - 1, int64_t(std::floor((mx - impl->origin[d]) / impl->h + 0.01f)));
            }
            for (int64_t k = i0[2]; k <= i1[2]; ++k)
                for (int64_t j = i0[1]; j <= i1[1]; ++j)
                    for (int64_t i = i0[0]; i <= i1[0]; ++i) {
                        size_t idx = impl->index(i, j, k);
                        if (solid[idx].load(std::memory_order_relaxed)) continue;
                        if (geometry::triangle_overlaps_box(a, b, c, impl->centre(i, j, k), half))
                            solid[idx].store(1, std::memory_order_relaxed);
                    }
        }
    });

    // 2. Components of free voxels (6-connected), in a fixed scan order: deterministic labels.
    impl->label.assign(total, -1);
    std::vector<size_t> queue;
    const Vec3 up = scene.up();
    for (int64_t k = 0; k < impl->n[2]; ++k)
        for (int64_t j = 0; j < impl->n[1]; ++j)
            for (int64_t i = 0; i < impl->n[0]; ++i) {
                size_t start = impl->index(i, j, k);
                if (solid[start].load(std::memory_order_relaxed) || impl->label[start] >= 0) continue;
                const int32_t id = int32_t(impl->all.size());
                AirComponent comp;
                size_t voxels = 0;
                int64_t lo[3] = {i, j, k}, hi[3] = {i, j, k};
                queue.clear();
                queue.push_back(start);
                impl->label[start] = id;
                for (size_t q = 0; q < queue.size(); ++q) {
                    size_t v = queue[q];
                    int64_t x = int64_t(v % size_t(impl->n[0]));
                    int64_t y = int64_t((v / size_t(impl->n[0])) % size_t(impl->n[1]));
                    int64_t z = int64_t(v / size_t(impl->n[0] * impl->n[1]));
                    ++voxels;
                    lo[0] = std::min(lo[0], x); lo[1] = std::min(lo[1], y); lo[2] = std::min(lo[2], z);
                    hi[0] = std::max(hi[0], x); hi[1] = std::max(hi[1], y); hi[2] = std::max(hi[2], z);
                    if (x == 0 || y == 0 || z == 0 || x == impl->n[0] - 1 || y == impl->n[1] - 1 || z == impl->n[2] - 1)
                        comp.outside = true;
                    const int64_t nb[6][3] = {{x - 1, y, z}, {x + 1, y, z}, {x, y - 1, z},
                                              {x, y + 1, z}, {x, y, z - 1}, {x, y, z + 1}};
                    for (const auto& m : nb) {
                        if (!impl->inside(m[0], m[1], m[2])) continue;
                        size_t w = impl->index(m[0], m[1], m[2]);
                        if (impl->label[w] >= 0 || solid[w].load(std::memory_order_relaxed)) continue;
                        impl->label[w] = id;
                        queue.push_back(w);
                    }
                }
                comp.volume = double(voxels) * double(impl->h) * impl->h * impl->h;
                comp.bounds.lo = impl->origin + Vec3(float(lo[0]), float(lo[1]), float(lo[2])) * impl->h;
                comp.bounds.hi = impl->origin + Vec3(float(hi[0] + 1), float(hi[1] + 1), float(hi[2] + 1)) * impl->h;
                impl->all.push_back(comp);
            }

    // 3. Which components the sensors face, and which of those are rooms.
    for (const Sensor& s : seeds) {
        int32_t c = impl->faced_component(s);
        if (c >= 0) ++impl->all[size_t(c)].sensors;
    }
    impl->admissible.assign(impl->all.size(), 0);
    int32_t largest = -1;
    for (size_t c = 0; c < impl->all.size(); ++c)
        if (impl->all[c].sensors > 0 && (largest < 0 || impl->all[c].volume > impl->all[size_t(largest)].volume))
            largest = int32_t(c);
    if (largest < 0) {
        // No sensor opens onto free voxels (a goal finer than the voxels everywhere): every
        // component that touches nothing but air is kept, i.e. the space is the free voxels.
        for (size_t c = 0; c < impl->all.size(); ++c) impl->admissible[c] = 1;
        impl->outside_admissible = true;
    } else {
        const AirComponent& big = impl->all[size_t(largest)];
        const float big_h = height_along(up, big.bounds);
        for (size_t c = 0; c < impl->all.size(); ++c) {
            AirComponent& comp = impl->all[c];
            if (comp.sensors == 0) continue;
            bool room = int32_t(c) == largest ||
                        (height_along(up, comp.bounds) >= o.min_height_fraction * big_h &&
                         comp.volume >= o.min_volume_fraction * big.volume);
            if (comp.outside && int32_t(c) != largest && !o.outside_allowed) room = false;
            comp.admissible = room;
            impl->admissible[c] = room ? 1 : 0;
        }
        impl->outside_admissible = o.outside_allowed || big.outside;
        if (o.outside_allowed)
            for (size_t c = 0; c < impl->all.size(); ++c)
                if (impl->all[c].outside) { impl->admissible[c] = 1; impl->all[c].admissible = true; }
    }
    for (size_t c = 0; c < impl->all.size(); ++c) {
        if (impl->admissible[c]) impl->admissible_volume += impl->all[c].volume;
        if (impl->all[c].sensors > 0) impl->faced.push_back(impl->all[c]);
    }
    std::stable_sort(impl->faced.begin(), impl->faced.end(),
                     [](const AirComponent& a, const AirComponent& b) { return a.volume > b.volume; });
    AdmissibleSpace out;
    out.impl_ = impl;
    return out;
}

bool AdmissibleSpace::contains(Vec3 p) const { return !impl_ || impl_->contains(p); }

bool AdmissibleSpace::faces_admissible(const Sensor& sensor) const {
    if (!impl_) return true;
    int32_t c = impl_->faced_component(sensor);
    return c < 0 || impl_->admissible[size_t(c)] != 0;
}

float AdmissibleSpace::voxel_size() const { return impl_ ? impl_->h : 0.0f; }

const std::vector<AirComponent>& AdmissibleSpace::components() const {
    static const std::vector<AirComponent> none;
    return impl_ ? impl_->faced : none;
}

bool AdmissibleSpace::any_admissible_in(const Bounds& box) const {
    if (!impl_) return true;
    const Impl& m = *impl_;
    int64_t lo[3], hi[3];
    m.voxel_of(box.lo, lo[0], lo[1], lo[2]);
    m.voxel_of(box.hi, hi[0], hi[1], hi[2]);
    bool beyond = false;
    for (int a = 0; a < 3; ++a) {
        if (lo[a] < 0 || hi[a] >= m.n[a]) beyond = true;
        lo[a] = std::max<int64_t>(lo[a], 0);
        hi[a] = std::min<int64_t>(hi[a], m.n[a] - 1);
        if (lo[a] > hi[a]) return m.outside_admissible;
    }
    for (int64_t k = lo[2]; k <= hi[2]; ++k)
        for (int64_t j = lo[1]; j <= hi[1]; ++j)
            for (int64_t i = lo[0]; i <= hi[0]; ++i) {
                int32_t c = m.label[m.index(i, j, k)];
                if (c >= 0 && m.admissible[size_t(c)]) return true;
            }
    return beyond && m.outside_admissible;
}

double AdmissibleSpace::admissible_volume() const { return impl_ ? impl_->admissible_volume : 0.0; }

}  // namespace ilp
