// EULUMDAT photometric files (parse_ldt, photometry.hpp): symmetry indicators 0 to 4,
// intensities in cd per 1000 lm of the first lamp set's flux (times the conversion factor),
// absolute photometry (a negative number of lamps: the flux field is then the luminaire's).
#include <cmath>
#include <string>

#include "ilp/error.hpp"
#include "ilp/photometry.hpp"
#include "luminaire/photometric_table.hpp"
#include "luminaire/photometric_text.hpp"

namespace ilp {
namespace {

using ilp::luminaire::CSymmetry;
using ilp::luminaire::FileTable;
using ilp::luminaire::NumberStream;
using ilp::luminaire::TextLine;

constexpr long kLdtMaxAngles = 10000;
constexpr long kLdtMaxValues = 1000000;  // real files hold ~10,000

std::string trimmed_text(const std::string& s) {
    size_t b = 0, e = s.size();
    while (b < e && (s[b] == ' ' || s[b] == '\t')) ++b;
    while (e > b && (s[e - 1] == ' ' || s[e - 1] == '\t')) --e;
    return s.substr(b, e - b);
}

}  // namespace

Photometry parse_ldt(const std::string& text, const std::string& source) {
    const std::vector<TextLine> lines = ilp::luminaire::split_lines(text);
    Photometry p;
    p.source = source;
    p.format = "EULUMDAT";
    auto line_at = [&](size_t n, const char* what) -> const TextLine& {  // n: 1-based field line
        if (n > lines.size())
            throw Error(source, lines.empty() ? 1 : lines.back().number,
                        std::string("the file ends before line ") + std::to_string(n) + " (" + what + ")");
        return lines[n - 1];
    };
    auto number_at = [&](size_t n, const char* what) {
        const TextLine& l = line_at(n, what);
        return ilp::luminaire::parse_number(l.text, source, l.number, what);
    };
    auto count_at = [&](size_t n, const char* what, long lo, long hi) {
        const double v = number_at(n, what);
        if (v != std::floor(v) || v < double(lo) || v > double(hi))
            throw Error(source, int(n), std::string(what) + " must be a whole number from " + std::to_string(lo) +
                                            " to " + std::to_string(hi));
        return long(v);
    };
    if (lines.empty()) throw Error(source, 1, "the file is empty (a EULUMDAT file is expected)");
    count_at(2, "type indicator Ityp", 0, 3);
    const long isym = count_at(3, "symmetry indicator Isym", 0, 4);
    const long mc = count_at(4, "number of C planes Mc", 1, kLdtMaxAngles);
    number_at(5, "distance between C planes Dc");
    const long ng = count_at(6, "number of intensities per C plane Ng", 2, kLdtMaxAngles);
    if (mc * ng > kLdtMaxValues)
        throw Error(source, 6, "the intensity table is too large (Mc x Ng = " + std::to_string(mc * ng) + " values)");
    number_at(7, "distance between intensities Dg");
    const std::string name = trimmed_text(line_at(9, "luminaire name").text);
    const std::string number = trimmed_text(line_at(10, "luminaire number").text);
    p.description = trimmed_text(lines[0].text);
    for (const std::string& s : {name, number})
        if (!s.empty()) p.description += (p.description.empty() ? "" : " ") + s;
    for (size_t n = 13; n <= 22; ++n) number_at(n, "luminaire dimension or downward flux fraction");
    const double lorl = number_at(23, "light output ratio LORL");
    if (lorl < 0 || lorl > 100) throw Error(source, 23, "light output ratio LORL must be within [0, 100] percent");
    const double conversion = number_at(24, "conversion factor for luminous intensities");
    if (!(conversion > 0)) throw Error(source, 24, "conversion factor for luminous intensities must be positive");
    number_at(25, "tilt of luminaire during measurement");
    const long sets = count_at(26, "number of standard sets of lamps", 1, 100);
    double first_flux = 0;
    for (long s = 0; s < sets; ++s) {
        const size_t base = 27 + size_t(s) * 6;
        const double lamps = number_at(base, "number of lamps");
        if (lamps == 0 || lamps != std::floor(lamps))
            throw Error(source, int(base), "number of lamps must be a non-zero whole number (negative: absolute photometry)");
        line_at(base + 1, "type of lamps");
        const double lamp_flux = number_at(base + 2, "total luminous flux of lamps");
        if (!(lamp_flux > 0)) throw Error(source, int(base + 2), "total luminous flux of lamps must be positive");
        line_at(base + 3, "colour temperature");
        line_at(base + 4, "colour rendering index");
        const double watts = number_at(base + 5, "wattage including ballast");
        if (watts < 0) throw Error(source, int(base + 5), "wattage including ballast must not be negative");
        if (s == 0) {
            first_flux = lamp_flux;
            p.input_watts = watts;
        }
    }
    NumberStream in(lines, 26 + size_t(sets) * 6, source);
    if (lines.size() < 26 + size_t(sets) * 6)
        throw Error(source, lines.back().number, "the file ends before the direct ratios");
    for (int k = 0; k < 10; ++k) in.next("direct ratio " + std::to_string(k + 1) + " of 10");

    std::vector<double> c_all, g_all;
    for (long k = 0; k < mc; ++k) {
        const std::string what = "C angle " + std::to_string(k + 1) + " of " + std::to_string(mc);
        const double c = in.next(what);
        if (c < 0 || c >= 360) throw Error(source, in.line(), what + " must be within [0, 360)");
        if (k == 0 && c != 0) throw Error(source, in.line(), "the first C angle must be 0");
        if (!c_all.empty() && !(c > c_all.back())) throw Error(source, in.line(), what + ": angles must be strictly ascending");
        c_all.push_back(c);
    }
    const int c_line = in.line();
    for (long k = 0; k < ng; ++k) {
        const std::string what = "gamma angle " + std::to_string(k + 1) + " of " + std::to_string(ng);
        const double g = in.next(what);
        if (g < 0 || g > 180) throw Error(source, in.line(), what + " must be within [0, 180]");
        if (!g_all.empty() && !(g > g_all.back())) throw Error(source, in.line(), what + ": angles must be strictly ascending");
        g_all.push_back(g);
    }

    // The planes the file holds, by Isym: all; one; C0..C180; C270 through C0 to C90; C0..C90.
    FileTable t;
    t.gamma = g_all;
    std::vector<double> planes;
    auto need = [&](bool ok, const char* why) {
        if (!ok) throw Error(source, c_line, std::string("symmetry indicator Isym ") + std::to_string(isym) + ": " + why);
    };
    switch (isym) {
        case 0: planes = c_all; t.symmetry = CSymmetry::None; break;
        case 1: planes = {0}; t.symmetry = CSymmetry::Rotational; break;
        case 2:
            need(mc % 2 == 0 && c_all[size_t(mc / 2)] == 180, "needs an even Mc with C = 180 at plane Mc/2 + 1");
            planes.assign(c_all.begin(), c_all.begin() + mc / 2 + 1);
            t.symmetry = CSymmetry::Plane0_180;
            break;
        case 3:
            need(mc % 4 == 0 && c_all[size_t(3 * mc / 4)] == 270 && c_all[size_t(mc / 4)] == 90,
                 "needs Mc divisible by 4 with C = 90 and C = 270 at planes Mc/4 + 1 and 3 Mc/4 + 1");
            for (long k = 3 * mc / 4; k < mc; ++k) planes.push_back(c_all[size_t(k)]);
            for (long k = 0; k <= mc / 4; ++k) planes.push_back(c_all[size_t(k)]);
            t.symmetry = CSymmetry::Plane90_270;
            break;
        default:
            need(mc % 4 == 0 && c_all[size_t(mc / 4)] == 90, "needs Mc divisible by 4 with C = 90 at plane Mc/4 + 1");
            planes.assign(c_all.begin(), c_all.begin() + mc / 4 + 1);
            t.symmetry = CSymmetry::Quadrant;
            break;
    }
    const double scale = conversion * first_flux / 1000.0;
    std::vector<double> values;
    const size_t nvalues = planes.size() * size_t(ng);
    values.reserve(nvalues);
    for (size_t k = 0; k < nvalues; ++k) {
        const std::string what = "luminous intensity " + std::to_string(k + 1) + " of " + std::to_string(nvalues);
        const double v = in.next(what);
        if (v < 0) throw Error(source, in.line(), what + " is negative");
        values.push_back(v * scale);
    }
    if (!in.at_end())
        throw Error(source, in.line(), "more numbers than the " + std::to_string(nvalues) +
                                           " luminous intensities that Isym, Mc and Ng call for");
    if (isym == 3) {
        // The planes C270..C360(=C0)..C90 hold, by the C90-C270 mirror, the planes
        // C270..C180..C90: store them as the ascending range 90..270 the unfolding expects.
        const size_t np = planes.size();
        t.c_planes.resize(np);
        t.candela.resize(values.size());
        for (size_t k = 0; k < np; ++k) {
            const double a = planes[k];
            const double mirrored = a >= 270 ? 540 - a : 180 - a;
            const size_t dst = np - 1 - k;
            t.c_planes[dst] = mirrored;
            std::copy(values.begin() + long(k * size_t(ng)), values.begin() + long((k + 1) * size_t(ng)),
                      t.candela.begin() + long(dst * size_t(ng)));
        }
    } else {
        t.c_planes = planes;
        t.candela = std::move(values);
    }
    ilp::luminaire::unfold_into(p, t, c_line);
    p.lamp_flux = first_flux;  // absolute photometry (lamps < 0): the luminaire's flux
    p.light_output_ratio = lorl / 100.0;
    return p;
}

}  // namespace ilp
