// One-dimensional transmittance profiles t(x) and their alias-safe sampling.
//
// A profile is piecewise smooth with known breakpoints (hard edges, period
// boundaries). Sampling starts from averages of t over cells (integrated
// exactly on piecewise-constant parts and by Gauss-Legendre between
// breakpoints elsewhere, so a hard edge lands at its true sub-sample
// position) and, where the grid holds the whole support, turns them into
// samples of t band-limited to the grid's Nyquist (cell_average.h).
#pragma once

#include <limits>
#include <memory>
#include <vector>

#include "fringe/scene/scene.h"
#include "fringe/wave/field.h"

namespace fringe {

inline constexpr double kUnbounded = std::numeric_limits<double>::infinity();

class Profile1D {
 public:
  virtual ~Profile1D() = default;
  // t(x) at wavelength lambda (m). May be evaluated only between breakpoints.
  virtual Complex Value(double x, double wavelength) const = 0;
  // Appends the breakpoints strictly inside (lo, hi), ascending.
  virtual void Breakpoints(double lo, double hi, std::vector<double>* out) const = 0;
  // True if t is constant between breakpoints.
  virtual bool PiecewiseConstant() const = 0;
  // t(x) = 0 for |x| > HalfWidth() (kUnbounded if never).
  virtual double HalfWidth() const = 0;
  // True if t = 1 everywhere (the y profile of a one-dimensional kind).
  virtual bool IsOpen() const { return false; }
  virtual bool DependsOnWavelength() const { return false; }
};

// t = 1 on a union of disjoint intervals, 0 elsewhere. An interval may be
// unbounded ({-kUnbounded, kUnbounded} is fully open).
std::unique_ptr<Profile1D> MakeIntervalsProfile(std::vector<std::pair<double, double>> intervals);

// Piecewise-constant cells: value[i] on [cells.at(i) - pitch/2, cells.at(i) + pitch/2].
std::unique_ptr<Profile1D> MakeCellsProfile(Grid1D cells, std::vector<Complex> values);

// Periodic gratings, optionally windowed to |x| <= window_half_width.
std::unique_ptr<Profile1D> MakeAmplitudeGratingProfile(const AmplitudeGrating& g,
                                                       double window_half_width);
std::unique_ptr<Profile1D> MakePhaseGratingProfile(const PhaseGrating& g, double window_half_width);

// Samples of t at wavelength lambda on grid: band-limited to its Nyquist
// (cell_average.h) where grid holds t's whole support, else cell averages.
Field1D SampleProfile(const Profile1D& profile, const Grid1D& grid, double wavelength);

}  // namespace fringe
