#include "fringe/scene/transmittance.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "fringe/base/format.h"
#include "fringe/scene/cell_average.h"
#include "fringe/scene/disk_area.h"
#include "fringe/scene/profile.h"

namespace fringe {
namespace {

constexpr double kMaxLength = 10.0;  // m: anything larger is a unit mistake

Status RequireLength(double v, const std::string& field, bool allow_zero = false) {
  if (!std::isfinite(v) || v < 0 || (v == 0 && !allow_zero) || v > kMaxLength) {
    return InvalidArgumentError(field + " must be " + (allow_zero ? ">= 0" : "> 0") + " and <= " +
                                FormatNumber(kMaxLength) + " m, got " + FormatNumber(v));
  }
  return OkStatus();
}

// lo <= v <= hi, finite.
Status RequireRange(double v, double lo, double hi, const std::string& field, const char* unit) {
  if (!std::isfinite(v) || v < lo || v > hi) {
    return InvalidArgumentError(field + " must be in [" + FormatNumber(lo) + ", " +
                                FormatNumber(hi) + "]" + unit + ", got " + FormatNumber(v));
  }
  return OkStatus();
}

Status RequireFraction(double v, const std::string& field) {
  if (!std::isfinite(v) || v <= 0 || v > 1) {
    return InvalidArgumentError(field + " must be in (0, 1], got " + FormatNumber(v));
  }
  return OkStatus();
}

// ---------------------------------------------------------------- separable

class SeparableTransmittance final : public Transmittance {
 public:
  SeparableTransmittance(std::string name, std::unique_ptr<Profile1D> x,
                         std::unique_ptr<Profile1D> y, double smallest, double period_x)
      : name_(std::move(name)),
        x_(std::move(x)),
        y_(std::move(y)),
        smallest_(smallest),
        period_x_(period_x) {}

  Field2D Sample(const Grid2D& grid, double wavelength) const override {
    const Field1D a = SampleProfile(*x_, grid.x, wavelength);
    const Field1D b = SampleProfile(*y_, grid.y, wavelength);
    Field2D t(grid);
    for (int iy = 0; iy < grid.y.n; ++iy) {
      for (int ix = 0; ix < grid.x.n; ++ix) t.at(ix, iy) = a[ix] * b[iy];
    }
    return t;
  }
  bool IsSeparable() const override { return true; }
  const Profile1D& XProfile() const override { return *x_; }
  const Profile1D& YProfile() const override { return *y_; }
  LowRankField2D SampleLowRank(const Grid2D& grid, double wavelength, double, int) const override {
    return SeparableProduct(SampleProfile(*x_, grid.x, wavelength),
                            SampleProfile(*y_, grid.y, wavelength));
  }
  double HalfWidthX() const override { return x_->HalfWidth(); }
  double HalfWidthY() const override { return y_->HalfWidth(); }
  bool DependsOnWavelength() const override {
    return x_->DependsOnWavelength() || y_->DependsOnWavelength();
  }
  double PeriodX() const override { return period_x_; }
  double SmallestFeature() const override { return smallest_; }
  std::string KindName() const override { return name_; }

 private:
  std::string name_;
  std::unique_ptr<Profile1D> x_, y_;
  double smallest_, period_x_;
};

std::unique_ptr<Profile1D> Open() { return MakeIntervalsProfile({{-kUnbounded, kUnbounded}}); }
std::unique_ptr<Profile1D> Centred(double width) {
  return width > 0 ? MakeIntervalsProfile({{-0.5 * width, 0.5 * width}}) : Open();
}
double HalfOrUnbounded(double width) { return width > 0 ? 0.5 * width : kUnbounded; }

// ---------------------------------------------------------------- disks

struct Disk {
  double cx, cy, r;
};

class DiskTransmittance final : public Transmittance {
 public:
  DiskTransmittance(std::string name, std::vector<Disk> disks)
      : name_(std::move(name)), disks_(std::move(disks)) {}

  Field2D Sample(const Grid2D& grid, double) const override {
    Field2D t(grid);
    const double px = grid.x.pitch, py = grid.y.pitch, cell = px * py;
    for (const Disk& d : disks_) {
      // Only cells that can touch the disk.
      const auto ix0 = std::max<std::int64_t>(0, grid.x.NearestIndex(d.cx - d.r) - 1);
      const auto ix1 = std::min<std::int64_t>(grid.x.n - 1, grid.x.NearestIndex(d.cx + d.r) + 1);
      const auto iy0 = std::max<std::int64_t>(0, grid.y.NearestIndex(d.cy - d.r) - 1);
      const auto iy1 = std::min<std::int64_t>(grid.y.n - 1, grid.y.NearestIndex(d.cy + d.r) + 1);
      for (auto iy = iy0; iy <= iy1; ++iy) {
        const double y = grid.y.at(static_cast<int>(iy));
        for (auto ix = ix0; ix <= ix1; ++ix) {
          const double x = grid.x.at(static_cast<int>(ix));
          t.at(static_cast<int>(ix), static_cast<int>(iy)) +=
              DiskRectOverlap(d.cx, d.cy, d.r, x - 0.5 * px, x + 0.5 * px, y - 0.5 * py,
                              y + 0.5 * py) /
              cell;
        }
      }
    }
    UndoCellAverage(&t);
    return t;
  }
  double HalfWidthX() const override {
    double h = 0;
    for (const Disk& d : disks_) h = std::max(h, std::abs(d.cx) + d.r);
    return h;
  }
  double HalfWidthY() const override {
    double h = 0;
    for (const Disk& d : disks_) h = std::max(h, std::abs(d.cy) + d.r);
    return h;
  }
  double SmallestFeature() const override { return 2 * disks_.front().r; }
  std::string KindName() const override { return name_; }

 private:
  std::string name_;
  std::vector<Disk> disks_;
};

// ---------------------------------------------------------------- cells

// Values on a centred grid of square cells (index j * nx + i, y up).
class CellTransmittance final : public Transmittance {
 public:
  CellTransmittance(std::string name, Grid2D cells, std::vector<Complex> values)
      : name_(std::move(name)), cells_(cells), values_(std::move(values)) {}

  Field2D Sample(const Grid2D& grid, double) const override {
    // t = Oy C Ox^T with sparse cell-overlap weights: each row of C is a
    // piecewise-constant profile along x; then each column along y.
    const int cx = cells_.x.n, cy = cells_.y.n;
    std::vector<Field1D> rows;  // per cell row j: the x-sampled row
    rows.reserve(static_cast<std::size_t>(cy));
    for (int j = 0; j < cy; ++j) {
      std::vector<Complex> row(values_.begin() + static_cast<std::ptrdiff_t>(j) * cx,
                               values_.begin() + static_cast<std::ptrdiff_t>(j + 1) * cx);
      rows.push_back(SampleProfile(*MakeCellsProfile(cells_.x, std::move(row)), grid.x, 0));
    }
    Field2D t(grid);
    std::vector<Complex> column(static_cast<std::size_t>(cy));
    for (int ix = 0; ix < grid.x.n; ++ix) {
      bool any = false;
      for (int j = 0; j < cy; ++j) {
        column[static_cast<std::size_t>(j)] = rows[static_cast<std::size_t>(j)][ix];
        any = any || column[static_cast<std::size_t>(j)] != Complex(0);
      }
      if (!any) continue;
      const Field1D sampled = SampleProfile(*MakeCellsProfile(cells_.y, column), grid.y, 0);
      for (int iy = 0; iy < grid.y.n; ++iy) t.at(ix, iy) = sampled[iy];
    }
    return t;
  }

  LowRankField2D SampleLowRank(const Grid2D& grid, double, double tolerance,
                               int max_rank) const override {
    // Factor the (small) cell matrix, then sample each factor's cells.
    Field2D c(cells_);
    std::copy(values_.begin(), values_.end(), c.values.begin());
    const LowRankField2D cell_rank = LowRankApproximation(c, tolerance, max_rank);
    LowRankField2D out;
    out.grid = grid;
    out.truncation_error = cell_rank.truncation_error;
    for (int r = 0; r < cell_rank.rank(); ++r) {
      const auto ur = static_cast<std::size_t>(r);
      const auto& ca = cell_rank.a[ur].values;
      const auto& cb = cell_rank.b[ur].values;
      LowRankField2D term = SeparableProduct(
          SampleProfile(*MakeCellsProfile(cells_.x, {ca.begin(), ca.end()}), grid.x, 0),
          SampleProfile(*MakeCellsProfile(cells_.y, {cb.begin(), cb.end()}), grid.y, 0));
      if (term.rank() == 0) continue;
      out.sigma.push_back(cell_rank.sigma[ur] * term.sigma[0]);
      out.a.push_back(std::move(term.a[0]));
      out.b.push_back(std::move(term.b[0]));
    }
    return out;
  }
  double HalfWidthX() const override { return 0.5 * cells_.x.extent(); }
  double HalfWidthY() const override { return 0.5 * cells_.y.extent(); }
  double SmallestFeature() const override { return std::min(cells_.x.pitch, cells_.y.pitch); }
  std::string KindName() const override { return name_; }

 private:
  std::string name_;
  Grid2D cells_;
  std::vector<Complex> values_;
};

// ---------------------------------------------------------------- builders

bool IsPrime(int p) {
  if (p < 2) return false;
  for (int d = 2; d * d <= p; ++d) {
    if (p % d == 0) return false;
  }
  return true;
}

// Modified uniformly redundant array (Gottesman & Fenimore 1989), p x p.
std::vector<Complex> MuraCells(int p) {
  std::vector<int> c(static_cast<std::size_t>(p), -1);
  for (int k = 1; k < p; ++k) c[static_cast<std::size_t>((static_cast<long>(k) * k) % p)] = 1;
  std::vector<Complex> a(static_cast<std::size_t>(p) * p, 0.0);
  for (int j = 0; j < p; ++j) {
    for (int i = 0; i < p; ++i) {
      double v;
      if (i == 0) {
        v = 0;
      } else if (j == 0) {
        v = 1;
      } else {
        v = c[static_cast<std::size_t>(i)] * c[static_cast<std::size_t>(j)] == 1 ? 1 : 0;
      }
      a[static_cast<std::size_t>(j) * p + i] = v;
    }
  }
  return a;
}

std::vector<Complex> RandomCells(int n, double fill, std::uint64_t seed) {
  std::mt19937_64 rng(seed);  // specified exactly by the standard: portable
  std::vector<Complex> a(static_cast<std::size_t>(n) * n);
  for (Complex& v : a) {
    const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53;  // [0, 1)
    v = u < fill ? 1.0 : 0.0;
  }
  return a;
}

Grid2D CentredCells(int nx, int ny, double pitch) {
  return Grid2D{Grid1D::Symmetric(nx, pitch), Grid1D::Symmetric(ny, pitch)};
}

// A binary grating's narrower strip (open or closed), or half a period.
double SmallestPeriodicFeature(double period, double duty, bool binary) {
  if (!binary) return 0.5 * period;
  return duty < 1 ? period * std::min(duty, 1 - duty) : period;
}

using Result = StatusOr<std::unique_ptr<Transmittance>>;

Result Build(const RectAperture& g) {
  FRINGE_RETURN_IF_ERROR(RequireLength(g.width, "grating.rectAperture.width"));
  FRINGE_RETURN_IF_ERROR(RequireLength(g.height, "grating.rectAperture.height"));
  return std::unique_ptr<Transmittance>(new SeparableTransmittance(
      "rectAperture", Centred(g.width), Centred(g.height), std::min(g.width, g.height), 0));
}

Result Build(const Slit& g) {
  FRINGE_RETURN_IF_ERROR(RequireLength(g.width, "grating.slit.width"));
  return std::unique_ptr<Transmittance>(
      new SeparableTransmittance("slit", Centred(g.width), Open(), g.width, 0));
}

Result Build(const DoubleSlit& g) {
  FRINGE_RETURN_IF_ERROR(RequireLength(g.width, "grating.doubleSlit.width"));
  FRINGE_RETURN_IF_ERROR(RequireLength(g.separation, "grating.doubleSlit.separation"));
  if (g.separation <= g.width) {
    return InvalidArgumentError("grating.doubleSlit.separation must exceed width (" +
                                FormatNumber(g.width) + " m) so the slits do not overlap, got " +
                                FormatNumber(g.separation));
  }
  const double s = 0.5 * g.separation, h = 0.5 * g.width;
  return std::unique_ptr<Transmittance>(new SeparableTransmittance(
      "doubleSlit", MakeIntervalsProfile({{-s - h, -s + h}, {s - h, s + h}}), Open(),
      std::min(g.width, g.separation - g.width), 0));
}

Result Build(const CircularAperture& g) {
  FRINGE_RETURN_IF_ERROR(RequireLength(g.diameter, "grating.circularAperture.diameter"));
  return std::unique_ptr<Transmittance>(
      new DiskTransmittance("circularAperture", {{0, 0, 0.5 * g.diameter}}));
}

Result Build(const Pinholes& g) {
  FRINGE_RETURN_IF_ERROR(RequireLength(g.diameter, "grating.pinholes.diameter"));
  if (g.centers.empty() || g.centers.size() > 4096) {
    return InvalidArgumentError("grating.pinholes.centers must hold 1..4096 points, got " +
                                std::to_string(g.centers.size()));
  }
  std::vector<Disk> disks;
  for (std::size_t i = 0; i < g.centers.size(); ++i) {
    const Point2& c = g.centers[i];
    if (!std::isfinite(c.x) || !std::isfinite(c.y) || std::abs(c.x) > kMaxLength ||
        std::abs(c.y) > kMaxLength) {
      return InvalidArgumentError("grating.pinholes.centers[" + std::to_string(i) +
                                  "] must be finite and within " + FormatNumber(kMaxLength) + " m");
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (std::hypot(c.x - g.centers[j].x, c.y - g.centers[j].y) < g.diameter) {
        return InvalidArgumentError("grating.pinholes.centers[" + std::to_string(j) + "] and [" +
                                    std::to_string(i) + "] overlap: centres must be at least " +
                                    "diameter (" + FormatNumber(g.diameter) + " m) apart");
      }
    }
    disks.push_back({c.x, c.y, 0.5 * g.diameter});
  }
  return std::unique_ptr<Transmittance>(new DiskTransmittance("pinholes", std::move(disks)));
}

Status CheckPatch(double width, double height, const std::string& kind) {
  FRINGE_RETURN_IF_ERROR(RequireLength(width, "grating." + kind + ".width", true));
  return RequireLength(height, "grating." + kind + ".height", true);
}

// Builds the separable form of a periodic grating from its 1D profile maker.
template <typename Desc, typename MakeProfile>
Result BuildPeriodic(const Desc& g, const std::string& kind, bool binary, MakeProfile make) {
  const double smallest = SmallestPeriodicFeature(g.period, g.duty_cycle, binary);
  const double hx = HalfOrUnbounded(g.width), hy = HalfOrUnbounded(g.height);
  std::unique_ptr<Profile1D> x, y;
  switch (g.orientation) {
    case Orientation::kX:
      x = make(hx);
      y = Centred(g.height);
      break;
    case Orientation::kY:
      x = Centred(g.width);
      y = make(hy);
      break;
    case Orientation::kXY:
      x = make(hx);
      y = make(hy);
      break;
  }
  const double period_x = g.orientation == Orientation::kY ? 0.0 : g.period;
  return std::unique_ptr<Transmittance>(
      new SeparableTransmittance(kind, std::move(x), std::move(y), smallest, period_x));
}

Result Build(const AmplitudeGrating& g) {
  FRINGE_RETURN_IF_ERROR(RequireLength(g.period, "grating.amplitudeGrating.period"));
  FRINGE_RETURN_IF_ERROR(RequireFraction(g.duty_cycle, "grating.amplitudeGrating.dutyCycle"));
  FRINGE_RETURN_IF_ERROR(CheckPatch(g.width, g.height, "amplitudeGrating"));
  return BuildPeriodic(g, "amplitudeGrating", g.profile == AmplitudeProfile::kBinary,
                       [&g](double half) { return MakeAmplitudeGratingProfile(g, half); });
}

Result Build(const PhaseGrating& g) {
  FRINGE_RETURN_IF_ERROR(RequireLength(g.period, "grating.phaseGrating.period"));
  FRINGE_RETURN_IF_ERROR(CheckPatch(g.width, g.height, "phaseGrating"));
  if (g.profile == PhaseProfile::kBinary) {
    FRINGE_RETURN_IF_ERROR(RequireFraction(g.duty_cycle, "grating.phaseGrating.dutyCycle"));
  }
  if (g.relief_depth > 0) {
    FRINGE_RETURN_IF_ERROR(RequireLength(g.relief_depth, "grating.phaseGrating.reliefDepth"));
    FRINGE_RETURN_IF_ERROR(
        RequireRange(g.refractive_index, 1, 5, "grating.phaseGrating.refractiveIndex", ""));
  } else {
    FRINGE_RETURN_IF_ERROR(RequireLength(g.relief_depth, "grating.phaseGrating.reliefDepth", true));
    FRINGE_RETURN_IF_ERROR(
        RequireRange(g.phase_depth, -1000, 1000, "grating.phaseGrating.phaseDepth", " rad"));
    if (g.phase_depth == 0) {
      return InvalidArgumentError("grating.phaseGrating needs reliefDepth > 0 or phaseDepth != 0");
    }
    FRINGE_RETURN_IF_ERROR(RequireRange(g.design_wavelength, 1e-9, 1e-3,
                                        "grating.phaseGrating.designWavelength", " m"));
  }
  return BuildPeriodic(g, "phaseGrating", g.profile == PhaseProfile::kBinary,
                       [&g](double half) { return MakePhaseGratingProfile(g, half); });
}

Result Build(const CodedAperture& g) {
  FRINGE_RETURN_IF_ERROR(RequireLength(g.cell_size, "grating.codedAperture.cellSize"));
  if (g.cells < 1 || g.cells > 4096) {
    return InvalidArgumentError("grating.codedAperture.cells must be 1..4096, got " +
                                std::to_string(g.cells));
  }
  std::vector<Complex> cells;
  if (g.pattern == CodedPattern::kMura) {
    if (!IsPrime(g.cells) || g.cells % 4 != 1) {
      return InvalidArgumentError(
          "grating.codedAperture.cells must be a prime of the form 4k+1 for MURA (5, 13, 17, 29, "
          "37, 41, ...), got " +
          std::to_string(g.cells));
    }
    cells = MuraCells(g.cells);
  } else {
    FRINGE_RETURN_IF_ERROR(RequireFraction(g.fill_factor, "grating.codedAperture.fillFactor"));
    cells = RandomCells(g.cells, g.fill_factor, g.seed);
  }
  return std::unique_ptr<Transmittance>(new CellTransmittance(
      "codedAperture", CentredCells(g.cells, g.cells, g.cell_size), std::move(cells)));
}

Result Build(const ImageMask& g) {
  FRINGE_RETURN_IF_ERROR(RequireLength(g.pixel_pitch, "grating.image.pixelPitch"));
  if (g.width < 1 || g.height < 1 || g.width > 16384 || g.height > 16384) {
    return InvalidArgumentError("grating.image size must be 1..16384 pixels per side, got " +
                                std::to_string(g.width) + "x" + std::to_string(g.height));
  }
  const std::size_t n = static_cast<std::size_t>(g.width) * g.height;
  if (g.amplitude.empty() && g.phase.empty()) {
    return InvalidArgumentError("grating.image needs amplitude and/or phase");
  }
  if ((!g.amplitude.empty() && g.amplitude.size() != n) ||
      (!g.phase.empty() && g.phase.size() != n)) {
    return InvalidArgumentError(
        "grating.image amplitude/phase must hold width*height = " + std::to_string(n) + " values");
  }
  std::vector<Complex> cells(n);
  for (int row = 0; row < g.height; ++row) {
    const int j = g.height - 1 - row;  // row 0 is the top (+y)
    for (int i = 0; i < g.width; ++i) {
      const std::size_t src = static_cast<std::size_t>(row) * g.width + i;
      const double a = g.amplitude.empty() ? 1.0 : g.amplitude[src];
      const double p = g.phase.empty() ? 0.0 : g.phase[src];
      if (!(a >= 0 && a <= 1) || !(p >= 0 && p <= 1)) {
        return InvalidArgumentError("grating.image values must be in [0, 1] at pixel (" +
                                    std::to_string(i) + ", " + std::to_string(row) + ")");
      }
      cells[static_cast<std::size_t>(j) * g.width + i] = std::polar(a, 2 * std::numbers::pi * p);
    }
  }
  return std::unique_ptr<Transmittance>(new CellTransmittance(
      "image", CentredCells(g.width, g.height, g.pixel_pitch), std::move(cells)));
}

}  // namespace

bool Transmittance::IsOneDimensional() const { return IsSeparable() && YProfile().IsOpen(); }

const Profile1D& Transmittance::XProfile() const {
  assert(false && "XProfile() of a non-separable transmittance");
  std::abort();
}
const Profile1D& Transmittance::YProfile() const {
  assert(false && "YProfile() of a non-separable transmittance");
  std::abort();
}

LowRankField2D Transmittance::SampleLowRank(const Grid2D& grid, double wavelength, double tolerance,
                                            int max_rank) const {
  return LowRankApproximation(Sample(grid, wavelength), tolerance, max_rank);
}

StatusOr<std::unique_ptr<Transmittance>> MakeTransmittance(const GratingDesc& desc) {
  return std::visit([](const auto& g) { return Build(g); }, desc);
}

Field1D SampleX(const Transmittance& t, const Grid1D& x, double wavelength) {
  return SampleProfile(t.XProfile(), x, wavelength);
}

}  // namespace fringe
