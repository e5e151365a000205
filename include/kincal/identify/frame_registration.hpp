// kincal: the unknown world and tool frames in closed form, before Levenberg-Marquardt.
//
// Levenberg-Marquardt is local: started from an identity world frame when the instrument stands
// 6 m away and turned half round, it has to find a rotation of 180 deg, and does not. The frames
// are found first, by rigid registration (Kabsch, Horn) of the positions the nominal model
// predicts to those measured, and written into the model's nominal values:
//
//   FrameEstimate frames = estimateWorldAndTool(model, data);
//   if (frames.usable()) {
//     KinematicModel registered = withFrames(model, frames);   // base row and tool row set
//     CalibrationResult fit = calibrate(registered, data, identifiable, options);
//   }
//
// Both frames unknown: with the flange pose (R_f,i, p_f,i) of pose i in the robot's base frame
// from the nominal model, the measured TCP is p_i = R_wb (R_f,i t + p_f,i) + t_wb. The estimate
// alternates (a) given the tool offset t, the rigid registration of the points R_f,i t + p_f,i
// to the measured p_i gives (R_wb, t_wb); (b) given R_wb, linear least squares gives t and t_wb.
// Each step lowers the same sum of squares; it stops when the frames no longer change.
//
// Model structure assumed (and checked): the chain starts with the base row, six transforms
// without joint, three translations along x, y, z and then three rotations about three different
// axes (the built-in models: Tx Ty Tz Rx Ry Rz), and ends with the tool row, three translations
// along x, y, z without joint, in the flange frame.
#pragma once

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "kincal/measure/error_statistics.hpp"
#include "kincal/model/kinematic_model.hpp"
#include "kincal/measure/measurement.hpp"

namespace kincal {

/// The rigid transform T minimising sum_i w_i |T p_model_i - p_measured_i|^2 (Kabsch/Umeyama:
/// SVD of the weighted cross-covariance, with the sign fix that keeps det R = +1, so that a
/// reflection is never returned). `weights` empty: all 1. Throws InputError for fewer than 3
/// points, lists of different lengths, negative or all-zero weights, values that are not finite,
/// or points (of either set) that are collinear or coincide, for which the rotation is not
/// determined.
Eigen::Isometry3d registerPointSets(const std::vector<Eigen::Vector3d>& p_model,
                                    const std::vector<Eigen::Vector3d>& p_measured,
                                    const std::vector<double>& weights = {});

/// Settings of the frame estimate.
struct FrameRegistrationOptions {
  /// true: the tool offset is unknown and estimated with the world frame; false: the model's
  /// tool offset is kept and only the world frame is estimated (one registration).
  bool estimate_tool = true;
  int max_iterations = 1000;  ///< of the alternation
  /// Converged when, in one alternation, the tool offset and the base translation move less
  /// than this and the base rotation less than this over 1000 mm (mm).
  double tolerance_mm = 1e-9;

  /// Throws InputError on settings that cannot work.
  void validate() const;
};

/// How the estimate ended.
enum class FrameStatus {
  kConverged,       ///< the frames stopped changing
  kIterationLimit,  ///< max_iterations reached first; the frames are still usable
  kDegenerate,      ///< the poses do not determine the frames (collinear points, or flange
                    ///< orientations too alike to separate the tool from the base translation)
  kInvalidProblem,  ///< fewer than 3 poses, or measurements that do not fit the model
};

std::string frameStatusName(FrameStatus status);

/// The world and tool frames found.
struct FrameEstimate {
  FrameStatus status = FrameStatus::kInvalidProblem;
  std::string message;
  /// Pose of the robot's base frame in the world (instrument) frame: what the base row should
  /// hold. Translation in mm.
  Eigen::Isometry3d T_world_base = Eigen::Isometry3d::Identity();
  /// TCP in the flange frame (the frame before the tool row), mm: what the tool row should hold.
  Eigen::Vector3d tool_offset_mm = Eigen::Vector3d::Zero();
  bool tool_estimated = false;  ///< false: tool_offset_mm is the model's, kept
  /// The six base-row values for T_world_base, in the row's order (mm, mm, mm, rad, rad, rad).
  Eigen::Matrix<double, 6, 1> base_row_values = Eigen::Matrix<double, 6, 1>::Zero();
  /// pi/2 - |middle rotation angle| of the base row (rad). Near 0 the row's first and last
  /// rotations turn about almost the same axis (gimbal lock): one tilt of the base becomes hard
  /// to identify and the identifiability analysis may remove it.
  double gimbal_margin_rad = 0.0;
  int iterations = 0;
  /// |measured - model| of the model as given, and with the frames found (nominal geometry
  /// otherwise: what remains is for Levenberg-Marquardt), mm.
  ErrorStatistics initial;
  ErrorStatistics final;

  /// True when the frames may be used: converged or at the iteration limit.
  bool usable() const;
  std::string briefReport() const;
};

/// Estimates T_world_base, and the tool offset when options.estimate_tool, from the nominal
/// model (zero parameter errors) and the measurements. The model's base row and tool row values
/// are ignored except as the starting tool offset. Throws InputError when the model does not
/// have the base row and tool row described above, or on invalid options.
FrameEstimate estimateWorldAndTool(
    const KinematicModel& model, const MeasurementSet& data,
    const FrameRegistrationOptions& options = FrameRegistrationOptions());

/// The model whose base row, at zero error, is T_world_base: the translations take its
/// translation, the rotations the angles of its rotation decomposed in the row's order (middle
/// angle in [-pi/2, pi/2]). Throws InputError when the model has no such base row.
KinematicModel withWorldFrame(const KinematicModel& model, const Eigen::Isometry3d& T_world_base);

/// The model whose tool row, at zero error, is the translation `tool_offset_mm` (flange frame).
/// Throws InputError when the model has no such tool row.
KinematicModel withToolOffset(const KinematicModel& model, const Eigen::Vector3d& tool_offset_mm);

/// withToolOffset(withWorldFrame(model, frames.T_world_base), frames.tool_offset_mm).
KinematicModel withFrames(const KinematicModel& model, const FrameEstimate& frames);

/// The rotation from the frame before the tool row (the flange) to the measured frame, from
/// 6-D measurements and the model's nominal geometry (its world frame already registered): the
/// rotation nearest to the mean of R_world_flange,i^T R_measured,i. Throws InputError when no
/// measurement has an orientation or the model has no base and tool rows.
Eigen::Matrix3d estimateToolRotation(const KinematicModel& model, const MeasurementSet& data);

/// The model with a row `tool_rotation` (Rx Ry Rz, parameters tool.rx, tool.ry, tool.rz, free)
/// inserted before the tool row, holding `R_flange_tool`, and the tool offset re-expressed in
/// the turned frame so that the TCP stays where it was. A model that has the row already gets
/// its values replaced. Throws InputError when the model has no tool row.
KinematicModel withToolRotation(const KinematicModel& model, const Eigen::Matrix3d& R_flange_tool);

/// The unknown frames of a measurement set found in closed form and written into the model:
/// the world frame and the tool offset (estimateWorldAndTool), the tool orientation when the
/// data has orientations (a tool_rotation row is added when needed), and the offset of each of
/// the model's targets, from that target's measurements alone. `frames` receives the estimate
/// of the target measured most (of the TCP when there are no targets). Throws InputError as
/// estimateWorldAndTool does; returns the model unchanged when the estimate is not usable.
KinematicModel withRegisteredFrames(const KinematicModel& model, const MeasurementSet& data,
                                    const FrameRegistrationOptions& options, FrameEstimate* frames);

/// Transform of the model's base row at its nominal values (zero error). Throws InputError when
/// the model has no such base row.
Eigen::Isometry3d baseRowTransform(const KinematicModel& model);

/// Status, message, T_world_base (4 x 4, mm), base-row values by name, tool offset (mm),
/// gimbal margin (rad), iterations, errors before and after.
nlohmann::json toJson(const FrameEstimate& frames, const KinematicModel& model);

}  // namespace kincal
