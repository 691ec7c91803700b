// What the IES and EULUMDAT readers share: the file's own angles and values as read, the
// horizontal symmetry the file states, and the step that unfolds them into the full C-gamma
// table of a Photometry (photometry.hpp).
#pragma once
#include <string>
#include <vector>

#include "ilp/photometry.hpp"

namespace ilp {
namespace luminaire {

// Which part of the C circle a file tabulates; the rest follows by symmetry.
enum class CSymmetry {
    Rotational,  // one plane: the same in every C
    Quadrant,    // C in [0, 90], mirrored about the C0-C180 and C90-C270 planes
    Plane0_180,  // C in [0, 180], mirrored about the C0-C180 plane: I(C) = I(360 - C)
    Plane90_270, // C in [90, 270], mirrored about the C90-C270 plane: I(C) = I(180 - C)
    None,        // C in [0, 360) (a missing 360 plane repeats the 0 plane)
};

// The table as the file gives it: gamma ascending within [0, 180], C ascending over the range
// the symmetry names, values[c * gamma.size() + g] in absolute candela (finite, >= 0).
struct FileTable {
    std::vector<double> gamma;
    std::vector<double> c_planes;
    std::vector<double> candela;
    CSymmetry symmetry = CSymmetry::None;
};

// Fills p.gamma, p.c_planes, p.candela (the full table) and p.flux from the file's table.
// Gamma outside the file's range holds 0 (with a step 1e-3 degrees wide where the file's edge
// value is not 0). Throws ilp::Error(source, line, ...) when the table emits no light.
void unfold_into(Photometry& p, const FileTable& table, int line);

// The integral over the sphere of the bilinear interpolant of a full table (exact for it).
double table_flux(const std::vector<double>& gamma, const std::vector<double>& c_planes,
                  const std::vector<double>& values);

}  // namespace luminaire
}  // namespace ilp
