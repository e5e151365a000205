#include "kincal/report/calibration_report.hpp"

#include "kincal/report/joint_error_report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>

#include "kincal/input_error.hpp"
#include "kincal/io/atomic_file.hpp"
#include "kincal/model/units.hpp"
#include "kincal/report/gnuplot_figure.hpp"
#include "kincal/report/parameter_table.hpp"

namespace kincal {
namespace {

std::string number(double value, int digits = 3) {
  if (!std::isfinite(value)) return "–";
  return fmt::format("{:.{}f}", value, digits);
}

std::string accuracyRows(const std::string& label, const MeasurementErrors& before,
                         const MeasurementErrors& after) {
  const ErrorStatistics b = statisticsOf(before.position_mm);
  const ErrorStatistics a = statisticsOf(after.position_mm);
  std::string out =
      fmt::format("| {} | {} | {} → {} | {} → {} | {} → {} | {} → {} |\n", label, a.count,
                  number(b.mean_mm), number(a.mean_mm), number(b.rms_mm), number(a.rms_mm),
                  number(b.p95_mm), number(a.p95_mm), number(b.max_mm), number(a.max_mm));
  return out;
}

std::string orientationRows(const std::string& label, const MeasurementErrors& before,
                            const MeasurementErrors& after) {
  const AngularErrorStatistics b = orientationStatistics(before);
  const AngularErrorStatistics a = orientationStatistics(after);
  if (a.count == 0) return "";
  return fmt::format("| {} | {} | {} → {} | {} → {} | {} → {} | {} → {} |\n", label, a.count,
                     number(b.mean_deg), number(a.mean_deg), number(b.rms_deg), number(a.rms_deg),
                     number(b.p95_deg), number(a.p95_deg), number(b.max_deg), number(a.max_deg));
}

std::string crossValidationRows(const std::string& label, const CrossValidationResult& cv) {
  if (!cv.usable()) return fmt::format("| {} | failed: {} | | | | |\n", label, cv.message);
  std::string out = fmt::format("| {} | {} | {} | {} | {} | {} |\n", label, cv.after.count,
                                number(cv.after.mean_mm), number(cv.after.rms_mm),
                                number(cv.after.p95_mm), number(cv.after.max_mm));
  return out;
}

// ---- Set-up checks: fit quality and weights ----

std::string fitQualitySection(const CalibrationReport& r) {
  if (!r.fit_quality) return "";
  const FitQuality& q = *r.fit_quality;
  std::string md = "## Does the fit explain the data?\n\n";
  md += fmt::format(
      "{}{}. (Against the stated or default standard deviations, before any were "
      "estimated: beyond 20 σ typical, or 3° of orientation, no model is written "
      "unless `--accept-poor-fit` is given.)\n\n",
      q.poor ? "**No.** " : "", q.message);
  return md;
}

std::string weightsSection(const CalibrationReport& r) {
  if (!r.weights) return "";
  const VarianceComponentResult& w = *r.weights;
  std::string md = "## Weights from the residuals\n\n";
  md += fmt::format(
      "The file states no standard deviation for some measurements; they were estimated from the "
      "residuals by variance-component estimation ({}), and the fit, its uncertainty and the "
      "cross-validation use them.\n\n",
      w.message);
  md +=
      "| group | rows | redundancy | σ given | σ estimated | ± | unit |\n"
      "|---|---:|---:|---:|---:|---:|---|\n";
  for (const VarianceComponent& c : w.components) {
    const double scale = c.orientation ? 180.0 / 3.14159265358979323846 : 1.0;
    md += fmt::format("| {} | {} | {:.1f} | {:.4g} | {} | {} | {} |\n", c.name(), c.rows,
                      c.redundancy, c.sigma_given * scale,
                      c.estimated ? fmt::format("{:.4g}", c.sigma * scale) : "stated, kept",
                      c.estimated ? fmt::format("{:.2g}", c.standard_error * scale) : "",
                      c.orientation ? "deg" : "mm");
  }
  md += "\n";
  if (r.cross_validation_given_weights && r.cross_validation &&
      r.cross_validation_given_weights->usable() && r.cross_validation->usable()) {
    const CrossValidationResult& g = *r.cross_validation_given_weights;
    const CrossValidationResult& e = *r.cross_validation;
    md += "What the estimated weights changed on poses the fit did not see:\n\n";
    md +=
        "| weights | position RMS (mm) | position max (mm) | orientation RMS (deg) |\n"
        "|---|---:|---:|---:|\n";
    for (const auto& [label, cv] :
         {std::pair<const char*, const CrossValidationResult*>{"stated or default σ", &g},
          {"estimated σ", &e}}) {
      md += fmt::format(
          "| {} | {} | {} | {} |\n", label, number(cv->after.rms_mm, 4),
          number(cv->after.max_mm, 4),
          cv->orientation_after.count > 0 ? number(cv->orientation_after.rms_deg, 4) : "–");
    }
    md += "\n";
  }
  return md;
}

// ---- end of the set-up checks ----

// Per-pose position errors before and after, as bars.
Figure residualFigure(const CalibrationReport& r) {
  Figure f;
  f.title = "Position error at each fitted pose";
  f.subtitle = "|measured - modelled| before and after calibration";
  f.x.label = "pose (row of the measurement file)";
  f.y.label = "position error (mm)";
  FigureSeries before, after;
  before.name = "before (nominal geometry" + std::string(r.frames ? ", frames found)" : ")");
  after.name = "after calibration";
  before.style = after.style = SeriesStyle::kBoxes;
  before.color = "#bbbbbb";
  after.color = "#1f77b4";
  // Side by side, so that neither hides the other.
  f.box_width = 0.4;
  before.x_shift = -0.2;
  after.x_shift = 0.2;
  for (int i = 0; i < r.data.size(); ++i) {
    const double x = i + 1;
    before.x.push_back(x);
    after.x.push_back(x);
    before.y.push_back(r.fitted.before.position_mm[static_cast<size_t>(i)]);
    after.y.push_back(r.fitted.after.position_mm[static_cast<size_t>(i)]);
  }
  f.series = {before, after};
  f.x.min = 0;
  f.x.max = r.data.size() + 1;
  f.y.min = 0;
  return f;
}

// Held-out errors of each pose, frames alone against the whole calibration.
Figure crossValidationFigure(const CrossValidationResult& frames, const CrossValidationResult& cv) {
  Figure f;
  f.title = "Error on poses the fit did not see (" + crossValidationSchemeName(cv.scheme) + ")";
  f.subtitle = "each pose predicted by the model fitted without it";
  f.x.label = "pose";
  f.y.label = "held-out position error (mm)";
  FigureSeries a, b;
  a.name = "frames only (before)";
  b.name = "calibrated (after)";
  a.style = b.style = SeriesStyle::kLinesPoints;
  a.color = "#d62728";
  b.color = "#1f77b4";
  for (const HeldOutPose& p : frames.poses) {
    a.x.push_back(p.pose + 1);
    a.y.push_back(p.error_mm);
  }
  for (const HeldOutPose& p : cv.poses) {
    b.x.push_back(p.pose + 1);
    b.y.push_back(p.error_mm);
  }
  f.series = {a, b};
  f.y.min = 0;
  return f;
}

// ---- Parameter-set selection ---------------------------------------------------------------

// Estimated held-out error against the number of parameters, with the exact refits where they
// were computed and the chosen and paper's points marked.
Figure selectionFigure(const ModelSelection& s) {
  Figure f;
  f.title = "Which parameter set predicts best";
  f.subtitle = fmt::format("leave one configuration out, {} configurations", s.group_count);
  if (!s.candidates.empty() && std::isfinite(s.candidates.front().press_orientation_rms_deg)) {
    f.subtitle += "; chosen by position and orientation together, in sigmas";
  }
  f.legend = "bottom right";
  f.x.label = "number of parameters (a prior fit: its effective number, the trace of H)";
  f.y.label = "held-out position RMS (mm)";
  FigureSeries press, prior, exact, chosen, paper;
  press.name = "estimated (block PRESS), least squares";
  prior.name = "estimated, with a prior (x: effective parameters)";
  prior.style = SeriesStyle::kLinesPoints;
  prior.color = "#9467bd";
  prior.point_type = 9;
  press.style = SeriesStyle::kLinesPoints;
  press.color = "#1f77b4";
  exact.name = "exact refits";
  exact.style = SeriesStyle::kPoints;
  exact.color = "#2ca02c";
  exact.point_type = 6;
  chosen.name = "chosen";
  chosen.style = SeriesStyle::kPoints;
  chosen.color = "#d62728";
  chosen.point_type = 7;
  paper.name = fmt::format("paper's rule (k <= {:g})", s.paper_threshold);
  paper.style = SeriesStyle::kPoints;
  paper.color = "#ff7f0e";
  paper.point_type = 5;
  for (size_t i = 0; i < s.candidates.size(); ++i) {
    const CandidateModel& c = s.candidates[i];
    const double n =
        c.prior_scale > 0.0 ? c.effective_parameters : static_cast<double>(c.parameters.size());
    FigureSeries& curve = c.prior_scale > 0.0 ? prior : press;
    curve.x.push_back(n);
    curve.y.push_back(c.press_rms_mm);
    if (std::isfinite(c.exact_loo_rms_mm)) {
      exact.x.push_back(n);
      exact.y.push_back(c.exact_loo_rms_mm);
    }
    if (static_cast<int>(i) == s.chosen) {
      chosen.x.push_back(n);
      chosen.y.push_back(c.press_rms_mm);
    }
    if (static_cast<int>(i) == s.paper) {
      paper.x.push_back(n);
      paper.y.push_back(c.press_rms_mm);
    }
  }
  f.series = {press, exact, paper, chosen};
  if (!prior.x.empty()) f.series.insert(f.series.begin() + 1, prior);
  f.y.min = 0;
  return f;
}

// Parameters of one set missing from the other, with value and standard error.
std::string changedParameterRows(const ModelSelection& s, const KinematicModel& model,
                                 const std::vector<int>& indices, int from, const char* what) {
  std::string md;
  const CandidateModel& c = s.candidates[static_cast<size_t>(from)];
  for (int k : indices) {
    const ElementaryTransform& t = model.chain[static_cast<size_t>(k)];
    md += fmt::format("| {} | `{}` | {:+.4g} | {:.2g} | {} |\n", what, t.parameter_name, c.error[k],
                      c.standard_error[k], parameterUnit(t.motion));
  }
  return md;
}

// How the candidates were made and scored, and the rule, in plain words.
std::string selectionRuleText(const ModelSelection& s) {
  std::string md =
      "Every prefix of the elimination path (the parameters ordered from the weakest) was "
      "fitted by least squares, from all numerically identifiable parameters down through the "
      "paper's rule";
  const bool priors = std::any_of(s.candidates.begin(), s.candidates.end(),
                                  [](const CandidateModel& c) { return c.prior_scale > 0.0; });
  if (priors) {
    double widest = 0.0;
    for (const CandidateModel& c : s.candidates) widest = std::max(widest, c.prior_scale);
    md += fmt::format(
        "; and the largest of them was also fitted with a Gaussian prior on every error of the "
        "robot's geometry (maximum a posteriori), 1, 2 and 4 times the tolerance wide{}",
        widest > 4.0
            ? fmt::format(", and, as that predicted clearly better, up to {:g} times", widest)
            : "");
  }
  md +=
      ". For each, the error on a configuration left out of the fit was estimated from the "
      "fit itself (block PRESS: the leave-one-out residual (I − H)⁻¹ r of each "
      "configuration's rows). ";
  if (priors && s.rule == SelectionRule::kLowestPrior) {
    md +=
        "The prior fit with the lowest estimate is taken: it keeps every parameter, and the "
        "data move each one only as far as they determine it.\n\n";
  } else {
    md +=
        "The paper's set (k(J) ≤ 100) is kept unless another candidate predicts better by "
        "more than one standard error; then that one is taken.\n\n";
  }
  return md;
}

// The section: what was chosen, why, and how it differs from the paper's rule.
template <typename FigureText>
std::string selectionSection(const CalibrationReport& r, const FigureText& figure) {
  if (!r.run.selection) return "";
  const ModelSelection& s = *r.run.selection;
  std::string md = "## Choice of the parameter set\n\n";
  md += selectionRuleText(s);
  md += s.message + ".\n\n";
  md += figure("selection", "Estimated held-out error against the number of parameters");
  if (s.ok && (!s.added_vs_paper.empty() || !s.removed_vs_paper.empty())) {
    md += "Against the paper's rule (values ± σ of the fit that has them):\n\n";
    md += "| | parameter | value | ± σ | unit |\n|---|---|---:|---:|---|\n";
    md += changedParameterRows(s, r.model, s.added_vs_paper, s.chosen, "added");
    md += changedParameterRows(s, r.model, s.removed_vs_paper, s.paper, "removed");
    md += "\n";
  } else if (s.ok) {
    md += "The set chosen is the one the paper's rule keeps.\n\n";
  }
  md += "```\n" + s.curveText() + "```\n\n";
  return md;
}

// ---- end of parameter-set selection --------------------------------------------------------

Figure convergenceFigure(const CalibrationResult& result) {
  Figure f;
  f.title = "Convergence of Levenberg-Marquardt";
  f.x.label = "iteration";
  f.y.label = "position error on the fitted poses (mm)";
  FigureSeries mean, max;
  mean.name = "mean";
  max.name = "max";
  for (const IterationRecord& h : result.history) {
    if (!h.accepted) continue;
    mean.x.push_back(h.iteration);
    mean.y.push_back(h.errors.mean_mm);
    max.x.push_back(h.iteration);
    max.y.push_back(h.errors.max_mm);
  }
  f.series = {mean, max};
  f.y.min = 0;
  return f;
}

Figure parameterFigure(const CalibrationReport& r) {
  Figure f;
  f.title = "Identified parameter errors with their standard errors";
  f.subtitle = "value / sigma: beyond +-2 the error is clearly resolved";
  f.x.label = "";
  f.y.label = "identified error / its standard error";
  FigureSeries s;
  s.style = SeriesStyle::kBoxes;
  s.color = "#2ca02c";
  for (size_t i = 0; i < r.uncertainty.sigmas.size(); ++i) {
    const ParameterSigma& p = r.uncertainty.sigmas[i];
    s.x.push_back(static_cast<double>(i + 1));
    s.y.push_back(p.standard_error > 0 ? p.value / p.standard_error : 0.0);
    s.labels.push_back(p.name);
  }
  // The names upright under the axis, and room for each: they never overlap, whatever the
  // parameter count.
  s.labels_under_axis = true;
  const int count = static_cast<int>(s.x.size());
  f.width_px = std::max(f.width_px, 200 + 22 * count);
  f.height_px = 700;
  f.x.min = 0;
  f.x.max = count + 1;
  f.series = {s};
  f.legend = "off";
  f.extra_commands = {"set arrow from graph 0, first 2 to graph 1, first 2 nohead dt 2",
                      "set arrow from graph 0, first -2 to graph 1, first -2 nohead dt 2"};
  return f;
}

// ---- The sections of the report, in its order ----

// The Markdown of a figure: the image with its caption, or a note that it was not drawn.
class FigureMarkdown {
 public:
  explicit FigureMarkdown(const std::vector<std::string>& drawn) : drawn_(drawn) {}

  std::string operator()(const std::string& name, const std::string& caption) const {
    if (std::find(drawn_.begin(), drawn_.end(), name) == drawn_.end()) {
      return fmt::format("*(figure {} not drawn: gnuplot unavailable)*\n\n", name);
    }
    return fmt::format("![{}]({}.png)\n\n*{}*\n\n", caption, name, caption);
  }

 private:
  const std::vector<std::string>& drawn_;
};

// The title and what was calibrated from what: data, targets, solver, command.
std::string headerSection(const CalibrationReport& r) {
  const CalibrationResult& result = r.run.result;
  std::string md = fmt::format("# Calibration of {}\n\n", r.model.name);
  md += fmt::format("- measurements: `{}`, {} measurements at {} residual rows{}\n", r.data_file,
                    r.data.size(), residualRows(r.data),
                    hasOrientation(r.data) ? " (positions and orientations)" : " (positions)");
  if (!r.model.targets.empty()) {
    std::string names;
    for (const std::string& t : r.model.targets) names += (names.empty() ? "" : ", ") + t;
    md += fmt::format("- targets on the flange: {}\n", names);
  }
  md += fmt::format("- solver: {} after {} iterations ({}); loss: {}\n", statusName(result.status),
                    result.iterations, result.message, r.robust_loss);
  if (!r.command_line.empty()) md += fmt::format("- command: `{}`\n", r.command_line);
  return md + "\n";
}

// The report's units: mm for lengths and degrees for angles, as in its other tables and the
// model table.
struct ReportUnit {
  double scale;
  const char* name;
};
ReportUnit reportUnit(Motion motion) {
  return motion == Motion::kTranslation ? ReportUnit{1.0, "mm"} : ReportUnit{kRadToDeg, "deg"};
}

// What was calibrated from what, the held-out error, whether to trust it, what to look at.
std::string verdictSection(const CalibrationReport& r) {
  if (r.verdict.empty()) return "";
  std::string md = "## Verdict\n\n";
  for (const std::string& line : r.verdict) md += "- " + line + "\n";
  return md + "\n";
}

// The scale of the measured points against the modelled ones, and every large error with its
// cause.
std::string plausibilitySection(const CalibrationReport& r) {
  if (!r.plausibility) return "";
  const PlausibilityCheck& p = *r.plausibility;
  std::string md = "## Is the calibrated robot the robot named?\n\n";
  md += fmt::format(
      "{}. The measured points are {:.4f} times the size of the modelled ones (a "
      "length unit would show as 1000, 25.4 or 0.001).\n\n",
      p.message, p.scale);
  if (p.findings.empty()) return md;
  md += "Large identified errors:\n\n";
  for (const PlausibilityFinding& f : p.findings) md += "- " + f.text + "\n";
  return md + "\n";
}

// Position and orientation errors on the fitted (and validation) poses, before and after.
std::string accuracyTables(const CalibrationReport& r) {
  std::string md = "## Accuracy\n\n";
  md += "Position error |measured − modelled| in mm, before → after calibration.\n\n";
  md += "| poses | count | mean | RMS | 95 % | max |\n|---|---:|---:|---:|---:|---:|\n";
  md += accuracyRows(r.fitted.label, r.fitted.before, r.fitted.after);
  if (r.validation)
    md += accuracyRows(r.validation->label, r.validation->before, r.validation->after);
  md += "\n";
  std::string orientation = orientationRows(r.fitted.label, r.fitted.before, r.fitted.after);
  if (r.validation) {
    orientation += orientationRows(r.validation->label, r.validation->before, r.validation->after);
  }
  if (!orientation.empty()) {
    md += "Orientation error (angle between measured and modelled frames) in degrees:\n\n";
    md += "| poses | count | mean | RMS | 95 % | max |\n|---|---:|---:|---:|---:|---:|\n";
    md += orientation + "\n";
  }
  return md;
}

// The held-out orientation errors of the cross-validation, in one sentence.
std::string heldOutOrientationText(const CalibrationReport& r, const CrossValidationResult& cv) {
  std::string md = "Held-out orientation error (deg): ";
  if (r.cross_validation_frames_only &&
      r.cross_validation_frames_only->orientation_after.count > 0) {
    const AngularErrorStatistics& b = r.cross_validation_frames_only->orientation_after;
    md += fmt::format("frames only mean {} RMS {} max {}; ", number(b.mean_deg), number(b.rms_deg),
                      number(b.max_deg));
  }
  md += fmt::format("calibrated mean {} RMS {} max {}.\n\n", number(cv.orientation_after.mean_deg),
                    number(cv.orientation_after.rms_deg), number(cv.orientation_after.max_deg));
  return md;
}

// The errors on poses the fit did not see, against the frames-only baseline.
std::string heldOutSection(const CalibrationReport& r, const FigureMarkdown& figure) {
  if (!r.cross_validation) return "";
  const CrossValidationResult& cv = *r.cross_validation;
  std::string md = fmt::format(
      "### On poses the fit did not see ({}, {} folds)\n\n"
      "Each pose is predicted by a model fitted without it. The baseline fits only the frames "
      "(world → base, flange → target) with the nominal geometry, cross-validated alike. "
      "Folds hold out whole configurations ({} configurations, {} measurements).{}\n\n",
      crossValidationSchemeName(cv.scheme), cv.fold_count, cv.group_count, cv.pose_count,
      r.run.selection ? " Nested: the parameter set was chosen again inside every fold, "
                        "from its training configurations alone, so the error includes the "
                        "cost of choosing."
                      : "");
  md += "| model | poses | mean | RMS | 95 % | max |\n|---|---:|---:|---:|---:|---:|\n";
  if (r.cross_validation_frames_only) {
    md += crossValidationRows("frames only (before)", *r.cross_validation_frames_only);
  }
  md += crossValidationRows("calibrated (after)", cv);
  md += "\n";
  if (cv.orientation_after.count > 0) md += heldOutOrientationText(r, cv);
  if (r.cross_validation_frames_only) {
    md += figure("cross_validation", "Held-out position error of each pose, before and after");
  }
  return md;
}

std::string framesSection(const CalibrationReport& r) {
  if (!r.frames) return "";
  return "## Frames found in closed form\n\n" +
         fmt::format(
             "Before the iterations, the world and tool frames were found by rigid "
             "registration: {} ({}).\n\n```\n{}```\n\n",
             frameStatusName(r.frames->status), r.frames->message, r.frames->briefReport());
}

// The parameters the analysis kept, and those it removed with the reason.
std::string identifiabilitySection(const IdentifiabilityResult& analysis) {
  std::string md = "## Identifiability\n\n";
  md += fmt::format(
      "{} candidate parameters, {} identifiable; condition number of the scaled Jacobian "
      "{:.3g} → {:.3g} (numerical rank {}, {} equations).\n\n",
      analysis.candidates.size(), analysis.identifiable.size(), analysis.condition_initial,
      analysis.condition_final, analysis.numerical_rank, analysis.equations);
  if (analysis.steps.empty()) return md;
  md += "Removed, in order, and why:\n\n| parameter | k before → after | reason |\n|---|---|---|\n";
  for (const EliminationStep& s : analysis.steps) {
    md += fmt::format("| `{}` | {:.3g} → {:.3g} | {} |\n", s.name, s.condition_before,
                      s.condition_after, s.explanation);
  }
  return md + "\n";
}

// The identified errors with their standard errors and the most correlated pairs.
std::string parametersWithUncertainty(const CalibrationReport& r, const FigureMarkdown& figure) {
  const ParameterUncertainty& u = r.uncertainty;
  std::string md = fmt::format(
      "Standard errors from the residuals and (JᵀJ)⁻¹ (σ = {:.4g}{}, {} degrees "
      "of freedom).\n\n",
      u.sigma_mm, u.sigma_known ? ", stated" : "", u.degrees_of_freedom);
  md +=
      "| # | parameter | nominal | identified error | ± σ | unit "
      "|\n|---:|---|---:|---:|---:|---|\n";
  for (size_t i = 0; i < u.sigmas.size(); ++i) {
    const ParameterSigma& p = u.sigmas[i];
    const ElementaryTransform& t = r.model.chain[static_cast<size_t>(p.parameter)];
    const ReportUnit unit = reportUnit(t.motion);
    md += fmt::format("| {} | `{}` | {:.6g} | {:+.6g} | {:.3g} | {} |\n", i + 1, p.name,
                      t.nominal * unit.scale, p.value * unit.scale, p.standard_error * unit.scale,
                      unit.name);
  }
  md += "\n";
  if (!u.most_correlated.empty()) {
    md += "Most correlated pairs: ";
    for (size_t i = 0; i < std::min<size_t>(5, u.most_correlated.size()); ++i) {
      const CorrelatedPair& c = u.most_correlated[i];
      md += fmt::format("{}`{}`/`{}` {:+.3f}", i ? ", " : "", c.first_name, c.second_name,
                        c.correlation);
    }
    md += ".\n\n";
  }
  return md + figure("parameters", "Each identified error divided by its standard error");
}

// The identified errors alone, and why there are no standard errors.
std::string parametersWithoutUncertainty(const CalibrationReport& r) {
  const CalibrationResult& result = r.run.result;
  std::string md = fmt::format("No standard errors: {}.\n\n", r.uncertainty.message);
  md += "| parameter | identified error | unit |\n|---|---:|---|\n";
  for (int k : result.parameters) {
    const ElementaryTransform& t = r.model.chain[static_cast<size_t>(k)];
    const ReportUnit unit = reportUnit(t.motion);
    md += fmt::format("| `{}` | {:+.6g} | {} |\n", t.parameter_name, result.error[k] * unit.scale,
                      unit.name);
  }
  return md + "\n";
}

std::string parametersSection(const CalibrationReport& r, const FigureMarkdown& figure) {
  return "## Parameters\n\n" + (r.uncertainty.usable() ? parametersWithUncertainty(r, figure)
                                                       : parametersWithoutUncertainty(r));
}

std::string suspiciousSection(const CalibrationReport& r) {
  std::string md = "## Suspicious measurements\n\n";
  if (r.suspicious.empty()) {
    return md + "None: no measurement's weighted residual exceeds 4 times the median.\n\n";
  }
  md +=
      "Weighted residual more than 4 times the median: check these poses (a broken beam, a "
      "wrong seat, a mistyped value).\n\n| line | residual (σ) | × median | position error (mm) |\n"
      "|---:|---:|---:|---:|\n";
  for (const SuspiciousMeasurement& s : r.suspicious) {
    md += fmt::format("| {} | {:.3g} | {:.1f} | {:.3f} |\n", s.source_line, s.weighted_sigma,
                      s.ratio_to_median, s.position_error_mm);
  }
  return md + "\n";
}

// Every fitted pose's position (and orientation) error, before and after.
std::string perPoseSection(const CalibrationReport& r) {
  std::string md = "## Per-pose residuals\n\n| # | line | before (mm) | after (mm) |";
  const bool oriented = hasOrientation(r.data);
  if (oriented) md += " before (deg) | after (deg) |";
  md += "\n|---:|---:|---:|---:|";
  if (oriented) md += "---:|---:|";
  md += "\n";
  for (int i = 0; i < r.data.size(); ++i) {
    const size_t k = static_cast<size_t>(i);
    md +=
        fmt::format("| {} | {} | {} | {} |", i + 1, r.data.measurements[k].source_line,
                    number(r.fitted.before.position_mm[k]), number(r.fitted.after.position_mm[k]));
    if (oriented) {
      md += fmt::format(" {} | {} |", number(r.fitted.before.orientation_deg[k]),
                        number(r.fitted.after.orientation_deg[k]));
    }
    md += "\n";
  }
  return md + "\n";
}

// The calibrated model's table, and the files written.
std::string modelSection(const CalibrationReport& r) {
  std::string md = "## The model\n\n";
  md += fmt::format("`{}`: {} joints, {} parameters. {}\n\n", r.model.name, jointCount(r.model),
                    parameterCount(r.model), r.model.description);
  md += parameterTable(r.model, r.run.result.error) + "\n";
  if (r.outputs.empty()) return md;
  md += "## Files written\n\n";
  for (const std::string& o : r.outputs) md += "- `" + o + "`\n";
  return md + "\n";
}

}  // namespace

std::string calibrationReportMarkdown(const CalibrationReport& r,
                                      const std::vector<std::string>& figures_drawn) {
  const FigureMarkdown figure(figures_drawn);
  std::string md = headerSection(r);
  md += verdictSection(r);
  md += accuracyTables(r);
  md += heldOutSection(r, figure);
  md += figure("residuals", "Position error of each fitted pose, before and after");
  md += figure("convergence", "Mean and maximum error during the iterations");
  md += fitQualitySection(r);
  md += plausibilitySection(r);
  md += weightsSection(r);
  md += framesSection(r);
  md += selectionSection(r, figure);
  md += identifiabilitySection(r.run.analysis);
  md += parametersSection(r, figure);
  md += jointErrorSection(r.joint_errors,
                          figure("joint_errors", "Each joint's error at the measured poses"));
  if (!r.joint_errors_left_out.empty()) md += "**" + r.joint_errors_left_out + ".**\n\n";
  md += suspiciousSection(r);
  md += perPoseSection(r);
  md += modelSection(r);
  return md;
}

std::vector<std::string> writeCalibrationReport(const CalibrationReport& r,
                                                const std::string& folder) {
  std::error_code ec;
  std::filesystem::create_directories(folder, ec);
  if (ec) throw InputError("report: cannot create folder '" + folder + "': " + ec.message());
  std::vector<std::string> written, drawn;
  std::vector<std::pair<std::string, Figure>> figures;
  figures.emplace_back("residuals", residualFigure(r));
  figures.emplace_back("convergence", convergenceFigure(r.run.result));
  if (r.uncertainty.usable() && !r.uncertainty.sigmas.empty()) {
    figures.emplace_back("parameters", parameterFigure(r));
  }
  if (r.run.selection && r.run.selection->ok) {
    figures.emplace_back("selection", selectionFigure(*r.run.selection));
  }
  if (!r.joint_errors.joints.empty()) {
    figures.emplace_back("joint_errors", jointErrorFigure(r.model, r.run.result.error, r.data));
  }
  if (r.cross_validation && r.cross_validation_frames_only && r.cross_validation->usable() &&
      r.cross_validation_frames_only->usable()) {
    figures.emplace_back("cross_validation", crossValidationFigure(*r.cross_validation_frames_only,
                                                                   *r.cross_validation));
  }
  bool have_gnuplot = true;
  try {
    findGnuplot();
  } catch (const InputError&) {
    have_gnuplot = false;
  }
  for (const auto& [name, f] : figures) {
    if (!have_gnuplot) break;
    const RenderedFigure out = renderFigure(f, (std::filesystem::path(folder) / name).string());
    drawn.push_back(name);
    for (const std::string& p : {out.csv_path, out.script_path, out.png_path, out.svg_path}) {
      if (!p.empty()) written.push_back(p);
    }
  }
  const std::string md = (std::filesystem::path(folder) / "report.md").string();
  writeFileAtomically(md, calibrationReportMarkdown(r, drawn));
  written.push_back(md);
  if (r.cross_validation) {
    const std::string csv = (std::filesystem::path(folder) / "held_out_poses.csv").string();
    writeFileAtomically(csv, heldOutPosesCsv(*r.cross_validation));
    written.push_back(csv);
  }
  return written;
}

}  // namespace kincal
