// The WDF at a later plane (the paper's Figure 3b): free space shears phase
// space, each direction's column moving by where its rays land,
//   W_z(x, u) = W(x - shift(u), u),  shift = lambda z u (paraxial) or
//   z tan(asin(lambda u)) (the exact ray map),
// directions unchanged. Over u, W_z is the intensity at that plane (for a
// complete WDF; wdf_projection.h projects without making W_z).
#pragma once

#include "fringe/base/grid.h"
#include "fringe/base/status.h"
#include "fringe/phase_space/phase_space.h"

namespace fringe {

// W_z on the points of x_out and w's own u grid. Each u column is shifted by
// trigonometric interpolation (W is band-limited along x to its grid's
// Nyquist) from a window twice its length, points past that window being
// zero; directions past 1 / lambda (evanescent) are zero. `threads` <= 0: all.
// Errors: INVALID_ARGUMENT for a bad wavelength, distance or grid;
// RESOURCE_EXHAUSTED when the work would hold more than max_bytes.
StatusOr<PhaseSpace2D> FreeSpaceWdf(const PhaseSpace2D& w, double wavelength, double z,
                                    const Grid1D& x_out, bool exact_map, double max_bytes,
                                    int threads = 0);

}  // namespace fringe
