// The field a source lays on the grating plane, before the grating multiplies
// it. Normalised as the contract says: a plane wave has |U| = 1; a point
// source, an extended source or a Gaussian beam gives intensity 1 at the
// centre of the grating plane. Coherent sources give one field; an incoherent
// extended source gives a weighted set of coherent point sources whose
// intensities add (paper Eq 13).
#pragma once

#include <vector>

#include "fringe/field.h"
#include "fringe/scene.h"
#include "fringe/status.h"

namespace fringe {

// One mutually coherent component of the illumination.
struct CoherentSource {
  SourceDesc source;    // PlaneWave, PointSource, GaussianBeam or RotatingBeam
  double weight = 1.0;  // its share of the intensity; weights sum to 1
};

// Validates desc (errors name the field: "source.pointSource.distance must be
// > 0 ...") and expands it into coherent components. An extended source of
// diameter D at distance d is sampled on rings of points, enough that the
// angular pitch between them, D / (d n), is below `angular_step` (rad) and
// within max_points.
StatusOr<std::vector<CoherentSource>> CoherentComponents(const SourceDesc& desc,
                                                         double angular_step, int max_points);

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

}  // namespace fringe
