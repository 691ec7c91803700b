// Photometric files (ilp/photometry.hpp): IES LM-63 and EULUMDAT readers, symmetry unfolding,
// the flux integral and the per-unit-flux profile, against the project's own files
// (scripts/make_photometry.py) and tables built here.
#include <doctest/doctest.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "ilp/error.hpp"
#include "ilp/photometry.hpp"
#include "unit/test_strings.hpp"

namespace {

constexpr double kPhotPi = 3.14159265358979323846;
using PhotFn = std::function<double(double, double)>;  // candela at (gamma, C) in degrees

std::string photometry_file(const std::string& name) {
    return std::string(ILP_SOURCE_DIR) + "/tests/data/photometry/" + name;
}

std::vector<double> phot_range(double from, double to, double step) {
    std::vector<double> a;
    for (double x = from; x <= to + 1e-9; x += step) a.push_back(x);
    return a;
}

std::string phot_num(double v) {
    std::ostringstream s;
    s.precision(10);
    s << v;
    return s.str();
}

struct IesSpec {
    std::string header = "IESNA:LM-63-2002";
    std::string tilt = "TILT=NONE";
    std::string lamps = "1", lumens = "1000", multiplier = "1", type = "1", ballast = "1", watts = "12";
};

// An IES file of f sampled on gamma x c (the file's own horizontal angles, any symmetry).
std::string ies_of(const std::vector<double>& gamma, const std::vector<double>& c, const PhotFn& f,
                   const IesSpec& spec = {}) {
    std::ostringstream s;
    if (!spec.header.empty()) s << spec.header << "\n";
    s << "[LUMINAIRE] test table\n" << spec.tilt << "\n";
    s << spec.lamps << " " << spec.lumens << " " << spec.multiplier << " " << gamma.size() << " " << c.size() << " "
      << spec.type << " 2 0 0 0\n";
    s << spec.ballast << " 1 " << spec.watts << "\n";
    for (double g : gamma) s << phot_num(g) << " ";
    s << "\n";
    for (double h : c) s << phot_num(h) << " ";
    s << "\n";
    for (double h : c) {
        for (double g : gamma) s << phot_num(f(g, h)) << " ";
        s << "\n";
    }
    return s.str();
}

// A EULUMDAT file of f (cd) with symmetry isym, mc C planes over the circle, lamp flux `flux`.
std::string ldt_of(int isym, int mc, const std::vector<double>& gamma, const PhotFn& f, double flux = 1000,
                   double lorl = 100, double conversion = 1) {
    std::vector<std::string> l = {"test", isym == 1 ? "1" : "3", std::to_string(isym), std::to_string(mc),
                                  phot_num(360.0 / mc), std::to_string(gamma.size()), "0", "report", "test table",
                                  "T-1", "t.ldt", "today"};
    for (int i = 0; i < 9; ++i) l.push_back("10");
    l.push_back("50");
    l.push_back(phot_num(lorl));
    l.push_back(phot_num(conversion));
    l.push_back("0");
    for (const char* x : {"1", "1", "LED"}) l.push_back(x);
    l.push_back(phot_num(flux));
    for (const char* x : {"3000", "90", "12"}) l.push_back(x);
    for (int i = 0; i < 10; ++i) l.push_back("0.5");
    const double dc = 360.0 / mc;
    for (int i = 0; i < mc; ++i) l.push_back(phot_num(i * dc));
    for (double g : gamma) l.push_back(phot_num(g));
    std::vector<double> planes;
    if (isym == 0) for (int i = 0; i < mc; ++i) planes.push_back(i * dc);
    if (isym == 1) planes = {0};
    if (isym == 2) for (int i = 0; i <= mc / 2; ++i) planes.push_back(i * dc);
    if (isym == 3) {
        for (int i = 3 * mc / 4; i < mc; ++i) planes.push_back(i * dc);
        for (int i = 0; i <= mc / 4; ++i) planes.push_back(i * dc);
    }
    if (isym == 4) for (int i = 0; i <= mc / 4; ++i) planes.push_back(i * dc);
    const double per_klm = 1000.0 / (flux * conversion);
    for (double c : planes)
        for (double g : gamma) l.push_back(phot_num(f(g, c) * per_klm));
    std::string s;
    for (const std::string& x : l) s += x + "\r\n";
    return s;
}

// Largest relative difference of two photometries' intensities on a grid between samples.
double phot_max_rel_difference(const ilp::Photometry& a, const ilp::Photometry& b) {
    double peak = 0, worst = 0;
    for (double g = 0; g <= 180; g += 3.7)
        for (double c = -20; c <= 380; c += 6.1) peak = std::max(peak, a.intensity(g, c));
    for (double g = 0; g <= 180; g += 3.7)
        for (double c = -20; c <= 380; c += 6.1)
            worst = std::max(worst, std::fabs(a.intensity(g, c) - b.intensity(g, c)) / peak);
    return worst;
}

// The ilp::Error a parse raises; fails the test when none is raised.
ilp::Error phot_error_of(const std::function<void()>& f) {
    try {
        f();
    } catch (const ilp::Error& e) {
        return e;
    }
    FAIL("no ilp::Error was thrown");
    return ilp::Error("");
}

const char* const kPhotometryFiles[] = {"isotropic", "lambertian", "spot30", "wallwasher"};

}  // namespace

TEST_CASE("photometry: the project's files read, and their table flux matches the stated lamp flux to 1 %") {
    for (const char* name : kPhotometryFiles)
        for (const char* ext : {".ies", ".ldt"}) {
            const std::string file = std::string(name) + ext;
            const ilp::Photometry p = ilp::load_photometry(photometry_file(file));
            const double err = std::fabs(p.flux - p.lamp_flux) / p.lamp_flux;
            INFO(file << ": flux " << p.flux << " lm, lamp flux " << p.lamp_flux << " lm, error " << err);
            CHECK(err < 0.01);
            CHECK(p.c_planes.front() == 0);
            CHECK(p.c_planes.back() == 360);
            CHECK(p.gamma.front() == 0);
            CHECK(p.gamma.back() == 180);
            MESSAGE(file << " (" << p.format << "): flux error " << err * 100 << " %");
        }
    const ilp::Photometry dl = ilp::load_photometry(std::string(ILP_SOURCE_DIR) + "/demo/downlight.ies");
    const ilp::Photometry sp = ilp::load_photometry(std::string(ILP_SOURCE_DIR) + "/demo/spot30.ldt");
    CHECK(std::fabs(dl.flux - 1200) < 12);
    CHECK(std::fabs(sp.flux - 800) < 8);
    CHECK(dl.input_watts == 11);
    CHECK(sp.input_watts == 8);
    CHECK(dl.intensity(100, 0) == 0);   // a downlight: nothing above the horizon
    CHECK(sp.intensity(45, 30) == 0);   // the spot's cut-off at 40 degrees
    CHECK(sp.intensity(15, 0) == doctest::Approx(sp.intensity(0, 0) / 2).epsilon(0.02));  // 30 degree beam
}

TEST_CASE("photometry: an IES file and a EULUMDAT file of the same distribution give the same intensities") {
    for (const char* name : kPhotometryFiles) {
        const ilp::Photometry ies = ilp::load_photometry(photometry_file(std::string(name) + ".ies"));
        const ilp::Photometry ldt = ilp::load_photometry(photometry_file(std::string(name) + ".ldt"));
        INFO(std::string(name));
        CHECK(phot_max_rel_difference(ies, ldt) < 1e-4);
        CHECK(std::fabs(ies.flux - ldt.flux) / ies.flux < 1e-4);
        CHECK(ies.format != ldt.format);
    }
}

TEST_CASE("photometry: intensities are the analytic distributions the files were made of") {
    const ilp::Photometry iso = ilp::load_photometry(photometry_file("isotropic.ies"));
    CHECK(iso.format == "IES LM-63-1995");
    for (double g : {0.0, 33.0, 90.0, 151.0, 180.0})
        for (double c : {0.0, 77.0, 300.0}) CHECK(iso.intensity(g, c) == doctest::Approx(1000 / (4 * kPhotPi)).epsilon(1e-6));
    const ilp::Photometry lam = ilp::load_photometry(photometry_file("lambertian.ldt"));
    const double i0 = 1000 / kPhotPi;
    for (double g : {0.0, 30.0, 60.0, 85.0}) CHECK(lam.intensity(g, 123) == doctest::Approx(i0 * std::cos(g * kPhotPi / 180)).epsilon(1e-6));
    CHECK(lam.intensity(62.5, 10) == doctest::Approx(i0 * std::cos(62.5 * kPhotPi / 180)).epsilon(2e-3));  // between samples
    CHECK(lam.intensity(120, 10) == 0);
    const ilp::Photometry spot = ilp::load_photometry(photometry_file("spot30.ies"));
    CHECK(spot.intensity(5, 0) == doctest::Approx(spot.intensity(15, 200)));
    CHECK(spot.intensity(15.5, 0) == doctest::Approx(spot.intensity(0, 0) / 2));
    CHECK(spot.intensity(16, 0) == 0);
    CHECK(spot.intensity(60, 0) == 0);
    const ilp::Photometry ww = ilp::load_photometry(photometry_file("wallwasher.ies"));
    CHECK(ww.format == "IES LM-63-2019");
    // (1 + 0.6 cos C + 0.2 sin C): the C = 0 side is brighter than C = 180, C = 90 than C = 270.
    CHECK(ww.intensity(35, 0) / ww.intensity(35, 180) == doctest::Approx(1.6 / 0.4).epsilon(1e-5));
    CHECK(ww.intensity(35, 90) / ww.intensity(35, 270) == doctest::Approx(1.2 / 0.8).epsilon(1e-5));
    CHECK(ww.intensity(35, 360 + 90) == doctest::Approx(ww.intensity(35, 90)));
    CHECK(ww.intensity(35, -90) == doctest::Approx(ww.intensity(35, 270)));
}

TEST_CASE("photometry: every IES horizontal symmetry unfolds to the table of the full circle") {
    const std::vector<double> gamma = phot_range(0, 180, 10);
    const std::vector<double> full = phot_range(0, 360, 10);
    struct Case {
        const char* name;
        std::vector<double> c;
        PhotFn f;
    };
    const auto s = [](double c) { return std::sin(c * kPhotPi / 180); };
    const auto co = [](double c) { return std::cos(c * kPhotPi / 180); };
    const std::vector<Case> cases = {
        {"single plane", {0}, [](double g, double) { return 100 + g; }},
        {"0-90", phot_range(0, 90, 10), [&](double g, double c) { return 100 + 50 * co(2 * c) * co(g); }},
        {"0-180", phot_range(0, 180, 10), [&](double g, double c) { return 100 + 50 * co(c) * co(g) + 10 * co(2 * c); }},
        {"90-270", phot_range(90, 270, 10), [&](double g, double c) { return 100 + 50 * s(c) * co(g) + 10 * co(2 * c); }},
    };
    for (const Case& k : cases) {
        INFO(k.name);
        const ilp::Photometry reduced = ilp::parse_ies(ies_of(gamma, k.c, k.f), "reduced.ies");
        const ilp::Photometry whole = ilp::parse_ies(ies_of(gamma, full, k.f), "full.ies");
        CHECK(phot_max_rel_difference(reduced, whole) < 1e-9);
        CHECK(reduced.flux == doctest::Approx(whole.flux).epsilon(1e-9));
        // And the function itself at the samples of the far side of the circle.
        for (double c : {200.0, 250.0, 330.0}) CHECK(reduced.intensity(40, c) == doctest::Approx(k.f(40, c)).epsilon(1e-9));
    }
    // 0 to 350 without a 360 plane wraps to the 0 plane.
    const PhotFn f = [&](double g, double c) { return 100 + 50 * s(c) * co(g); };
    const ilp::Photometry open = ilp::parse_ies(ies_of(gamma, phot_range(0, 350, 10), f), "open.ies");
    CHECK(open.intensity(40, 355) == doctest::Approx(0.5 * (f(40, 350) + f(40, 0))));
}

TEST_CASE("photometry: every EULUMDAT symmetry indicator unfolds like Isym 0") {
    const std::vector<double> gamma = phot_range(0, 180, 5);
    const auto co = [](double c) { return std::cos(c * kPhotPi / 180); };
    const auto s = [](double c) { return std::sin(c * kPhotPi / 180); };
    const PhotFn fs[5] = {
        [&](double g, double c) { return 100 + 50 * s(c) * co(g) + 20 * co(c); },
        [](double g, double) { return 100 + g; },
        [&](double g, double c) { return 100 + 50 * co(c) * co(g) + 10 * co(2 * c); },
        [&](double g, double c) { return 100 + 50 * s(c) * co(g) + 10 * co(2 * c); },
        [&](double g, double c) { return 100 + 50 * co(2 * c) * co(g); },
    };
    for (int isym = 1; isym <= 4; ++isym) {
        INFO("Isym " << isym);
        const ilp::Photometry reduced = ilp::parse_ldt(ldt_of(isym, 24, gamma, fs[isym], 1500), "reduced.ldt");
        const ilp::Photometry whole = ilp::parse_ldt(ldt_of(0, 24, gamma, fs[isym], 1500), "full.ldt");
        CHECK(phot_max_rel_difference(reduced, whole) < 1e-8);
        for (double c : {15.0, 105.0, 195.0, 285.0, 330.0}) CHECK(reduced.intensity(40, c) == doctest::Approx(fs[isym](40, c)).epsilon(1e-8));
    }
    // IES and EULUMDAT of one asymmetric table.
    const ilp::Photometry ies = ilp::parse_ies(ies_of(gamma, phot_range(0, 345, 15), fs[0]), "a.ies");
    const ilp::Photometry ldt = ilp::parse_ldt(ldt_of(0, 24, gamma, fs[0], 700), "a.ldt");
    CHECK(phot_max_rel_difference(ies, ldt) < 1e-8);
}

TEST_CASE("photometry: header fields scale the table as LM-63 and EULUMDAT say") {
    const std::vector<double> gamma = phot_range(0, 90, 5);
    const PhotFn f = [](double g, double) { return 300 * std::cos(g * kPhotPi / 180); };
    const ilp::Photometry base = ilp::parse_ies(ies_of(gamma, {0}, f), "base.ies");
    CHECK(base.input_watts == 12);
    IesSpec twice;
    twice.multiplier = "2";
    const ilp::Photometry doubled = ilp::parse_ies(ies_of(gamma, {0}, f, twice), "m.ies");
    CHECK(doubled.intensity(30, 0) == doctest::Approx(2 * base.intensity(30, 0)));
    CHECK(doubled.lamp_flux == doctest::Approx(2 * base.lamp_flux));
    IesSpec lamps;
    lamps.lamps = "3";
    const ilp::Photometry three = ilp::parse_ies(ies_of(gamma, {0}, f, lamps), "l.ies");
    CHECK(three.lamp_flux == doctest::Approx(3000));
    CHECK(three.intensity(30, 0) == doctest::Approx(base.intensity(30, 0)));
    IesSpec absolute;
    absolute.lumens = "-1";
    const ilp::Photometry abs = ilp::parse_ies(ies_of(gamma, {0}, f, absolute), "abs.ies");
    CHECK(abs.lamp_flux == doctest::Approx(abs.flux));
    CHECK(abs.flux == doctest::Approx(300 * kPhotPi).epsilon(0.005));  // integral of I0 cos over the lower half
    for (const char* h : {"", "IESNA91", "IESNA:LM-63-1995", "IES:LM-63-2019"}) {
        IesSpec v;
        v.header = h;
        if (std::string(h).empty()) v.header = "Old untagged luminaire description";
        const ilp::Photometry p = ilp::parse_ies(ies_of(gamma, {0}, f, v), "v.ies");
        CHECK(p.intensity(30, 0) == doctest::Approx(base.intensity(30, 0)));
    }
    CHECK(ilp::parse_ies(ies_of(gamma, {0}, f, IesSpec{"Old lamp", "TILT=NONE"}), "o.ies").format == "IES LM-63-1986");
    const ilp::Photometry tilted_words = ilp::parse_ies(ies_of(gamma, {0}, f, IesSpec{"Tilted housing, 1986", "TILT = NONE"}), "w.ies");
    CHECK(tilted_words.format == "IES LM-63-1986");  // "Tilted ..." is text, "TILT = NONE" the tilt line
    IesSpec tilt;
    tilt.tilt = "TILT=INCLUDE\n1\n3\n0 45 90\n1 0.95 0.9";
    const ilp::Photometry tilted = ilp::parse_ies(ies_of(gamma, {0}, f, tilt), "t.ies");
    CHECK(tilted.intensity(30, 0) == doctest::Approx(base.intensity(30, 0)));
    CHECK(tilted.tilt_factors_line == 3);  // factors that vary: the TILT= line is recorded
    IesSpec flat_tilt;
    flat_tilt.tilt = "TILT=INCLUDE\n1\n3\n0 45 90\n1 1 1";
    CHECK(ilp::parse_ies(ies_of(gamma, {0}, f, flat_tilt), "f.ies").tilt_factors_line == 0);
    CHECK(base.tilt_factors_line == 0);
    // EULUMDAT: cd/klm x lamp flux / 1000 x conversion factor; LORL is the table's share of it.
    const PhotFn g80 = [](double g, double) { return 0.8 * 1000 / kPhotPi * std::cos(g * kPhotPi / 180); };
    const ilp::Photometry ldt = ilp::parse_ldt(ldt_of(1, 24, gamma, g80, 1000, 80, 2), "lor.ldt");
    CHECK(ldt.light_output_ratio == doctest::Approx(0.8));
    CHECK(ldt.intensity(0, 0) == doctest::Approx(800 / kPhotPi));
    CHECK(ldt.flux == doctest::Approx(ldt.lamp_flux * ldt.light_output_ratio).epsilon(0.005));
    CHECK(ldt.input_watts == 12);
}

TEST_CASE("photometry: profile() is the distribution per unit flux and integrates to 1") {
    for (const char* name : kPhotometryFiles)
        for (const char* ext : {".ies", ".ldt"}) {
            const std::string file = std::string(name) + ext;
            INFO(file);
            const ilp::Photometry p = ilp::load_photometry(photometry_file(file));
            const ilp::EmissionProfile e = p.profile();
            CHECK_NOTHROW(e.validate("profile"));
            CHECK(e.integrated() == doctest::Approx(1).epsilon(1e-5));
            for (double g : {0.0, 12.5, 35.0, 89.0, 140.0})
                for (double c : {0.0, 47.0, 181.0, 359.0})
                    CHECK(double(e.at(float(g), float(c))) * p.flux == doctest::Approx(p.intensity(g, c)).epsilon(1e-5).scale(p.flux * 1e-3));
        }
    // An isotropic profile is 1 / (4 pi) in every direction, whatever the frame.
    const ilp::EmissionProfile iso = ilp::load_photometry(photometry_file("isotropic.ldt")).profile();
    for (ilp::Vec3 d : {ilp::Vec3{0, 0, -1}, ilp::Vec3{0.6f, 0, 0.8f}, ilp::Vec3{0, 1, 0}})
        CHECK(iso.toward(d, {0, 0, -1}, {1, 0, 0}) == doctest::Approx(1 / (4 * kPhotPi)).epsilon(1e-6));
}

TEST_CASE("photometry: EmissionProfile::toward follows the C-gamma frame of emission.hpp") {
    const ilp::EmissionProfile ww = ilp::load_photometry(photometry_file("wallwasher.ies")).profile();
    const ilp::LightEmission e = ilp::aimed_emission(0, {0, 0, -1});
    CHECK(e.c0.x == doctest::Approx(1));
    const float g = 35 * float(kPhotPi) / 180;
    // C = 90 is cross(c0, nadir) = +y for a light aimed down with c0 = +x.
    const ilp::Vec3 toward_c90{0, std::sin(g), -std::cos(g)};
    const ilp::Vec3 toward_c0{std::sin(g), 0, -std::cos(g)};
    CHECK(ww.toward(toward_c90, e.nadir, e.c0) == doctest::Approx(ww.at(35, 90)).epsilon(1e-4));
    CHECK(ww.toward(toward_c0, e.nadir, e.c0) == doctest::Approx(ww.at(35, 0)).epsilon(1e-4));
    CHECK(ww.at(35, 90) != doctest::Approx(ww.at(35, 270)));
}

TEST_CASE("photometry: malformed and unsupported files give ilp::Error naming file and line") {
    using ilp_test_strings::contains;
    const std::vector<double> gamma = phot_range(0, 90, 10);
    const PhotFn f = [](double g, double) { return 100 - g / 2; };
    const std::string good = ies_of(gamma, {0}, f);  // line 3 TILT, 4 counts, 5 ballast, 6 gamma, 7 C, 8 candela
    struct Bad {
        std::string text;
        int line;
        const char* says;
    };
    auto replace = [&](std::string s, const std::string& from, const std::string& to) {
        const size_t at = s.find(from);
        REQUIRE(at != std::string::npos);
        return s.replace(at, from.size(), to);
    };
    IesSpec typeb, typea, tiltfile, zero_lamps;
    typeb.type = "2";
    typea.type = "3";
    tiltfile.tilt = "TILT=lamp.tlt";
    zero_lamps.lumens = "0";
    const std::vector<Bad> bad = {
        {good.substr(0, good.rfind(' ', good.size() - 3)), 8, "ends before candela value 10"},
        {replace(good, " 65 ", " -65 "), 8, "is negative"},
        {replace(good, " 65 ", " nan "), 8, "not finite"},
        {replace(good, " 65 ", " inf "), 8, "not finite"},
        {replace(good, " 65 ", " 6x5 "), 8, "not a number"},
        {good + "5\n", 9, "more numbers"},
        {ies_of(gamma, {0}, f, typeb), 4, "photometric type B is not supported"},
        {ies_of(gamma, {0}, f, typea), 4, "photometric type A is not supported"},
        {ies_of(gamma, {0}, f, tiltfile), 3, "separate file"},
        {ies_of(gamma, {0}, f, zero_lamps), 4, "lumens per lamp"},
        {replace(good, "TILT=NONE\n", ""), 7, "no TILT"},
        {replace(good, "0 10 20 30", "0 20 10 30"), 6, "strictly ascending"},
        {replace(good, "\n0 \n", "\n0 45 \n"), 8, "more numbers"},
        {ies_of(gamma, {0, 45}, f), 7, "no symmetry"},
        {ies_of(gamma, {0}, [](double, double) { return 0.0; }), 7, "emits no light"},
        {"IESNA:LM-63-2030\nTILT=NONE\n", 1, "unrecognised IES format"},
        {"", 1, "empty"},
    };
    for (const Bad& b : bad) {
        const ilp::Error e = phot_error_of([&] { ilp::parse_ies(b.text, "bad.ies"); });
        INFO(e.what());
        CHECK(e.file() == "bad.ies");
        CHECK(e.line() == b.line);
        CHECK(contains(e.what(), b.says));
        CHECK(contains(e.what(), "bad.ies:" + std::to_string(b.line) + ":"));
    }

    const std::string ldt = ldt_of(1, 24, gamma, f);  // lines: 26 lamp sets, 27-32 set 1, 33-42 DR, 43-66 C, 67-76 gamma, 77-86 values
    std::vector<std::string> ldt_lines;
    {
        std::istringstream in(ldt);
        for (std::string l; std::getline(in, l);) ldt_lines.push_back(l);
    }
    REQUIRE(ldt_lines.size() == 86);
    auto ldt_line = [&](int n, const std::string& to) {
        std::string s;
        for (size_t i = 0; i < ldt_lines.size(); ++i) s += (i + 1 == size_t(n) ? to : ldt_lines[i]) + "\n";
        return s;
    };
    auto ldt_first = [&](size_t n) {
        std::string s;
        for (size_t i = 0; i < n; ++i) s += ldt_lines[i] + "\n";
        return s;
    };
    const std::vector<Bad> bad_ldt = {
        {ldt_first(85), 85, "ends before luminous intensity 10 of 10"},
        {ldt_line(80, "-3"), 80, "is negative"},
        {ldt_line(80, "nan"), 80, "not finite"},
        {ldt_line(3, "5"), 3, "symmetry indicator"},
        {ldt_line(3, "2"), 86, "ends before luminous intensity 11 of 130"},  // Isym 2: 13 planes of 10
        {ldt_line(4, "abc"), 4, "not a number"},
        {ldt_line(26, "0"), 26, "number of standard sets of lamps"},
        {ldt_line(29, "-5"), 29, "total luminous flux"},
        {ldt + "7\r\n", 87, "more numbers"},
        {ldt_line(44, "0"), 44, "strictly ascending"},
        {ldt_first(20), 20, "ends before line 21"},
    };
    for (const Bad& b : bad_ldt) {
        const ilp::Error e = phot_error_of([&] { ilp::parse_ldt(b.text, "bad.ldt"); });
        INFO(e.what());
        CHECK(e.file() == "bad.ldt");
        CHECK(e.line() == b.line);
        CHECK(contains(e.what(), b.says));
    }
    const ilp::Error ext = phot_error_of([] { ilp::load_photometry("lamp.txt"); });
    CHECK(contains(ext.what(), ".ies or .ldt"));
    const ilp::Error missing = phot_error_of([] { ilp::load_photometry("/nonexistent/lamp.IES"); });
    CHECK(contains(missing.what(), "/nonexistent/lamp.IES"));
    CHECK(contains(missing.what(), "cannot open"));
    const ilp::Error folder = phot_error_of([] { ilp::load_photometry(std::string(ILP_SOURCE_DIR) + "/tests/data/photometry/.ies"); });
    CHECK(contains(folder.what(), "cannot open"));
    const ilp::Error device = phot_error_of([] { ilp::load_photometry("/dev/null/x.ldt"); });
    CHECK(contains(device.what(), "/dev/null/x.ldt"));
}

TEST_CASE("photometry: randomly damaged files give a photometry or an ilp::Error, never anything else") {
    std::mt19937 rng(11);
    const char* alphabet = "0123456789.-+eE ,\n\r\tx=";
    size_t parsed = 0, refused = 0;
    for (const char* name : kPhotometryFiles)
        for (const char* ext : {".ies", ".ldt"}) {
            std::ifstream in(photometry_file(std::string(name) + ext), std::ios::binary);
            std::ostringstream buf;
            buf << in.rdbuf();
            const std::string original = buf.str();
            for (int trial = 0; trial < 150; ++trial) {
                std::string text = original;
                const int edits = 1 + int(rng() % 4);
                for (int k = 0; k < edits; ++k) {
                    const size_t at = rng() % text.size();
                    switch (rng() % 4) {
                        case 0: text[at] = alphabet[rng() % 22]; break;       // replace
                        case 1: text.erase(at, 1 + rng() % 20); break;        // delete a run
                        case 2: text.insert(at, 1, alphabet[rng() % 22]); break;
                        default: text.resize(at); break;                      // truncate
                    }
                    if (text.empty()) text = "x";
                }
                try {
                    const ilp::Photometry p = std::string(ext) == ".ies" ? ilp::parse_ies(text, "fuzz.ies")
                                                                         : ilp::parse_ldt(text, "fuzz.ldt");
                    REQUIRE(std::isfinite(p.flux));
                    REQUIRE(p.flux > 0);
                    for (double v : p.candela) REQUIRE((std::isfinite(v) && v >= 0));
                    CHECK_NOTHROW(p.profile());
                    ++parsed;
                } catch (const ilp::Error& e) {
                    CHECK(std::string(e.what()).rfind("fuzz.", 0) == 0);  // names the file
                    ++refused;
                }
            }
        }
    MESSAGE("damaged files: " << parsed << " still parsed, " << refused << " refused with ilp::Error");
    CHECK(refused > 500);
}
