// Where a grating's light lands, by direction: how narrow a WDF's band of
// directions may be. The directions that reach the sensor are a geometric
// bound; at a wide sensor they reach far past where the light is (a 100 um
// slit at 5 mm on a 10 mm sensor: 45 degrees, where its sinc^2 tail is 1e-5
// of the peak), and the WDF's cells grow with the band's square (its x
// pitch 1 / (4 band), its u pitch the shear's). LandingLight estimates, from
// the grating's angular spectrum, the error on the sensor's intensity of
// keeping only the directions |u| < band: each direction's power spread
// over the landing of the grating's support (geometric optics in phase
// space, exact in the far field and for a shadow in the near), the error a
// pixel takes the left-out light plus its interference with the kept light,
// relative L2 over the sensor's points.
#pragma once

#include <vector>

#include "fringe/base/grid.h"
#include "fringe/phase_space/wdf_projection.h"
#include "fringe/wave/field.h"

namespace fringe {

class LandingLight {
 public:
  // f: the field leaving the grating (band-limited samples on a grid fine
  // enough for every direction that reaches the sensor), its support within
  // [-half_width, half_width]; u_offset: the incident direction's sine /
  // lambda (its columns land at x + z tan(asin(lambda (u + u_offset)))).
  LandingLight(const Field1D& f, double half_width, double distance, double wavelength,
               double u_offset, const Grid1D& sensor, RayMapping mapping);

  // The relative L2 error of the sensor's intensity when the field keeps
  // |u| < band with BandLimitForWdf's taper (flat to 0.75 band).
  double ErrorOutside(double band) const;

 private:
  double PowerBelow(const std::vector<double>& cumulative, double u) const;

  double du_ = 0, u_first_ = 0;
  std::vector<double> power_;            // per bin, ascending u from u_first_ (integral: power)
  std::vector<double> all_;              // cumulative power up to each bin's upper edge
  std::vector<double> box_lo_, box_hi_;  // each sensor point's landing directions (u)
  double support_ = 0;
};

// The narrowest rung band_max / 2^k (k <= 6, never below `floor`) whose
// left-out light, estimated at each of `lights`, is within `budget`;
// band_max where none narrower is. Returns the band and its estimate.
struct LightBand {
  double band = 0;
  double error = 0;
};
LightBand ChooseLightBand(const std::vector<LandingLight>& lights, double band_max, double floor,
                          double budget);

}  // namespace fringe
