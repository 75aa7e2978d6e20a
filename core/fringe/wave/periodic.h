// An unbounded periodic grating (width 0) under a plane wave: the field it
// leaves is periodic, a sum of diffraction orders u_k = u0 + k / period
// (u0 = sin(angle) / lambda), so every method renders it exactly on a sensor
// of any width, Talbot images included, with no window and no edge:
//   ANGULAR_SPECTRUM, RAYLEIGH_SOMMERFELD  each order's exact phase
//       2 pi z sqrt(1/lambda^2 - u_k^2) (evanescent ones decay);
//   FRESNEL  the paraxial phase -pi lambda z u_k^2 (propagating orders);
//   WDF      the WDF's discrete orders: W = sum c_m c_n* delta(u - (u_m +
//       u_n) / 2) exp(2 pi i (u_m - u_n) x), each pair sheared along its
//       ray (exact or paraxial map), so the intensity's harmonic h = m - n
//       is sum_n c_{n+h} c_n* exp(-2 pi i (h / period) z T(u_bar));
//   FRAUNHOFER  refused: an unbounded grating's orders never separate into
//       a far-field pattern.
// The orders' coefficients come from cell averages over one period (exact
// for hard edges), the cells' sinc undone, at 64 samples per propagating
// order; their aliasing is estimated from the same at half the samples.
#pragma once

#include <memory>
#include <vector>

#include "fringe/base/grid.h"
#include "fringe/base/status.h"
#include "fringe/phase_space/wdf_projection.h"
#include "fringe/scene/transmittance.h"
#include "fringe/wave/propagation.h"

namespace fringe {

// Whether t is periodic along x and unbounded there (rendered by its orders).
bool IsUnboundedPeriodic(const Transmittance& t);

struct PeriodicLine {
  std::vector<double> intensity;  // on the sensor
  int orders = 0;                 // propagating orders summed
  int samples_per_period = 0;
  double max_direction_sine = 0;  // the steepest order carrying power (> 1e-8 of it)
  double coefficient_error = 0;   // relative, of the orders' coefficients (aliasing)
  std::vector<Warning> warnings;
};

// One wavelength's intensity on `sensor` at `distance` behind the grating
// lit by a plane wave of direction sine `sine_in`, by `method` (see above).
// Errors: INVALID_ARGUMENT for FRAUNHOFER or a grating that is not
// unbounded and periodic; RESOURCE_EXHAUSTED past max_samples per period or
// (WDF) 8192 propagating orders.
StatusOr<PeriodicLine> RenderPeriodicLine(const Transmittance& t, double sine_in, double lambda,
                                          double distance, const Grid1D& sensor, Method method,
                                          RayMapping mapping, int max_samples);

// The orders of RenderPeriodicLine prepared once for many distances (a
// sweep): their coefficients from a period's cell averages (the exact
// methods' decaying orders counted at the nearest distance); each plane
// then costs the orders' phases and their sum at the sensor's points.
// RenderPeriodicLine is Prepare at its distance, then Line.
class PeriodicOrders {
 public:
  // With `sensor`, the sum onto it is prepared as one chirp-z (a plane is
  // then two transforms of the sensor's size, not a sum per pixel).
  static StatusOr<PeriodicOrders> Prepare(const Transmittance& t, double sine_in, double lambda,
                                          double nearest, Method method, int max_samples,
                                          const Grid1D* sensor = nullptr);
  // INVALID_ARGUMENT nearer than the prepared distance.
  StatusOr<PeriodicLine> Line(double distance, const Grid1D& sensor, RayMapping mapping) const;
  int samples_per_period() const;

 private:
  struct Data;
  std::shared_ptr<const Data> data_;
};

// A grating periodic and unbounded along x and bounded along y, t = a(x) b(y),
// under a plane wave, exactly (ANGULAR_SPECTRUM or RAYLEIGH_SOMMERFELD): order
// k of a, u_k = sine_x / lambda + k / period, carries b(y) lit by the wave
// (b_lit: b(y) exp(2 pi i sine_y y / lambda) on its own grid) as a 2D wave in
// (y, z) of wavenumber 2 pi sqrt(1/lambda^2 - u_k^2): one exact line
// propagation of b_lit per propagating order at the effective wavelength
// 1 / sqrt(1/lambda^2 - u_k^2), and the orders summed at every point.
struct PeriodicStrip {
  std::vector<double> intensity;  // at (along.at(i), across.at(j)): [j * along.n + i]
  int orders = 0;                 // propagating orders
  int samples_per_period = 0;     // of a's cell averages
  double max_direction_sine = 0;  // along x, of the steepest order carrying power
  double coefficient_error = 0;   // relative, of a's orders' coefficients
  double evanescent_share = 0;    // of t's power evanescent orders still bring to the plane
  std::vector<Warning> warnings;
};
// Errors: INVALID_ARGUMENT for another method or an a that is not unbounded
// and periodic; RESOURCE_EXHAUSTED as RenderPeriodicLine, or from a line's
// propagation.
StatusOr<PeriodicStrip> RenderPeriodicStrip(const Transmittance& a, const Field1D& b_lit,
                                            double sine_x, double lambda, double distance,
                                            const Grid1D& along, const Grid1D& across,
                                            Method method, const PropagationOptions& options,
                                            int max_samples);

}  // namespace fringe
