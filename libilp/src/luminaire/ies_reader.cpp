// IES LM-63 photometric files (parse_ies, photometry.hpp): the 1995, 2002 and 2019 headers,
// the 1991 one (IESNA91) and the untagged 1986 form; TILT=NONE and TILT=INCLUDE (tilt data are
// read and checked; the luminaire is taken at its photometered output, as the table states it,
// and factors that vary are recorded, Photometry::tilt_factors_line, for the goal to refuse
// tilting such a luminaire);
// photometric type C with every horizontal symmetry (one plane, 0-90, 0-180, 90-270, 0-360).
// Types A and B, and tilt data in a separate file, are refused.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <string>

#include "ilp/error.hpp"
#include "ilp/photometry.hpp"
#include "luminaire/photometric_table.hpp"
#include "luminaire/photometric_text.hpp"
#include "core/number_text.hpp"

namespace ilp {
namespace {

using ilp::luminaire::CSymmetry;
using ilp::luminaire::FileTable;
using ilp::luminaire::NumberStream;
using ilp::luminaire::TextLine;

constexpr long kIesMaxAngles = 10000;
constexpr long kIesMaxValues = 1000000;  // 1,000 x 1,000 angles; real files hold ~65,000

bool ies_starts_with(const std::string& s, const char* prefix) { return s.rfind(prefix, 0) == 0; }

std::string upper_text(std::string s) {
    for (char& ch : s) ch = char(std::toupper(static_cast<unsigned char>(ch)));
    return s;
}

// "TILT=..." (blanks allowed before '='): the line that ends the header. A description line of
// the untagged 1986 form that merely starts with the word ("Tilted ...") is not it.
bool is_tilt_line(const std::string& line) {
    const std::string u = upper_text(line);
    if (!ies_starts_with(u, "TILT")) return false;
    size_t k = 4;
    while (k < u.size() && (u[k] == ' ' || u[k] == '\t')) ++k;
    return k < u.size() && u[k] == '=';
}

std::string ies_number(double v) {
    return ::ilp::core::printf_number("%g", v);
}

// Strictly ascending angles within [lo, hi], named `what` in errors.
std::vector<double> read_ies_angles(NumberStream& in, long count, double lo, double hi, const char* what) {
    std::vector<double> a;
    a.reserve(size_t(count));
    for (long i = 0; i < count; ++i) {
        const std::string name = std::string(what) + " " + std::to_string(i + 1) + " of " + std::to_string(count);
        const double v = in.next(name);
        if (v < lo || v > hi)
            throw Error(in.source(), in.line(), name + " is " + ies_number(v) + " degrees, outside [" +
                                                    std::to_string(int(lo)) + ", " + std::to_string(int(hi)) + "]");
        if (!a.empty() && !(v > a.back()))
            throw Error(in.source(), in.line(), name + ": angles must be strictly ascending");
        a.push_back(v);
    }
    return a;
}

}  // namespace

Photometry parse_ies(const std::string& text, const std::string& source) {
    const std::vector<TextLine> lines = ilp::luminaire::split_lines(text);
    Photometry p;
    p.source = source;
    if (lines.empty()) throw Error(source, 1, "the file is empty (an IES LM-63 file is expected)");

    // Format line and keywords, up to the TILT= line.
    size_t i = 0;
    const std::string first = upper_text(lines[0].text);
    if (ies_starts_with(first, "IESNA:LM-63-1995")) p.format = "IES LM-63-1995";
    else if (ies_starts_with(first, "IESNA:LM-63-2002")) p.format = "IES LM-63-2002";
    else if (ies_starts_with(first, "IES:LM-63-2019")) p.format = "IES LM-63-2019";
    else if (ies_starts_with(first, "IESNA91")) p.format = "IES LM-63-1991";
    else if (ies_starts_with(first, "IESNA") || ies_starts_with(first, "IES:"))
        throw Error(source, 1, "unrecognised IES format line '" + lines[0].text.substr(0, 40) +
                                   "' (expected IESNA:LM-63-1995, IESNA:LM-63-2002, IES:LM-63-2019 or IESNA91)");
    else p.format = "IES LM-63-1986";
    if (p.format != "IES LM-63-1986") i = 1;
    std::string luminaire, catalogue, manufacturer, first_text;
    size_t tilt = lines.size();
    for (; i < lines.size(); ++i) {
        const std::string& l = lines[i].text;
        if (is_tilt_line(l)) {
            tilt = i;
            break;
        }
        if (first_text.empty()) first_text = l;
        auto value_of = [&](const char* key) -> std::string {
            const std::string u = upper_text(l);
            if (!ies_starts_with(u, key)) return {};
            std::string v = l.substr(std::char_traits<char>::length(key));
            while (!v.empty() && (v.front() == ' ' || v.front() == '\t')) v.erase(v.begin());
            return v;
        };
        if (luminaire.empty()) luminaire = value_of("[LUMINAIRE]");
        if (catalogue.empty()) catalogue = value_of("[LUMCAT]");
        if (manufacturer.empty()) manufacturer = value_of("[MANUFAC]");
    }
    if (tilt == lines.size())
        throw Error(source, lines.back().number, "no TILT= line: the file ends in its header");
    std::vector<std::string> parts;
    for (const std::string* s : {&manufacturer, &catalogue, &luminaire})
        if (!s->empty()) parts.push_back(*s);
    for (size_t k = 0; k < parts.size(); ++k) p.description += (k ? " " : "") + parts[k];
    if (p.description.empty() && p.format == "IES LM-63-1986") p.description = first_text;

    const TextLine& tl = lines[tilt];
    const size_t eq = tl.text.find('=');
    std::string tilt_value = eq == std::string::npos ? std::string() : tl.text.substr(eq + 1);
    while (!tilt_value.empty() && (tilt_value.front() == ' ' || tilt_value.front() == '\t'))
        tilt_value.erase(tilt_value.begin());
    const std::string tilt_kind = upper_text(tilt_value);
    if (eq == std::string::npos || tilt_value.empty())
        throw Error(source, tl.number, "malformed TILT line (expected TILT=NONE or TILT=INCLUDE)");
    NumberStream in(lines, tilt + 1, source);
    if (tilt_kind == "INCLUDE") {
        in.next_count("TILT lamp-to-luminaire geometry", 1, 3);
        const long pairs = in.next_count("TILT number of angle/factor pairs", 1, kIesMaxAngles);
        read_ies_angles(in, pairs, 0, 180, "TILT angle");
        double lo = INFINITY, hi = -INFINITY;
        for (long k = 0; k < pairs; ++k) {
            const double f = in.next("TILT factor " + std::to_string(k + 1));
            if (f < 0) throw Error(source, in.line(), "TILT factor " + std::to_string(k + 1) + " is negative");
            lo = std::min(lo, f);
            hi = std::max(hi, f);
        }
        if (hi - lo > 1e-9 * hi) p.tilt_factors_line = tl.number;
    } else if (tilt_kind != "NONE") {
        throw Error(source, tl.number, "TILT=" + tilt_value.substr(0, 60) +
                                           ": tilt data in a separate file are not supported (use TILT=NONE, or "
                                           "TILT=INCLUDE with the data in this file)");
    }

    const double lamps = in.next("number of lamps");
    if (!(lamps > 0)) throw Error(source, in.line(), "number of lamps must be positive");
    const double lumens = in.next("lumens per lamp");
    const int lumens_line = in.line();
    const bool absolute = lumens == -1;
    if (!absolute && !(lumens > 0))
        throw Error(source, lumens_line, "lumens per lamp must be positive, or -1 for absolute photometry");
    const double multiplier = in.next("candela multiplier");
    if (!(multiplier > 0)) throw Error(source, in.line(), "candela multiplier must be positive");
    const long nv = in.next_count("number of vertical angles", 2, kIesMaxAngles);
    const long nh = in.next_count("number of horizontal angles", 1, kIesMaxAngles);
    if (nv * nh > kIesMaxValues)
        throw Error(source, in.line(), "the candela table is too large (" + std::to_string(nv * nh) + " values)");
    const long type = in.next_count("photometric type", 1, 3);
    if (type == 2) throw Error(source, in.line(), "photometric type B is not supported (only type C)");
    if (type == 3) throw Error(source, in.line(), "photometric type A is not supported (only type C)");
    in.next_count("units type", 1, 2);
    in.next("luminous opening width");
    in.next("luminous opening length");
    in.next("luminous opening height");
    const double ballast = in.next("ballast factor");
    if (!(ballast > 0)) throw Error(source, in.line(), "ballast factor must be positive");
    in.next(p.format == "IES LM-63-2019" ? "file generation type" : "ballast-lamp photometric factor");
    p.input_watts = in.next("input watts");
    if (p.input_watts < 0) throw Error(source, in.line(), "input watts must not be negative");

    FileTable t;
    t.gamma = read_ies_angles(in, nv, 0, 180, "vertical angle");
    t.c_planes = read_ies_angles(in, nh, 0, 360, "horizontal angle");
    const int c_line = in.line();
    const double c_first = t.c_planes.front(), c_last = t.c_planes.back();
    if (nh == 1 && c_first == 0) t.symmetry = CSymmetry::Rotational;
    else if (c_first == 0 && c_last == 90) t.symmetry = CSymmetry::Quadrant;
    else if (c_first == 0 && c_last == 180) t.symmetry = CSymmetry::Plane0_180;
    else if (c_first == 90 && c_last == 270) t.symmetry = CSymmetry::Plane90_270;
    else if (c_first == 0 && c_last > 180) t.symmetry = CSymmetry::None;
    else
        throw Error(source, c_line, "horizontal angles from " + ies_number(c_first) + " to " + ies_number(c_last) +
                                        " name no symmetry (expected 0; 0 to 90; 0 to 180; 90 to 270; or 0 to more than 180)");
    const double scale = multiplier * ballast;
    t.candela.reserve(size_t(nv * nh));
    for (long h = 0; h < nh; ++h)
        for (long v = 0; v < nv; ++v) {
            const std::string name = "candela value " + std::to_string(v + 1) + " of horizontal angle " +
                                     std::to_string(h + 1) + " (" + std::to_string(nv * nh) + " expected)";
            const double cd = in.next(name);
            if (cd < 0) throw Error(source, in.line(), name + " is negative");
            t.candela.push_back(cd * scale);
        }
    if (!in.at_end())
        throw Error(source, in.line(), "more numbers than the header's " + std::to_string(nv) + " x " +
                                           std::to_string(nh) + " candela values");
    ilp::luminaire::unfold_into(p, t, c_line);
    p.lamp_flux = absolute ? p.flux : lamps * lumens * multiplier * ballast;
    return p;
}

}  // namespace ilp
