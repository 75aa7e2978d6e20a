// Ray batches: the augmented light field (Oh et al.) leaving the grating, as
// SCENE.md defines it. Each ray is a phase-space sample: position x, y (m),
// direction cosines dirX = lambda u, dirY = lambda v, wavelength, and a
// signed power weight (the WDF is negative in places). Summing the weights
// of the rays that land in a sensor pixel after straight travel, divided by
// the pixel's area (its width in 1D), gives that pixel's intensity.
// Structure of arrays, for the hot loops of a ray tracer.
#pragma once

#include <cstdint>
#include <vector>

#include "fringe/phase_space.h"
#include "fringe/status.h"
#include "fringe/wdf_projection.h"

namespace fringe {

struct RayBatch {
  std::vector<double> x, y, dir_x, dir_y, wavelength, weight;
  std::size_t size() const { return x.size(); }
  void Reserve(std::size_t n);
  void Append(const RayBatch& other);
};

struct RaySamplingOptions {
  // 0: every phase-space sample with |W| above 1e-12 of the peak is a ray
  // (deterministic, exact weights). > 0: that many rays drawn with
  // probability proportional to |W|, each carrying sign(W) times an equal
  // share of the total |W| power (an unbiased estimate), from `seed`, each
  // spread uniformly over its sample's (x, u) cell so that rays cover phase
  // space continuously rather than as a comb of grid points.
  std::int64_t count = 0;
  std::uint64_t seed = 1;
};

// Rays of a 1D WDF at `wavelength` (the scene is uniform along y: y = 0,
// dirY = 0, weights per metre of y), with u offset by u_offset (a tilted
// plane wave). Rays with lambda |u| >= 1 are evanescent and left out.
// Error: INVALID_ARGUMENT for a bad wavelength or count.
StatusOr<RayBatch> SampleRays(const PhaseSpace2D& w, double wavelength, double u_offset,
                              const RaySamplingOptions& options = {});

// Bins rays on a line sensor after straight travel over z: the intensity of
// each pixel (sum of weights landing in [x_j - pitch/2, x_j + pitch/2)
// divided by the pitch).
std::vector<double> BinRays(const RayBatch& rays, double z, const Grid1D& sensor,
                            RayMapping mapping = RayMapping::kExact);

}  // namespace fringe
