// Transmittance t(x, y) of every grating and aperture kind in SCENE.md, in the
// plane z = 0, centred on the optical axis.
//
// Sampling is alias-safe: each sample is the average of t over its cell (exact
// for edges, disks and cells; Gauss-Legendre between breakpoints for smooth
// profiles). Kinds that factor as a(x) b(y) say so, and give that factorisation
// directly, so a separable scene never needs a 2D array, let alone a 4D one.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "fringe/base/status.h"
#include "fringe/scene/low_rank.h"
#include "fringe/scene/scene.h"
#include "fringe/wave/field.h"

namespace fringe {

class Profile1D;

class Transmittance {
 public:
  virtual ~Transmittance() = default;

  // Samples of t on grid at wavelength lambda (m): band-limited to the grid's
  // Nyquist where it holds the support (cell_average.h), else cell averages.
  virtual Field2D Sample(const Grid2D& grid, double wavelength) const = 0;

  // t = a(x) b(y) exactly? Then XProfile()/YProfile() are its factors.
  virtual bool IsSeparable() const { return false; }
  // Separable and b(y) = 1: the scene is one-dimensional along x.
  bool IsOneDimensional() const;
  // The factors of a separable t. REQUIRES: IsSeparable().
  virtual const Profile1D& XProfile() const;
  virtual const Profile1D& YProfile() const;

  // A low-rank view on grid: exact for separable kinds (rank 1) and cell masks
  // (SVD of the cells, mapped through the sampling), else the SVD of Sample().
  // Terms beyond relative L2 error `tolerance` are dropped.
  virtual LowRankField2D SampleLowRank(const Grid2D& grid, double wavelength, double tolerance,
                                       int max_rank) const;

  // t = 0 outside [-hx, hx] x [-hy, hy] (kUnbounded where it never is).
  virtual double HalfWidthX() const = 0;
  virtual double HalfWidthY() const = 0;
  // Whether t (not just the propagation) changes with wavelength.
  virtual bool DependsOnWavelength() const { return false; }
  // Grating period along x, if periodic along x (0 if not).
  virtual double PeriodX() const { return 0.0; }
  // The smallest feature, e.g. a slit width or a grating's open strip (m):
  // what the sampling must resolve.
  virtual double SmallestFeature() const = 0;
  // The kind's SCENE.md name, e.g. "rectAperture".
  virtual std::string KindName() const = 0;
};

// Validates desc (errors name the field: "grating.slit.width must be > 0, got
// -1e-3") and builds its transmittance.
StatusOr<std::unique_ptr<Transmittance>> MakeTransmittance(const GratingDesc& desc);

// Samples of a separable transmittance's x factor on a 1D grid.
// REQUIRES: t.IsSeparable().
Field1D SampleX(const Transmittance& t, const Grid1D& x, double wavelength);

// The least band (1/m) a line render's grid carries along x: a period's
// first order with a margin (1.2 / period), else the aperture's main lobe
// (2 / smallest feature).
inline double LineBandFloor(const Transmittance& t) {
  return t.PeriodX() > 0 ? 1.2 / t.PeriodX() : 2.0 / t.SmallestFeature();
}

}  // namespace fringe
