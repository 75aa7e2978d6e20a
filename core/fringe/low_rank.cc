#include "fringe/low_rank.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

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

LowRankField2D LowRankApproximation(const Field2D& t, double relative_tolerance, int max_rank) {
  const int nx = t.grid.x.n, ny = t.grid.y.n;
  Eigen::MatrixXcd m(nx, ny);
  for (int iy = 0; iy < ny; ++iy) {
    for (int ix = 0; ix < nx; ++ix) m(ix, iy) = t.at(ix, iy);
  }
  Eigen::BDCSVD<Eigen::MatrixXcd> svd(m, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd& s = svd.singularValues();
  double total = 0;
  for (int i = 0; i < s.size(); ++i) total += s(i) * s(i);

  // Fewest leading terms whose tail energy is within tolerance.
  const double allowed = relative_tolerance * relative_tolerance * total;
  int keep = static_cast<int>(s.size());
  double tail = 0;
  while (keep > 0 && tail + s(keep - 1) * s(keep - 1) <= allowed) {
    tail += s(keep - 1) * s(keep - 1);
    --keep;
  }
  while (keep > max_rank) {
    --keep;
    tail += s(keep) * s(keep);
  }
  LowRankField2D out;
  out.grid = t.grid;
  out.truncation_error = total > 0 ? std::sqrt(tail / total) : 0.0;
  for (int r = 0; r < keep; ++r) {
    if (!(s(r) > 0)) break;
    Field1D a(t.grid.x), b(t.grid.y);
    for (int ix = 0; ix < nx; ++ix) a[ix] = svd.matrixU()(ix, r);
    for (int iy = 0; iy < ny; ++iy) b[iy] = std::conj(svd.matrixV()(iy, r));
    out.sigma.push_back(s(r));
    out.a.push_back(std::move(a));
    out.b.push_back(std::move(b));
  }
  return out;
}

}  // namespace fringe
