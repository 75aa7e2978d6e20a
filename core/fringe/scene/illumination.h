// The field a source lays on the grating plane, before the grating multiplies
// it. Normalised as the contract says: a plane wave has |U| = 1; a point
// source, an extended source or a Gaussian beam gives intensity 1 at the
// centre of the grating plane. Coherent sources give one field; an incoherent
// extended source gives a weighted set of coherent point sources whose
// intensities add (paper Eq 13), or, for the WDF, its coherence function,
// which weighs the lags of one WDF (Eq 13's convolution along u).
#pragma once

#include <vector>

#include "fringe/base/status.h"
#include "fringe/scene/scene.h"
#include "fringe/wave/field.h"

namespace fringe {

// One mutually coherent component of the illumination.
struct CoherentSource {
  SourceDesc source;    // PlaneWave, PointSource, GaussianBeam or RotatingBeam
  double weight = 1.0;  // its share of the intensity; weights sum to 1
};

// Validates desc; errors name the field ("source.pointSource.distance must
// be > 0 ...").
Status ValidateSource(const SourceDesc& desc);

// The degree of coherence a uniform incoherent disk lays across two points
// `lag` apart (van Cittert-Zernike, paraxial in the source's angle):
// 2 J1(v) / v, v = pi D lag / (lambda d). Real and even in lag; 1 at 0.
double DiskCoherence(const ExtendedSource& s, double wavelength, double lag);

// The same for a 1D scene's line sources (the disk's chord along x), with
// each line source's exact direction at the grating's centre, sin(theta) =
// x / hypot(x, d), where the closed form above takes the paraxial x / d:
// sum over the disk's chord of cos(2 pi lag sin(theta) / lambda), at lags 0,
// step, ..., (count - 1) step. Through it one WDF's lags carry every line
// source's tilt exactly.
std::vector<double> LineSourceCoherence(const ExtendedSource& s, double wavelength, double step,
                                        int count);

// What that leaves out, in the measure SampleSource's rule is held to (the
// largest error of the coherence over the lags the grating spans): each
// line source's wave is the centre's times its exact tilt, so its own
// curvature and coma about the centre's, the fourth-order phase
// phi = k (-6 x^2 x_s^2 + 4 x^3 x_s) / (8 d^3) between two grating points
// x1, x2 = x_c +- s/2 (x_c as far out as the grating allows), are what the
// mutual intensity misses: max over s of |sum over the chord of
// e^(i 2 pi s sin(theta) / lambda) (e^(i (phi(x1) - phi(x2))) - 1)|, plus
// the amplitude a R / d^2 of its falloff (a = half_width, R the radius).
// The disk's coherence decays over lags of lambda d / D, so the rim's
// phase errors (0.14 rad for a 45 mm disk at 0.2 m behind a 1 mm double
// slit) cost 1e-4 of it, where a bound by the phase alone said 0.14.
double LineSourceCoherencePathError(const ExtendedSource& s, double wavelength, double half_width);

// How finely an extended source is sampled: its coherent points must
// reproduce the source's coherence (DiskCoherence) over every lag up to
// max_lag, the widest separation of two grating points, to `tolerance`.
// The intensity a source gives is, point by point, a sum over those lags
// (paraxially, band-limited in the source's position to max_lag / (lambda
// d)), so that is the rule's whole error there.
// The share of a render's tolerance an extended source's rule may spend
// (its Gaussian rule converges faster than exponentially: a tenth costs a
// few points more than the whole).
inline constexpr double kSourceShare = 0.1;

struct SourceRule {
  int dimensions = 2;       // 1: line sources along x (a 1D scene); 2: points on the disk
  double wavelength = 0;    // the shortest, where coherence varies fastest (m)
  double max_lag = 0;       // m
  double tolerance = 1e-3;  // on |rule's coherence - DiskCoherence|
  int max_points = 20000;
};

struct SampledSource {
  std::vector<CoherentSource> parts;
  // The rule's largest |coherence - DiskCoherence| over lags in [0, max_lag]
  // (0 for a coherent source).
  double error = 0;
};

// Validates desc and expands it into coherent components. A coherent
// source is itself. An extended source of diameter D at distance d becomes
// a Gaussian rule over the disk, refined until its error meets the rule's
// tolerance:
//  - 1D, line sources at x (uniform along y): the disk's projection on x
//    weighs them by its chord, sqrt(1 - (x/R)^2), and Gauss-Chebyshev of
//    the second kind integrates that weight exactly: n nodes are exact for
//    polynomials of degree 2n - 1, so about 0.7 v_max + 3 points do
//    (v_max = pi D max_lag / (lambda d)), where the old rings took 2.5 v^2;
//  - 2D: Gauss-Legendre in r^2 (equal areas) times the trapezoid in angle.
// Error: RESOURCE_EXHAUSTED where more than max_points are needed.
StatusOr<SampledSource> SampleSource(const SourceDesc& desc, const SourceRule& rule);

// The incident field of one coherent source on a 2D grating grid.
// REQUIRES: source is a validated coherent kind (not ExtendedSource).
Field2D IncidentField(const SourceDesc& source, double wavelength, const Grid2D& grid);

// The same on a 1D grid for a one-dimensional scene (uniform along y): a
// point source becomes a line source parallel to y (a cylindrical wave), a
// Gaussian beam a 1D beam, a rotating beam its y = 0 line; angle_y is ignored.
Field1D IncidentField(const SourceDesc& source, double wavelength, const Grid1D& grid);

// Largest direction sine the source sends through an aperture of half-width
// `half_width` (for sampling plans): sin(angle) of a plane wave, the marginal
// ray of a point source, the divergence of a beam.
double IncidentDirectionSine(const SourceDesc& source, double wavelength, double half_width);

// The half-width of the light a source lays on the grating plane (m): a
// Gaussian beam's 1/e^2 intensity radius there, the rotating beam's radius
// where its intensity falls to 1/e^2 of its peak (1.63 beam radii: its
// LG(0,2) part peaks off the axis); kUnbounded for waves that light the
// whole plane (plane, point and extended sources).
double IlluminatedHalfWidth(const SourceDesc& source, double wavelength);

// The half-width of the light leaving a grating of half-width `grating_half`
// (m): the grating's, unless the source's light (IlluminatedHalfWidth) is
// under half of it, where the grating's edge is dark and the beam's width
// sets it. (An edge within two beam half-widths still diffracts: a beam of
// 0.9 times the aperture's radius had been taken as its own width.)
double LitHalfWidth(double grating_half, const SourceDesc& source, double wavelength);

// The half-width a grid must cover to hold a source's light (m): 3.5 beam
// radii for a Gaussian beam (its field there is 5e-6 of its peak), 4.2 for
// the rotating beam (7e-7: its LG(0,2) part reaches farther), kUnbounded for
// the waves.
double SampledHalfWidth(const SourceDesc& source, double wavelength);

}  // namespace fringe
