#include "easel/sim/ik.hpp"

#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

namespace easel::sim {
namespace {

struct Attempt {
  Eigen::VectorXd q;
  double position_error = 0.0;
  double axis_error = 0.0;
  int iterations = 0;
  bool converged = false;
};

void clamp_to_limits(Eigen::VectorXd& q, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) {
  q = q.cwiseMax(lo).cwiseMin(hi);
}

Attempt descend(const KinematicChain& chain, const IkTarget& target, Eigen::VectorXd q,
                const IkOptions& o, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) {
  Attempt a;
  const int n = chain.dof();
  Eigen::Matrix<double, 5, Eigen::Dynamic> task(5, n);
  Eigen::Matrix<double, 5, 1> error;
  for (a.iterations = 0; a.iterations <= o.max_iterations; ++a.iterations) {
    const auto frames = chain.frames(q);
    const Eigen::Isometry3d& tip = frames.back();
    const Eigen::Vector3d z = tip.linear().col(2);
    Eigen::Vector3d dp = target.position - tip.translation();
    const Eigen::Vector3d rot =
        z.cross(target.tool_axis);  // rotates z towards the target, |rot| = sin angle
    a.position_error = dp.norm();
    a.axis_error = std::atan2(rot.norm(), z.dot(target.tool_axis));
    if (a.position_error <= o.position_tolerance_m && a.axis_error <= o.axis_tolerance_rad) {
      a.converged = true;
      break;
    }
    if (a.iterations == o.max_iterations) break;
    if (a.position_error > o.max_step_m) dp *= o.max_step_m / a.position_error;
    // Past 90 degrees the cross product shrinks again; step at full strength towards the target
    // instead.
    Eigen::Vector3d w = rot;
    if (z.dot(target.tool_axis) < 0.0)
      w = (rot.norm() > 1e-9 ? rot.normalized() : tip.linear().col(0));
    const auto jac = chain.jacobian(q);
    const Eigen::Vector3d x = tip.linear().col(0), y = tip.linear().col(1);
    task.topRows<3>() = jac.topRows<3>();
    task.row(3) = x.transpose() * jac.bottomRows<3>();
    task.row(4) = y.transpose() * jac.bottomRows<3>();
    error << dp, x.dot(w), y.dot(w);
    const Eigen::Matrix<double, 5, 5> jjt =
        task * task.transpose() + o.damping * o.damping * Eigen::Matrix<double, 5, 5>::Identity();
    q += task.transpose() * jjt.ldlt().solve(error);
    clamp_to_limits(q, lo, hi);
  }
  a.q = q;
  return a;
}

// A chain of prismatic joints (a gantry) moves its tip by J q with a constant J and never turns
// it: the closest position is one least-squares solve from the seed (minimum norm, so a redundant
// axis stays where it was), clamped to the travel. No iteration, no restarts: the answer is exact,
// and a target beyond the travel or with another brush axis is simply not reached.
Attempt translate(const KinematicChain& chain, const IkTarget& target, const Eigen::VectorXd& seed,
                  const IkOptions& o, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) {
  Attempt a;
  const Eigen::Isometry3d from = chain.forward(seed);
  const Eigen::MatrixXd axes = chain.jacobian(seed).topRows<3>();
  a.q = seed + axes.completeOrthogonalDecomposition().solve(target.position - from.translation());
  clamp_to_limits(a.q, lo, hi);
  const Eigen::Isometry3d tip = chain.forward(a.q);
  const Eigen::Vector3d z = tip.linear().col(2);
  a.position_error = (target.position - tip.translation()).norm();
  a.axis_error = std::atan2(z.cross(target.tool_axis).norm(), z.dot(target.tool_axis));
  a.iterations = 1;
  a.converged = a.position_error <= o.position_tolerance_m && a.axis_error <= o.axis_tolerance_rad;
  return a;
}

bool better(const Attempt& a, const Attempt& b) {
  if (a.converged != b.converged) return a.converged;
  return a.position_error + 0.1 * a.axis_error < b.position_error + 0.1 * b.axis_error;
}

}  // namespace

IkResult solve_ik(const KinematicChain& chain, const IkTarget& target, const Eigen::VectorXd& seed,
                  const IkOptions& options) {
  if (seed.size() != chain.dof()) {
    throw std::invalid_argument("solve_ik: seed has " + std::to_string(seed.size()) +
                                " joints, chain has " + std::to_string(chain.dof()));
  }
  if (!(target.tool_axis.norm() > 1e-9) || !target.position.allFinite()) {
    throw std::invalid_argument(
        "solve_ik: target needs a finite position and a non-zero tool axis");
  }
  IkTarget t = target;
  t.tool_axis.normalize();
  const Eigen::VectorXd lo = chain.lower_limits();
  const Eigen::VectorXd hi = chain.upper_limits();
  Eigen::VectorXd start = seed;
  clamp_to_limits(start, lo, hi);

  if (chain.translates_only() && chain.dof() > 0) {
    Attempt a = translate(chain, t, start, options, lo, hi);
    return {std::move(a.q), a.converged, a.position_error, a.axis_error, a.iterations};
  }
  Attempt best = descend(chain, t, start, options, lo, hi);
  int iterations = best.iterations;
  // Restarts: deterministic (fixed seed) perturbations of the seed, growing in size, inside the
  // limits.
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int r = 0; r < options.restarts && !best.converged; ++r) {
    Eigen::VectorXd q = start;
    const double spread = 0.6 * (r + 1);
    for (int i = 0; i < q.size(); ++i)
      q[i] += spread * unit(rng);
    clamp_to_limits(q, lo, hi);
    Attempt a = descend(chain, t, q, options, lo, hi);
    iterations += a.iterations;
    if (better(a, best)) best = std::move(a);
  }
  IkResult result;
  result.q = best.q;
  result.converged = best.converged;
  result.position_error_m = best.position_error;
  result.axis_error_rad = best.axis_error;
  result.iterations = iterations;
  return result;
}

}  // namespace easel::sim
