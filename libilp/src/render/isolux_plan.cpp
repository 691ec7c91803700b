// The isolux plan of a requirements region (isolux_plan.hpp).
#include "render/isolux_plan.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/number_text.hpp"
#include "ilp/report.hpp"
#include "ilp/scene.hpp"
#include "render/isolines.hpp"
#include "render/raster.hpp"

namespace ilp::render {

namespace {

// Blue, cyan, green, yellow, red over t in [0, 1].
Colour8 isolux_colour(double t) {
    t = std::clamp(t, 0.0, 1.0);
    const double stops[5][3] = {{0.10, 0.15, 0.55}, {0.10, 0.60, 0.85}, {0.20, 0.70, 0.30}, {0.95, 0.85, 0.20}, {0.85, 0.20, 0.15}};
    const double s = t * 4.0;
    const int k = std::min(3, int(s));
    const double f = s - k;
    Colour8 c;
    c.r = uint8_t(std::lround(255 * (stops[k][0] + f * (stops[k + 1][0] - stops[k][0]))));
    c.g = uint8_t(std::lround(255 * (stops[k][1] + f * (stops[k + 1][1] - stops[k][1]))));
    c.b = uint8_t(std::lround(255 * (stops[k][2] + f * (stops[k + 1][2] - stops[k][2]))));
    return c;
}

std::string lux_label(double v) {
    return ::ilp::core::printf_number(v >= 100 || v == std::floor(v) ? "%.0f" : "%.3g", v);
}

}  // namespace

std::vector<double> isolux_levels(double em, double top) {
    std::vector<double> out;
    if (!(em > 0) || !std::isfinite(em)) return out;
    const double want = em / 4;
    const double p = std::pow(10.0, std::floor(std::log10(want)));
    double step = p;
    for (double m : {1.0, 2.0, 2.5, 5.0, 10.0})
        if (m * p <= want * (1 + 1e-9)) step = m * p;
    if (!(top > 0) || !std::isfinite(top)) top = em;
    while (top / step > 11) step *= 2;
    for (double v = step; v <= top * (1 + 1e-9); v += step) out.push_back(v);
    if (std::find_if(out.begin(), out.end(), [&](double v) { return std::fabs(v - em) < 1e-9 * em; }) == out.end()) {
        out.push_back(em);
        std::sort(out.begin(), out.end());
    }
    return out;
}

std::string isolux_file_name(const Goal& goal, size_t region) {
    std::string name;
    for (char c : goal.regions[region].name) {
        if (std::isalnum(static_cast<unsigned char>(c))) name += char(std::tolower(static_cast<unsigned char>(c)));
        else if (!name.empty() && name.back() != '_') name += '_';
        if (name.size() >= 40) break;
    }
    while (!name.empty() && name.back() == '_') name.pop_back();
    return "isolux_" + std::to_string(region + 1) + (name.empty() ? "" : "_" + name) + ".png";
}

IsoluxPlan isolux_plan(const Scene& scene, const Goal& goal, size_t region, const SensorSet& sensors,
                       const std::vector<Light>& lights, RadianceEstimator& estimator,
                       const RegionCompliance* compliance, int cells, int width) {
    IsoluxPlan plan;
    const Vec3 up = scene.up();
    Vec3 eu = std::fabs(up.x) < 0.9f ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
    eu = normalize(eu - up * dot(eu, up));
    const Vec3 ev = cross(up, eu);
    std::vector<double> su, sv;
    double height = 0;
    Vec3 normal{0, 0, 0};
    for (const Sensor& s : sensors)
        if (s.region == region) {
            su.push_back(dot(s.position, eu));
            sv.push_back(dot(s.position, ev));
            height += dot(s.position, up);
            normal = normal + s.normal;
        }
    const size_t n = su.size();
    const double mf = goal.maintenance_factor;
    const Requirement* q = goal.regions[region].requirement ? &*goal.regions[region].requirement : nullptr;
    if (n == 0 || length(normal) <= 0) {
        plan.image = Image(std::max(width, 64), 48, Rgb(0.15f));
        draw_label(plan.image, 6, 6, goal.regions[region].name + ": no sensors", Colour8{230, 230, 230}, 2);
        return plan;
    }
    plan.empty = false;
    height /= double(n);
    normal = normalize(normal);
    double u0 = *std::min_element(su.begin(), su.end()), u1 = *std::max_element(su.begin(), su.end());
    double v0 = *std::min_element(sv.begin(), sv.end()), v1 = *std::max_element(sv.begin(), sv.end());
    // The mask: raster points within three times the mean nearest-neighbour spacing of a sensor
    // (random samples leave gaps of about twice it).
    double nn = 0;
    for (size_t i = 0; i < n; ++i) {
        double best = std::numeric_limits<double>::infinity();
        for (size_t k = 0; k < n; ++k)
            if (k != i) best = std::min(best, (su[i] - su[k]) * (su[i] - su[k]) + (sv[i] - sv[k]) * (sv[i] - sv[k]));
        if (std::isfinite(best)) nn += std::sqrt(best);
    }
    nn = n > 1 ? nn / double(n) : 0.05 * std::max(u1 - u0, v1 - v0);
    const double reach = std::max(3.0 * nn, 1e-6);
    const double pad = 0.25 * nn;
    u0 -= pad, u1 += pad, v0 -= pad, v1 += pad;
    const double side = std::max(u1 - u0, v1 - v0);
    const double cell = side / double(std::max(cells, 8) - 1);
    const size_t nx = size_t(std::ceil((u1 - u0) / cell)) + 1, ny = size_t(std::ceil((v1 - v0) / cell)) + 1;
    std::vector<double> field(nx * ny, std::numeric_limits<double>::quiet_NaN());
    SensorSet points;
    std::vector<size_t> where;
    for (size_t iy = 0; iy < ny; ++iy)
        for (size_t ix = 0; ix < nx; ++ix) {
            const double u = u0 + double(ix) * cell, v = v0 + double(iy) * cell;
            bool near = false;
            for (size_t i = 0; i < n && !near; ++i)
                near = (su[i] - u) * (su[i] - u) + (sv[i] - v) * (sv[i] - v) <= reach * reach;
            if (!near) continue;
            Sensor s;
            s.position = eu * float(u) + ev * float(v) + up * float(height);
            s.normal = normal;
            s.region = uint32_t(region);
            points.push_back(s);
            where.push_back(iy * nx + ix);
        }
    plan.points = points.size();
    double top = 0;
    if (!points.empty()) {
        const std::vector<Rgb> e = sensor_irradiance(points, lights, estimator, goal.luminaires);
        for (size_t k = 0; k < e.size(); ++k) {
            field[where[k]] = mf * (double(e[k].r) + e[k].g + e[k].b) / 3.0;
            top = std::max(top, field[where[k]]);
        }
    }
    const double em = q && !q->dark ? q->maintained : (q ? goal.dark_level : top);
    const double scale_top = std::max(2.0 * em, 1e-9);  // the colour scale: 0 .. 2 Em
    plan.levels = isolux_levels(em, top);

    // Layout: a title band, the plan, a colour bar.
    const int title_h = 40, bar_h = 34, margin = 8;
    const int plot_w = std::max(width - 2 * margin, 64);
    const double px_per_unit = double(plot_w) / std::max(u1 - u0, 1e-9);
    const int plot_h = std::max(16, int(std::lround((v1 - v0) * px_per_unit)));
    plan.image = Image(plot_w + 2 * margin, title_h + plot_h + bar_h + margin, Rgb(0.12f));
    Image& img = plan.image;
    auto to_px = [&](double u, double v) {
        return std::make_pair(float(margin + (u - u0) * px_per_unit), float(title_h + (v1 - v) * px_per_unit));
    };
    // The field, bilinear between raster points, grey where the region has no surface.
    for (int y = 0; y < plot_h; ++y)
        for (int x = 0; x < plot_w; ++x) {
            const double u = u0 + (x + 0.5) / px_per_unit, v = v1 - (y + 0.5) / px_per_unit;
            const double fx = (u - u0) / cell, fy = (v - v0) / cell;
            const size_t ix = std::min(nx - 2, size_t(std::max(0.0, std::floor(fx))));
            const size_t iy = std::min(ny - 2, size_t(std::max(0.0, std::floor(fy))));
            const double tx = std::clamp(fx - double(ix), 0.0, 1.0), ty = std::clamp(fy - double(iy), 0.0, 1.0);
            const double c00 = field[iy * nx + ix], c10 = field[iy * nx + ix + 1], c01 = field[(iy + 1) * nx + ix],
                         c11 = field[(iy + 1) * nx + ix + 1];
            double val;
            if (std::isnan(c00) || std::isnan(c10) || std::isnan(c01) || std::isnan(c11)) {
                // Edge of the region: the nearest raster point, if it has a value.
                val = field[std::min(ny - 1, size_t(std::lround(fy))) * nx + std::min(nx - 1, size_t(std::lround(fx)))];
            } else {
                val = (1 - ty) * ((1 - tx) * c00 + tx * c10) + ty * ((1 - tx) * c01 + tx * c11);
            }
            if (std::isnan(val)) continue;
            const Colour8 c = isolux_colour(val / scale_top);
            fill_rect(img, margin + x, title_h + y, margin + x + 1, title_h + y + 1, c);
        }
    // The isolux lines, labelled; the Em line bold and white.
    for (double level : plan.levels) {
        const std::vector<IsoSegment> segs = isolines(field, nx, ny, level, u0, v0, cell, cell);
        const bool is_em = std::fabs(level - em) < 1e-9 * std::max(em, 1.0);
        const Colour8 c = is_em ? Colour8{255, 255, 255} : Colour8{20, 20, 20};
        for (const IsoSegment& s : segs) {
            const auto a = to_px(s.x0, s.y0), b = to_px(s.x1, s.y1);
            draw_line(img, a.first, a.second, b.first, b.second, is_em ? 2.5f : 1.2f, c);
        }
        if (!segs.empty()) {
            const IsoSegment& s = segs[segs.size() / 2];
            const auto m = to_px(0.5 * (s.x0 + s.x1), 0.5 * (s.y0 + s.y1));
            draw_label(img, int(m.first) + 2, int(m.second) - 4, lux_label(level), Colour8{255, 255, 255}, 1);
        }
    }
    // The luminaires over the region.
    for (const Light& l : lights) {
        const double u = dot(l.position, eu), v = dot(l.position, ev);
        if (u < u0 || u > u1 || v < v0 || v > v1) continue;
        const auto p = to_px(u, v);
        draw_ring(img, p.first, p.second, 5.0f, 1.5f, Colour8{255, 255, 255});
        fill_disc(img, p.first, p.second, 2.0f, Colour8{255, 220, 60});
    }
    // Title: the region, what is required, what is achieved.
    std::string title = goal.regions[region].name + ": ";
    if (q && !q->dark) {
        title += "Em required " + lux_label(q->maintained) + " lx";
        if (q->uniformity > 0) title += ", U0 " + ::ilp::core::printf_number("%.2f", q->uniformity);
    } else if (q) {
        title += "dark (<= " + lux_label(goal.dark_level) + " lx)";
    }
    std::string sub = "maintained lx (MF " + ::ilp::core::printf_number("%.2f", mf) + ")";
    if (compliance) {
        sub += "; achieved Em " + lux_label(compliance->maintained) + " lx, U0 " +
               ::ilp::core::printf_number("%.2f", compliance->uniformity) + (compliance->compliant ? ": pass" : ": FAIL");
    }
    draw_label(img, margin, 4, title, Colour8{240, 240, 240}, 2);
    draw_label(img, margin, 24, sub, Colour8{210, 210, 210}, 1);
    // The colour bar: 0 .. 2 Em, ticks at 0, Em, 2 Em.
    const int by = title_h + plot_h + 6, bw = plot_w;
    for (int x = 0; x < bw; ++x) fill_rect(img, margin + x, by, margin + x + 1, by + 10, isolux_colour(double(x) / (bw - 1)));
    for (double t : {0.0, 0.5, 1.0}) {
        const int x = margin + int(std::lround(t * (bw - 1)));
        const std::string s = lux_label(t * scale_top) + " lx";
        const int tx = std::clamp(x - text_width(s, 1) / 2, 0, img.width - text_width(s, 1));
        draw_label(img, tx, by + 14, s, Colour8{230, 230, 230}, 1);
    }
    return plan;
}

}  // namespace ilp::render
