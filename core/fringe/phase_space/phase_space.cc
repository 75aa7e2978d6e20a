#include "fringe/phase_space/phase_space.h"

namespace fringe {

std::vector<double> PhaseSpace2D::IntegrateOverU() const {
  std::vector<double> out(static_cast<std::size_t>(x.n), 0.0);
  for (int ix = 0; ix < x.n; ++ix) {
    double s = 0;
    for (int ku = 0; ku < u.n; ++ku) s += at(ix, ku);
    out[static_cast<std::size_t>(ix)] = s * u.pitch;
  }
  return out;
}

std::vector<double> PhaseSpace2D::IntegrateOverX() const {
  std::vector<double> out(static_cast<std::size_t>(u.n), 0.0);
  for (int ix = 0; ix < x.n; ++ix) {
    for (int ku = 0; ku < u.n; ++ku) out[static_cast<std::size_t>(ku)] += at(ix, ku);
  }
  for (double& v : out) v *= x.pitch;
  return out;
}

}  // namespace fringe
