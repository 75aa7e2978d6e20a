// Ray batches: the augmented light field (Oh et al.) leaving the grating, as
// SCENE.md defines it. Each ray is a phase-space sample: position x, y (m),
// direction cosines dirX = lambda u, dirY = lambda v, wavelength, and a
// signed power weight (the WDF is negative in places). Summing the weights
// of the rays that land in a sensor pixel after straight travel, divided by
// the pixel's area (its width in 1D), gives that pixel's intensity.
// Structure of arrays, for the hot loops of a ray tracer.
#pragma once

#include <atomic>
#include <cstdint>
#include <vector>

#include "fringe/base/status.h"
#include "fringe/phase_space/phase_space.h"
#include "fringe/phase_space/wdf_projection.h"

namespace fringe {

struct RayBatch {
  std::vector<double> x, y, dir_x, dir_y, wavelength, weight;
  std::size_t size() const { return x.size(); }
  void Reserve(std::size_t n);
  void Append(const RayBatch& other);
  RayBatch Slice(std::size_t begin, std::size_t end) const;  // rays [begin, end)
};

// A uniform in [0, 1) for (seed, index): counter-based, so any ray of a
// draw can be made on its own.
double HashUniform(std::uint64_t seed, std::uint64_t index);

struct RaySamplingOptions {
  // 0: every phase-space sample with |W| above 1e-12 of the peak is a ray
  // (deterministic, exact weights). > 0: exactly that many rays, each
  // carrying sign(W) times an equal share of the total |W| power, drawn by
  // |W| systematically (one uniform offset from `seed`, then evenly spaced
  // along the cumulative |W|) over the cells in the order their rays land at
  // `order_distance`: every cell gets its expected count to within one ray
  // and every stretch of the sensor to within a few, where independent
  // draws would leave sqrt(count) of noise. A cell's rays spread evenly
  // over its x cell (where each falls in the cell's share of the cumulative
  // |W|; its direction is its column's: a projection's u sum is the
  // trapezoid over columns), so that rays land continuously rather than as
  // a comb of grid points; UndoCellAverageAlongX first makes that spread
  // lay down W's band-limited interpolant. Unbiased over the seed's offset:
  // each cell's expected share is its |W|.
  std::int64_t count = 0;
  std::uint64_t seed = 1;
  double order_distance = 0;  // m
  // PlanSceneRays: set to stop with CANCELLED (checked between streams,
  // while a 4D stream is weighed, in the check's render and between its
  // draws).
  const std::atomic<bool>* cancel = nullptr;
};

// One WDF's cells prepared for drawing (the live cells in landing order and
// their cumulative |W|), so that several counts can be drawn from it.
class RaySampler {
 public:
  // Rays with lambda |u + u_offset| >= 1 are evanescent and left out.
  RaySampler(const PhaseSpace2D& w, double wavelength, double u_offset, double order_distance);
  double total_abs() const { return total_abs_; }  // sum |W| dx du of the live cells
  double total() const { return total_; }          // sum W dx du
  // Rays [begin, end) of a draw of `count` (see RaySamplingOptions; end 0:
  // count), appended to `out` with weights times `scale`. A draw taken in
  // pieces is the same draw.
  void Draw(std::int64_t count, std::uint64_t seed, double scale, RayBatch* out,
            std::int64_t begin = 0, std::int64_t end = 0) const;
  // Every live cell as one ray at its centre with its exact weight W dx du
  // (times `scale`), in landing order.
  void DrawEvery(double scale, RayBatch* out) const;

 private:
  const PhaseSpace2D* w_;
  double wavelength_, u_offset_, total_abs_ = 0, total_ = 0;
  std::vector<std::size_t> live_;  // in landing order
  std::vector<double> cumulative_;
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

// The same on an area sensor (exact straight travel): row-major from the
// top row (largest y), each pixel's summed weight over its area.
std::vector<double> BinRays2D(const RayBatch& rays, double z, const Grid1D& sensor_x,
                              const Grid1D& sensor_y);

// Rays of a separable light field W(x, u) W(y, v) from equal-share rays of
// each factor (rx along x, ry along y, as SampleRays draws them, the same
// count n): n pairs, stratified by where they land at z. The pairs of each
// (column, row) of the sensor (and of the strips beside it) are as many as
// the product of the factor's rays landing in that column and that row
// allows (systematically rounded), each x and y ray reused in turn, so
// every pixel's sign mix is right to within a pair or two; each pair
// weighs wx wy n (the n pairs sum to Px Py). Pairs with dirX^2 + dirY^2 >= 1
// are evanescent and left out, so a few fewer than n may come back.
// REQUIRES rx.size() == ry.size().
RayBatch PairRays(const RayBatch& rx, const RayBatch& ry, double z, const Grid1D& sensor_x,
                  const Grid1D& sensor_y, std::uint64_t seed);

}  // namespace fringe
