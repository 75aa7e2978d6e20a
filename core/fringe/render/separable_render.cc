#include "fringe/render/separable_render.h"

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <numbers>
#include <optional>

#include "fringe/base/bytes.h"
#include "fringe/base/format.h"
#include "fringe/phase_space/wdf.h"
#include "fringe/phase_space/wdf_projection.h"
#include "fringe/phase_space/wdf_slice.h"
#include "fringe/phase_space/wdf_store.h"
#include "fringe/planning/sampling.h"
#include "fringe/scene/illumination.h"
#include "fringe/scene/low_rank.h"
#include "fringe/wave/propagation_internal.h"

namespace fringe {
namespace {

// The complex projection of the cross-WDF of f and g (f == g: the auto-WDF)
// on the band of columns that reaches the sensor, sheared: where the slices
// would cost more (near the grating, ProjectPairsBySlices' samples grow as
// 1 / z).
StatusOr<Field1D> ShearPair(const Field1D& f, const Field1D& g, bool same, double z, double lambda,
                            double sine, const Grid1D& sensor, int threads,
                            std::vector<Warning>* warnings) {
  const internal::Span target = internal::SpanOf(sensor);
  const WdfColumns band =
      ChooseWdfColumns(f.grid, z, target.lo, target.hi, lambda, lambda, sine, sine, false);
  Field1D out;
  StatusOr<Projection> p = InternalError("unset");
  if (same) {
    FRINGE_ASSIGN_OR_RETURN(const PhaseSpace2D w, WdfBand(f, band, {.threads = threads}));
    p = ShearableWdf::Prepare(w, threads)
            .ProjectComplex(z, lambda, sine / lambda, sensor, &out,
                            {RayMapping::kParaxial, threads});
  } else {
    FRINGE_ASSIGN_OR_RETURN(const CrossPhaseSpace2D w,
                            CrossWdfBand(f, g, band, {.threads = threads}));
    p = ShearableWdf::Prepare(w, threads)
            .ProjectComplex(z, lambda, sine / lambda, sensor, &out,
                            {RayMapping::kParaxial, threads});
  }
  if (!p.ok()) return p.status();
  MergeWarnings(std::move(p->warnings), warnings);
  return out;
}

// Every pair's projection along one axis (r <= s, PairSlices' order), for
// any walk-off in [walk_lo, walk_hi]: by their slices, prepared once for
// all pairs and walks, where that is predicted no more work than shearing
// each pair's band (a transform of its window per column); else sheared
// pair by pair for each walk.
class AxisPairs {
 public:
  // `walks`: how many walk-offs will be projected (the shear pays for each,
  // the slices are prepared once).
  static StatusOr<AxisPairs> Prepare(const std::vector<Field1D>& factors, double z, double lambda,
                                     double walk_lo, double walk_hi, int walks,
                                     const Grid1D& sensor, const SeparableRenderOptions& options,
                                     double max_bytes) {
    AxisPairs out;
    out.z_ = z;
    out.lambda_ = lambda;
    out.sensor_ = sensor;
    const int rank = static_cast<int>(factors.size());
    const Grid1D& grid = factors.front().grid;
    const internal::Span target = internal::SpanOf(sensor);
    const WdfColumns band = ChooseWdfColumns(grid, z, target.lo, target.hi, lambda, lambda,
                                             walk_lo / z, walk_hi / z, false);
    const double window = NextFftSize(grid.n + 2 * ShearableWdf::kColumnPad);
    const double shear = 0.5 * rank * (rank + 1) * band.count * window * std::log2(window) * walks;
    if (options.slices &&
        PairSlicesWork(grid, rank, lambda * z, walk_lo, walk_hi, sensor) <= shear) {
      FRINGE_ASSIGN_OR_RETURN(PairSlices slices,
                              PairSlices::Prepare(factors, lambda * z, walk_lo, walk_hi, sensor,
                                                  max_bytes, options.threads));
      out.slices_ = std::move(slices);
    }
    return out;
  }
  bool by_slices() const { return slices_.has_value(); }
  const PairSlices* slices() const { return slices_ ? &*slices_ : nullptr; }

  // `factors`: Prepare's; the pairs sheared on `threads` threads.
  StatusOr<std::vector<Field1D>> Project(const std::vector<Field1D>& factors, double walk,
                                         int threads, std::vector<Warning>* warnings) const {
    if (slices_) return slices_->Project(walk);
    const std::vector<Field1D>& f = factors;
    const int rank = static_cast<int>(f.size());
    std::vector<Field1D> out;
    for (int r = 0; r < rank; ++r) {
      for (int s = r; s < rank; ++s) {
        FRINGE_ASSIGN_OR_RETURN(
            Field1D p, ShearPair(f[static_cast<std::size_t>(r)], f[static_cast<std::size_t>(s)],
                                 r == s, z_, lambda_, walk / z_, sensor_, threads, warnings));
        out.push_back(std::move(p));
      }
    }
    return out;
  }

  // Into and out of a prepared part's bytes (PreparedPart::Serialize);
  // Read checks the slices hold `pairs` pairs on this axis's sensor.
  void Write(ByteWriter* out) const {
    out->Put(z_);
    out->Put(lambda_);
    out->PutGrid(sensor_);
    const std::string slices = slices_ ? slices_->Serialize() : std::string();
    out->PutVector(slices);
  }
  static StatusOr<AxisPairs> Read(ByteReader* in, int pairs) {
    AxisPairs out;
    std::string slices;
    if (!in->Get(&out.z_) || !in->Get(&out.lambda_) || !in->GetGrid(&out.sensor_) ||
        !in->GetVector(&slices)) {
      return DataLossError("a prepared part's axis is truncated");
    }
    if (!slices.empty()) {
      FRINGE_ASSIGN_OR_RETURN(PairSlices s, PairSlices::Deserialize(slices));
      if (s.pairs() != pairs || !(s.sensor() == out.sensor_)) {
        return DataLossError("a prepared part's slices disagree with its rank or sensor");
      }
      out.slices_ = std::move(s);
    }
    return out;
  }

 private:
  double z_ = 0, lambda_ = 0;
  Grid1D sensor_;
  std::optional<PairSlices> slices_;
};

// What leaves the grating as low-rank factors: the grids (resolving the
// source's directions, `spread`, as well as the grating's; a plane wave's
// tilts per axis) and the band-limited factors.
struct Factored {
  Grid2D grid;
  LowRankField2D lr;
  std::vector<Field1D> a, b;
  double bytes = 0;  // held while factoring
};

// The grid Factor samples the field on (the grids resolving the source's
// directions, `spread`, as well as the grating's; a plane wave's tilts per
// axis).
StatusOr<Grid2D> FactorGrid(const Transmittance& t, double sine_x, double sine_y, double lambda,
                            double z, const Grid2D& sensor, const SeparableRenderOptions& options) {
  // A non-separable kind's smallest feature sets a floor on both axes, as
  // for the 2D wave solvers (render.cc): a sensor that sees only small
  // angles had left two 20 um pinholes 24 samples, 1.1 % off ANGULAR_SPECTRUM
  // with an estimate of 0.05 %.
  const double floor = t.IsSeparable() ? 0 : 2.0 / t.SmallestFeature();
  // Behind elements, t itself is sampled before the equivalent lens: the
  // lens adds |chirp| x / lambda to the directions at x (at the edge its
  // steepest, carried so that it does not fold), and the directions of t
  // that then reach the sensor are those of a grating |a| times as wide
  // over |b| (a = 1 - chirp b): a diverging lens magnifying 2x had left the
  // disk's edge wave 2.3 % off at the band of the lens's field alone.
  auto t_band = [&](double half, const Grid1D& to, double sine) {
    if (options.chirp == 0) return 0.0;
    const double b = options.conjugate ? -z : z, wide = std::abs(1 - options.chirp * b) * half;
    const double lo = to.first() - 0.5 * to.pitch, hi = to.last() + 0.5 * to.pitch;
    const double reach = std::max(std::abs(hi + wide), std::abs(lo - wide));
    const double lens = std::abs(options.chirp) * half / lambda;
    return std::max(lens,
                    1.5 * std::min(1.0, reach / std::hypot(reach, z) + std::abs(sine)) / lambda);
  };
  Grid2D grid;
  FRINGE_ASSIGN_OR_RETURN(grid.x,
                          ChooseRenderGrid(t.HalfWidthX(), sensor.x, z, sine_x, lambda, lambda,
                                           floor + t_band(t.HalfWidthX(), sensor.x, sine_x), false,
                                           options.max_samples, options.sampling_factor));
  FRINGE_ASSIGN_OR_RETURN(grid.y,
                          ChooseRenderGrid(t.HalfWidthY(), sensor.y, z, sine_y, lambda, lambda,
                                           floor + t_band(t.HalfWidthY(), sensor.y, sine_y), false,
                                           options.max_samples, options.sampling_factor));
  return grid;
}

// What preparing a part on `grid` costs, roughly: the factoring sketch's six
// products of the field by max_rank + 8 columns, and about as much again
// for the slices (make and sum came to 1.05 to 2x the sketch on an
// extended source's pinholes near an image).
double MakingWork(const Grid2D& grid, const SeparableRenderOptions& options) {
  return 2 * 48.0 * static_cast<double>(grid.size()) * (options.max_rank + 8);
}

// A plane wave's factors are the grating's (its tilt walks the
// projections off); any other coherent `field` source's field is part of
// what leaves the grating, factored with it by SVD: a Gaussian beam is
// rank 1 (the rank stays the grating's), a rotating beam's LG(0,2) part
// adds two terms per term, a point source's sphere is smooth (a few terms).
// A non-separable field is low-passed to the WDF's band before it is
// factored (its factors, as every factor, again after: the same band, the
// taper applied twice), so that the rank and the truncation
// count only the light the WDF carries: a 0.3 mm disk at 2 cm on a 3 mm
// sensor had been cut at rank 64 with 1.6 % of its energy left out, most
// of it the edge's spectrum past the band that the factors' filter then
// dropped anyway (an estimate of 3 % where the error was 2e-4); now rank
// 40, truncation 6e-4. (Low-passing further, to the directions that land on
// the sensor, spreads a small pinhole's field past its grid.)
// The field's samples, their matrix and the SVD's factors are held at
// once: three fields' worth, checked before any is made (and by a dry run).
StatusOr<double> FactoringBytes(const Grid2D& grid, const SeparableRenderOptions& options) {
  const double field_bytes = 3.0 * sizeof(Complex) * static_cast<double>(grid.size());
  if (field_bytes > options.max_bytes) {
    return ResourceExhaustedError(
        "the low-rank field of " + std::to_string(grid.x.n) + " x " + std::to_string(grid.y.n) +
        " samples needs " + FormatNumber(field_bytes, 2) + " bytes to factor, over the " +
        "limit of " + FormatNumber(options.max_bytes) + " (max-wdf-bytes)");
  }
  return field_bytes;
}

StatusOr<Factored> Factor(const Transmittance& t, const SourceDesc& field, double sine_x,
                          double sine_y, double lambda, double z, const Grid2D& sensor,
                          const SeparableRenderOptions& options) {
  Factored out;
  FRINGE_ASSIGN_OR_RETURN(out.grid, FactorGrid(t, sine_x, sine_y, lambda, z, sensor, options));
  FRINGE_ASSIGN_OR_RETURN(out.bytes, FactoringBytes(out.grid, options));
  if (t.IsSeparable() && std::holds_alternative<PlaneWave>(field)) {
    out.lr = t.SampleLowRank(out.grid, lambda, options.tolerance, options.max_rank);
  } else {
    Field2D f = t.Sample(out.grid, lambda);
    if (!std::holds_alternative<PlaneWave>(field)) {
      const Field2D u = IncidentField(field, lambda, out.grid);
      for (std::size_t i = 0; i < f.values.size(); ++i) f.values[i] *= u.values[i];
    }
    BandLimitForWdf2D(&f, options.threads);
    out.lr = LowRankApproximation(f, options.tolerance, options.max_rank);
  }
  // The equivalent lens (and conjugation) of elements, per axis: the field
  // times a separable chirp keeps its rank.
  auto equivalent = [&](Field1D v) {
    if (options.chirp == 0 && !options.conjugate) return v;
    for (int i = 0; i < v.grid.n; ++i) {
      const double x = v.grid.at(i);
      v[i] *= std::polar(1.0, -std::numbers::pi * options.chirp * x * x / lambda);
      if (options.conjugate) v[i] = std::conj(v[i]);
    }
    return v;
  };
  for (int r = 0; r < out.lr.rank(); ++r) {
    out.a.push_back(BandLimitForWdf(equivalent(out.lr.a[static_cast<std::size_t>(r)])));
    out.b.push_back(BandLimitForWdf(equivalent(out.lr.b[static_cast<std::size_t>(r)])));
  }
  out.lr.a.clear();  // (only sigma, the rank and the truncation are read after)
  out.lr.b.clear();
  return out;
}

Status CheckCancelled(const SeparableRenderOptions& options) {
  return options.cancel != nullptr && options.cancel->load()
             ? CancelledError("the render was cancelled")
             : OkStatus();
}

// One part's walks along x and y, and its share of the intensity.
struct Walk {
  double x = 0, y = 0, weight = 1;
};

// The intensity of `walks` with both axes by their slices, summed in the
// frequency domain (the 2D projection-slice theorem for a low-rank field):
// with Re(P_x P_y) = (P_x P_y + P_x* P_y*) / 2 and P* of spectrum b(-xi)*,
//   I^(xi, eta) = S(xi, eta) sum_rs c_rs (bx_rs(xi) by_rs(eta)
//                 + bx_rs(-xi)* by_rs(-eta)*) / 2,
// S = sum_k w_k exp(-i 2 pi (xi wx_k + eta wy_k)) the walks' (an extended
// source's points': its coherence, van Cittert-Zernike) factor; then one
// separable 2D chirp-z to the sensor. Three matrix products whatever the
// number of walks, where each walk had cost a chirp-z per pair per axis.
void SumSpectra2D(const PairSlices& sx, const PairSlices& sy, const std::vector<double>& c,
                  const std::vector<Walk>& walks, int threads, std::vector<double>* intensity) {
  const int pairs = sx.pairs(), tx = sx.top(), ty = sy.top();
  const int rx = 2 * tx + 1, ry = 2 * ty + 1;
  Eigen::MatrixXcd bx(rx, 2 * pairs), by(ry, 2 * pairs);
  for (int p = 0; p < pairs; ++p) {
    const Complex* ax = sx.spectrum(p);
    const Complex* ay = sy.spectrum(p);
    const double half = 0.5 * c[static_cast<std::size_t>(p)];
    for (int j = 0; j < rx; ++j) {
      bx(j, p) = half * ax[j];
      bx(j, pairs + p) = half * std::conj(ax[rx - 1 - j]);
    }
    for (int l = 0; l < ry; ++l) {
      by(l, p) = ay[l];
      by(l, pairs + p) = std::conj(ay[ry - 1 - l]);
    }
  }
  Eigen::MatrixXcd spectrum = bx * by.transpose();  // (xi_j, eta_l)
  if (walks.size() != 1 || walks.front().x != 0 || walks.front().y != 0 ||
      walks.front().weight != 1) {
    const int parts = static_cast<int>(walks.size());
    Eigen::MatrixXcd ex(rx, parts), ey(ry, parts);
    for (int k = 0; k < parts; ++k) {
      const Walk& w = walks[static_cast<std::size_t>(k)];
      for (int j = 0; j < rx; ++j)
        ex(j, k) = w.weight * std::polar(1.0, -2 * std::numbers::pi * (j - tx) * sx.dxi() * w.x);
      for (int l = 0; l < ry; ++l)
        ey(l, k) = std::polar(1.0, -2 * std::numbers::pi * (l - ty) * sy.dxi() * w.y);
    }
    spectrum = spectrum.cwiseProduct(ex * ey.transpose());
  }
  // To the sensor: along x for every eta, then along y for every pixel
  // column, each chirp-z from its first frequency (-top), that phase after.
  // (Each axis's chirp-z and first-frequency phases are its slices' own.)
  const int nx = sx.sensor().n, ny = sy.sensor().n;
  Eigen::MatrixXcd along_x(nx, ry);  // column-major: each eta's column contiguous
  sx.chirp().ApplyMany(spectrum.data(), 1, rx, along_x.data(), 1, nx, ry, threads);
  for (int q = 0; q < nx; ++q) along_x.row(q) *= sx.first_phase()[static_cast<std::size_t>(q)];
  Eigen::MatrixXcd image(nx, ny);
  sy.chirp().ApplyMany(along_x.data(), nx, 1, image.data(), nx, 1, nx, threads);
  intensity->resize(static_cast<std::size_t>(nx) * ny, 0.0);
  for (int r = 0; r < ny; ++r) {
    const Complex phase = sy.first_phase()[static_cast<std::size_t>(r)];
    for (int q = 0; q < nx; ++q)
      (*intensity)[static_cast<std::size_t>(r) * nx + q] += (image(q, r) * phase).real();
  }
}

// One coherent part made ready for its walks: its factors, both axes'
// pairs (by their slices, or the factors kept for the shear), the c_rs and
// the bytes held: what a store keeps between renders of one scene, so that
// a render seen before pays only its sum.
struct PreparedPart {
  Factored f;
  AxisPairs x, y;
  std::vector<double> c;  // c_rs: sigma_r sigma_s, doubled off the diagonal
  double kept = 0;        // both axes' slices
  double peak = 0;        // the most held while preparing
  double Bytes() const {
    double factors = 0;
    for (const Field1D& v : f.a) factors += sizeof(Complex) * v.grid.n;
    for (const Field1D& v : f.b) factors += sizeof(Complex) * v.grid.n;
    return factors + kept;
  }
  // For the tiers that outlive a process: everything above (the
  // factoring's grid, sigma, truncation and band-limited factors; each
  // axis's pairs). Deserialize checks every size (DATA_LOSS).
  std::string Serialize() const;
  static StatusOr<PreparedPart> Deserialize(std::string_view bytes);
};

constexpr std::string_view kPreparedPartMagic = "FRLRPT02";

std::string PreparedPart::Serialize() const {
  ByteWriter out(kPreparedPartMagic);
  out.PutGrid(f.grid);
  out.PutGrid(f.lr.grid);
  out.PutVector(f.lr.sigma);
  out.Put(f.lr.truncation_error);
  out.Put(f.bytes);
  out.Put(static_cast<std::uint64_t>(f.a.size()));
  for (const Field1D& v : f.a) out.PutField(v);
  for (const Field1D& v : f.b) out.PutField(v);
  x.Write(&out);
  y.Write(&out);
  out.PutVector(c);
  out.Put(kept);
  out.Put(peak);
  return out.Take();
}

StatusOr<PreparedPart> PreparedPart::Deserialize(std::string_view bytes) {
  ByteReader in(bytes, kPreparedPartMagic);
  if (!in.magic_ok()) return DataLossError("not a prepared low-rank part (bad magic)");
  PreparedPart p;
  std::uint64_t rank = 0;
  if (!in.GetGrid(&p.f.grid) || !in.GetGrid(&p.f.lr.grid) || !in.GetVector(&p.f.lr.sigma) ||
      !in.Get(&p.f.lr.truncation_error) || !in.Get(&p.f.bytes) || !in.Get(&rank) ||
      rank != p.f.lr.sigma.size()) {
    return DataLossError("a prepared low-rank part is truncated in its factoring");
  }
  if (rank > 1024)
    return DataLossError("a prepared low-rank part claims rank " + std::to_string(rank));
  for (auto [factors, grid] : {std::pair{&p.f.a, p.f.grid.x}, std::pair{&p.f.b, p.f.grid.y}}) {
    factors->resize(rank);
    for (Field1D& v : *factors) {
      if (!in.GetField(&v) || !(v.grid == grid)) {
        return DataLossError("a prepared low-rank part's factor is truncated or off its grid");
      }
    }
  }
  const int pairs = static_cast<int>(rank * (rank + 1) / 2);
  FRINGE_ASSIGN_OR_RETURN(p.x, AxisPairs::Read(&in, pairs));  // (rank 0: nothing was prepared)
  FRINGE_ASSIGN_OR_RETURN(p.y, AxisPairs::Read(&in, pairs));
  if (!in.GetVector(&p.c, static_cast<std::uint64_t>(pairs)) || !in.Get(&p.kept) ||
      !in.Get(&p.peak) || !in.AtEnd()) {
    return DataLossError("a prepared low-rank part is truncated or has trailing bytes");
  }
  return p;
}

double RowsOf(const AxisPairs& a) {
  return a.slices() != nullptr ? 2.0 * a.slices()->top() + 1 : 0.0;
}

// Factors `field` (Factor) and prepares both axes' pairs for walk-offs in
// [lo, hi] (x, y), `count` walks. One budget: x's slices stay while y's
// are prepared.
StatusOr<std::shared_ptr<const PreparedPart>> PreparePart(
    const Transmittance& t, const SourceDesc& field, double sine_x, double sine_y, double lambda,
    double z, const Grid2D& sensor, const std::array<double, 4>& walk_span, int count,
    const SeparableRenderOptions& options) {
  auto part = std::make_shared<PreparedPart>();
  FRINGE_ASSIGN_OR_RETURN(part->f, Factor(t, field, sine_x, sine_y, lambda, z, sensor, options));
  const Factored& f = part->f;
  part->peak = f.bytes;
  const int rank = f.lr.rank(), pairs = rank * (rank + 1) / 2;
  if (rank == 0) return std::shared_ptr<const PreparedPart>(std::move(part));
  FRINGE_ASSIGN_OR_RETURN(
      part->x, AxisPairs::Prepare(part->f.a, z, lambda, walk_span[0], walk_span[1], count, sensor.x,
                                  options, options.max_bytes));
  const double x_kept = sizeof(Complex) * RowsOf(part->x) * pairs;
  FRINGE_ASSIGN_OR_RETURN(
      part->y, AxisPairs::Prepare(part->f.b, z, lambda, walk_span[2], walk_span[3], count, sensor.y,
                                  options, options.max_bytes - x_kept));
  const double y_peak = part->y.by_slices()
                            ? PairSlicesBytes(f.b.front().grid, rank, lambda * z, walk_span[2],
                                              walk_span[3], sensor.y)
                            : sizeof(Complex) * static_cast<double>(pairs) * sensor.y.n;
  part->kept = x_kept + sizeof(Complex) * RowsOf(part->y) * pairs;
  part->peak = std::max(part->peak, x_kept + y_peak);
  for (int r = 0; r < rank; ++r) {
    for (int s = r; s < rank; ++s) {
      const auto ur = static_cast<std::size_t>(r), us = static_cast<std::size_t>(s);
      part->c.push_back(f.lr.sigma[ur] * f.lr.sigma[us] * (r == s ? 1.0 : 2.0));
    }
  }
  return std::shared_ptr<const PreparedPart>(std::move(part));
}

// The walks' extent: x's lowest and highest, then y's.
std::array<double, 4> SpanOf(const std::vector<Walk>& walks) {
  std::array<double, 4> span = {walks.front().x, walks.front().x, walks.front().y, walks.front().y};
  for (const Walk& w : walks) {
    span = {std::min(span[0], w.x), std::max(span[1], w.x), std::min(span[2], w.y),
            std::max(span[3], w.y)};
  }
  return span;
}

// A prepared part's key in the store: everything PreparePart depends on.
std::string PartKey(const SourceDesc& field, double sine_x, double sine_y, double lambda, double z,
                    const Grid2D& sensor, const std::array<double, 4>& span, int count,
                    const SeparableRenderOptions& options) {
  std::string key = "lowrank/2|";  // (bump with PreparedPart or its bytes)
  key += options.store_key;
  key += '|';
  key += CanonicalSource(field);
  for (double v : {sine_x, sine_y, lambda, z, sensor.x.first(), sensor.x.pitch, sensor.y.first(),
                   sensor.y.pitch, span[0], span[1], span[2], span[3], options.tolerance,
                   options.sampling_factor, options.max_bytes, options.chirp}) {
    key += '|';
    key += CanonicalNumber(v);
  }
  for (int v : {sensor.x.n, sensor.y.n, count, options.max_rank, options.max_samples,
                options.slices ? 1 : 0, options.conjugate ? 1 : 0}) {
    key += '|';
    key += std::to_string(v);
  }
  return key;
}

// PreparePart through the options' store (when it has one and a key): a
// scene rendered before finds its parts there.
StatusOr<std::shared_ptr<const PreparedPart>> FindOrPreparePart(
    const Transmittance& t, const SourceDesc& field, double sine_x, double sine_y, double lambda,
    double z, const Grid2D& sensor, const std::vector<Walk>& walks,
    const SeparableRenderOptions& options, SeparableRender* out) {
  const std::array<double, 4> span = SpanOf(walks);
  const int count = static_cast<int>(walks.size());
  auto prepare = [&] {
    return PreparePart(t, field, sine_x, sine_y, lambda, z, sensor, span, count, options);
  };
  if (options.store == nullptr || options.store_key.empty()) return prepare();
  const std::string key = PartKey(field, sine_x, sine_y, lambda, z, sensor, span, count, options);
  FRINGE_ASSIGN_OR_RETURN(
      auto found, GetOrComputeAs<PreparedPart>(options.store, key, prepare,
                                               [](const PreparedPart& p) { return p.Bytes(); }));
  out->store_uses.push_back(found.second);
  return std::move(found.first);
}

// What summing a prepared part's `count` walks costs (flops, bytes), each
// way: the frequency-domain sum's product is rows_x x rows_y x 2 pairs
// complex, each walk's pixels x pairs real twice and a chirp-z per pair per
// axis. (A 3 mm sensor 128 px wide, 300 rows, rank 64: the walk's way is 3x
// less; an extended source's 40 points make the spectral sum 5x less.)
// Each sum's own temporaries: the spectral one both axes' pair spectra
// twice over, the 2D spectrum, the walks' phases and the two chirp-z
// passes; each walk's the pairs at the pixels, complex and as real parts.
struct SumCost {
  double spectral = 0, walked = 0, spectral_bytes = 0, walked_bytes = 0;
};
SumCost CostOfSum(const PreparedPart& part, int count, const Grid2D& sensor) {
  const int rank = part.f.lr.rank();
  const double pairs = 0.5 * rank * (rank + 1);
  const double rx = RowsOf(part.x), ry = RowsOf(part.y);
  auto chirp = [](double n) { return 6 * n * std::log2(n); };
  const double nx = sensor.x.n, ny = sensor.y.n, parts = count;
  SumCost c;
  c.spectral = 8 * rx * ry * pairs + (count > 1 ? 4 * rx * ry * parts : 0) + chirp(rx + nx) * ry +
               chirp(ry + ny) * nx;
  c.walked = parts * pairs * (2.0 * nx * ny + chirp(rx + nx) + chirp(ry + ny));
  c.spectral_bytes = sizeof(Complex) * (4.0 * (rx + ry) * pairs + 2 * rx * ry + parts * (rx + ry) +
                                        nx * ry + nx * ny);
  c.walked_bytes = sizeof(Complex) * 2.0 * pairs * (nx + ny);
  return c;
}

// The intensity of `walks` (the part's projections along both axes,
// combined pair by pair, weighed) added to out->intensity:
//   I(x, y) += w sum_{r <= s} c_rs Re(P_x,rs(x) P_y,rs(y)),
// per walk two real matrix products (pixels x pairs by pairs x pixels), or
// for all walks at once in the frequency domain (SumSpectra2D).
Status SumWalks(const PreparedPart& part, const std::vector<Walk>& walks, const Grid2D& sensor,
                const SeparableRenderOptions& options, SeparableRender* out) {
  const Factored& f = part.f;
  const int rank = f.lr.rank(), pairs = rank * (rank + 1) / 2;
  out->bytes = std::max(out->bytes, part.peak);
  if (rank == 0) {  // no light leaves the grating (an opaque one): a dark sensor
    out->intensity.resize(static_cast<std::size_t>(sensor.size()), 0.0);
    return OkStatus();
  }
  const AxisPairs &along_x = part.x, &along_y = part.y;
  out->by_slices = out->by_slices && along_x.by_slices() && along_y.by_slices();
  const double kept = part.kept;
  const std::vector<double>& c = part.c;
  const int count = static_cast<int>(walks.size());
  const SumCost cost = CostOfSum(part, count, sensor);
  const double spectral = cost.spectral, walked = cost.walked;
  const double spectral_bytes = cost.spectral_bytes, walked_bytes = cost.walked_bytes;
  const bool spectral_fits = kept + spectral_bytes <= options.max_bytes;
  if (!spectral_fits && kept + walked_bytes > options.max_bytes) {
    return ResourceExhaustedError(
        "summing the low-rank field's " + std::to_string(pairs) + " pairs on " +
        std::to_string(sensor.x.n) + " x " + std::to_string(sensor.y.n) + " pixels needs " +
        FormatNumber(kept + walked_bytes, 2) + " bytes, over the limit of " +
        FormatNumber(options.max_bytes) + " (max-wdf-bytes)");
  }
  const bool by_spectra =
      along_x.by_slices() && along_y.by_slices() && spectral <= walked && spectral_fits;
  out->bytes = std::max(out->bytes, kept + (by_spectra ? spectral_bytes : walked_bytes));
  if (by_spectra) {
    FRINGE_RETURN_IF_ERROR(CheckCancelled(options));
    SumSpectra2D(*along_x.slices(), *along_y.slices(), c, walks, options.threads, &out->intensity);
    out->terms += pairs * count;
    return OkStatus();
  }
  out->intensity.resize(static_cast<std::size_t>(sensor.size()), 0.0);
  Eigen::Map<Eigen::MatrixXd> image(out->intensity.data(), sensor.x.n, sensor.y.n);  // (ix, iy)
  Eigen::MatrixXd xr(sensor.x.n, pairs), xi(sensor.x.n, pairs), yr(sensor.y.n, pairs),
      yi(sensor.y.n, pairs);
  for (const Walk& w : walks) {
    FRINGE_RETURN_IF_ERROR(CheckCancelled(options));
    FRINGE_ASSIGN_OR_RETURN(const std::vector<Field1D> px,
                            along_x.Project(f.a, w.x, options.threads, &out->warnings));
    FRINGE_ASSIGN_OR_RETURN(const std::vector<Field1D> py,
                            along_y.Project(f.b, w.y, options.threads, &out->warnings));
    for (int p = 0; p < pairs; ++p) {
      const double cw = c[static_cast<std::size_t>(p)] * w.weight;
      for (int ix = 0; ix < sensor.x.n; ++ix) {
        xr(ix, p) = cw * px[static_cast<std::size_t>(p)][ix].real();
        xi(ix, p) = cw * px[static_cast<std::size_t>(p)][ix].imag();
      }
      for (int iy = 0; iy < sensor.y.n; ++iy) {
        yr(iy, p) = py[static_cast<std::size_t>(p)][iy].real();
        yi(iy, p) = py[static_cast<std::size_t>(p)][iy].imag();
      }
    }
    image.noalias() += xr * yr.transpose();
    image.noalias() -= xi * yi.transpose();
    out->terms += pairs;
  }
  return OkStatus();
}

// A part prepared (or found) and its walks summed.
Status RenderPart(const Transmittance& t, const SourceDesc& field, double sine_x, double sine_y,
                  double lambda, double z, const Grid2D& sensor, const std::vector<Walk>& walks,
                  const SeparableRenderOptions& options, SeparableRender* out) {
  FRINGE_ASSIGN_OR_RETURN(
      const std::shared_ptr<const PreparedPart> part,
      FindOrPreparePart(t, field, sine_x, sine_y, lambda, z, sensor, walks, options, out));
  out->grating_grid = part->f.grid;
  out->rank = std::max(out->rank, part->f.lr.rank());
  out->truncation_error = std::max(out->truncation_error, part->f.lr.truncation_error);
  return SumWalks(*part, walks, sensor, options, out);
}

// Where an extended source's points (PointSource parts at one distance d)
// may share one factoring: the centre's spherical wave times a plane wave
// tilted to (-xs / d, -ys / d) for the point at (xs, ys). Paraxially that is
// exact (the quadratic terms cancel); what is left is the quartic term,
// k |rho_k^4 - rho_s^4 - rho^4| / (8 d^3) <= k (4 A^3 S + 6 A^2 S^2 +
// 4 A S^3) / (8 d^3) in phase (A the grating's half-diagonal, S the source's
// radius), and the amplitude's r0 / r, within A S / d^2. The field's
// relative error, at most their sum.
double SharedTiltError(const Transmittance& t, const ExtendedSource& e, double lambda) {
  const double a = std::hypot(t.HalfWidthX(), t.HalfWidthY()), s = 0.5 * e.diameter, d = e.distance,
               k = 2 * std::numbers::pi / lambda;
  return k * (4 * a * a * a * s + 6 * a * a * s * s + 4 * a * s * s * s) / (8 * d * d * d) +
         a * s / (d * d);
}

// The coherent parts RenderSeparable renders: each a field to factor (a
// plane wave's tilts per axis, else the source's spread of directions) and
// its walks. An extended source: its points (SampleSource's rule over the
// grating's lags) as walks of one factoring where the shared tilt's error
// allows, else one part each.
struct PlannedPart {
  SourceDesc field;
  double sine_x = 0, sine_y = 0;
  std::vector<Walk> walks;
};
struct PartsPlan {
  SampledSource sampled;
  std::vector<PlannedPart> parts;
  double shared_tilt_error = 0;  // intensity
};
StatusOr<PartsPlan> PlanParts(const Transmittance& t, const SourceDesc& source, double lambda,
                              double z, const SeparableRenderOptions& options) {
  if (!std::isfinite(z) || z <= 0)
    return InvalidArgumentError("distance must be > 0, got " + FormatNumber(z));
  if (!std::isfinite(lambda) || lambda <= 0) {
    return InvalidArgumentError("wavelength must be > 0, got " + FormatNumber(lambda));
  }
  PartsPlan plan;
  FRINGE_ASSIGN_OR_RETURN(
      plan.sampled, SampleSource(source, {.dimensions = 2,
                                          .wavelength = lambda,
                                          .max_lag = 2 * std::hypot(t.HalfWidthX(), t.HalfWidthY()),
                                          .tolerance = kSourceShare * options.source_tolerance,
                                          .max_points = options.max_source_points}));
  const double diagonal = std::hypot(t.HalfWidthX(), t.HalfWidthY());
  const auto* ext = std::get_if<ExtendedSource>(&source);
  const double shared_error = ext != nullptr ? SharedTiltError(t, *ext, lambda) : HUGE_VAL;
  // A conjugated field's tilts are reversed, and so are their walks.
  const double flip = options.conjugate ? -1.0 : 1.0;
  if (const auto* plane = std::get_if<PlaneWave>(&source)) {
    // A plane wave's tilt walks the projections off (a phase per frequency).
    const double sx = flip * std::sin(plane->angle_x), sy = flip * std::sin(plane->angle_y);
    plan.parts.push_back({source, sx, sy, {{z * sx, z * sy, 1.0}}});
  } else if (ext != nullptr && shared_error <= 0.5 * kSourceShare * options.source_tolerance) {
    // Every point of the disk as a walk of one factoring (the centre's
    // wave): one SVD and one preparation of the slices for all of them.
    const double spread = IncidentDirectionSine(source, lambda, diagonal);
    PlannedPart part{PointSource{0, 0, ext->distance}, spread, spread, {}};
    for (const CoherentSource& point : plan.sampled.parts) {
      const auto& p = std::get<PointSource>(point.source);
      part.walks.push_back(
          {-flip * z * p.x / p.distance, -flip * z * p.y / p.distance, point.weight});
    }
    plan.parts.push_back(std::move(part));
    plan.shared_tilt_error = 2 * shared_error;  // twice, in intensity
  } else {
    // Each coherent part its own factoring.
    for (const CoherentSource& point : plan.sampled.parts) {
      const double spread = IncidentDirectionSine(point.source, lambda, diagonal);
      plan.parts.push_back({point.source, spread, spread, {{0, 0, point.weight}}});
    }
  }
  return plan;
}

}  // namespace

StatusOr<SeparablePlan> PlanSeparable(const Transmittance& t, const SourceDesc& source,
                                      double lambda, double z, const Grid2D& sensor,
                                      const SeparableRenderOptions& options) {
  FRINGE_ASSIGN_OR_RETURN(const PartsPlan plan, PlanParts(t, source, lambda, z, options));
  SeparablePlan out;
  out.parts = static_cast<int>(plan.parts.size());
  out.points = static_cast<int>(plan.sampled.parts.size());
  out.source_error = plan.sampled.error;
  out.shared_tilt_error = plan.shared_tilt_error;
  for (const PlannedPart& p : plan.parts) {
    FRINGE_ASSIGN_OR_RETURN(const Grid2D grid,
                            FactorGrid(t, p.sine_x, p.sine_y, lambda, z, sensor, options));
    FRINGE_ASSIGN_OR_RETURN(const double bytes, FactoringBytes(grid, options));
    if (out.grid.size() == 0) out.grid = grid;
    out.bytes = std::max(out.bytes, bytes);
    out.making_work += MakingWork(grid, options);
  }
  return out;
}

StatusOr<SeparableForecast> ForecastSeparable(const Transmittance& t, const SourceDesc& source,
                                              double lambda, double z, const Grid2D& sensor,
                                              bool prepare, const SeparableRenderOptions& options,
                                              double max_prepare_work, bool peek) {
  FRINGE_ASSIGN_OR_RETURN(const PartsPlan plan, PlanParts(t, source, lambda, z, options));
  SeparableForecast out;
  out.parts = static_cast<int>(plan.parts.size());
  out.points = static_cast<int>(plan.sampled.parts.size());
  out.prepared = options.store != nullptr && !options.store_key.empty();
  for (const PlannedPart& p : plan.parts) {
    if (!out.prepared) break;
    FRINGE_RETURN_IF_ERROR(CheckCancelled(options));
    SeparableRender scratch;
    // Held already? (Found, it is a memory hit; not, nothing is made, or
    // with `prepare` it is made unless that alone is priced over
    // max_prepare_work: near an image an extended source's part had taken
    // 21 s to prepare for AUTO to then take FRESNEL.)
    const std::string key = PartKey(p.field, p.sine_x, p.sine_y, lambda, z, sensor, SpanOf(p.walks),
                                    static_cast<int>(p.walks.size()), options);
    if (peek) {
      out.prepared = options.store->Holds(key);
      if (!out.prepared) break;
      continue;
    }
    if (!options.store->Holds(key)) {
      if (!prepare) {
        out.prepared = false;
        break;
      }
      const StatusOr<Grid2D> grid = FactorGrid(t, p.sine_x, p.sine_y, lambda, z, sensor, options);
      if (!grid.ok() || MakingWork(*grid, options) > max_prepare_work) {
        out.prepared = false;
        break;
      }
    }
    FRINGE_ASSIGN_OR_RETURN(const std::shared_ptr<const PreparedPart> part,
                            FindOrPreparePart(t, p.field, p.sine_x, p.sine_y, lambda, z, sensor,
                                              p.walks, options, &scratch));
    out.store_uses.insert(out.store_uses.end(), scratch.store_uses.begin(),
                          scratch.store_uses.end());
    if (part->f.lr.rank() > 0 && (!part->x.by_slices() || !part->y.by_slices())) {
      out.prepared = false;  // sheared pairs: their sum is not priced
      break;
    }
    const SumCost cost = CostOfSum(*part, static_cast<int>(p.walks.size()), sensor);
    out.sum_work += std::min(cost.spectral, cost.walked);
    out.prepare_work += MakingWork(part->f.grid, options);
    out.rank = std::max(out.rank, part->f.lr.rank());
  }
  return out;
}

StatusOr<SeparableRender> RenderSeparable(const Transmittance& t, const SourceDesc& source,
                                          double lambda, double z, const Grid2D& sensor,
                                          const SeparableRenderOptions& options) {
  FRINGE_ASSIGN_OR_RETURN(const PartsPlan plan, PlanParts(t, source, lambda, z, options));
  SeparableRender out;
  out.by_slices = true;
  out.source_error = plan.sampled.error;
  out.source_parts = static_cast<int>(plan.sampled.parts.size());
  out.shared_tilt_error = plan.shared_tilt_error;
  for (const PlannedPart& p : plan.parts) {
    FRINGE_RETURN_IF_ERROR(CheckCancelled(options));
    FRINGE_RETURN_IF_ERROR(
        RenderPart(t, p.field, p.sine_x, p.sine_y, lambda, z, sensor, p.walks, options, &out));
  }
  out.most_negative = MostNegative(out.intensity);
  WarnIfNegative(out.most_negative,
                 "the low-rank or sampled WDF is incomplete; tighten the tolerance", &out.warnings);
  return out;
}

}  // namespace fringe
