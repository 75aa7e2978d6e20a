// Paraxial first-order optics: the ray (ABCD) matrix of a chain of elements
// (free space, thin lens, GRIN medium) and the wave field it gives (the
// Collins integral). In phase space the same matrix moves every ray
// (x, theta = lambda u) to (a x + b theta, c x + d theta), so the WDF is
// transported by it exactly, and a GRIN medium of length L and pitch p
// rotates phase space by 2 pi L / p: a fractional Fourier transform.
//
// Angles are reduced (n theta): a GRIN medium's own index adds only a
// constant phase, which an intensity does not see.
#pragma once

#include <vector>

#include "fringe/base/status.h"
#include "fringe/scene/scene.h"
#include "fringe/wave/field.h"
#include "fringe/wave/propagation.h"

namespace fringe {

struct RayMatrix {
  double a = 1, b = 0;  // x' = a x + b theta   (b in m)
  double c = 0, d = 1;  // theta' = c x + d theta (c in 1/m)
};

// `later` after `earlier`: the matrix product later * earlier.
RayMatrix Then(const RayMatrix& earlier, const RayMatrix& later);
RayMatrix FreeSpaceMatrix(double distance);
RayMatrix ThinLensMatrix(double focal_length);
// n(r) = n0 (1 - (g r)^2 / 2), g = 2 pi / pitch: x' = cos(gL) x + sin(gL) / g theta.
RayMatrix GrinMatrix(double length, double pitch);

// The chain `elements` (in order) followed by free space over `distance`.
// Errors: INVALID_ARGUMENT naming the element and field, e.g.
// "elements[1].lens.focalLength must be non-zero and within 1e3 m, got 0".
StatusOr<RayMatrix> SystemMatrix(const std::vector<ElementDesc>& elements, double distance);

// A system with b != 0, for the intensity it gives, as a thin lens then
// free space: M = L((1 - d) / b) F(b) L((1 - a) / b) (L(q) = [1 0; -q 1],
// F(b) = [1 b; 0 1]; the last lens is a phase the intensity does not see),
// so the field times exp(-i pi q x^2 / lambda), q = (1 - a) / b, then free
// space over b: the Collins integral's kernel, rewritten. For b < 0 that
// free space runs backwards, whose intensity is the conjugate field's over
// |b| (the Fresnel kernel of -z is the conjugate of z's): `conjugate`, and
// the distance |b|. What the low-rank WDF uses behind elements.
struct FreeSpaceEquivalent {
  double distance = 0;  // |b| (m)
  double chirp = 0;     // q (1/m): a thin lens of focal length 1 / q
  bool conjugate = false;
};
// Errors: INVALID_ARGUMENT for an image (b = 0: no free space is left).
StatusOr<FreeSpaceEquivalent> EquivalentFreeSpace(const RayMatrix& m);

// The sensor grid seen in another coordinate: positions x / scale, as an
// increasing grid, and whether it runs backwards (scale < 0).
struct ScaledGrid {
  Grid1D grid;
  bool reversed = false;
};
ScaledGrid DivideGrid(const Grid1D& sensor, double scale);

// The field after the system (up to a constant phase), on the sensor grid:
// the Collins integral
//   U'(x') = (i lambda b)^(-1/2) int U(x) exp(i pi (a x^2 - 2 x x' + d x'^2) / (lambda b)) dx
// by chirp-z, or for b = 0 (an image) U(x' / a) exp(i pi c x'^2 / (lambda a)) / sqrt(a)
// by trigonometric interpolation. UNDERSAMPLED when the input chirp
// a x^2 / (lambda b) is too steep for its pitch.
StatusOr<Propagated1D> PropagateCollins(const Field1D& input, const RayMatrix& m, double wavelength,
                                        const Grid1D& sensor,
                                        const PropagationOptions& options = {});

// The same in 2D, through a system that is the same along x and y (each of
// ours is rotationally symmetric): its kernel is the product of the two
// axes', so any field, separable or not, goes by the 1D integral along each
// row and then along each column of the result (rows of zeros skipped).
// The warnings of every line are merged.
StatusOr<Propagated2D> PropagateCollins(const Field2D& input, const RayMatrix& m, double wavelength,
                                        const Grid2D& sensor,
                                        const PropagationOptions& options = {});

}  // namespace fringe
