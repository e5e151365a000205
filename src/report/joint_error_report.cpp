#include "kincal/report/joint_error_report.hpp"

#include <fmt/core.h>

#include <cmath>

#include "kincal/model/joint_errors.hpp"

namespace kincal {
namespace {

std::string number(double value, int digits) {
  return std::isfinite(value) ? fmt::format("{:.{}f}", value, digits) : "–";
}

std::string jointTable(const JointErrorSummary& s) {
  std::string md = fmt::format(
      "Each joint's error over the {} measured configurations (mrad; mm for a prismatic "
      "joint), with the standard error of the largest:\n\n"
      "| joint | RMS | largest | ± | terms |\n|---|---|---|---|---|\n",
      s.configurations);
  for (const JointErrorSize& j : s.joints) {
    const double unit = j.prismatic ? 1.0 : 1e3;
    md += fmt::format("| {} | {} | {} | {} | {} |\n", j.name, number(unit * j.rms, 4),
                      number(unit * j.largest, 4), number(unit * j.largest_standard_error, 4),
                      j.terms);
  }
  return md + "\n";
}

std::string termTable(const JointErrorSummary& s) {
  std::string md =
      "The identified terms: the coefficient is the joint's error at the pose where the term is "
      "largest (mrad), ± one standard error; RMS is its part over the data.\n\n"
      "| term | family | coefficient | ± | RMS |\n|---|---|---|---|---|\n";
  for (const JointErrorTermSize& t : s.terms) {
    md += fmt::format("| {} | {} | {} | {} | {} |\n", t.name, jointErrorFamilyName(t.family),
                      number(1e3 * t.coefficient, 4), number(1e3 * t.standard_error, 4),
                      number(1e3 * t.rms, 4));
  }
  return md + "\n";
}

std::string familyTable(const JointErrorSummary& s) {
  std::string md =
      "The families, as the data judged them: the estimated held-out position RMS (leave one "
      "configuration out) of the geometry alone and with each family added; a family is kept "
      "only when the held-out loss falls by more than one paired standard error.\n\n"
      "| model | held-out RMS (mm) | parameters | loss change (σ² per configuration) | |\n"
      "|---|---|---|---|---|\n";
  for (const FamilyTrial& t : s.trials) {
    const std::string label =
        t.geometry_only ? "geometry alone" : std::string("+ ") + jointErrorFamilyName(t.added);
    const std::string change =
        t.geometry_only ? "" : fmt::format("{:+.3g} ± {:.2g}", -t.gain, t.gain_standard_error);
    md += fmt::format("| {} | {} | {} | {} | {} |\n", label,
                      t.ok ? number(t.press_rms_mm, 4) : "–", t.parameters, change,
                      t.geometry_only ? "" : (t.kept ? "kept" : "left out"));
  }
  return md + "\n";
}

}  // namespace

std::string jointErrorSection(const JointErrorSummary& s, const std::string& figure) {
  if (s.empty()) return "";
  std::string md = "## Joint errors\n\n";
  if (s.joints.empty()) {
    md += "No joint error family predicted held-out configurations better than the geometry "
          "alone: the calibrated model is rigid.\n\n";
  } else {
    md += jointTable(s) + figure + termTable(s);
  }
  if (!s.trials.empty()) md += familyTable(s);
  return md;
}

Figure jointErrorFigure(const KinematicModel& model, const Eigen::VectorXd& error,
                        const MeasurementSet& data) {
  Figure f;
  f.title = "Joint errors at the measured poses";
  f.subtitle = "delta q = the joint's actual value minus the value its encoder reads";
  f.x.label = "pose (row of the measurement file)";
  f.y.label = "joint error (mrad; mm for a prismatic joint)";
  std::vector<FigureSeries> series(model.joints.size());
  for (size_t j = 0; j < model.joints.size(); ++j) series[j].name = model.joints[j].name;
  for (int i = 0; i < data.size(); ++i) {
    const Eigen::VectorXd delta =
        jointErrorsAt(model, data.measurements[static_cast<size_t>(i)].q, error);
    for (size_t j = 0; j < series.size(); ++j) {
      const double unit = model.joints[j].type == JointType::kPrismatic ? 1.0 : 1e3;
      series[j].x.push_back(i + 1);
      series[j].y.push_back(unit * delta[static_cast<Eigen::Index>(j)]);
    }
  }
  for (FigureSeries& s : series) {
    bool any = false;
    for (double y : s.y) any = any || y != 0.0;
    if (any) f.series.push_back(std::move(s));
  }
  f.x.min = 0;
  f.x.max = data.size() + 1;
  return f;
}

}  // namespace kincal
