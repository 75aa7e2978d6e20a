// A scene's grating in phase space, for the service's ComputeWdf and
// RenderRays: the WDF of the field just after the grating (incident x t) at
// one wavelength, and ray batches sampled from it (SCENE.md "ray batches").
#pragma once

#include "fringe/phase_space.h"
#include "fringe/rays.h"
#include "fringe/render.h"

namespace fringe {

struct SceneWdf {
  PhaseSpace2D wdf;  // W(x, u) of the field's x factor
  double wavelength = 0;
  bool x_factor = true;  // false: a non-separable t, cut along y = 0
};

// The WDF along x at the spectrum's first wavelength, on a grid that carries
// the directions reaching the sensor (as RenderLine chooses it) or, with
// samples > 0, exactly that many samples over the grating.
// Errors: the scene's validation errors; RESOURCE_EXHAUSTED beyond
// limits.max_wdf_bytes.
StatusOr<SceneWdf> ComputeSceneWdf(const SceneDesc& scene, int samples,
                                   const RenderLimits& limits = {});

// Rays leaving the grating over the scene's spectrum, weights scaled by the
// spectrum's weights (so binning them gives the INTENSITY output):
//   1D scenes: SampleRays of each wavelength's WDF (y = 0, dirY = 0);
//   separable 2D scenes under a plane wave: x and y rays drawn
//   independently by |W| and paired (needs count > 0; the pair's weight is
//   the product, an unbiased estimate of W(x, u) W(y, v)).
// count is split over wavelengths by weight. With count 0 and tolerance > 0
// the count is chosen so that binning on the scene's sensor meets the
// tolerance (relative L2, N = pixels kappa^2 / tolerance^2 with kappa =
// sum |W| / |sum W|). Elements and extended sources are UNIMPLEMENTED;
// RESOURCE_EXHAUSTED past max_rays.
StatusOr<RayBatch> SceneRays(const SceneDesc& scene, const RaySamplingOptions& options,
                             long long max_rays, const RenderLimits& limits = {},
                             double tolerance = 0);

}  // namespace fringe
