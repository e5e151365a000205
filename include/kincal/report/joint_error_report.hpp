// kincal: the joint errors in the calibration report: a section and a figure.
//
// The section gives each joint's error over the measured configurations (mrad) with the
// standard error of its largest value, each identified term's coefficient, and the held-out
// error of the geometry alone against each family added: what the data chose and why. The
// figure draws each joint's error at every measured configuration.
//
// Example:
//   JointErrorSummary summary = summarizeJointErrors(model, error, {}, data, {});
//   std::string md = jointErrorSection(summary, "![joint errors](joint_errors.png)");
//   Figure f = jointErrorFigure(model, error, data);
#pragma once

#include <string>

#include "kincal/identify/joint_error_summary.hpp"
#include "kincal/measure/measurement.hpp"
#include "kincal/report/gnuplot_figure.hpp"

namespace kincal {

/// The Markdown section "Joint errors" (empty when the summary is), with `figure` (the
/// figure's Markdown, or the note that it was not drawn) after the table of joints.
std::string jointErrorSection(const JointErrorSummary& summary, const std::string& figure);

/// Each joint's error (mrad; mm for a prismatic joint) at every measurement of `data`, for the
/// joints that carry one.
Figure jointErrorFigure(const KinematicModel& model, const Eigen::VectorXd& error,
                        const MeasurementSet& data);

}  // namespace kincal
