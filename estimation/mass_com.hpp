// Mass and centre of mass from static poses (physics.md §3.1, phase `rotate`).
//
// palpa: x = [m, m·r (3), b_F (3), b_τ (3)], weighted least squares on the pose means with the
// covariance of every parameter, the column-scaled condition number and per-component
// observability. thesis: x = [m, m·r], x = A⁺ b, no bias.
#pragma once

#include <Eigen/Core>

#include <array>
#include <vector>

#include "estimation/estimate.hpp"
#include "estimation/frames.hpp"
#include "estimation/settling.hpp"
#include "estimation/trace.hpp"
#include "palpa/result.hpp"

namespace palpa::estimation {

// One static pose: gravity in the grasp frame and the mean wrench on the pair (grasp frame).
struct PoseMean {
  Eigen::Vector3d gravity = Eigen::Vector3d::Zero();
  Wrench wrench = Wrench::Zero();
  Wrench variance = Wrench::Ones();  // variance of `wrench` (of the mean), per component
  std::size_t samples = 0;
};

// One sample of the pair wrench at pose `pose` (consecutive samples of a pose share the index).
struct PoseSample {
  int pose = 0;
  Eigen::Vector3d gravity = Eigen::Vector3d::Zero();
  Wrench wrench = Wrench::Zero();
};

// Means per pose; the variance of each mean comes from the per-component scatter pooled over all
// poses (one noise level per component), divided by that pose's sample count.
std::vector<PoseMean> average_poses(const std::vector<PoseSample>& samples);

struct MassComOptions {
  double com_std_bound = 0.005;  // m: a COM component with a larger std is not observable
  // The object pivots (or slips) in the grasp where the poses' moments misfit one COM this many
  // times worse, per row, than their forces misfit one weight: the weight does not change when the
  // COM moves in the grasp frame. 10 is about the 10⁻⁶ quantile of F(15, 15), the 5 poses a rotate
  // phase has; a rigid grasp's misfit (crosstalk, support shear) stays below 1 on the realistic
  // world, a pivoting mustard bottle's is ≈ 180 (docs/estimation.md).
  double pivot_misfit_ratio = 10.0;
  // Systematic terms the rotate phase cannot see in its own scatter. The support's friction holds
  // an object squeezed a little off its resting line with a shear on the fingers proportional to
  // the grip, one grasp-frame vector on both: the squeeze calibrates it as Fz crosstalk, and each
  // finger's slopes are then off by it (estimate_trace.cpp moves both fingers' slopes together).
  // Its bound, as a share of the grip (catalog.yaml realism.support_shear): a magnitude between
  // half and all of it, in any direction of the grasp x–y plane.
  double support_shear = 0.002;
  // Force-into-moment crosstalk left after the sensors' 6×6 calibration, as a lever (N·m per N):
  // F/T datasheets specify 1–5 % crosstalk before calibration; 0.1 mm is what a calibrated
  // fingertip keeps. Each entry of each finger's force-into-moment block is taken uniform within
  // it; estimate_trace.cpp propagates the nine entries of the pair through the fit.
  double moment_crosstalk_lever = 1e-4;
};

// Variance of each grasp-axis component of that shear (share of the grip): its magnitude s is
// uniform on [b/2, b] and its direction uniform on the circle, so the component has mean 0 and
// variance E[s²]/2 = 7b²/24.
double support_shear_axis_variance(double bound);

struct MassComFit {
  double mass = 0.0;
  double mass_std = 0.0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  Eigen::Vector3d com_std = Eigen::Vector3d::Zero();
  std::array<bool, 3> observable{};
  Eigen::Vector3d force_bias = Eigen::Vector3d::Zero();   // palpa only
  Eigen::Vector3d moment_bias = Eigen::Vector3d::Zero();  // palpa only
  Eigen::MatrixXd covariance;                             // of x (10×10 palpa, 4×4 thesis)
  double condition_number = 0.0;  // column-scaled, of the (weighted) design matrix
  double chi2_per_dof = 0.0;
  // palpa only: χ² per row of the force rows and of the moment rows, and whether the moments
  // misfit far more than the forces (MassComOptions::pivot_misfit_ratio): the COM moved between
  // the poses (physics.md §3.1, "watch Mz for rotational slip").
  double force_chi2_per_row = 0.0;
  double moment_chi2_per_row = 0.0;
  bool com_moved = false;
};

// The 6×10 rows of one pose: F = m g + b_F, τ = −S(g)(m r) + b_τ.
Eigen::Matrix<double, 6, 10> mass_com_design(const Eigen::Vector3d& gravity);

// Condition number of `a` after scaling every column to unit length.
double column_scaled_condition(const Eigen::MatrixXd& a);

Result<MassComFit> fit_mass_com(const std::vector<PoseMean>& poses, Method method,
                                const MassComOptions& options = {});

// Pose means of the `rotate` phase of a trace: settled samples only, corrected by `correction`,
// gravity from R (or from q, the kinematics and tool.R_f_g where R is absent).
Result<std::vector<PoseMean>> rotate_pose_means(const Trace& trace,
                                                const SensorCorrection& correction,
                                                const SettlingOptions& settling = {});

}  // namespace palpa::estimation
