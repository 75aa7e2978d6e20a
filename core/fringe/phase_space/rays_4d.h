// Rays of a 2D field that is not a product of line factors (a disk,
// pinholes, a coded aperture; or any grating under a source that is not a
// plane wave), drawn from its 4D WDF W(x, y, u, v) (issue 17).
//
// The 4D table is streamed, never held: its cells are the field's samples
// where it lives, each a (u, v) tile from one 2D transform of its lag kernel
// t(x + m) t*(x - m), the lags padded so that neighbouring directions land
// at most half a pixel apart over the distance (the pitch the shear
// needs; a coarser comb aliases on the pixels: a disk's floor went from
// 0.4 % to 2.9 % at a pixel apart, and to 0.3 % at a quarter, for 4x the
// transforms). Only directions whose
// straight rays land on the sensor or a strip two pixels wide around it are
// kept: rays are for what reaches the sensor.
//
// Drawing, as RaySampler's (rays.h): every ray carries sign(W) times an
// equal share of the kept |W| power, placed systematically along the
// cumulative |W| taken bucket by bucket (a bucket: the positive or the
// negative part of the cells' directions landing in one pixel), so each
// pixel gets its positive and its negative power each to within one ray,
// whatever their mix, as far as the buckets go (keyed by where the centre
// of a cell's direction lands; the rays then spread across pixel edges):
// measured, ordering by landing alone had left twice the miss. A ray leaves
// from a point spread over its cell (x by where it falls in the cell's
// share, y by the R3 sequence along the ray index) in a direction spread
// over its (u, v) cell (R3 as well; the lag kernel is pre-emphasised by
// 1 / sinc so that this spread lays down W's interpolant). Two passes of
// transforms (two cells each): one to weigh the buckets (Make), one per
// draw. The miss falls as about 1 / sqrt(rays).
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <vector>

#include "fringe/base/status.h"
#include "fringe/phase_space/rays.h"
#include "fringe/wave/field.h"

namespace fringe {

class RaySampler4D {
 public:
  // The cells of `field` (its grid's samples; the field should already be
  // band-limited to the WDF's half band, BandLimitForWdf2D) with |t|^2 above
  // 1e-12 of its peak, and the cells between them (where their cross terms
  // live), over the directions that land on the sensor (centres of pixels
  // sensor_x x sensor_y) after straight travel over `distance`.
  // Errors: INVALID_ARGUMENT for a bad wavelength, distance or grid;
  // RESOURCE_EXHAUSTED when the table it streams (cells x directions, as
  // floats), or what it holds (the field, the buckets' sums per chunk, a
  // transform per thread), is over max_bytes, naming both: checked before
  // either is made; CANCELLED once `cancel` is set (checked per chunk of
  // cells).
  static StatusOr<RaySampler4D> Make(const Field2D& field, double wavelength, double distance,
                                     const Grid1D& sensor_x, const Grid1D& sensor_y,
                                     double max_bytes, int threads = 0,
                                     const std::atomic<bool>* cancel = nullptr);

  // The least Make holds for a field on `grid` whose support spans
  // [-half_x, half_x] x [-half_y, half_y]: the field and its live cells'
  // search, and one transform of twice the support's samples (the lags).
  // To refuse before the field is even sampled.
  static double LeastBytes(const Grid2D& grid, double half_x, double half_y);

  double total_abs() const { return total_abs_; }  // sum |W| dx dy du dv of what is kept
  double total() const { return total_; }          // sum W dx dy du dv (power on the sensor)
  std::int64_t cells() const { return static_cast<std::int64_t>(cells_.size()); }
  int lags_x() const { return lags_x_; }
  int lags_y() const { return lags_y_; }
  double table_bytes() const;  // the streamed table's, as floats (a bound on the work)
  double held_bytes() const;   // what the sampler holds: the field and the buckets' sums

  // `count` rays (less at most a few lost to rounding where the buckets
  // meet), weights times `scale`, handed to `sink` in pieces (one per chunk
  // of cells, in a fixed order: a draw is the same whatever the threads).
  // Error: CANCELLED when sink returns false.
  Status Draw(std::int64_t count, std::uint64_t seed, double scale,
              const std::function<bool(RayBatch&&)>& sink) const;

 private:
  struct Cell {
    int ix, iy;
  };
  // Visits every kept direction of cells [begin, end): visit(cell, ku, kv,
  // bucket, mass) with mass = W dx dy du dv (signed).
  template <typename Visit>
  void Walk(std::size_t begin, std::size_t end, Visit&& visit) const;
  std::size_t Chunks() const;

  Field2D field_;
  double wavelength_ = 0, distance_ = 0;
  Grid1D sensor_x_, sensor_y_, u_, v_;
  int lags_x_ = 0, lags_y_ = 0, threads_ = 0;
  std::vector<Cell> cells_;
  double total_abs_ = 0, total_ = 0;
  std::vector<double> bucket_start_;  // the cumulative |W| before each bucket
  // Per chunk of cells, each bucket's |W| in the chunks before it.
  std::vector<std::vector<double>> chunk_offset_;
};

}  // namespace fringe
