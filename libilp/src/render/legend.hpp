// The strip under every picture: a caption, a colour bar and its ticks in the goal's unit.
#pragma once
#include <functional>
#include <string>

#include "ilp/render.hpp"
#include "render/raster.hpp"

namespace ilp {
namespace render {

struct LegendSpec {
    std::string title;
    std::string note;                        // right-aligned on the title row
    std::string unit;
    float lo = 0, hi = 1;                    // values at the bar's ends
    std::function<Rgb(float)> colour;        // value -> display colour in [0, 1]
    bool signed_labels = false;              // "+5" rather than "5"
};

int legend_height(int width);
// The picture with the legend strip appended below it.
Image with_legend(const Image& picture, const LegendSpec& spec);

// 1, 2, 2.5 or 5 times a power of ten, >= x (x > 0).
float nice_ceil(float x);
// "%g"-style with at most 4 significant digits, no exponent for everyday magnitudes.
std::string format_number(double v, bool with_sign = false);

}  // namespace render
}  // namespace ilp
