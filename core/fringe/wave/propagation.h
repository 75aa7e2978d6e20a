// Wave-optics propagation from the grating plane (z = 0) to a sensor plane:
// the ground truth the WDF is judged against, and render methods of their own.
// Each solver takes the complex field just after the grating, sampled on its
// grid (zero outside it), and returns the complex field on the sensor's grid
// with the sampling it used and every warning that applies.
//
// Solvers (one file pair each):
//   FRAUNHOFER           fraunhofer.h       far field, one scaled DFT
//   FRESNEL              fresnel.h          transfer function or impulse response
//   ANGULAR_SPECTRUM     angular_spectrum.h exact scalar, band-limited
//   RAYLEIGH_SOMMERFELD  rayleigh_sommerfeld.h  direct summation, exact paths
//
// Conventions: exp(-i omega t) time dependence, fields carry exp(i k z);
// an unobstructed unit plane wave stays a unit plane wave. 1D fields are
// uniform along y (a 2D scalar problem: the exact 1D kernels are those of
// cylindrical waves).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "fringe/base/status.h"
#include "fringe/scene/illumination.h"
#include "fringe/scene/scene.h"
#include "fringe/wave/field.h"

namespace fringe {

enum class Method { kAuto, kWdf, kFresnel, kAngularSpectrum, kRayleighSommerfeld, kFraunhofer };

// The SCENE.md name, e.g. "ANGULAR_SPECTRUM".
const char* MethodName(Method method);

enum class WarningCode {
  kUndersampled,       // the input pitch cannot carry the directions the sensor needs
  kWrapped,            // the periodic computation window does not cover the sensor
  kEvanescentDropped,  // evanescent components (|u| > 1/lambda) were dropped
  kBandLimited,        // band limiting dropped components that reach the sensor
  kOutsideFarField,    // Fraunhofer used at a Fresnel number that is not << 1
  kNonParaxial,        // the Fresnel (paraxial) approximation's phase error is large
  kNegativeIntensity,  // a projected WDF went negative: truncated or undersampled, not noise
  kOverTolerance,      // the render's own error estimate is over the scene's tolerance
};
const char* WarningCodeName(WarningCode code);  // e.g. "UNDERSAMPLED"

struct Warning {
  WarningCode code;
  std::string message;  // what was found and what to change
};

// Whether `warnings` holds one with `code`.
bool HasWarning(const std::vector<Warning>& warnings, WarningCode code);

// Appends the warnings of `from` whose code `into` does not hold yet.
void MergeWarnings(std::vector<Warning> from, std::vector<Warning>* into);

// min / max of an intensity if it dips below zero, else 0; and the
// NEGATIVE_INTENSITY warning when that is below -1e-6 (`cause` says why it
// can happen and what to change). Negative intensity is a sampling defect to
// report, never to clamp.
double MostNegative(const std::vector<double>& intensity);
void WarnIfNegative(double most_negative, const std::string& cause, std::vector<Warning>* warnings);

// How a solver sampled the problem.
struct SolverSampling {
  std::string form;                    // e.g. "transfer function", "impulse response (chirp-z)"
  int window_x = 0, window_y = 0;      // computation grid (padded), samples
  double critical_pitch = 0;           // FRESNEL: lambda z / L of the window (m)
  double fresnel_number = 0;           // D^2 / (4 lambda z), D the input's support width
  double max_direction_sine = 0;       // largest sin(theta) from the input to the sensor
  double paraxial_phase_error = 0;     // rad: pi a^4 / (4 lambda z^3), a the largest lateral offset
  double paraxial_error_estimate = 0;  // FRESNEL: relative L2 intensity error (paraxial_error.h)
  double evanescent_fraction = 0;      // power share dropped as evanescent
  double band_limited_fraction = 0;    // power share dropped by band limiting
};

struct Propagated1D {
  Field1D field;  // on the sensor grid
  SolverSampling sampling;
  std::vector<Warning> warnings;
};

struct Propagated2D {
  Field2D field;
  SolverSampling sampling;
  std::vector<Warning> warnings;
};

enum class FresnelForm { kAuto, kTransferFunction, kImpulseResponse };

struct PropagationOptions {
  int threads = 0;                           // worker threads; <= 0: all cores
  long long max_window_samples = 1LL << 26;  // padded grid limit (samples, 2D: product)
  long long max_direct_terms = 4LL << 30;    // RAYLEIGH_SOMMERFELD: input x output terms
  int padding = 2;  // FRESNEL (transfer function), ANGULAR_SPECTRUM: window >= padding x input
  FresnelForm fresnel_form = FresnelForm::kAuto;
  bool band_limit = true;  // ANGULAR_SPECTRUM: Matsushima-Shimobaba band limit
  // FRESNEL: the relative L2 intensity error above which NON_PARAXIAL is
  // raised (the scene's tolerance).
  double tolerance = 0.01;
  // FRESNEL: the caller's a-priori estimate of its paraxial error (the
  // regime's phase and direction bounds). From a tenth of the tolerance on,
  // where the exact sum over every pixel costs at most 1e6 terms
  // (fresnel.cc), the result is compared with it, even under the phase
  // bound's own limit.
  double paraxial_estimate = 0;
  // FRESNEL: false skips its own check of its paraxial error (the landing
  // estimate, the exact sums on every pixel or at spots) and so its
  // NON_PARAXIAL warning, as for a ladder's comparison render, whose pixels
  // alone are read; the phase bound is still reported.
  bool check_paraxial = true;
};

// Dispatches to the solver for `method`.
// Errors: INVALID_ARGUMENT for a bad distance, wavelength or grid, or a
// method that is not a wave solver (AUTO, WDF); RESOURCE_EXHAUSTED beyond the
// option limits.
StatusOr<Propagated1D> Propagate(Method method, const Field1D& input, double distance,
                                 double wavelength, const Grid1D& sensor,
                                 const PropagationOptions& options = {});
StatusOr<Propagated2D> Propagate(Method method, const Field2D& input, double distance,
                                 double wavelength, const Grid2D& sensor,
                                 const PropagationOptions& options = {});

// Intensity on the sensor behind transmittance samples `t` lit by `source`:
// |U|^2 for a coherent source; for an incoherent extended source the weighted
// sum of the intensities its coherent points give (paper Eq 13), a rule
// (illumination.h, SampleSource) that reproduces the source's coherence over
// lags up to `max_lag` (m: the widest separation of two grating points)
// within a tenth of options.tolerance. The warnings of every component are
// merged (each code once).
template <typename Grid>
struct Intensity {
  Grid grid;
  std::vector<double> values;  // on grid (2D: index iy * nx + ix)
  int coherent_components = 0;
  double source_error = 0;  // the source rule's coherence error (SampledSource::error)
  SolverSampling sampling;  // of the first component
  std::vector<Warning> warnings;
};
using Intensity1D = Intensity<Grid1D>;
using Intensity2D = Intensity<Grid2D>;

StatusOr<Intensity1D> PropagateIntensity(Method method, const Field1D& t, const SourceDesc& source,
                                         double distance, double wavelength, const Grid1D& sensor,
                                         double max_lag, const PropagationOptions& options = {});
StatusOr<Intensity2D> PropagateIntensity(Method method, const Field2D& t, const SourceDesc& source,
                                         double distance, double wavelength, const Grid2D& sensor,
                                         double max_lag, const PropagationOptions& options = {});
// The coherent parts PropagateIntensity sums for `source` (its rule, as
// above): what a dry run counts. Errors: as SampleSource.
StatusOr<SampledSource> IncoherentRule(const SourceDesc& source, bool two_dimensional,
                                       double wavelength, double max_lag, double tolerance);
// The same with any propagator of the coherent field (a system's Collins
// integral, ray_matrix.h); `tolerance` the scene's, as options.tolerance.
using Propagator2D = std::function<StatusOr<Propagated2D>(const Field2D&)>;
StatusOr<Intensity2D> PropagateIntensity(const Propagator2D& propagate, const Field2D& t,
                                         const SourceDesc& source, double wavelength,
                                         const Grid2D& sensor, double max_lag, double tolerance);

}  // namespace fringe
