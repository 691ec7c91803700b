// Legends: a designer must read numbers off a picture, so every colour has a scale in the
// goal's unit printed beside it.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "render/legend.hpp"

namespace ilp {
namespace render {

namespace {
int font_scale(int width) { return width >= 560 ? 2 : 1; }
const Colour8 kStrip{22, 23, 27}, kText{225, 225, 225}, kDim{160, 160, 165};

float nice_step(float range, int target_ticks) {
    const float raw = range / float(std::max(target_ticks, 1));
    const float p = std::pow(10.0f, std::floor(std::log10(raw)));
    for (float m : {1.0f, 2.0f, 5.0f, 10.0f})
        if (m * p >= raw * 0.999f) return m * p;
    return 10 * p;
}
}  // namespace

float nice_ceil(float x) {
    if (!(x > 0) || !std::isfinite(x)) return 1.0f;
    const float p = std::pow(10.0f, std::floor(std::log10(x)));
    for (float m : {1.0f, 2.0f, 2.5f, 5.0f, 10.0f})
        if (m * p >= x * 0.9999f) return m * p;
    return 10 * p;
}

std::string format_number(double v, bool with_sign) {
    if (std::fabs(v) < 1e-12) return "0";
    char buf[64];
    std::snprintf(buf, sizeof buf, with_sign ? "%+.4g" : "%.4g", v);
    return buf;
}

int legend_height(int width) {
    const int s = font_scale(width);
    return 6 + text_height(s) + 8 + 7 * s + 6 + text_height(s) + 8;
}

Image with_legend(const Image& picture, const LegendSpec& spec) {
    const int w = picture.width, s = font_scale(w);
    const int strip = legend_height(w);
    Image img(w, picture.height + strip);
    std::copy(picture.rgb.begin(), picture.rgb.end(), img.rgb.begin());
    const int y0 = picture.height;
    fill_rect(img, 0, y0, w, y0 + strip, kStrip);

    int y = y0 + 6;
    draw_text(img, 10, y, spec.title, kText, s);
    // The note gives way to the title: smaller when both do not fit, left out when even that fails.
    const int room = w - 50 - text_width(spec.title, s);
    for (int ns = s; ns >= 1 && !spec.note.empty(); --ns)
        if (text_width(spec.note, ns) <= room) {
            draw_text(img, w - 10 - text_width(spec.note, ns), y + (text_height(s) - text_height(ns)), spec.note, kDim, ns);
            break;
        }
    y += text_height(s) + 8;

    const std::string unit = spec.unit.empty() ? "" : "[" + spec.unit + "]";
    const int bar_h = 7 * s;
    const int x0 = 10 + text_width("-0000", s) / 2, x1 = w - 16 - text_width(unit, s) - text_width("0000", s) / 2;
    if (x1 > x0 + 10 && spec.hi > spec.lo) {
        for (int x = x0; x < x1; ++x) {
            const float v = spec.lo + (spec.hi - spec.lo) * (float(x - x0) + 0.5f) / float(x1 - x0);
            fill_rect(img, x, y, x + 1, y + bar_h, to8(spec.colour(v)));
        }
        const float step = nice_step(spec.hi - spec.lo, w >= 560 ? 6 : 4);
        const float first = std::ceil(spec.lo / step - 1e-4f) * step;
        for (float v = first; v <= spec.hi + 1e-4f * step; v += step) {
            const float fx = float(x0) + (v - spec.lo) / (spec.hi - spec.lo) * float(x1 - x0);
            const int xi = int(std::lround(fx));
            fill_rect(img, xi, y + bar_h, xi + 1, y + bar_h + 4, kText);
            const std::string label = format_number(std::fabs(v) < 1e-4f * step ? 0.0 : v, spec.signed_labels);
            draw_text(img, xi - text_width(label, s) / 2, y + bar_h + 4 + 2, label, kText, s);
        }
        draw_text(img, x1 + 8 + text_width("0000", s) / 2, y + (bar_h - text_height(s)) / 2, unit, kText, s);
    }
    return img;
}

}  // namespace render
}  // namespace ilp
