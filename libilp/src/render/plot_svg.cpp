// The solver's history as SVG plots (paper Fig. 8: error against light count over the tree's
// cuts; Fig. 5: annealing convergence). Hand-written SVG: a viewer, a browser or rsvg shows it.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "ilp/report.hpp"
#include "core/number_text.hpp"

namespace ilp {

namespace {

constexpr double kW = 760, kH = 460, kLeft = 78, kRight = 24, kTop = 46, kBottom = 64;

std::string num(double v) {
    return ::ilp::core::printf_number("%.2f", v);
}

std::string label(double v) {
    char buf[48];
    std::snprintf(buf, sizeof buf, "%g", std::fabs(v) < 1e-12 ? 0.0 : v);
    return buf;
}

std::string xml_escape(const std::string& s) {
    std::string o;
    for (char c : s) {
        if (c == '&') o += "&amp;";
        else if (c == '<') o += "&lt;";
        else if (c == '>') o += "&gt;";
        else if (c == '"') o += "&quot;";
        else o += c;
    }
    return o;
}

std::string text(double x, double y, const std::string& s, const char* anchor = "middle", int size = 13,
                 const char* extra = "") {
    return "<text x=\"" + num(x) + "\" y=\"" + num(y) + "\" text-anchor=\"" + anchor + "\" font-size=\"" +
           std::to_string(size) + "\"" + extra + ">" + xml_escape(s) + "</text>\n";
}

double nice_step(double range, int ticks) {
    const double raw = range / std::max(ticks, 1);
    const double p = std::pow(10.0, std::floor(std::log10(raw)));
    for (double m : {1.0, 2.0, 2.5, 5.0, 10.0})
        if (m * p >= raw * 0.999) return m * p;
    return 10 * p;
}

struct Axis {
    double lo = 0, hi = 1;
    bool log = false;
    double a0 = 0, a1 = 1;  // pixel range
    double map(double v) const {
        const double t = log ? (std::log10(v) - std::log10(lo)) / (std::log10(hi) - std::log10(lo))
                             : (v - lo) / (hi - lo);
        return a0 + t * (a1 - a0);
    }
    std::vector<double> ticks() const {
        std::vector<double> t;
        if (log) {
            for (double p = std::pow(10.0, std::floor(std::log10(lo))); p <= hi * 1.0001; p *= 10)
                for (double m : {1.0, 2.0, 5.0})
                    if (m * p >= lo * 0.9999 && m * p <= hi * 1.0001) t.push_back(m * p);
        } else {
            const double step = nice_step(hi - lo, 6);
            for (double v = std::ceil(lo / step - 1e-9) * step; v <= hi + 1e-9 * step; v += step) t.push_back(v);
        }
        return t;
    }
};

std::string svg_frame(const std::string& title, const Axis& x, const Axis& y, const std::string& xlabel,
                  const std::string& ylabel) {
    std::string s;
    s += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
    s += "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + num(kW) + "\" height=\"" + num(kH) +
         "\" viewBox=\"0 0 " + num(kW) + " " + num(kH) + "\" font-family=\"DejaVu Sans, Arial, sans-serif\">\n";
    s += "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
    s += text(kW / 2, 26, title, "middle", 16, " font-weight=\"bold\"");
    for (double v : y.ticks()) {
        const double py = y.map(v);
        s += "<line x1=\"" + num(kLeft) + "\" y1=\"" + num(py) + "\" x2=\"" + num(kW - kRight) + "\" y2=\"" +
             num(py) + "\" stroke=\"#e4e4e4\"/>\n";
        s += text(kLeft - 8, py + 4, label(v), "end", 12);
    }
    for (double v : x.ticks()) {
        const double px = x.map(v);
        s += "<line x1=\"" + num(px) + "\" y1=\"" + num(kH - kBottom) + "\" x2=\"" + num(px) + "\" y2=\"" +
             num(kH - kBottom + 5) + "\" stroke=\"black\"/>\n";
        s += "<line x1=\"" + num(px) + "\" y1=\"" + num(kTop) + "\" x2=\"" + num(px) + "\" y2=\"" +
             num(kH - kBottom) + "\" stroke=\"#f0f0f0\"/>\n";
        s += text(px, kH - kBottom + 19, label(v), "middle", 12);
    }
    s += "<rect x=\"" + num(kLeft) + "\" y=\"" + num(kTop) + "\" width=\"" + num(kW - kLeft - kRight) +
         "\" height=\"" + num(kH - kTop - kBottom) + "\" fill=\"none\" stroke=\"black\"/>\n";
    s += text((kLeft + kW - kRight) / 2, kH - 18, xlabel, "middle", 13);
    s += "<text x=\"20\" y=\"" + num((kTop + kH - kBottom) / 2) + "\" text-anchor=\"middle\" font-size=\"13\" "
         "transform=\"rotate(-90 20 " + num((kTop + kH - kBottom) / 2) + ")\">" + xml_escape(ylabel) + "</text>\n";
    return s;
}

struct LegendItem {
    std::string name, colour;
    bool line = true, marker = true;
    const char* shape = "circle";
};

std::string legend(const std::vector<LegendItem>& items) {
    if (items.empty()) return "";
    size_t longest = 0;
    for (const auto& i : items) longest = std::max(longest, i.name.size());
    const double w = 44 + 7.2 * double(longest), h = 10 + 18 * double(items.size());
    const double x0 = kW - kRight - w - 10, y0 = kTop + 10;
    std::string s = "<rect x=\"" + num(x0) + "\" y=\"" + num(y0) + "\" width=\"" + num(w) + "\" height=\"" +
                    num(h) + "\" fill=\"white\" fill-opacity=\"0.9\" stroke=\"#999\"/>\n";
    for (size_t k = 0; k < items.size(); ++k) {
        const double y = y0 + 14 + 18 * double(k);
        const auto& i = items[k];
        if (i.line)
            s += "<line x1=\"" + num(x0 + 8) + "\" y1=\"" + num(y) + "\" x2=\"" + num(x0 + 32) + "\" y2=\"" + num(y) +
                 "\" stroke=\"" + i.colour + "\" stroke-width=\"2\"/>\n";
        if (i.marker) {
            if (std::string(i.shape) == "diamond")
                s += "<path d=\"M" + num(x0 + 20) + " " + num(y - 6) + " l6 6 l-6 6 l-6 -6 z\" fill=\"" + i.colour +
                     "\" stroke=\"black\"/>\n";
            else
                s += "<circle cx=\"" + num(x0 + 20) + "\" cy=\"" + num(y) + "\" r=\"3.5\" fill=\"" + i.colour + "\"/>\n";
        }
        s += text(x0 + 38, y + 4, i.name, "start", 12);
    }
    return s;
}

std::string polyline(const std::vector<std::pair<double, double>>& pts, const std::string& colour, double width,
                     const char* dash = nullptr) {
    if (pts.size() < 2) return "";
    std::string s = "<polyline fill=\"none\" stroke=\"" + colour + "\" stroke-width=\"" + num(width) + "\"";
    if (dash) s += std::string(" stroke-dasharray=\"") + dash + "\"";
    s += " points=\"";
    for (const auto& p : pts) s += num(p.first) + "," + num(p.second) + " ";
    return s + "\"/>\n";
}

std::string empty_plot(const std::string& title, const std::string& why, const std::string& xl,
                       const std::string& yl) {
    Axis x{0, 1, false, kLeft, kW - kRight}, y{0, 1, false, kH - kBottom, kTop};
    return svg_frame(title, x, y, xl, yl) + text(kW / 2, kH / 2, why, "middle", 14, " fill=\"#a00\"") + "</svg>\n";
}

double y_top(double max_error) { return std::max(1.0, max_error * 1.08); }

}  // namespace

std::string plot_cuts_svg(const LightDesign& d) {
    const std::string title = "Error against number of lights over the light-tree cuts";
    const std::string xl = "number of lights", yl = "relative L2 error (%)";
    if (d.cuts.empty())
        return empty_plot(title, "this design has no cut history (it was not made by the coverage solver)", xl, yl);
    double nmin = INFINITY, nmax = 0, emax = d.error;
    for (const auto& c : d.cuts) {
        nmin = std::min(nmin, double(std::max<size_t>(c.light_count, 1)));
        nmax = std::max(nmax, double(c.light_count));
        emax = std::max({emax, c.tree_error, c.annealed_error});
    }
    nmin = std::min(nmin, double(std::max<size_t>(d.lights.size(), 1)));
    nmax = std::max(nmax, double(d.lights.size()));
    Axis x;
    x.log = nmax / nmin >= 20;
    x.lo = x.log ? nmin : std::max(0.0, nmin - 1);
    x.hi = nmax + (x.log ? 0 : 1);
    if (x.log) {
        x.lo = std::pow(10.0, std::floor(std::log10(x.lo)));
        x.hi *= 1.15;
    }
    x.a0 = kLeft + 8;
    x.a1 = kW - kRight - 8;
    Axis y{0, 0, false, kH - kBottom, kTop};
    y.hi = y_top(emax);
    y.hi = std::ceil(y.hi / nice_step(y.hi, 6)) * nice_step(y.hi, 6);
    std::string s = svg_frame(title, x, y, xl + (x.log ? " (log scale)" : ""), yl);

    std::vector<std::pair<double, double>> tree, annealed;
    for (const auto& c : d.cuts) {
        if (c.light_count == 0) continue;
        tree.push_back({x.map(double(c.light_count)), y.map(c.tree_error)});
        if (c.annealed_error >= 0) annealed.push_back({x.map(double(c.light_count)), y.map(c.annealed_error)});
    }
    s += polyline(tree, "#1f77b4", 1.8);
    for (const auto& p : tree) s += "<circle cx=\"" + num(p.first) + "\" cy=\"" + num(p.second) + "\" r=\"2.8\" fill=\"#1f77b4\"/>\n";
    s += polyline(annealed, "#d62728", 1.8, "5,3");
    for (const auto& p : annealed)
        s += "<circle cx=\"" + num(p.first) + "\" cy=\"" + num(p.second) + "\" r=\"3.8\" fill=\"#d62728\"/>\n";
    std::vector<LegendItem> items = {{"tree error (clustering)", "#1f77b4"},
                                     {"after simulated annealing", "#d62728"}};
    if (!d.lights.empty()) {
        const double px = x.map(double(d.lights.size())), py = y.map(d.error);
        s += "<path d=\"M" + num(px) + " " + num(py - 7) + " l7 7 l-7 7 l-7 -7 z\" fill=\"#2ca02c\" stroke=\"black\"/>\n";
        char buf[96];
        std::snprintf(buf, sizeof buf, "final: %zu lights, %.2f %%", d.lights.size(), d.error);
        s += text(px + 10, py - 8, buf, "start", 12, " fill=\"#1a661a\"");
        items.push_back({"final design (refined)", "#2ca02c", false, true, "diamond"});
    }
    s += legend(items);
    return s + "</svg>\n";
}

std::string plot_annealing_svg(const LightDesign& d) {
    const std::string title = "Simulated annealing convergence per cut";
    const std::string xl = "iteration", yl = "best relative L2 error (%)";
    std::vector<const CutRecord*> runs;
    for (const auto& c : d.cuts)
        if (!c.convergence.empty()) runs.push_back(&c);
    if (runs.empty()) return empty_plot(title, "no cut of this design was annealed", xl, yl);
    size_t iters = 1;
    double emax = 0;
    for (const auto* c : runs) {
        iters = std::max(iters, c->convergence.size());
        for (double e : c->convergence) emax = std::max(emax, e);
    }
    Axis x{0, double(std::max<size_t>(iters - 1, 1)), false, kLeft + 4, kW - kRight - 4};
    Axis y{0, 0, false, kH - kBottom, kTop};
    y.hi = y_top(emax);
    y.hi = std::ceil(y.hi / nice_step(y.hi, 6)) * nice_step(y.hi, 6);
    std::string s = svg_frame(title, x, y, xl, yl);
    static const char* kTab10[10] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
                                     "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};
    std::vector<LegendItem> items;
    for (size_t k = 0; k < runs.size(); ++k) {
        std::string colour;
        if (runs.size() <= 10) {
            colour = kTab10[k];
        } else {  // many cuts: a blue->yellow ramp by light count keeps the order readable
            const double t = double(k) / double(runs.size() - 1);
            char buf[16];
            std::snprintf(buf, sizeof buf, "#%02x%02x%02x", int(68 + t * (253 - 68)), int(1 + t * (231 - 1)),
                          int(84 + t * (37 - 84)));
            colour = buf;
        }
        std::vector<std::pair<double, double>> pts;
        for (size_t i = 0; i < runs[k]->convergence.size(); ++i)
            pts.push_back({x.map(double(i)), y.map(runs[k]->convergence[i])});
        if (pts.size() == 1) pts.push_back({x.map(double(iters - 1)), pts[0].second});
        s += polyline(pts, colour, 1.8);
        if (runs.size() <= 12 || k == 0 || k + 1 == runs.size())
            items.push_back({std::to_string(runs[k]->light_count) + " lights", colour, true, false});
    }
    s += legend(items);
    return s + "</svg>\n";
}

}  // namespace ilp
