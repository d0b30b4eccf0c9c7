#pragma once
// Inverse kinematics for a brush: damped least squares on the chain's Jacobian. The task is the
// tool tip's position plus its axis direction (5 constraints); the roll about the brush axis is
// left free, so a 6-DOF arm keeps one redundant degree of freedom and the minimum-norm step stays
// close to the seed.

#include <Eigen/Core>

#include "easel/sim/kinematics.hpp"

namespace easel::sim {

struct IkTarget {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< tool tip, chain base frame, m
  Eigen::Vector3d tool_axis =
      -Eigen::Vector3d::UnitZ();  ///< where the tip frame's +z should point (unit)
};

struct IkOptions {
  int max_iterations = 60;
  /// Damping λ of (J Jᵀ + λ² I); larger is steadier near singularities, slower to converge.
  double damping = 0.02;
  double position_tolerance_m = 1e-5;
  double axis_tolerance_rad = 1e-4;
  /// Largest Cartesian correction per iteration; keeps the linearisation honest on long jumps.
  double max_step_m = 0.05;
  /// Extra attempts from deterministic spread-out seeds when the given seed does not converge.
  int restarts = 3;
};

struct IkResult {
  Eigen::VectorXd q;  ///< within the joint limits, best found even when not converged
  bool converged = false;
  double position_error_m = 0.0;
  double axis_error_rad = 0.0;
  int iterations = 0;  ///< over all attempts
};

/// A chain that only translates (KinematicChain::translates_only: a gantry) is solved in closed
/// form instead: one least-squares step from the seed, clamped to the limits (iterations = 1; its
/// brush axis is fixed, so a target with another axis does not converge).
/// Throws std::invalid_argument when seed.size() != chain.dof() or the axis has zero length.
[[nodiscard]] IkResult solve_ik(const KinematicChain& chain, const IkTarget& target,
                                const Eigen::VectorXd& seed, const IkOptions& options = {});

}  // namespace easel::sim
