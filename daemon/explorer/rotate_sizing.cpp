// size_rotate: the level hold's mass and lever, the tilt set and the grip (rotate_sizing.hpp).
#include "daemon/explorer/rotate_sizing.hpp"

#include <Eigen/SVD>

#include <algorithm>
#include <cmath>

#include "estimation/mass_com.hpp"

namespace palpa::daemon::explorer {

double worst_grasp_moment(double m, const Eigen::Vector3d& first_moment, const Eigen::Vector3d& g0,
                          double hang_bound, const Eigen::Vector3d& g) noexcept {
  return std::abs(first_moment.cross(g).z()) +
         m * hang_bound * std::abs(g0.normalized().cross(g).z());
}

RotateSizing size_rotate(const estimation::Wrench& level_wrench, const Eigen::Vector3d& g0,
                         const std::vector<RotateOption>& options,
                         const ExplorerOptions& o) noexcept {
  RotateSizing s;
  // F = m g, τ = −S(g)(m r) (physics.md §1): the mass column and the three m·r columns of the
  // 10-unknown design. −S(g) has g in its null space, so the minimum-norm solution gives the COM
  // across g0; its part along g0 (how far the COM hangs) is bounded by com_hang_bound instead.
  const Eigen::Matrix<double, 6, 4> a = estimation::mass_com_design(g0).leftCols<4>();
  const Eigen::JacobiSVD<Eigen::Matrix<double, 6, 4>> svd(
      a, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector4d x = svd.solve(level_wrench);
  // The mass for the plan is |F| / |g| rather than the least-squares x(0) = F·ĝ / |g|: the grip's
  // crosstalk into shear (physics.md §2, 3 % of 8 N per finger next to a foam brick's 0.27 N of
  // weight) can make the projection small or negative, never |F| smaller than the weight's share.
  s.mass = level_wrench.head<3>().norm() / g0.norm();
  if (!(s.mass > 0.0) || !x.allFinite() || options.empty()) {
    return s;
  }
  const Eigen::Vector3d first_moment = x.tail<3>();  // m·r across g0
  s.lever = first_moment / s.mass;
  // The pads hold 2 · torsion_coefficient · grip about the grasp line (physics.md §3.1); the plan
  // keeps the worst pose under torsion_margin of that.
  const double per_newton = o.torsion_margin * 2.0 * o.torsion_coefficient;
  for (std::size_t k = 0; k < options.size(); ++k) {
    double worst = 0.0;
    for (const Eigen::Vector3d& g : options[k].gravity) {
      worst = std::max(worst, worst_grasp_moment(s.mass, first_moment, g0, o.com_hang_bound, g));
    }
    const double grip = std::max(o.rotate_grip_force, worst / per_newton);
    if (grip <= o.rotate_grip_max) {
      s.ok = true;
      s.option = k;
      s.moment = worst;
      s.grip = grip;
      return s;
    }
  }
  return s;
}

}  // namespace palpa::daemon::explorer
