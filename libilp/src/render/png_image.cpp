// 8-bit sRGB pictures and their PNG encoding through libpng (in memory, so the file itself is
// written atomically like every other output).
#include <png.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "ilp/error.hpp"
#include "ilp/output.hpp"
#include "ilp/render.hpp"

namespace ilp {

Image::Image(int w, int h, Rgb fill) : width(w), height(h) {
    if (w < 0 || h < 0) throw Error("image size must not be negative");
    rgb.resize(size_t(w) * size_t(h) * 3);
    const uint8_t c[3] = {uint8_t(std::lround(std::clamp(fill.r, 0.0f, 1.0f) * 255.0f)),
                          uint8_t(std::lround(std::clamp(fill.g, 0.0f, 1.0f) * 255.0f)),
                          uint8_t(std::lround(std::clamp(fill.b, 0.0f, 1.0f) * 255.0f))};
    for (size_t i = 0; i < rgb.size(); ++i) rgb[i] = c[i % 3];
}

void Image::set(int x, int y, uint8_t r, uint8_t g, uint8_t b) {
    if (x < 0 || y < 0 || x >= width || y >= height) return;
    uint8_t* p = &rgb[(size_t(y) * size_t(width) + size_t(x)) * 3];
    p[0] = r;
    p[1] = g;
    p[2] = b;
}

std::string encode_png(const Image& image) {
    if (image.width <= 0 || image.height <= 0 ||
        image.rgb.size() != size_t(image.width) * size_t(image.height) * 3)
        throw Error("PNG: the image is empty or its pixel buffer does not match its size");
    // libpng's simplified API reports errors through png_image::message instead of longjmp, so
    // no C frame is ever unwound by a C++ exception.
    png_image pi;
    std::memset(&pi, 0, sizeof pi);
    pi.version = PNG_IMAGE_VERSION;
    pi.width = png_uint_32(image.width);
    pi.height = png_uint_32(image.height);
    pi.format = PNG_FORMAT_RGB;
    png_alloc_size_t size = 0;
    if (!png_image_write_get_memory_size(pi, size, 0, image.rgb.data(), 0, nullptr))
        throw Error(std::string("PNG: ") + pi.message);
    std::string out(size, '\0');
    if (!png_image_write_to_memory(&pi, &out[0], &size, 0, image.rgb.data(), 0, nullptr))
        throw Error(std::string("PNG: ") + pi.message);
    out.resize(size);
    return out;
}

void write_png(const std::string& path, const Image& image, const std::vector<std::string>& protected_inputs) {
    std::string data;
    try {
        data = encode_png(image);
    } catch (const Error& e) {
        throw Error(path, 0, e.what());
    }
    write_file_atomic(path, data, protected_inputs);
}

Image decode_png(const std::string& path) {
    png_image pi;
    std::memset(&pi, 0, sizeof pi);
    pi.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_file(&pi, path.c_str()))
        throw Error(path, 0, std::string("cannot read PNG: ") + pi.message);
    pi.format = PNG_FORMAT_RGB;
    Image img(int(pi.width), int(pi.height));
    if (!png_image_finish_read(&pi, nullptr, img.rgb.data(), 0, nullptr)) {
        std::string why = pi.message;
        png_image_free(&pi);
        throw Error(path, 0, "cannot decode PNG: " + why);
    }
    return img;
}

}  // namespace ilp
