// Candidate lights (paper §3.3): a fine grid over the free space, thinned by filters in a fixed
// order, each reported with how many candidates remain:
//   grid -> free space -> away from goal -> near geometry (optional) -> sees a sensor (optional)
// or, with a mounting constraint, points on the mounting surfaces instead of the grid:
//   mounting -> free space -> away from goal -> sees a sensor (optional)
// "Near geometry" (paper §4) uses the exact closest-surface distance from Embree point queries
// rather than a voxelised, dilated mesh: it costs one query per surviving cell and has no
// voxelisation error. "Sees a sensor" lives in sensor_visibility.cpp: it is most of the cost.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <string>
#include <unordered_map>

#include "candidates/admissible_space_impl.hpp"
#include "candidates/constraint.hpp"
#include "candidates/sensor_visibility.hpp"
#include "parallel/parallel_for.hpp"
#include "random/random.hpp"
#include "geometry/ray_scene.hpp"
#include "geometry/surface_sampling.hpp"
#include "geometry/measured_side.hpp"
#include "ilp/candidates.hpp"
#include "ilp/error.hpp"
#include "ilp/scene.hpp"
#include "core/number_text.hpp"

namespace ilp {

namespace {

constexpr size_t kMaxCells = size_t(1) << 26;  // 67M cells: 8 bytes of flags each is still sane

std::string fmt_number(double v) {
    return ::ilp::core::printf_number("%g", v);
}

[[noreturn]] void nothing_left(const Scene& scene, const std::string& filter, const CandidateOptions& o,
                               size_t before, const SensorSet& sensors) {
    std::string advice;
    if (filter == "grid")
        advice = "the candidate domain holds no cell; check CandidateOptions::box (--box) and cell_size";
    else if (filter == "mounting")
        advice = "the mounting surfaces offer no point inside the candidate domain; check the mounting "
                 "selector and box";
    else if (filter == "free space")
        advice = "every cell lies within min_distance_geometry = " + fmt_number(o.min_distance_geometry) +
                 " of a surface; lower it (--min-distance-geometry) or use a finer cell_size";
    else if (filter == "admissible air")
        advice = "no cell lies in the air that the goal's surfaces face (the admissible space); check the "
                 "goal regions' facing/side, or give a box (--box) that says where lights may go";
    else if (filter == "admissible")
        advice = "no candidate passes the final placement check (mount offset, distances)";
    else if (filter == "away from goal")
        advice = "every remaining cell lies within min_distance_goal = " + fmt_number(o.min_distance_goal) +
                 " of a sensor; lower it (--min-distance-goal)";
    else if (filter == "near geometry")
        advice = "no remaining cell lies within near_geometry = " + fmt_number(o.near_geometry) +
                 " of a surface; raise it (--near-geometry) or use a finer cell_size";
    else
        advice = sensors.empty() ? "there are no sensors to see"
                                 : "no remaining candidate sees the measured side of any sensor; check "
                                   "the goal regions' facing/side, or turn require_visible off";
    throw Error(scene.source(), 0,
                "candidates: the \"" + filter + "\" filter removed the last " + std::to_string(before) +
                    " candidates: " + advice);
}

}  // namespace

SensorHash::SensorHash(const SensorSet& sensors, float radius) : r_(radius) {
    positions_.reserve(sensors.size());
    for (const Sensor& s : sensors) positions_.push_back(s.position);
    for (uint32_t i = 0; i < positions_.size(); ++i) buckets_[key(cell_of(positions_[i]))].push_back(i);
}

SensorHash::Cell SensorHash::cell_of(Vec3 p) const {
    return {{int64_t(std::floor(p.x / r_)), int64_t(std::floor(p.y / r_)), int64_t(std::floor(p.z / r_))}};
}

uint64_t SensorHash::key(const Cell& c) {
    // 21 bits per axis covers 2M cells of any size in each direction around the origin.
    auto f = [](int64_t v) { return uint64_t(v + (int64_t(1) << 20)) & 0x1FFFFFu; };
    return f(c.v[0]) | (f(c.v[1]) << 21) | (f(c.v[2]) << 42);
}

bool SensorHash::any_within(Vec3 p) const {
    if (positions_.empty()) return false;
    const Cell c = cell_of(p);
    const float r2 = r_ * r_;
    for (int64_t dz = -1; dz <= 1; ++dz)
        for (int64_t dy = -1; dy <= 1; ++dy)
            for (int64_t dx = -1; dx <= 1; ++dx) {
                auto it = buckets_.find(key({{c.v[0] + dx, c.v[1] + dy, c.v[2] + dz}}));
                if (it == buckets_.end()) continue;
                for (uint32_t i : it->second) {
                    Vec3 d = positions_[i] - p;
                    if (dot(d, d) < r2) return true;
                }
            }
    return false;
}

Vec3 CandidateSet::Constraint::onto_mount(Vec3 p, float radius) const {
    if (!mounting) return p;
    auto c = mounting->closest(p, radius);
    if (!c) return p;
    auto it = mounting_normals.find(c->triangle);
    if (it == mounting_normals.end()) return p;
    return c->point + it->second * mounting_offset;
}

bool CandidateSet::Constraint::admissible(Vec3 p) const {
    if (!domain.contains(p)) return false;
    if (free_distance > 0 && clearance && clearance->within(p, free_distance)) return false;
    if (near_geometry > 0 && !rays->within(p, near_geometry)) return false;
    if (goal_distance > 0 && goal.any_within(p)) return false;
    if (mounting) {
        // On the mount surface at its offset: the closest mount point is offset away (within
        // the tolerance), and p lies on its measured side.
        auto c = mounting->closest(p, mounting_offset + mounting_tolerance);
        if (!c || c->distance < mounting_offset - mounting_tolerance) return false;
        auto it = mounting_normals.find(c->triangle);
        if (it == mounting_normals.end() || !(dot(p - c->point, it->second) > 0)) return false;
    }
    if (space.valid()) return space.contains(p);
    if (!use_cells) return true;
    Vec3 q = (p - cells.origin) / cells.cell;
    int64_t i = int64_t(std::floor(q.x)), j = int64_t(std::floor(q.y)), k = int64_t(std::floor(q.z));
    if (mounted) {
        // Mounted candidates lie off the cell centres; the side test above already keeps p in
        // front of its surface, so being near a surviving candidate is enough.
        for (int64_t dz = -1; dz <= 1; ++dz)
            for (int64_t dy = -1; dy <= 1; ++dy)
                for (int64_t dx = -1; dx <= 1; ++dx)
                    if (cells.get(i + dx, j + dy, k + dz)) return true;
        return false;
    }
    // p is admissible when a clear line joins it to the centre of a surviving cell (its own or
    // a neighbour): it is then in the same open space, not behind a wall nor inside a solid,
    // even where p's own cell centre was dropped or lies on the other side of a thin wall.
    const float eps = rays->epsilon();
    if (cells.get(i, j, k) && !rays->occluded(p, cells.centre(i, j, k), eps)) return true;
    for (int64_t dz = -1; dz <= 1; ++dz)
        for (int64_t dy = -1; dy <= 1; ++dy)
            for (int64_t dx = -1; dx <= 1; ++dx) {
                if ((dx | dy | dz) == 0 || !cells.get(i + dx, j + dy, k + dz)) continue;
                if (!rays->occluded(p, cells.centre(i + dx, j + dy, k + dz), eps)) return true;
            }
    return false;
}

bool CandidateSet::admissible(Vec3 p) const {
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) return false;
    if (!constraint_) return domain_.contains(p);
    return constraint_->admissible(p);
}

bool CandidateSet::mounted() const { return constraint_ && constraint_->mounting != nullptr; }

const AdmissibleSpace* CandidateSet::space() const {
    return constraint_ && constraint_->space.valid() ? &constraint_->space : nullptr;
}

CandidateSet::MoveFrame CandidateSet::move_frame(Vec3 p) const {
    MoveFrame f;
    f.origin = p;
    f.axis[0] = {1, 0, 0};
    f.axis[1] = {0, 1, 0};
    f.axis[2] = {0, 0, 1};
    if (!mounted()) return f;
    // The mount's tangent plane at the closest mount point: moves stay on the surface.
    auto c = constraint_->mounting->closest(p, 4 * constraint_->mounting_offset + cell_size_);
    if (!c) return f;
    auto it = constraint_->mounting_normals.find(c->triangle);
    const Vec3 n = it != constraint_->mounting_normals.end() ? it->second : normalize(p - c->point);
    // The world axis least aligned with n, made orthogonal to it, then the third by a cross.
    int least = 0;
    for (int a = 1; a < 3; ++a)
        if (std::fabs(n[a]) < std::fabs(n[least])) least = a;
    Vec3 w;
    w[least] = 1;
    Vec3 t1 = normalize(w - n * dot(w, n));
    Vec3 t2 = normalize(cross(n, t1));
    f.axis[0] = t1;
    f.axis[1] = t2;
    f.axis[2] = n;
    f.dims = 2;
    return f;
}

Vec3 CandidateSet::place(const MoveFrame& f, const float* u) const {
    Vec3 p = f.origin;
    float moved = 0;
    for (int d = 0; d < f.dims; ++d) {
        p = p + f.axis[d] * u[d];
        moved += std::fabs(u[d]);
    }
    if (f.dims == 3 || !mounted()) return p;
    return constraint_->onto_mount(p, 2 * moved + 4 * constraint_->mounting_offset + cell_size_);
}

CandidateOptions apply_placement(CandidateOptions o, const Placement& p) {
    if (p.mount) o.mounting = p.mount;
    if (p.mount_offset) o.mounting_offset = *p.mount_offset;
    if (p.box) o.box = p.box;
    if (p.min_distance_geometry) o.min_distance_geometry = *p.min_distance_geometry;
    if (p.min_distance_goal) o.min_distance_goal = *p.min_distance_goal;
    if (p.near_geometry) o.near_geometry = *p.near_geometry;
    if (p.outside) o.space_options.outside_allowed = *p.outside;
    return o;
}

AdmissibleSpace build_admissible_space(const Scene& scene, const SensorSet& sensors, const CandidateOptions& o) {
    if (o.space) return *o.space;
    AdmissibleSpace space = AdmissibleSpace::build(scene, sensors, o.space_options);
    // A box that holds none of the building's air says the lights go outside (a facade, a
    // courtyard); a box that merely overlaps the outside keeps them in.
    if (o.box && !o.space_options.outside_allowed && !space.any_admissible_in(*o.box)) {
        AdmissibleSpaceOptions so = o.space_options;
        so.outside_allowed = true;
        space = AdmissibleSpace::build(scene, sensors, so);
    }
    return space;
}

CandidateSet CandidateSet::from_positions(std::vector<Vec3> positions, Bounds domain) {
    CandidateSet c;
    c.positions_ = std::move(positions);
    c.domain_ = domain;
    c.report_.push_back({"explicit", c.positions_.size()});
    return c;
}

namespace {

// The options build() refuses, naming the field.
void check_build_options(const Scene& scene, const CandidateOptions& o) {
    auto bad = [&](const std::string& m) { throw Error(scene.source(), 0, "candidates: " + m); };
    if (!(o.min_distance_geometry >= 0) || !std::isfinite(o.min_distance_geometry)) bad("min_distance_geometry must be >= 0");
    if (!(o.min_distance_goal >= 0) || !std::isfinite(o.min_distance_goal)) bad("min_distance_goal must be >= 0");
    if (!(o.near_geometry >= 0) || !std::isfinite(o.near_geometry)) bad("near_geometry must be >= 0");
    if (!(o.cell_size >= 0) || !std::isfinite(o.cell_size)) bad("cell_size must be >= 0");
    if (o.cell_size == 0 && o.target_count == 0) bad("target_count must be > 0 when cell_size is 0");
    if (!(o.mounting_offset > 0) && o.mounting) bad("mounting_offset must be > 0");

    if (o.box) {
        // Embree's rays are valid within about +-1.8e18; the same bound the scene loader uses.
        constexpr float kMaxCoordinate = 1e18f;
        for (int a = 0; a < 3; ++a)
            if (!std::isfinite(o.box->lo[a]) || !std::isfinite(o.box->hi[a]) || std::fabs(o.box->lo[a]) > kMaxCoordinate ||
                std::fabs(o.box->hi[a]) > kMaxCoordinate)
                bad("the candidate box reaches beyond +-1e18 scene units (or is not finite); give a box inside the scene");
    }
}

// The candidate points of one build, before and through the filters.
struct BuildPoints {
    std::vector<Vec3> pts;
    std::vector<size_t> cell_of;  // grid cell of each point (grid mode)
};

// Grid mode: one point at the centre of every cell of the domain.
void grid_points(const Scene& scene, const SensorSet& sensors, const CandidateOptions& o, const CellGrid& grid,
                 const int64_t n[3], const Bounds& domain, BuildPoints& b, std::vector<FilterReport>& report) {
    std::vector<Vec3>& pts = b.pts;
    std::vector<size_t>& cell_of = b.cell_of;
    pts.reserve(grid.size());
    for (int64_t k = 0; k < n[2]; ++k)
        for (int64_t j = 0; j < n[1]; ++j)
            for (int64_t i = 0; i < n[0]; ++i) {
                Vec3 c = grid.centre(i, j, k);
                // Grid rounding may push an outermost centre a hair outside a thin domain.
                pts.push_back(min(max(c, domain.lo), domain.hi));
                cell_of.push_back(grid.index(i, j, k));
            }
    report.push_back({"grid", pts.size()});
    if (pts.empty()) nothing_left(scene, "grid", o, 0, sensors);
}

// Mount mode: points spread over the mount's surfaces at the offset, the grid re-laid over the
// loosened domain for admissible(), and the clearance of every other surface. (A template: the
// constraint is CandidateSet's private type, named by build().)
template <class Constraint>
void mount_points(const Scene& scene, const SensorSet& sensors, const CandidateOptions& o, Constraint* constraint,
                  const std::shared_ptr<const geometry::RayScene>& rays, const Bounds& domain, float cell, int64_t n[3],
                  BuildPoints& b, Bounds& out_domain, std::vector<FilterReport>& report) {
    auto bad = [&](const std::string& m) { throw Error(scene.source(), 0, "candidates: " + m); };
    std::vector<Vec3>& pts = b.pts;
    CellGrid& grid = constraint->cells;
    std::vector<uint32_t> tris;
    try {
        tris = o.mounting->select(scene, "mounting");
    } catch (const Error& e) {
        bad(e.what());
    }
    geometry::AreaTable table = geometry::area_table(scene, tris);
    if (table.triangles.empty()) bad("the mounting selector selects no triangles");
    double count_d = std::max(1.0, std::round(table.total() / (double(cell) * cell)));
    if (!(count_d <= double(kMaxCells)))
        bad("the mounting surfaces would hold " + fmt_number(count_d) + " candidates; use a larger cell_size");
    size_t count = size_t(count_d);
    random::Random rng(random::stream_seed(0x6D6F756E74ull, 0));  // "mount": fixed, reproducible
    auto samples = geometry::sample_area(scene, table, count, rng);
    ilp::geometry::SideResolver sides(scene, *o.mounting);
    sides.prepare(table.triangles, [&]() -> const geometry::RayScene& { return *rays; });
    for (uint32_t t : table.triangles) constraint->mounting_normals[t] = sides.normal(t);
    Bounds loose = domain;
    loose.lo = loose.lo - Vec3(1, 1, 1) * o.mounting_offset;
    loose.hi = loose.hi + Vec3(1, 1, 1) * o.mounting_offset;
    for (const auto& s : samples) {
        Vec3 p = s.position + sides.normal(s.triangle) * o.mounting_offset;
        if (loose.contains(p)) pts.push_back(p);
    }
    out_domain = loose;
    constraint->domain = loose;
    double md[3];
    for (int a = 0; a < 3; ++a) md[a] = std::ceil(double(loose.extent()[a]) / cell) + 1;
    if (!(md[0] * md[1] * md[2] <= double(kMaxCells)))
        bad("the mounting domain needs too many cells of size " + fmt_number(cell) + "; use a larger cell_size");
    for (int a = 0; a < 3; ++a) {
        n[a] = int64_t(md[a]);
        grid.n[a] = n[a];
        grid.origin[a] = loose.lo[a] - 0.5f * cell;
    }
    constraint->free_distance = o.min_distance_geometry;
    {
        // The mount itself is at the offset by construction; every other surface (walls, a
        // beam, furniture) must be min_distance_geometry away.
        std::vector<char> on_mount(scene.triangle_count(), 0);
        for (uint32_t t : table.triangles) on_mount[t] = 1;
        std::vector<uint32_t> others;
        for (uint32_t t = 0; t < scene.triangle_count(); ++t)
            if (!on_mount[t]) others.push_back(t);
        constraint->clearance = others.empty() ? nullptr : std::make_shared<geometry::RayScene>(scene, others);
    }
    constraint->near_geometry = 0;
    constraint->mounting = std::make_shared<geometry::RayScene>(scene, table.triangles);
    constraint->mounting_offset = o.mounting_offset;
    // "On its mount" within 2 % of the offset and never more than 1 mm (scene units taken as
    // metres); the moves place lights at the offset exactly, so this only absorbs rounding.
    constraint->mounting_tolerance = std::min(0.02f * o.mounting_offset, 1e-3f);
    report.push_back({"mounting", pts.size()});
    if (pts.empty()) nothing_left(scene, "mounting", o, count, sensors);
}

}  // namespace

CandidateSet CandidateSet::build(const Scene& scene, const SensorSet& sensors, const CandidateOptions& o) {
    check_build_options(scene, o);
    auto bad = [&](const std::string& m) { throw Error(scene.source(), 0, "candidates: " + m); };
    CandidateSet out;
    auto constraint = std::make_shared<Constraint>();
    std::shared_ptr<const geometry::RayScene> rays;
    if (o.admissible_air) {
        constraint->space = build_admissible_space(scene, sensors, o);
        rays = constraint->space.internals()->rays;  // one BVH of the scene for both
    } else {
        rays = std::make_shared<geometry::RayScene>(scene);
    }
    constraint->rays = rays;
    constraint->clearance = rays;

    Bounds domain = o.box ? *o.box : scene.bounds();
    if (!o.box && !o.mounting) {
        domain.lo = domain.lo + Vec3(1, 1, 1) * o.min_distance_geometry;
        domain.hi = domain.hi - Vec3(1, 1, 1) * o.min_distance_geometry;
    }
    if (domain.empty()) bad("the candidate domain is empty (a scene or box thinner than 2 x min_distance_geometry?)");
    Vec3 ext = domain.extent();
    float cell = o.cell_size;
    if (cell == 0) {
        double volume = double(ext.x) * ext.y * ext.z;
        if (!(volume > 0)) bad("the candidate domain is flat; give a box or a cell_size");
        cell = float(std::cbrt(volume / double(o.target_count)));
    }
    if (!(cell > 0) || !std::isfinite(cell)) bad("the cell size " + fmt_number(cell) + " is not a positive finite number");
    // Counts in double first: an absurd extent / cell ratio must be refused, not overflow int64.
    double nd[3];
    for (int a = 0; a < 3; ++a) nd[a] = std::max(1.0, std::round(double(ext[a]) / double(cell)));
    if (nd[0] * nd[1] * nd[2] > double(kMaxCells))
        bad("a cell size of " + fmt_number(cell) + " gives " + fmt_number(nd[0] * nd[1] * nd[2]) +
            " cells; use a larger cell_size or a smaller target_count");
    int64_t n[3];
    // Rounded, and centred in the domain, so every centre lies inside it (see grid below).
    for (int a = 0; a < 3; ++a) n[a] = int64_t(nd[a]);
    CellGrid& grid = constraint->cells;
    grid.cell = cell;
    for (int a = 0; a < 3; ++a) {
        grid.n[a] = n[a];
        grid.origin[a] = domain.center()[a] - 0.5f * float(n[a]) * cell;
    }
    out.cell_size_ = cell;
    out.domain_ = domain;
    constraint->domain = domain;
    constraint->free_distance = o.min_distance_geometry;
    constraint->near_geometry = o.near_geometry;

    BuildPoints points;
    std::vector<Vec3>& pts = points.pts;
    std::vector<size_t>& cell_of = points.cell_of;
    if (!o.mounting) grid_points(scene, sensors, o, grid, n, domain, points, out.report_);
    else mount_points(scene, sensors, o, constraint.get(), rays, domain, cell, n, points, out.domain_, out.report_);

    // keep[i]: 1 while point i survives; flags are per point so threads never share a byte.
    std::vector<uint8_t> keep(pts.size(), 1);
    auto remaining = [&] { return size_t(std::count(keep.begin(), keep.end(), uint8_t(1))); };
    auto apply = [&](const char* name, auto predicate, size_t chunk) {
        size_t before = remaining();
        parallel::parallel_chunks(pts.size(), chunk, [&](size_t lo, size_t hi) {
            for (size_t i = lo; i < hi; ++i)
                if (keep[i] && !predicate(i)) keep[i] = 0;
        });
        size_t after = remaining();
        out.report_.push_back({name, after});
        if (after == 0) nothing_left(scene, name, o, before, sensors);
    };

    const float free_d = constraint->free_distance;
    const geometry::RayScene* clear = constraint->clearance.get();
    apply("free space", [&](size_t i) { return free_d <= 0 || !clear || !clear->within(pts[i], free_d); }, 1024);
    if (o.min_distance_goal > 0) {
        constraint->goal = SensorHash(sensors, o.min_distance_goal);
        constraint->goal_distance = o.min_distance_goal;
    }
    if (o.admissible_air) {
        // One definition of where a light may be (admissible()), so the grid, the search and
        // the refinement agree; visibility is only a filter here, decided for the survivors.
        const AdmissibleSpace& space = constraint->space;
        apply("admissible air", [&](size_t i) { return space.contains(pts[i]); }, 1024);
        apply("away from goal", [&](size_t i) { return !constraint->goal.any_within(pts[i]); }, 1024);
        if (o.near_geometry > 0 && !o.mounting)
            apply("near geometry", [&](size_t i) { return rays->within(pts[i], o.near_geometry); }, 1024);
        if (o.require_visible) {
            ilp::candidates::SensorVisibility sees(scene, *rays, sensors);
            std::vector<uint8_t> visible(pts.size(), 0);
            parallel::parallel_chunks(pts.size(), 256, [&](size_t lo, size_t hi) {
                ilp::candidates::SensorVisibility::Walk walk(sensors.size());
                for (size_t i = lo; i < hi; ++i)
                    if (keep[i]) visible[i] = sees.sees_any(pts[i], walk) ? 1 : 0;
            });
            apply("sees a sensor", [&](size_t i) { return visible[i] != 0; }, 1 << 16);
        }
        apply("admissible", [&](size_t i) { return constraint->admissible(pts[i]); }, 256);
    } else {
        // Visibility is decided for every free cell, not only those away from the goal: admissible()
        // needs it for the cells near the goal too, and those are the cheap ones (they see a sensor
        // with the first rays).
        std::vector<uint8_t> near_ok(pts.size(), 1);
        if (o.near_geometry > 0 && !o.mounting) {
            parallel::parallel_chunks(pts.size(), 1024, [&](size_t lo, size_t hi) {
                for (size_t i = lo; i < hi; ++i)
                    if (keep[i]) near_ok[i] = rays->within(pts[i], o.near_geometry) ? 1 : 0;
            });
        }
        std::vector<uint8_t> visible(pts.size(), 1);
        if (o.require_visible) {
            // Chunks are runs of neighbouring cells, which is what the walk's caches feed on.
            ilp::candidates::SensorVisibility sees(scene, *rays, sensors);
            parallel::parallel_chunks(pts.size(), 256, [&](size_t lo, size_t hi) {
                ilp::candidates::SensorVisibility::Walk walk(sensors.size());
                for (size_t i = lo; i < hi; ++i)
                    if (keep[i] && near_ok[i]) visible[i] = sees.sees_any(pts[i], walk) ? 1 : 0;
            });
            if (!o.mounting) {
                constraint->use_cells = true;
                grid.allocate();
                for (size_t i = 0; i < pts.size(); ++i)
                    if (keep[i] && near_ok[i] && visible[i]) grid.set(cell_of[i]);
            }
        }

        if (o.min_distance_goal > 0) {
            apply("away from goal", [&](size_t i) { return !constraint->goal.any_within(pts[i]); }, 1024);
        } else {
            apply("away from goal", [](size_t) { return true; }, 1 << 20);
        }
        if (o.near_geometry > 0 && !o.mounting) apply("near geometry", [&](size_t i) { return near_ok[i] != 0; }, 1 << 16);
        if (o.require_visible) apply("sees a sensor", [&](size_t i) { return visible[i] != 0; }, 1 << 16);

        if (o.mounting && o.require_visible) {
            // Mounted candidates are not on the grid: record their cells so that admissible() keeps
            // refined lights in the open space they were found in.
            constraint->use_cells = true;
            constraint->mounted = true;
            grid.allocate();
            for (size_t i = 0; i < pts.size(); ++i) {
                if (!(keep[i] && visible[i])) continue;
                Vec3 q = (pts[i] - grid.origin) / grid.cell;
                int64_t a = int64_t(std::floor(q.x)), b = int64_t(std::floor(q.y)), c = int64_t(std::floor(q.z));
                if (a >= 0 && b >= 0 && c >= 0 && a < n[0] && b < n[1] && c < n[2]) grid.set(grid.index(a, b, c));
            }
        }
    }

    for (size_t i = 0; i < pts.size(); ++i)
        if (keep[i]) out.positions_.push_back(pts[i]);
    out.constraint_ = constraint;
    return out;
}

}  // namespace ilp
