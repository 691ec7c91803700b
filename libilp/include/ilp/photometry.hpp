// Photometric files: a luminaire's measured intensity distribution, read from IES LM-63
// (.ies: 1995, 2002 and 2019 headers) or EULUMDAT (.ldt), with any symmetry of the file
// unfolded into a full table in the C-gamma system of emission.hpp.
#pragma once
#include "ilp/export.hpp"
#include <string>
#include <vector>

#include "ilp/emission.hpp"

namespace ilp {

struct ILP_API Photometry {
    std::string source;            // the file it was read from
    std::string format;            // e.g. "IES LM-63-2002", "EULUMDAT"
    std::string description;       // luminaire / catalogue text from the header (may be empty)

    // The full table, absolute candela at the file's rated output: gamma ascending over
    // [0, 180] (angles the file does not cover hold 0), C ascending over [0, 360] with the 360
    // plane repeating the 0 plane. candela[c * gamma.size() + g].
    std::vector<double> gamma;
    std::vector<double> c_planes;
    std::vector<double> candela;

    double lamp_flux = 0;   // lm, as the header states: IES lamps x lumens per lamp x
                            // multiplier x ballast factor (the integrated flux for absolute
                            // photometry, lumens = -1); EULUMDAT the first lamp set's flux
    double flux = 0;        // lm: the table integrated over the sphere, the luminaire's output
                            // (exact for the bilinear interpolant of the table)
    double input_watts = 0; // W from the file (0 when it states none; EULUMDAT: first lamp set)
    double light_output_ratio = 0;  // EULUMDAT's LORL as a fraction (0 for IES, which has none)
    // IES TILT=INCLUDE whose lamp-output factors vary with the luminaire's tilt: the line of its
    // TILT= entry (0: TILT=NONE, EULUMDAT, or every factor equal). The table is the output as
    // photometered (aimed down); libilp does not apply the factors, so a goal refuses such a
    // file for a luminaire it would tilt (aim other than "down").
    int tilt_factors_line = 0;

    // Candela values are the file's times its multiplier (IES: candela multiplier x ballast
    // factor; EULUMDAT: conversion factor x first lamp set's flux / 1000).
    // Absolute intensity in cd, bilinear in (gamma, C) (degrees; gamma clamped, C wrapped).
    double intensity(double gamma_deg, double c_deg) const;
    // The same distribution per unit flux (divided by `flux`), as estimators take it.
    EmissionProfile profile() const;
};

// Reads a .ies or .ldt file (by extension, case-insensitive). Throws ilp::Error naming the file
// and line on anything malformed or unsupported (with the reason, e.g. "photometric type B is
// not supported").
ILP_API Photometry load_photometry(const std::string& path);
ILP_API Photometry parse_ies(const std::string& text, const std::string& source_name);
ILP_API Photometry parse_ldt(const std::string& text, const std::string& source_name);

}  // namespace ilp
