// ANGULAR_SPECTRUM: exact scalar propagation, no paraxial approximation:
//   H(u, v) = exp(i 2 pi z sqrt(1/lambda^2 - u^2 - v^2))
// on a padded window, band-limited (Matsushima & Shimobaba 2009: components
// beyond 1 / (lambda sqrt((2 du z)^2 + 1)) would wrap around the window and
// are dropped) and with evanescent components (|u| > 1/lambda) dropped; both
// losses are reported.
#pragma once

#include <memory>
#include <utility>
#include <vector>

#include "fringe/base/aligned.h"
#include "fringe/base/scratch_pool.h"
#include "fringe/wave/propagation.h"

namespace fringe {
namespace internal {
struct InverseAxis;
}

StatusOr<Propagated1D> PropagateAngularSpectrum(const Field1D& input, double distance,
                                                double wavelength, const Grid1D& sensor,
                                                const PropagationOptions& options = {});
StatusOr<Propagated2D> PropagateAngularSpectrum(const Field2D& input, double distance,
                                                double wavelength, const Grid2D& sensor,
                                                const PropagationOptions& options = {});

// What varies over a prepared line's planes besides the distance (a sweep
// in angle or in wavelength): the sines of the plane wave's tilt, lo <= hi,
// and the longest wavelength (0: the line's one only). Where either varies,
// the input is the grating's field at normal incidence (a grating that does
// not depend on the wavelength, for a range of them), and
// At(z, sine, wavelength) the field under a plane wave of that tilt and
// wavelength.
struct LineVariation {
  double sine_lo = 0, sine_hi = 0;
  double lambda_max = 0;  // m
};

// A line field's angular spectrum, transformed once for many distances (a
// sweep of planes): the window holds the passband of the farthest plane and
// the padding of the nearest, so each plane then costs its transfer
// function and one inverse transform onto the sensor.
// PropagateAngularSpectrum (1D) is Prepare for one distance, then At.
class AngularSpectrumLine {
 public:
  // Errors: those PropagateAngularSpectrum returns before any work (a bad
  // grid or distance, RESOURCE_EXHAUSTED naming the window limit, a window
  // that would wrap onto the sensor).
  // float_phase: each plane's transfer phase by float sine and cosine
  // after an exact reduction in double (|H| within 1e-7 of 1, below the
  // float32 images' resolution, at a third of the double functions' cost,
  // which are most of a plane's time); else in double (power conserved to
  // 1e-12).
  using Variation = LineVariation;
  static StatusOr<AngularSpectrumLine> Prepare(const Field1D& input, double z_min, double z_max,
                                               double wavelength, const Grid1D& sensor,
                                               const PropagationOptions& options = {},
                                               bool float_phase = false, Variation variation = {});
  // The field on the sensor at `z` in [z_min, z_max] (INVALID_ARGUMENT
  // outside it), with that plane's diagnostics and warnings. (A varied
  // line: At(z, 0, its shortest wavelength), refused where 0 is not among
  // its tilts.)
  StatusOr<Propagated1D> At(double z) const;
  // ... lit by a plane wave of sin(theta) = `sine` at `wavelength` (0: the
  // line's), both in the prepared variation (INVALID_ARGUMENT outside it):
  // the input's spectrum T(k / L) is the
  // same for every tilt, each component leaving in the direction
  // u = k / L + sine / lambda, so a plane is T times the transfer function
  // at those directions, one inverse transform, and the carrier
  // exp(i 2 pi sine x / lambda) on the sensor (exact: the single render's
  // window sampled at frequencies offset by the tilt, a sine and a square
  // root a bin, no stepping).
  StatusOr<Propagated1D> At(double z, double sine, double wavelength = 0) const;

  // A range [lo, hi) of the kept bins (indices into the prepared spectrum).
  struct Bins {
    int lo = 0, hi = 0;
  };
  // The planes z0, z0 + dz, z0 + 2 dz, ... in turn: each next plane's
  // transfer phase is the last one's times exp(i 2 pi dz w) (a multiply a
  // bin, where At takes a sine and a cosine; in double, it drifts about
  // 1e-16 a step). The line must outlive it.
  // `step`: StepFactors(dz), made once for every run of planes dz apart.
  class Steps {
   public:
    Steps(const AngularSpectrumLine& line, double z0, double dz, const std::vector<Complex>& step);
    StatusOr<Propagated1D> Next();

   private:
    const AngularSpectrumLine& line_;
    double z0_, dz_;
    int k_ = 0;
    const std::vector<Complex>& step_;
    ScratchBuffer phase_;  // per kept bin exp(i 2 pi z w) of the next plane (pooled pages)
    Bins current_;         // the bins whose phase_ is current (a plane's band only narrows)
  };
  // Per kept bin exp(i 2 pi dz w).
  std::vector<Complex> StepFactors(double dz) const;
  int window_samples() const { return window_.n; }
  // What it holds: the spectrum and the axial wavenumbers (for a cache's bound).
  double bytes() const {
    return static_cast<double>(spectrum_.size()) * sizeof(Complex) +
           static_cast<double>(axial_.size() + frequency_.size() + cumulative_.size() +
                               signed_power_.size()) *
               sizeof(double) +
           static_cast<double>(input_.values.size()) * sizeof(Complex);
  }

 private:
  // At z with each kept bin's phase exp(i 2 pi z w) given (null: taken
  // here), first multiplied by `step` where given (the next of Steps'
  // planes) over the bins this plane uses within `*current`, which it
  // narrows to them.
  StatusOr<Propagated1D> AtPhases(double z, Complex* phases, const Complex* step,
                                  Bins* current) const;
  // A plane's output with its diagnostics (INVALID_ARGUMENT outside [z_min, z_max]).
  StatusOr<Propagated1D> Begin(double z, double lambda) const;
  // The field on the sensor from a plane's bins_ accumulated bins.
  Field1D Inverse(AlignedVector<Complex>& a) const;

  Field1D input_;  // kept for the diagnostics' support and pitch
  Grid1D sensor_, window_;
  double lambda_ = 0, z_min_ = 0, z_max_ = 0;
  bool float_phase_ = false;
  // The sensor on every fold_stride_-th window sample from fold_first_
  // (> 1: each plane folds its spectrum and inverts window / stride bins).
  int fold_first_ = 0, fold_stride_ = 0;
  PropagationOptions options_;
  // The bins any plane in [z_min, z_max] uses (they propagate, and lie
  // inside the nearest plane's band limit: the farther a plane, the
  // narrower its band), contiguous in signed frequency k (from -neg_),
  // so that a plane runs over its own band and nothing else (a third of a
  // sweep's window where the grating is sampled past 1/lambda).
  // spectrum_[p] is bin k = p - neg_ (a varied line's bins need not hold k = 0:
  // neg_ may be < 0 or >= size; only At(z, sine, wavelength) reads those).
  int neg_ = 0;
  Variation variation_;  // (lambda_max set: lambda_ or more)
  std::vector<double> signed_power_;  // tilted: the power of bins k < -n/2 + i (i = 0 .. n)
  int bins_ = 0;                     // what a plane inverts: the window, or window / fold stride
  AlignedVector<Complex> spectrum_;  // the input's forward transform (the sensor's shift folded in)
  std::vector<double> axial_;        // sqrt(1/lambda^2 - u^2)
  std::vector<double> frequency_;    // |u|
  std::vector<double> cumulative_;   // power of spectrum_[0 .. p) (p = 0 .. size)
  std::shared_ptr<const internal::InverseAxis> inverse_;  // onto the sensor (null: aligned)
  // The spectrum's power in all, past 1/lambda, and propagating outside the kept bins.
  double total_power_ = 0, evanescent_power_ = 0, outside_power_ = 0;
  double support_lo_ = 0, support_hi_ = -1;  // where the input's light is (m)
};

// The samples of the window PropagateAngularSpectrum takes along one axis
// for a field on `input` whose light leaves [support_lo, support_hi] (m),
// onto `sensor` (for cost predictions: AUTO's PredictCosts and UseDirectSum):
// three times the light's reach (internal::LightReach), at least `padding`
// times the input, 4x near the aperture, 7-smooth (past 2^30 samples, its
// width in samples); not bounded by max_window_samples.
double AngularSpectrumWindowSize(const Grid1D& input, double support_lo, double support_hi,
                                 const Grid1D& sensor, double distance, double wavelength,
                                 int padding = PropagationOptions{}.padding);

// The window (samples along x and y) PropagateAngularSpectrum takes for a
// 2D field on `input` whose light leaves [x_lo, x_hi] x [y_lo, y_hi] (m),
// under options.max_window_samples (a dry run's: render.cc). Errors: those
// PropagateAngularSpectrum returns before any work (RESOURCE_EXHAUSTED
// naming the limit, a window that would wrap onto the sensor).
StatusOr<std::pair<int, int>> AngularSpectrumWindow2D(const Grid2D& input, double x_lo, double x_hi,
                                                      double y_lo, double y_hi, double z,
                                                      double lambda, const Grid2D& sensor,
                                                      const PropagationOptions& options = {});

}  // namespace fringe
