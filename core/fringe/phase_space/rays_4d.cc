#include "fringe/phase_space/rays_4d.h"

#include <algorithm>
#include <cmath>
#include <mutex>
#include <numbers>

#include "fringe/base/aligned.h"
#include "fringe/base/format.h"
#include "fringe/base/parallel.h"
#include "fringe/planning/sampling.h"
#include "fringe/wave/fft.h"

namespace fringe {
namespace {

constexpr double kCombPerPixel = 2;     // neighbouring directions land <= a pixel / 2 apart
constexpr double kLagOversampling = 2;  // lags per sample of the live box
constexpr int kMargin = 2;              // pixels kept around the sensor
constexpr std::size_t kChunks = 64;     // of cells: a draw's pieces, fixed for any thread count
constexpr double kLive = 1e-12;         // |t|^2 below this of its peak is no light

// The R3 sequence's steps (1 / g^k, g the real root of x^4 = x + 1).
constexpr double kR3[3] = {0.8191725133961645, 0.6710436067037893, 0.5497004779019703};
double Fraction(double v) { return v - std::floor(v); }

int Wrap(int i, int n) { return ((i % n) + n) % n; }
int BinOf(int k, int size) { return Wrap(k - size / 2, size); }

// The cells where W can be non-zero: the midpoints of pairs of live
// samples (twice a cell's index is the sum of the pair's), found by the
// self-convolution of the live mask.
std::vector<std::pair<int, int>> MidpointCells(const std::vector<char>& live, int nx, int ny) {
  const int sx = NextFftSize(2 * nx), sy = NextFftSize(2 * ny);
  AlignedVector<Complex> mask(static_cast<std::size_t>(sx) * sy, Complex(0));
  for (int iy = 0; iy < ny; ++iy)
    for (int ix = 0; ix < nx; ++ix)
      if (live[static_cast<std::size_t>(iy) * nx + ix])
        mask[static_cast<std::size_t>(iy) * sx + ix] = 1;
  FftPlan::Get2D(sx, sy, FftDirection::kForward).Execute(mask.data());
  for (Complex& c : mask) c *= c;
  FftPlan::Get2D(sx, sy, FftDirection::kBackward).Execute(mask.data());
  const double norm = 1.0 / (static_cast<double>(sx) * sy);
  std::vector<std::pair<int, int>> cells;
  for (int iy = 0; iy < ny; ++iy) {
    for (int ix = 0; ix < nx; ++ix) {
      const double pairs = mask[static_cast<std::size_t>(2 * iy) * sx + 2 * ix].real() * norm;
      if (pairs > 0.5) cells.emplace_back(ix, iy);
    }
  }
  return cells;
}

}  // namespace

StatusOr<RaySampler4D> RaySampler4D::Make(const Field2D& field, double wavelength, double distance,
                                          const Grid1D& sensor_x, const Grid1D& sensor_y,
                                          double max_bytes, int threads,
                                          const std::atomic<bool>* cancel) {
  if (!std::isfinite(wavelength) || wavelength <= 0) {
    return InvalidArgumentError("wavelength must be > 0, got " + FormatNumber(wavelength));
  }
  if (!std::isfinite(distance) || distance <= 0) {
    return InvalidArgumentError("distance must be > 0, got " + FormatNumber(distance));
  }
  const int nx = field.grid.x.n, ny = field.grid.y.n;
  if (nx < 1 || ny < 1 || sensor_x.n < 1 || sensor_y.n < 1) {
    return InvalidArgumentError("the field and the sensor need at least one sample each");
  }
  double peak = 0;
  for (const Complex& v : field.values) peak = std::max(peak, std::norm(v));
  RaySampler4D s;
  s.wavelength_ = wavelength;
  s.distance_ = distance;
  s.sensor_x_ = sensor_x;
  s.sensor_y_ = sensor_y;
  s.threads_ = threads;
  if (peak == 0) return s;  // no light: no rays
  std::vector<char> live(field.values.size());
  int x0 = nx, x1 = -1, y0 = ny, y1 = -1;
  std::int64_t live_count = 0;
  for (int iy = 0; iy < ny; ++iy) {
    for (int ix = 0; ix < nx; ++ix) {
      const std::size_t i = static_cast<std::size_t>(iy) * nx + ix;
      live[i] = std::norm(field.values[i]) > kLive * peak;
      if (!live[i]) continue;
      ++live_count;
      x0 = std::min(x0, ix), x1 = std::max(x1, ix), y0 = std::min(y0, iy), y1 = std::max(y1, iy);
    }
  }
  // The lags: every pair within the live box, padded so that a step of one
  // direction moves a landing point by at most a pixel / kCombPerPixel
  // (lambda z du, du = 1 / (2 L dx), steepened by 1 / cos^3 at the
  // sensor's edge).
  const double dx = field.grid.x.pitch, dy = field.grid.y.pitch, z = distance;
  // Twice the live box: at its Nyquist rate a pixel's window of directions
  // holds too few samples of W's ripple along u (a disk on 16 pixels had
  // missed by 2.8 %). `by_comb`: whether the landing step set the count.
  bool by_comb = false;
  auto lags = [&](int box, double pitch, const Grid1D& sensor, double reach) {
    const double steep = std::pow(std::hypot(reach, z) / z, 3);
    const double comb = kCombPerPixel * wavelength * z * steep / (2 * pitch * sensor.pitch);
    const double least = kLagOversampling * (box + 1);
    by_comb = by_comb || comb > least;
    return NextFftSize(
        static_cast<int>(std::ceil(std::min(std::max(least, comb), double(1 << 24)))));
  };
  const double reach_x = std::max(std::abs(sensor_x.first()), std::abs(sensor_x.last())) +
                         std::max(std::abs(field.grid.x.first()), std::abs(field.grid.x.last()));
  const double reach_y = std::max(std::abs(sensor_y.first()), std::abs(sensor_y.last())) +
                         std::max(std::abs(field.grid.y.first()), std::abs(field.grid.y.last()));
  s.lags_x_ = lags(x1 - x0 + 1, dx, sensor_x, reach_x);
  s.lags_y_ = lags(y1 - y0 + 1, dy, sensor_y, reach_y);
  // What it holds, priced before anything large is made: the field, the
  // buckets' sums per chunk, a transform per thread (and the live cells'
  // search, a transform of twice the grid).
  const std::size_t chunks = std::max<std::size_t>(1, std::min<std::size_t>(kChunks, live_count));
  const std::size_t buckets =
      2 * static_cast<std::size_t>(sensor_x.n + 2 * kMargin) * (sensor_y.n + 2 * kMargin);
  const int workers =
      ThreadsFor(threads);
  const double held = static_cast<double>(field.values.size()) * sizeof(Complex) * 5 +
                      static_cast<double>(buckets) * sizeof(double) * (2.0 * chunks + 1) +
                      static_cast<double>(workers) * s.lags_x_ * s.lags_y_ * sizeof(Complex);
  // (The live samples bound the cells from below: the table is at least so.)
  const double at_least = static_cast<double>(live_count) * s.lags_x_ * s.lags_y_ * sizeof(float);
  auto refuse = [&](double table, std::int64_t cells) {
    return ResourceExhaustedError(
        "the rays' 4D WDF streams " + std::to_string(cells) + " cells by " +
        std::to_string(s.lags_x_) + " x " + std::to_string(s.lags_y_) + " directions (" +
        FormatNumber(table, 2) + " bytes as floats; " + FormatNumber(held, 2) +
        " held), over the limit of " + std::to_string(static_cast<long long>(max_bytes)) +
        " (max-wdf-bytes): " +
        (by_comb ? std::string("the directions grow with distance / (sample pitch x pixel "
                               "pitch); coarser pixels or a shorter distance need fewer")
                 : std::string("the directions grow with the grating's sampled width; a smaller "
                               "grating, or a sensor seeing smaller angles (coarser samples), "
                               "needs fewer")));
  };
  if (at_least > max_bytes || held > max_bytes) return refuse(at_least, live_count);
  s.field_ = field;
  for (const auto& [ix, iy] : MidpointCells(live, nx, ny)) s.cells_.push_back({ix, iy});
  if (s.table_bytes() > max_bytes) return refuse(s.table_bytes(), s.cells());
  s.u_ = Grid1D::Centered(s.lags_x_, 1.0 / (2.0 * s.lags_x_ * dx));
  s.v_ = Grid1D::Centered(s.lags_y_, 1.0 / (2.0 * s.lags_y_ * dy));
  // Weigh the buckets, chunk by chunk.
  std::vector<std::vector<double>> partial(chunks, std::vector<double>(buckets, 0.0));
  std::vector<double> chunk_total(chunks, 0.0), chunk_abs(chunks, 0.0);
  const std::size_t per = (s.cells_.size() + chunks - 1) / chunks;
  std::atomic<bool> stopped{false};
  ParallelFor(static_cast<int>(chunks), threads, [&](int b, int e) {
    for (int c = b; c < e; ++c) {
      if (cancel != nullptr && cancel->load()) {
        stopped = true;
        return;
      }
      const auto k = static_cast<std::size_t>(c);
      std::vector<double>& p = partial[k];
      s.Walk(k * per, std::min(s.cells_.size(), (k + 1) * per),
             [&](const Cell&, int, int, std::size_t bucket, double mass) {
               p[bucket] += std::abs(mass);
               chunk_total[k] += mass;
               chunk_abs[k] += std::abs(mass);
             });
    }
  });
  if (stopped) return CancelledError("the rays were cancelled");
  s.chunk_offset_.assign(chunks, std::vector<double>(buckets, 0.0));
  for (std::size_t c = 1; c < chunks; ++c)
    for (std::size_t b = 0; b < buckets; ++b)
      s.chunk_offset_[c][b] = s.chunk_offset_[c - 1][b] + partial[c - 1][b];
  s.bucket_start_.assign(buckets, 0.0);
  double cumulative = 0;
  for (std::size_t b = 0; b < buckets; ++b) {
    s.bucket_start_[b] = cumulative;
    cumulative += s.chunk_offset_[chunks - 1][b] + partial[chunks - 1][b];
  }
  for (std::size_t c = 0; c < chunks; ++c) {
    s.total_ += chunk_total[c];
    s.total_abs_ += chunk_abs[c];
  }
  return s;
}

double RaySampler4D::LeastBytes(const Grid2D& grid, double half_x, double half_y) {
  const double lags = kLagOversampling * (2 * half_x / grid.x.pitch + 1) * kLagOversampling *
                      (2 * half_y / grid.y.pitch + 1);
  return static_cast<double>(grid.size()) * sizeof(Complex) * 5 + lags * sizeof(Complex);
}

double RaySampler4D::table_bytes() const {
  return static_cast<double>(cells_.size()) * lags_x_ * lags_y_ * sizeof(float);
}

double RaySampler4D::held_bytes() const {
  return static_cast<double>(field_.values.size()) * sizeof(Complex) +
         static_cast<double>(bucket_start_.size()) * sizeof(double) * (chunk_offset_.size() + 1);
}

std::size_t RaySampler4D::Chunks() const {
  return std::max<std::size_t>(1, chunk_offset_.size());  // (none: no light, no cells)
}

template <typename Visit>
void RaySampler4D::Walk(std::size_t begin, std::size_t end, Visit&& visit) const {
  const int nx = field_.grid.x.n, ny = field_.grid.y.n, lx = lags_x_, ly = lags_y_;
  const double dx = field_.grid.x.pitch, dy = field_.grid.y.pitch;
  const double scale = 4.0 * dx * dy, cell = dx * dy * u_.pitch * v_.pitch;
  const int cols = sensor_x_.n + 2 * kMargin;
  const int rows = sensor_y_.n + 2 * kMargin;
  const double left = sensor_x_.first() - (0.5 + kMargin) * sensor_x_.pitch;
  const double bottom = sensor_y_.first() - (0.5 + kMargin) * sensor_y_.pitch;
  const FftPlan& plan = FftPlan::Get2D(lx, ly, FftDirection::kForward);
  AlignedVector<Complex> bins(static_cast<std::size_t>(lx) * ly);
  // A ray's direction spreads evenly over its (u, v) cell, so that rays
  // land continuously rather than as a comb: W convolved with that box, which
  // over the lags s = 2 m dx is sinc(pi du s) = sinc(pi m / L). Dividing the
  // kernel by it first makes the spread lay down W's band-limited
  // interpolant (at most 1 / sinc(pi / 4) = 1.11: the lags fill at most half
  // of L).
  auto undo = [](int lags) {
    std::vector<double> g(static_cast<std::size_t>(lags));
    for (int m = -(lags - 1) / 2; m <= (lags - 1) / 2; ++m) {
      const double a = std::numbers::pi * m / lags;
      g[static_cast<std::size_t>(Wrap(m, lags))] = m == 0 ? 1.0 : a / std::sin(a);
    }
    return g;
  };
  const std::vector<double> gx = undo(lx), gy = undo(ly);
  auto fill = [&](const Cell& c, Complex weight) {
    const int mx_max = std::min({c.ix, nx - 1 - c.ix, (lx - 1) / 2});
    const int my_max = std::min({c.iy, ny - 1 - c.iy, (ly - 1) / 2});
    for (int my = -my_max; my <= my_max; ++my) {
      const auto wy = static_cast<std::size_t>(Wrap(my, ly));
      const std::size_t row = wy * lx;
      const Complex w = weight * gy[wy];
      for (int mx = -mx_max; mx <= mx_max; ++mx) {
        const auto wx = static_cast<std::size_t>(Wrap(mx, lx));
        bins[row + wx] += w * gx[wx] * field_.at(c.ix + mx, c.iy + my) *
                          std::conj(field_.at(c.ix - mx, c.iy - my));
      }
    }
  };
  std::vector<double> su(static_cast<std::size_t>(lx)), sv(static_cast<std::size_t>(ly));
  for (int k = 0; k < lx; ++k) su[static_cast<std::size_t>(k)] = wavelength_ * u_.at(k);
  for (int k = 0; k < ly; ++k) sv[static_cast<std::size_t>(k)] = wavelength_ * v_.at(k);
  auto unpack = [&](const Cell& c, bool imag) {
    const double x = field_.grid.x.at(c.ix), y = field_.grid.y.at(c.iy);
    for (int kv = 0; kv < ly; ++kv) {
      const double e = sv[static_cast<std::size_t>(kv)];
      const std::size_t brow = static_cast<std::size_t>(BinOf(kv, ly)) * lx;
      for (int ku = 0; ku < lx; ++ku) {
        const double d = su[static_cast<std::size_t>(ku)];
        const double cz2 = 1 - d * d - e * e;
        if (cz2 <= 0) continue;  // evanescent
        const Complex& z = bins[brow + static_cast<std::size_t>(BinOf(ku, lx))];
        const double mass = scale * (imag ? z.imag() : z.real()) * cell;
        if (mass == 0) continue;
        const double t = distance_ / std::sqrt(cz2);
        const double col = std::floor((x + t * d - left) / sensor_x_.pitch);
        const double row = std::floor((y + t * e - bottom) / sensor_y_.pitch);
        if (col < 0 || col >= cols || row < 0 || row >= rows) continue;
        const std::size_t bucket =
            2 * (static_cast<std::size_t>(row) * cols + static_cast<std::size_t>(col)) +
            (mass < 0 ? 1 : 0);
        visit(c, ku, kv, bucket, mass);
      }
    }
  };
  // Two cells share a transform: each kernel is Hermitian, so its
  // transform is real, and a + i b keeps them apart.
  for (std::size_t i = begin; i < end; i += 2) {
    std::fill(bins.begin(), bins.end(), Complex(0));
    fill(cells_[i], 1.0);
    const bool pair = i + 1 < end;
    if (pair) fill(cells_[i + 1], Complex(0, 1));
    plan.Execute(bins.data());
    unpack(cells_[i], false);
    if (pair) unpack(cells_[i + 1], true);
  }
}

Status RaySampler4D::Draw(std::int64_t count, std::uint64_t seed, double scale,
                          const std::function<bool(RayBatch&&)>& sink) const {
  if (count <= 0 || cells_.empty() || total_abs_ <= 0) return OkStatus();
  const double share = total_abs_ / static_cast<double>(count);
  const double offset = HashUniform(seed, ~std::uint64_t{0});
  const std::size_t chunks = Chunks();
  const std::size_t per = (cells_.size() + chunks - 1) / chunks;
  const double dx = field_.grid.x.pitch, dy = field_.grid.y.pitch;
  const double jitter[3] = {HashUniform(seed, 1), HashUniform(seed, 2), HashUniform(seed, 3)};
  // Chunks in waves of one per thread; each wave's pieces handed on in order.
  const int threads =
      ThreadsFor(threads_);
  for (std::size_t first = 0; first < chunks; first += static_cast<std::size_t>(threads)) {
    const std::size_t last = std::min(chunks, first + static_cast<std::size_t>(threads));
    std::vector<RayBatch> pieces(last - first);
    ParallelFor(static_cast<int>(last - first), threads, [&](int b, int e) {
      for (int j = b; j < e; ++j) {
        const std::size_t c = first + static_cast<std::size_t>(j);
        std::vector<double> running = bucket_start_;
        for (std::size_t k = 0; k < running.size(); ++k) running[k] += chunk_offset_[c][k];
        RayBatch& out = pieces[static_cast<std::size_t>(j)];
        Walk(c * per, std::min(cells_.size(), (c + 1) * per),
             [&](const Cell& cell, int ku, int kv, std::size_t bucket, double mass) {
               const double a = std::abs(mass), lo = running[bucket], hi = lo + a;
               running[bucket] = hi;
               const auto k0 = static_cast<std::int64_t>(std::ceil(lo / share - offset));
               const auto k1 =
                   std::min(count, static_cast<std::int64_t>(std::ceil(hi / share - offset)));
               for (std::int64_t k = std::max<std::int64_t>(0, k0); k < k1; ++k) {
                 const double frac =
                     std::clamp(((static_cast<double>(k) + offset) * share - lo) / a, 0.0, 1.0);
                 out.x.push_back(field_.grid.x.at(cell.ix) + (frac - 0.5) * dx);
                 // y and the direction within the cell: the R3 low-discrepancy
                 // sequence along the ray index, so that the consecutive rays of
                 // a pixel's bucket cover the cell evenly (hashes had left
                 // noise falling as 1 / sqrt(rays)).
                 const double kd = static_cast<double>(k);
                 const double jy = Fraction(jitter[0] + kd * kR3[0]),
                              ju = Fraction(jitter[1] + kd * kR3[1]),
                              jv = Fraction(jitter[2] + kd * kR3[2]);
                 out.y.push_back(field_.grid.y.at(cell.iy) + (jy - 0.5) * dy);
                 out.dir_x.push_back(wavelength_ * (u_.at(ku) + (ju - 0.5) * u_.pitch));
                 out.dir_y.push_back(wavelength_ * (v_.at(kv) + (jv - 0.5) * v_.pitch));
                 out.wavelength.push_back(wavelength_);
                 out.weight.push_back(std::copysign(share, mass) * scale);
               }
             });
      }
    });
    for (RayBatch& piece : pieces) {
      if (!sink(std::move(piece))) return CancelledError("rays: the receiver stopped");
    }
  }
  return OkStatus();
}

}  // namespace fringe
