// Pieces the wave solvers share: request validation, geometry diagnostics,
// the padded computation window, and evaluation on the sensor grid (by FFT
// when the grids align, by chirp-z otherwise). Not part of the public API.
#pragma once

#include <memory>
#include <vector>

#include "fringe/base/scratch_pool.h"
#include "fringe/wave/propagation.h"

namespace fringe::internal {

Status ValidateRequest(const Grid1D& input, double distance, double wavelength,
                       const Grid1D& sensor);

// [lo, hi] spanned by the cells of non-negligible samples (|f| > 1e-12 max);
// empty (lo > hi) for an all-zero field.
struct Span {
  double lo = 0, hi = -1;
  bool empty() const { return lo > hi; }
  double width() const { return empty() ? 0.0 : hi - lo; }
};
Span SupportOf(const Field1D& f);
Span SupportAlongX(const Field2D& f);
Span SupportAlongY(const Field2D& f);
Span SpanOf(const Grid1D& g);  // cell-centred extent of a grid

// Diagnostics every solver reports: Fresnel number, largest direction, the
// Fresnel phase-error estimate, and the undersampling warning when the input
// pitch cannot carry the directions the sensor needs (|u| <= 1/(2 pitch)).
void Diagnose(const Span& input, double pitch, const Span& sensor, double distance,
              double wavelength, const char* axis, SolverSampling* sampling,
              std::vector<Warning>* warnings);

// A padded window on the input's pitch covering the input and the sensor,
// at least `min_factor` times the input's size and `min_extent` metres wide,
// 7-smooth. Its origin is the input's origin shifted by whole samples.
// `offset` is the input's first index in the window. Returns n = 0 when over
// max_samples.
struct Window {
  Grid1D grid;
  int offset = 0;
  bool covers_sensor = true;
};
Window ChooseWindow(const Grid1D& input, const Grid1D& sensor, int min_factor,
                    long long max_samples, double min_extent = 0);

// The largest lateral offset |x - xi| between the input's support and the sensor.
double MaxLateralOffset(const Span& input, const Span& sensor);

// The paraxial phase bound pi a^4 / (4 lambda z^3) (rad) of a lateral
// offset a: the largest term the Fresnel kernel drops at distance z.
double ParaxialPhaseBound(double a, double wavelength, double distance);

// How far off a sensor point the light that reaches it leaves the input:
// the largest lateral offset plus two Fresnel zones sqrt(lambda z) (a
// point gathers directions within about 1 / sqrt(lambda z) of its ray's).
// ANGULAR_SPECTRUM's window spans three times it.
double LightReach(const Span& input, const Span& sensor, double z, double lambda);

// RESOURCE_EXHAUSTED naming the method and axis when ChooseWindow gave up.
Status CheckWindow(const Window& w, const char* method, const char* axis);
// A window that does not hold the sensor would wrap values onto it: the
// transform forms refuse it (RESOURCE_EXHAUSTED, naming the limit) rather
// than return them.
Status RefuseIfWrapped(const Window& w, const char* method, const char* axis);

// Multiplies a direct Fresnel/Fraunhofer sum on the sensor by its output
// factor exp(ikz) exp(i pi r^2 / (lambda z)) / sqrt(i lambda z) (1D) or
// / (i lambda z) (2D).
void ApplyFresnelOutputPhase(double z, double wavelength, Field1D* field);
void ApplyFresnelOutputPhase(double z, double wavelength, Field2D* field);

// u (1/m) of FFT bin k on a window of n samples and pitch p.
inline double BinFrequency(int k, int n, double pitch) {
  return (k < (n + 1) / 2 ? k : k - n) / (n * pitch);
}

// The periodic field whose DFT (FFT bin order, unnormalised) is `spectrum`
// on `window`, sampled at the sensor's points: an inverse FFT when the sensor
// sits on the window's grid, else an exact trigonometric interpolation by
// chirp-z.
// The spectrum is overwritten.
Field1D InverseToSensor(AlignedVector<Complex>& spectrum, const Grid1D& window,
                        const Grid1D& sensor, int threads);
// Whether the sensor's points are window samples: sensor point j is window
// sample first + stride j.
bool SensorOnWindow(const Grid1D& window, const Grid1D& sensor, int* first, int* stride);

// The same through an axis made once (a sweep's many planes onto one
// sensor); null where the window's samples fall on the sensor's (one
// inverse FFT, no chirp-z).
struct InverseAxis;
std::shared_ptr<const InverseAxis> MakeInverseAxis(const Grid1D& window, const Grid1D& sensor);
Field1D InverseToSensor(AlignedVector<Complex>& spectrum, const Grid1D& window,
                        const Grid1D& sensor, int threads, const InverseAxis* axis);
Field2D InverseToSensor(AlignedVector<Complex>& spectrum, const Grid2D& window,
                        const Grid2D& sensor, int threads);

// G(x_j) = pitch * sum_n g_n exp(-i 2 pi x_j xi_n / scale) at the sensor's
// points (scale = lambda z): the direct Fresnel/Fraunhofer sum, by chirp-z.
Field1D DirectSumToSensor(const Field1D& g, const Grid1D& sensor, double scale);
Field2D DirectSumToSensor(const Field2D& g, const Grid2D& sensor, double scale, int threads);

// The input copied into a zeroed window (x fastest for 2D). The 2D window
// is a lease from the scratch pool (base/scratch_pool.h), given back when
// it goes: large windows allocated afresh each call spent more time in page
// faults than in their FFTs.
ScratchBuffer Embed(const Field1D& f, const Window& w);  // (pooled pages)
ScratchBuffer Embed(const Field2D& f, const Window& wx, const Window& wy);

}  // namespace fringe::internal
