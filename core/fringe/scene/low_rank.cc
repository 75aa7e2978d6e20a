#include "fringe/scene/low_rank.h"

#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <random>

namespace fringe {
namespace {

double Normalise(Field1D& f) {
  double s = 0;
  for (const Complex& v : f.values) s += std::norm(v);
  const double norm = std::sqrt(s);
  if (norm > 0) {
    for (Complex& v : f.values) v /= norm;
  }
  return norm;
}

}  // namespace

Field2D LowRankField2D::ToField() const {
  Field2D t(grid);
  for (int r = 0; r < rank(); ++r) {
    for (int iy = 0; iy < grid.y.n; ++iy) {
      const Complex by = sigma[static_cast<std::size_t>(r)] * b[static_cast<std::size_t>(r)][iy];
      for (int ix = 0; ix < grid.x.n; ++ix) t.at(ix, iy) += a[static_cast<std::size_t>(r)][ix] * by;
    }
  }
  return t;
}

LowRankField2D SeparableProduct(const Field1D& a, const Field1D& b) {
  LowRankField2D out;
  out.grid = Grid2D{a.grid, b.grid};
  Field1D na = a, nb = b;
  const double s = Normalise(na) * Normalise(nb);
  if (s > 0) {
    out.sigma.push_back(s);
    out.a.push_back(std::move(na));
    out.b.push_back(std::move(nb));
  }
  return out;
}

namespace {

// The factors of m = U S V^H kept: the fewest leading terms whose tail
// energy, with what the basis `q` (m's range, or the identity) leaves out,
// is within tolerance, and at most max_rank. `outside`: |m - q q^H m|^2.
LowRankField2D Truncate(const Grid2D& grid, const Eigen::MatrixXcd& u, const Eigen::VectorXd& s,
                        const Eigen::MatrixXcd& v, double total, double outside,
                        double relative_tolerance, int max_rank) {
  const double allowed = relative_tolerance * relative_tolerance * total;
  int keep = static_cast<int>(s.size());
  double tail = outside;
  while (keep > 0 && tail + s(keep - 1) * s(keep - 1) <= allowed) {
    tail += s(keep - 1) * s(keep - 1);
    --keep;
  }
  while (keep > max_rank) {
    --keep;
    tail += s(keep) * s(keep);
  }
  LowRankField2D out;
  out.grid = grid;
  out.truncation_error = total > 0 ? std::sqrt(std::max(0.0, tail) / total) : 0.0;
  for (int r = 0; r < keep; ++r) {
    if (!(s(r) > 0)) break;
    Field1D a(grid.x), b(grid.y);
    for (int ix = 0; ix < grid.x.n; ++ix) a[ix] = u(ix, r);
    for (int iy = 0; iy < grid.y.n; ++iy) b[iy] = std::conj(v(iy, r));
    out.sigma.push_back(s(r));
    out.a.push_back(std::move(a));
    out.b.push_back(std::move(b));
  }
  return out;
}

// An orthonormal basis of the columns of y (thin QR).
Eigen::MatrixXcd Orthonormal(const Eigen::MatrixXcd& y) {
  const Eigen::HouseholderQR<Eigen::MatrixXcd> qr(y);
  return qr.householderQ() * Eigen::MatrixXcd::Identity(y.rows(), y.cols());
}

}  // namespace

LowRankField2D LowRankApproximation(const Field2D& t, double relative_tolerance, int max_rank) {
  const int nx = t.grid.x.n, ny = t.grid.y.n;
  Eigen::MatrixXcd m(nx, ny);
  for (int iy = 0; iy < ny; ++iy) {
    for (int ix = 0; ix < nx; ++ix) m(ix, iy) = t.at(ix, iy);
  }
  const double total = m.squaredNorm();
  // A randomized range finder (Halko, Martinsson and Tropp 2011, with two
  // power iterations) where the rank is far below the grid: a sketch of 8 + 8
  // columns, then one of max_rank + 8, each one's tail computed exactly
  // (|m - q q^H m|^2 = |m|^2 - |q^H m|^2), so what it reports is what it
  // returns; the full SVD only where neither fits a quarter of the grid. A
  // full SVD of a 392^2 disk under the rotating beam (rank 5) had spent 90 %
  // of its render on U and V (465 -> 60 ms); a 0.6 mm disk on 500^2 at the
  // rank limit, half of its. (Doubling the sketch cost more than it saved at
  // the ranks of 20-64 a disk has.)
  const int smaller = std::min(nx, ny);
  constexpr int kOversample = 8;
  std::mt19937 random(12345);
  std::normal_distribution<double> normal;
  for (const int k : {8, max_rank}) {
    if (k < 1 || k + kOversample > smaller / 4) continue;
    Eigen::MatrixXcd omega(ny, k + kOversample);
    for (Eigen::Index c = 0; c < omega.cols(); ++c)
      for (Eigen::Index r = 0; r < omega.rows(); ++r)
        omega(r, c) = Complex(normal(random), normal(random));
    Eigen::MatrixXcd q = Orthonormal(m * omega);
    for (int power = 0; power < 2; ++power) q = Orthonormal(m * Orthonormal(m.adjoint() * q));
    const Eigen::MatrixXcd b = q.adjoint() * m;  // (k + 8) x ny
    const double outside = std::max(0.0, total - b.squaredNorm());
    const Eigen::BDCSVD<Eigen::MatrixXcd> small(b, Eigen::ComputeThinU | Eigen::ComputeThinV);
    const Eigen::VectorXd& s = small.singularValues();
    // Done where the sketch's first k directions meet the tolerance, or the
    // rank limit binds there.
    double captured = 0;
    for (int r = 0; r < k && r < s.size(); ++r) captured += s(r) * s(r);
    if (total - captured <= relative_tolerance * relative_tolerance * total || k >= max_rank) {
      return Truncate(t.grid, q * small.matrixU(), s, small.matrixV(), total, outside,
                      relative_tolerance, std::min(max_rank, k));
    }
  }
  const Eigen::BDCSVD<Eigen::MatrixXcd> svd(m, Eigen::ComputeThinU | Eigen::ComputeThinV);
  return Truncate(t.grid, svd.matrixU(), svd.singularValues(), svd.matrixV(), total, 0,
                  relative_tolerance, max_rank);
}

}  // namespace fringe
