// Drawing on 8-bit pictures: the few primitives legends, markers and labels need. Everything
// clips to the picture, so callers may draw partly outside it.
#pragma once
#include <string>

#include "ilp/render.hpp"

namespace ilp {
namespace render {

struct Colour8 {
    uint8_t r = 0, g = 0, b = 0;
};
Colour8 to8(Rgb display);  // display values in [0, 1] (already sRGB-encoded)
float srgb_encode(float linear);

void fill_rect(Image& img, int x0, int y0, int x1, int y1, Colour8 c);  // [x0, x1) × [y0, y1)
void draw_line(Image& img, float x0, float y0, float x1, float y1, float width, Colour8 c);
void fill_disc(Image& img, float cx, float cy, float radius, Colour8 c);
void draw_ring(Image& img, float cx, float cy, float radius, float width, Colour8 c);

// The project's 5×7 bitmap font (+1 descender row) (printable ASCII), each pixel drawn as scale×scale.
constexpr int kGlyphW = 5, kGlyphH = 8;  // 7 rows + a descender row
int text_width(const std::string& text, int scale);   // advance is (5 + 1) × scale per character
int text_height(int scale);
void draw_text(Image& img, int x, int y, const std::string& text, Colour8 c, int scale);
// Text with a one-pixel dark halo, readable over any picture.
void draw_label(Image& img, int x, int y, const std::string& text, Colour8 c, int scale);

}  // namespace render
}  // namespace ilp
