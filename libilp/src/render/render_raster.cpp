// Drawing primitives for legends and markers (anti-aliased by coverage where it shows).
#include <algorithm>
#include <cmath>

#include "render/raster.hpp"

namespace ilp {
namespace render {

float srgb_encode(float x) {
    x = std::clamp(x, 0.0f, 1.0f);
    return x <= 0.0031308f ? 12.92f * x : 1.055f * std::pow(x, 1.0f / 2.4f) - 0.055f;
}

Colour8 to8(Rgb d) {
    auto q = [](float v) { return uint8_t(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f)); };
    return {q(d.r), q(d.g), q(d.b)};
}

namespace {
void blend(Image& img, int x, int y, Colour8 c, float a) {
    if (x < 0 || y < 0 || x >= img.width || y >= img.height || a <= 0) return;
    a = std::min(a, 1.0f);
    uint8_t* p = &img.rgb[(size_t(y) * size_t(img.width) + size_t(x)) * 3];
    const uint8_t s[3] = {c.r, c.g, c.b};
    for (int k = 0; k < 3; ++k) p[k] = uint8_t(std::lround(float(p[k]) * (1 - a) + float(s[k]) * a));
}
}  // namespace

void fill_rect(Image& img, int x0, int y0, int x1, int y1, Colour8 c) {
    x0 = std::max(x0, 0);
    y0 = std::max(y0, 0);
    x1 = std::min(x1, img.width);
    y1 = std::min(y1, img.height);
    for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x) img.set(x, y, c.r, c.g, c.b);
}

void draw_line(Image& img, float x0, float y0, float x1, float y1, float width, Colour8 c) {
    const float r = 0.5f * width;
    const int bx0 = int(std::floor(std::min(x0, x1) - r - 1)), bx1 = int(std::ceil(std::max(x0, x1) + r + 1));
    const int by0 = int(std::floor(std::min(y0, y1) - r - 1)), by1 = int(std::ceil(std::max(y0, y1) + r + 1));
    const float dx = x1 - x0, dy = y1 - y0, len2 = dx * dx + dy * dy;
    for (int y = std::max(by0, 0); y < std::min(by1, img.height); ++y)
        for (int x = std::max(bx0, 0); x < std::min(bx1, img.width); ++x) {
            const float px = float(x) + 0.5f - x0, py = float(y) + 0.5f - y0;
            const float t = len2 > 0 ? std::clamp((px * dx + py * dy) / len2, 0.0f, 1.0f) : 0.0f;
            const float d = std::hypot(px - t * dx, py - t * dy);
            blend(img, x, y, c, r + 0.5f - d);
        }
}

void fill_disc(Image& img, float cx, float cy, float radius, Colour8 c) {
    for (int y = int(cy - radius - 1); y <= int(cy + radius + 1); ++y)
        for (int x = int(cx - radius - 1); x <= int(cx + radius + 1); ++x) {
            const float d = std::hypot(float(x) + 0.5f - cx, float(y) + 0.5f - cy);
            blend(img, x, y, c, radius + 0.5f - d);
        }
}

void draw_ring(Image& img, float cx, float cy, float radius, float width, Colour8 c) {
    const float r = radius + width;
    for (int y = int(cy - r - 1); y <= int(cy + r + 1); ++y)
        for (int x = int(cx - r - 1); x <= int(cx + r + 1); ++x) {
            const float d = std::fabs(std::hypot(float(x) + 0.5f - cx, float(y) + 0.5f - cy) - radius);
            blend(img, x, y, c, 0.5f * width + 0.5f - d);
        }
}

}  // namespace render
}  // namespace ilp
