// kincal: a whole calibration from tracker measurements, step by step.
#include "kincal/identify/calibration_workflow.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <limits>
#include <map>

#include "kincal/identify/identifiability.hpp"
#include "kincal/input_error.hpp"
#include "kincal/measure/error_statistics.hpp"
#include "kincal/measure/robust_loss.hpp"
#include "kincal/model/units.hpp"
#ifdef KINCAL_HAVE_CERES
#include "kincal/identify/ceres_calibration.hpp"
#endif

namespace kincal {
namespace {

/// Above this RMS error (mm) of the nominal model, the measurements are plainly in another
/// frame than the model's world: FrameRegistrationMode::kAuto finds the frames first.
constexpr double kAutoRegisterRms_mm = 10.0;

/// Exact leave-one-configuration-out refits for the selection's curve up to this many
/// configurations (beyond, they would cost more than the rest of the run).
constexpr int kMaxConfigurationsForExactPoints = 200;

std::string solverName(SolverChoice solver) {
  return solver == SolverChoice::kKincal ? "kincal" : "ceres";
}

std::string name(const CalibrationWorkflowOptions& o, const std::string& setting) {
  return settingName(o.spelling, setting);
}

/// The settings of runCalibration.
CalibrationRunOptions runOptionsOf(const CalibrationWorkflowOptions& o) {
  CalibrationRunOptions run_options;
  run_options.analysis = o.analysis;
  run_options.solver = o.solver_options;
  run_options.solver.scaling = o.analysis.scaling;
  run_options.reanalyze_at_estimate = o.reanalyze;
  run_options.selection = o.selection;
  // The Ceres comparator solves plain least squares: with it, cv chooses among the prefixes.
  run_options.prior_candidates = o.solver == SolverChoice::kKincal;
  run_options.choose_joint_error_families = o.joint_errors.mode == JointErrorSetting::Mode::kAuto;
  return run_options;
}

SolverOptions solverOptionsOf(const CalibrationWorkflowOptions& o) {
  SolverOptions solver = o.solver_options;
  solver.scaling = o.analysis.scaling;
  return solver;
}

CalibrationResult solveWith(const CalibrationWorkflowOptions& o, const KinematicModel& model,
                            const MeasurementSet& data, const std::vector<int>& parameters) {
#ifdef KINCAL_HAVE_CERES
  if (o.solver == SolverChoice::kCeres) {
    return calibrateWithCeres(model, data, parameters, solverOptionsOf(o));
  }
#endif
  return calibrate(model, data, parameters, solverOptionsOf(o));
}

std::string orientationFrameText(const FrameEstimate& frames) {
  const Eigen::AngleAxisd turn(frames.R_instrument_world);
  return fmt::format(
      "orientations in a frame of their own, turned {:.3f} deg about ({:.3f}, {:.3f}, {:.3f}) "
      "against the position frame: rms {:.3f} -> {:.3f} deg\n",
      turn.angle() * kRadToDeg, turn.axis().x(), turn.axis().y(), turn.axis().z(),
      frames.orientation_rms_deg_tool_only, frames.orientation_rms_deg);
}

std::string accuracyLine(const std::string& label, const MeasurementErrors& before,
                         const MeasurementErrors& after) {
  const ErrorStatistics b = statisticsOf(before.position_mm);
  const ErrorStatistics a = statisticsOf(after.position_mm);
  std::string line = fmt::format(
      "{}: position mean {:.4f} -> {:.4f} mm, rms {:.4f} -> {:.4f} mm, p95 {:.4f} -> {:.4f} mm, "
      "max {:.4f} -> {:.4f} mm",
      label, b.mean_mm, a.mean_mm, b.rms_mm, a.rms_mm, b.p95_mm, a.p95_mm, b.max_mm, a.max_mm);
  const AngularErrorStatistics ob = orientationStatistics(before);
  const AngularErrorStatistics oa = orientationStatistics(after);
  if (oa.count > 0) {
    line += fmt::format("; orientation mean {:.4f} -> {:.4f} deg, max {:.4f} -> {:.4f} deg",
                        ob.mean_deg, oa.mean_deg, ob.max_deg, oa.max_deg);
  }
  return line + "\n";
}

/// One run of the workflow: the result it fills and the steps that fill it.
class Workflow {
 public:
  Workflow(const KinematicModel& model, const MeasurementSet& measured,
           const CalibrationWorkflowOptions& options,
           const std::optional<MeasurementSet>& validation, const WorkflowListener& listener) {
    r_.log = WorkflowLog(listener);
    r_.options = options;
    r_.given_model = model;
    r_.model = model;
    r_.measured = measured;
    r_.data = measured;
    r_.validation = validation;
  }

  CalibrationWorkflowResult run() {
    r_.log.note(fmt::format("model {}: {} parameters; data {}: {} measurements, {} equations{}\n",
                            r_.model.name, parameterCount(r_.model), r_.measured.source,
                            r_.data.size(), residualRows(r_.data),
                            hasOrientation(r_.data) ? " (positions and orientations)" : ""));
    const std::optional<CrossValidationOptions> cv =
        o().cross_validation.resolve(groupCount(configurationGroups(r_.data)));
    if (!placeFrames()) return finish();
    noteAddedFrameParameters();
    chooseCandidates();
    if (!solveWithChecks()) return finish();
    if (!acceptSolve()) return finish();
    if (!acceptPlausibility()) return finish();
    describeFit();
    checkOnValidation();
    crossValidateRun(cv);
    noteVerdict();
    return finish();
  }

 private:
  const CalibrationWorkflowOptions& o() const { return r_.options; }
  Eigen::VectorXd start() const { return Eigen::VectorXd::Zero(parameterCount(r_.model)); }

  CalibrationWorkflowResult finish() {
    r_.log.detach();
    return std::move(r_);
  }

  bool registering(double nominal_rms_mm) const {
    switch (o().register_frames) {
      case FrameRegistrationMode::kAuto:
        return nominal_rms_mm > kAutoRegisterRms_mm;
      case FrameRegistrationMode::kNone:
        return false;
      default:
        return true;
    }
  }

  /// The frames in closed form, when the measurements are in a frame of their own (or only the
  /// orientation frames). False, with the status set, when they cannot be found.
  bool placeFrames() {
    r_.nominal_rms_mm =
        statisticsOf(measurementErrors(r_.model, start(), r_.data).position_mm).rms_mm;
    FrameRegistrationOptions registration;
    registration.orientation_frame = o().orientation_frame;
    FrameEstimate estimate;
    if (!registering(r_.nominal_rms_mm)) {
      if (hasOrientation(r_.data)) placeOrientationFramesOnly(registration);
      return true;
    }
    registration.estimate_tool = o().register_frames != FrameRegistrationMode::kWorld;
    r_.model = withRegisteredFrames(r_.model, r_.data, registration, &estimate);
    r_.frames = estimate;
    if (estimate.orientation_frame_estimated) {
      r_.data = inPositionFrame(r_.measured, estimate.R_instrument_world);
      r_.log.note(orientationFrameText(estimate));
    }
    if (!estimate.usable()) {
      r_.status = WorkflowStatus::kFramesNotFound;
      r_.message = fmt::format("the frames could not be found ({}): {}",
                               frameStatusName(estimate.status), estimate.message);
      return false;
    }
    r_.log.note(fmt::format("frames found in closed form{}: rms {:.3f} -> {:.3f} mm\n",
                            o().register_frames == FrameRegistrationMode::kAuto
                                ? fmt::format(" (the nominal model is {:.1f} mm rms off: {} auto)",
                                              r_.nominal_rms_mm, name(o(), "register"))
                                : "",
                            estimate.initial.rms_mm, estimate.final.rms_mm));
    return true;
  }

  void placeOrientationFramesOnly(const FrameRegistrationOptions& registration) {
    FrameEstimate estimate;
    r_.model = withOrientationFrames(r_.model, r_.data, registration, &estimate);
    if (!estimate.orientation_frame_estimated) return;
    r_.data = inPositionFrame(r_.measured, estimate.R_instrument_world);
    r_.log.note(orientationFrameText(estimate));
    estimate.status = FrameStatus::kConverged;
    estimate.message = fmt::format("orientation frames only ({} none)", name(o(), "register"));
    r_.frames = estimate;
  }

  /// Says how many parameters the frames added, so that the counts that follow add up.
  void noteAddedFrameParameters() {
    const int added = parameterCount(r_.model) - parameterCount(r_.given_model);
    if (added <= 0) return;
    r_.log.note(fmt::format("the frames add {} parameter{}: {} in all\n", added,
                            added == 1 ? "" : "s", parameterCount(r_.model)));
  }

  /// The parameters the analysis may keep: free/fix, or exactly `only` and the frames.
  /// The joint error terms of the families asked for, added to the model as candidates. With
  /// auto, a family is added only when the distinct poses give at least twice as many equations
  /// as the candidates with it: fewer, and its fit would follow the noise.
  void addJointErrorTerms() {
    std::vector<JointErrorFamily> families = o().joint_errors.familiesFor(o().selection);
    const std::vector<JointErrorFamily> present = jointErrorFamilies(r_.model);
    families.erase(std::remove_if(families.begin(), families.end(),
                                  [&](JointErrorFamily f) {
                                    return std::find(present.begin(), present.end(), f) !=
                                           present.end();
                                  }),
                   families.end());
    const bool automatic = o().joint_errors.mode == JointErrorSetting::Mode::kAuto;
    if (automatic && o().selection != ParameterSelection::kCrossValidation) {
      r_.log.note(fmt::format("joint errors: none ({} auto chooses them with {} cv only)\n",
                              name(o(), "joint-errors"), name(o(), "select")));
    }
    if (families.empty()) return;
    JointErrorRequest request = o().joint_errors.request;
    request.families = families;
    const size_t before = r_.model.joint_errors.terms.size();
    KinematicModel with_terms = withJointErrorTerms(r_.model, request, configurations(r_.data));
    if (automatic) with_terms = affordableFamilies(with_terms, families);
    if (with_terms.joint_errors.terms.size() == before) return;
    r_.model = std::move(with_terms);
    r_.log.note(jointErrorTermsText(r_.model, before));
  }

  /// `model` without the families (of `added`) whose terms the data cannot afford, each named.
  KinematicModel affordableFamilies(const KinematicModel& model,
                                    const std::vector<JointErrorFamily>& added) {
    const std::vector<int> candidates = candidatesOf(model);
    const int equations = distinctPoses(r_.data).equations;
    size_t count = geometryCandidates(model, candidates).size();
    std::vector<JointErrorFamily> drop;
    for (JointErrorFamily family : added) {
      size_t terms = 0;
      for (int k : jointErrorParameters(model, family)) {
        terms += std::find(candidates.begin(), candidates.end(), k) != candidates.end() ? 1 : 0;
      }
      if (equations >= 2 * static_cast<int>(count + terms)) {
        count += terms;
        continue;
      }
      drop.push_back(family);
      r_.log.note(fmt::format(
          "joint errors: {} not tried: {} equations, fewer than twice the {} candidates with its "
          "{} terms; measure more poses to let the data judge it\n",
          jointErrorFamilyName(family), equations, count + terms, terms));
    }
    return drop.empty() ? model : withoutJointErrorFamilies(model, drop);
  }

  /// The candidates of `model`: the defaults with free and fix, or only.
  std::vector<int> candidatesOf(const KinematicModel& model) const {
    const std::string free = name(o(), "free"), fix = name(o(), "fix");
    if (o().only.empty()) return candidateParameters(model, o().free, o().fix, free, fix);
    std::vector<std::string> names = o().only;
    if (r_.frames || hasOrientation(r_.data)) {
      for (int k : frameParameters(model, defaultFreeParameters(model))) {
        names.push_back(model.chain[static_cast<size_t>(k)].parameter_name);
      }
    }
    KinematicModel none_free = model;
    for (ElementaryTransform& t : none_free.chain) t.identify = false;
    return candidateParameters(none_free, names, o().fix, free, fix);
  }

  static std::string jointErrorTermsText(const KinematicModel& model, size_t first) {
    std::string text = "joint errors: candidate terms";
    for (JointErrorFamily family : jointErrorFamilies(model)) {
      std::map<int, int> per_joint;
      for (size_t k = first; k < model.joint_errors.terms.size(); ++k) {
        const JointErrorTerm& term = model.joint_errors.terms[k];
        if (term.family == family) ++per_joint[term.joint];
      }
      if (per_joint.empty()) continue;
      std::string joints;
      for (const auto& [joint, count] : per_joint) {
        joints += fmt::format("{}{} {}", joints.empty() ? "" : ", ",
                              model.joints[static_cast<size_t>(joint)].name, count);
      }
      text += fmt::format("; {} ({})", jointErrorFamilyName(family), joints);
    }
    return text + "\n";
  }

  void chooseCandidates() {
    r_.start_quality = assessFitQuality(r_.model, start(), r_.data);
    if (r_.start_quality.poor) {
      r_.log.note(fmt::format("at the start{}: {}; the solver may still find the rest\n",
                              r_.frames ? " (after the closed-form frames)" : "",
                              r_.start_quality.message));
    }
    addJointErrorTerms();
    r_.candidates = candidatesOf(r_.model);
    r_.equations = residualRows(r_.data);
  }

  /// Analyses the candidates on `data` and solves from the nominal start, with the solver and
  /// the selection asked for.
  CalibrationRun solve(const MeasurementSet& data) {
    CalibrationRun run;
    const auto analyzeAtStart = [&] {
      run.analysis = analyzeIdentifiability(r_.model, weightedJacobian(r_.model, data, start()),
                                            r_.candidates, o().analysis);
      run.nominal_analysis = run.analysis;
    };
    if (const std::string refusal = tooFewEquations(data, requiredCandidates());
        !refusal.empty()) {
      analyzeAtStart();
      run.result.status = SolverStatus::kInvalidProblem;
      run.result.message = refusal;
      run.result.parameters = run.analysis.identifiable;
      run.result.error = start();
      return run;
    }
    CalibrationRunOptions run_options = runOptionsOf(o());
    if (r_.model_all_joint_errors) run_options.choose_joint_error_families = false;
    if (o().selection == ParameterSelection::kCrossValidation) {
      if (run_options.choose_joint_error_families && hasJointErrors(r_.model)) {
        // The families chosen first (without the curve), then the set solved on the model that
        // holds only them.
        run_options.selection_curve = false;
        run = runCalibration(r_.model, data, r_.candidates, run_options, start());
        if (!run.family_trials.empty()) keepChosenFamilies(run);
        run_options.choose_joint_error_families = false;
        run_options.selection_curve = true;
      }
      run = runCalibration(r_.model, data, r_.candidates, run_options, start());
      if (o().solver != SolverChoice::kKincal && run.selection && run.selection->ok) {
        run.result = solveWith(o(), r_.model, data, run.analysis.identifiable);
      }
    } else if (o().solver == SolverChoice::kKincal) {
      run = runCalibration(r_.model, data, r_.candidates, run_options, start());
    } else {
      analyzeAtStart();
      run.result = solveWith(o(), r_.model, data, run.analysis.identifiable);
    }
    warnOfFewEquations(data, run);
    return run;
  }

  /// After the data chose the joint error families: the model keeps those alone, and the
  /// candidates follow by name; the whole model is kept for the nested cross-validation, which
  /// makes the choice again in every fold. The choice is made once; later solves keep it.
  void keepChosenFamilies(const CalibrationRun& run) {
    r_.log.note(familyTrialsText(run.family_trials));
    r_.model_all_joint_errors = r_.model;
    r_.candidates_all_joint_errors = r_.candidates;
    r_.family_trials = run.family_trials;
    std::vector<JointErrorFamily> drop;
    for (JointErrorFamily family : jointErrorFamilies(r_.model)) {
      if (std::find(run.joint_error_families.begin(), run.joint_error_families.end(), family) ==
          run.joint_error_families.end()) {
        drop.push_back(family);
      }
    }
    if (drop.empty()) return;
    const KinematicModel all = r_.model;
    r_.model = withoutJointErrorFamilies(all, drop);
    std::vector<int> kept;
    for (int k : r_.candidates) {
      const int index = findParameter(r_.model, all.chain[static_cast<size_t>(k)].parameter_name);
      if (index >= 0) kept.push_back(index);
    }
    r_.candidates = kept;
  }

  /// The candidates the data must at least determine: with the joint errors chosen by the data,
  /// the geometry's (the families are tried only when affordable).
  size_t requiredCandidates() const {
    if (o().joint_errors.mode != JointErrorSetting::Mode::kAuto) return r_.candidates.size();
    return geometryCandidates(r_.model, r_.candidates).size();
  }

  void warnOfFewEquations(const MeasurementSet& data, const CalibrationRun& run) {
    const int equations = residualRows(data);
    if (equations < 2 * static_cast<int>(run.analysis.identifiable.size())) {
      r_.log.warning(fmt::format(
          "only {} equations for {} parameters: the fit will follow the noise; the paper "
          "recommends 2 to 3 times as many equations as parameters",
          equations, run.analysis.identifiable.size()));
    }
  }

  /// Alternates the instrument's orientation frame (closed form, given the fit) with the fit.
  void refineOrientationFrame() {
    FrameEstimate& frames = *r_.frames;
    for (int round = 0; round < 8 && r_.run.result.usable(); ++round) {
      const Eigen::Matrix3d R =
          refineInstrumentRotation(r_.model, r_.run.result.error, r_.measured);
      const double change = Eigen::AngleAxisd(R * frames.R_instrument_world.transpose()).angle();
      frames.R_instrument_world = R;
      r_.data = reoriented(r_.data, r_.measured, R);
      if (change < 1e-9) break;
      r_.run = solve(r_.data);
    }
    r_.log.note("instrument orientation frame refined with the fit: " +
                orientationFrameText(frames));
  }

  /// The solve with the set-up checks around it: the instrument's orientation frame refined, a
  /// poor fit refused (false), the weights estimated.
  bool solveWithChecks() {
    r_.run = solve(r_.data);
    if (r_.frames && r_.frames->orientation_frame_estimated) refineOrientationFrame();
    r_.fit_quality =
        assessFitQuality(r_.model, r_.run.result.usable() ? r_.run.result.error : start(), r_.data);
    if (r_.run.result.usable() && r_.fit_quality.poor && refusePoorFit()) {
      noteRun();
      return false;
    }
    r_.data_given_weights = r_.data;
    if (r_.run.result.usable() && o().weights == WeightsMode::kAuto) estimateWeights();
    if (r_.run.selection) addExactPoints();
    noteRun();
    return true;
  }

  /// Diagnoses a poor fit; refuses it (true) unless it was accepted, which is a warning.
  bool refusePoorFit() {
    DiagnosisOptions options;
    options.estimate_tool = o().register_frames != FrameRegistrationMode::kWorld;
    r_.diagnosis = diagnoseSetUp(r_.given_model, r_.measured, options);
    r_.log.detail(describeDiagnosis(*r_.diagnosis, 3));
    const std::string what = fmt::format(
        "the fit does not explain the measurements: {}. Tried: {}. A set-up mistake is likely (a "
        "frame, a unit, an orientation convention, a joint's sign or zero); `kincal diagnose` "
        "tests the usual ones",
        r_.fit_quality.message, triedSummary(r_.frames, r_.run.result));
    if (o().accept_poor_fit) {
      r_.log.warning(fmt::format("{}; the model is written as asked ({})", what,
                                 name(o(), "accept-poor-fit")));
      return false;
    }
    r_.status = WorkflowStatus::kPoorFit;
    r_.message = fmt::format("{}; no model written ({} writes it anyway)", what,
                             name(o(), "accept-poor-fit"));
    return true;
  }

  /// Weights from the residuals (variance components) for the sigmas the data does not state;
  /// the problem is solved again with them, from the nominal start.
  void estimateWeights() {
    VarianceComponentResult w =
        estimateVarianceComponents(r_.model, r_.data, r_.run.analysis.identifiable,
                                   solverOptionsOf(o()), {}, r_.run.result.error);
    if (!w.anyEstimated() || !w.converged) return;
    r_.log.note(weightsText(w));
    r_.data = w.data;
    r_.run = solve(r_.data);
    r_.weights = std::move(w);
  }

  static std::string weightsText(const VarianceComponentResult& weights) {
    std::string text =
        fmt::format("weights from the residuals (variance components, {}):\n", weights.message);
    for (const VarianceComponent& c : weights.components) {
      const double scale = c.orientation ? kRadToDeg : 1.0;
      const char* unit = c.orientation ? "deg" : "mm";
      if (c.estimated) {
        text += fmt::format(
            "  sigma {:<24} {:.4g} +- {:.2g} {} (was {:.4g}; redundancy {:.1f} of {} rows)\n",
            c.name(), c.sigma * scale, c.standard_error * scale, unit, c.sigma_given * scale,
            c.redundancy, c.rows);
      } else {
        text += fmt::format("  sigma {:<24} {:.4g} {} (stated, kept)\n", c.name(), c.sigma * scale,
                            unit);
      }
    }
    return text;
  }

  /// Exact leave-one-configuration-out refits of the chosen, the paper's and the largest
  /// candidate, for the curve, when there are few enough configurations for it to be quick.
  void addExactPoints() {
    ModelSelection& selection = *r_.run.selection;
    if (selection.group_count > kMaxConfigurationsForExactPoints || !selection.ok) return;
    const ModelSelectionOptions options = selectionOptions(r_.model, runOptionsOf(o()));
    addExactLeaveOneOut(r_.model, r_.data, options, {0, selection.chosen, selection.paper},
                        &selection);
  }

  /// The identifiability analyses of the run (or the choice of the parameter set) and the
  /// solver's few lines.
  void noteRun() {
    const CalibrationRun& run = r_.run;
    if (run.selection) {
      r_.log.note(run.analysis.pathReport() + run.selection->curveText() +
                  run.selection->briefReport(r_.model));
    } else {
      r_.log.note(run.nominal_analysis.fullReport(o().analysis.condition_threshold));
      if (run.stages == 2) {
        r_.log.note("re-analysis at the estimate changed the identifiable set; solved again:\n" +
                    run.analysis.fullReport(o().analysis.condition_threshold));
      }
    }
    r_.log.note(run.result.briefReport());
  }

  /// A failed solve must not be used; the iteration limit is a warning.
  bool acceptSolve() {
    const CalibrationResult& result = r_.run.result;
    if (!result.usable()) {
      r_.status = WorkflowStatus::kSolverFailed;
      r_.message = fmt::format("calibration failed ({}): {}; no model written",
                               statusName(result.status), result.message);
      return false;
    }
    if (result.status == SolverStatus::kIterationLimit) {
      r_.log.warning(
          "the solver stopped at its iteration limit before converging; the model is "
          "the best found so far");
    }
    return true;
  }

  /// The calibrated robot must be the one named: a units slip or another robot is refused
  /// (diagnosed, the better alternative named) unless accepted; a large error with a known
  /// cause is a warning that names it.
  bool acceptPlausibility() {
    r_.plausibility = checkPlausibility(r_.model, r_.run.result.error, r_.data, o().plausibility,
                                        parametersCarryingFrames(r_.model, r_.run.analysis));
    notePlausibilityCauses();
    if (r_.plausibility.plausible) return true;
    compareAlternatives();
    std::string what = "the calibrated robot is not plausible: " + r_.plausibility.message;
    if (r_.better_model) {
      what += fmt::format(
          "; {} fits the data better ({:.3f} mm rms after the frames, against "
          "{:.3f} mm for {})",
          *r_.better_model, r_.better_model_rms_mm, r_.named_model_rms_mm, r_.given_model.name);
    }
    const std::string accept = name(o(), "accept-implausible");
    // A poor fit accepted has been diagnosed and written as asked: its robot is a warning too.
    if (o().accept_implausible || (r_.fit_quality.poor && o().accept_poor_fit)) {
      r_.log.warning(fmt::format("{}; the model is written as asked ({})", what, accept));
      return true;
    }
    std::string detail = r_.plausibility.explanation();
    if (!r_.diagnosis) {  // (a poor fit accepted has printed its diagnosis already)
      DiagnosisOptions options;
      options.estimate_tool = o().register_frames != FrameRegistrationMode::kWorld;
      r_.diagnosis = diagnoseSetUp(r_.given_model, r_.measured, options);
      detail += describeDiagnosis(*r_.diagnosis, 3);
    }
    r_.log.detail(detail);
    r_.status = WorkflowStatus::kImplausible;
    r_.message = fmt::format("{}; no model written ({} writes it anyway)", what, accept);
    return false;
  }

  /// Large errors with a known cause: a joint zero from another convention is a warning with
  /// its fix; frames far from the model's (where the instrument stands, an unmeasured tool) are
  /// a note, since finding them is the calibration's job.
  void notePlausibilityCauses() {
    std::string frames;
    for (const PlausibilityFinding& f : r_.plausibility.findings) {
      if (f.kind == PlausibilityFinding::Kind::kJointConvention) r_.log.warning(f.text);
      if (f.kind != PlausibilityFinding::Kind::kFrame) continue;
      const bool length =
          r_.model.chain[static_cast<size_t>(f.parameter)].motion == Motion::kTranslation;
      frames += fmt::format("{}{} {:+.1f} {}", frames.empty() ? "" : ", ", f.name,
                            length ? f.error : f.error * kRadToDeg, length ? "mm" : "deg");
    }
    if (!frames.empty()) {
      r_.log.note(
          "frames far from the model's, identified from the data (where the instrument "
          "stands, an unmeasured tool): " +
          frames + "\n");
    }
  }

  /// The position rms of `model` after its frames are found in closed form (nominal geometry).
  double rmsAfterFrames(const KinematicModel& model) const {
    FrameRegistrationOptions registration;
    registration.orientation_frame = OrientationFrameMode::kNone;
    FrameEstimate estimate;
    const KinematicModel placed = withRegisteredFrames(model, r_.measured, registration, &estimate);
    if (!estimate.usable()) return std::numeric_limits<double>::infinity();
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(parameterCount(placed));
    return statisticsOf(measurementErrors(placed, zero, r_.measured).position_mm).rms_mm;
  }

  /// The alternative with as many joints that the data fit best, when it fits clearly better
  /// than the model named.
  void compareAlternatives() {
    if (o().alternatives.empty()) return;
    r_.named_model_rms_mm = rmsAfterFrames(r_.given_model);
    double best = std::numeric_limits<double>::infinity();
    for (const KinematicModel& m : o().alternatives) {
      if (m.name == r_.given_model.name || jointCount(m) != jointCount(r_.given_model)) continue;
      const double rms = rmsAfterFrames(m);
      if (rms < best) {
        best = rms;
        r_.better_model = m.name;
      }
    }
    if (!r_.better_model || !(best < 0.5 * r_.named_model_rms_mm)) {
      r_.better_model.reset();
      return;
    }
    r_.better_model_rms_mm = best;
  }

  /// The accuracy on the fitted poses, the parameters with their standard errors, and the
  /// measurements that look wrong.
  void describeFit() {
    const CalibrationResult& result = r_.run.result;
    r_.fitted = {"fitted poses", measurementErrors(r_.model, start(), r_.data),
                 measurementErrors(r_.model, result.error, r_.data)};
    r_.log.note(accuracyLine("fitted poses", r_.fitted.before, r_.fitted.after));
    r_.uncertainty = estimateUncertainty(r_.model, r_.data, result);
    noteParameters();
    if (hasJointErrors(r_.model) || !r_.family_trials.empty()) {
      r_.joint_error_summary = summarizeJointErrors(r_.model, result.error, r_.uncertainty,
                                                    r_.data, r_.family_trials);
      if (hasJointErrors(r_.model)) r_.log.note(r_.joint_error_summary.jointsText());
    }
    r_.suspicious = findSuspiciousMeasurements(r_.model, result.error, r_.data);
    for (const SuspiciousMeasurement& s : r_.suspicious) {
      r_.log.warning(fmt::format(
          "{}:{}: suspicious measurement: residual {:.3g} sigma, {:.1f} times the median "
          "({:.3f} mm){}",
          r_.measured.source, s.source_line, s.weighted_sigma, s.ratio_to_median,
          s.position_error_mm,
          o().solver_options.loss.loss == RobustLoss::kNone
              ? fmt::format("; {} cauchy would let it count less", name(o(), "robust"))
              : ""));
    }
  }

  void noteParameters() {
    const CalibrationResult& result = r_.run.result;
    const ParameterUncertainty& u = r_.uncertainty;
    std::string text =
        fmt::format("identified parameters{}:\n", u.usable() ? " (+- one standard error)" : "");
    for (size_t i = 0; i < result.parameters.size(); ++i) {
      const int k = result.parameters[i];
      const ElementaryTransform& t = r_.model.chain[static_cast<size_t>(k)];
      const std::string sigma =
          u.usable() ? fmt::format(" +- {:.6f}", u.sigmas[i].standard_error) : "";
      text += fmt::format("  {:<18} {:>+14.6f}{} {}\n", t.parameter_name, result.error[k], sigma,
                          parameterUnit(t.motion));
    }
    r_.log.note(text);
    if (!u.usable()) r_.log.warning("no standard errors: " + u.message);
  }

  void checkOnValidation() {
    if (!r_.validation) return;
    const std::string& source = r_.validation->source;
    r_.validation_accuracy = AccuracyComparison{
        "validation " + source, measurementErrors(r_.model, start(), *r_.validation),
        measurementErrors(r_.model, r_.run.result.error, *r_.validation)};
    r_.log.note(accuracyLine("validation " + source + " (not used for fitting)",
                             r_.validation_accuracy->before, r_.validation_accuracy->after));
  }

  /// Cross-validation by whole configurations, against the frames-only baseline, and with the
  /// weights as given when they were estimated. With select cv the choice is made again inside
  /// every fold (nested).
  void crossValidateRun(const std::optional<CrossValidationOptions>& cv_options) {
    if (!cv_options || o().solver != SolverChoice::kKincal) return;
    // With the joint error families chosen by the data, every fold chooses them again from all.
    const bool all = r_.model_all_joint_errors.has_value();
    const KinematicModel& fold_model = all ? *r_.model_all_joint_errors : r_.model;
    const std::vector<int>& fold_candidates = all ? r_.candidates_all_joint_errors : r_.candidates;
    const FitFunction calibrated_fit = makeCalibrationRunFit(
        fold_model, fold_candidates, runOptionsOf(o()),
        Eigen::VectorXd::Zero(parameterCount(fold_model)));
    FittedModel nominal;
    nominal.ok = true;
    nominal.model = r_.model;
    nominal.error = start();
    r_.cross_validation = crossValidate(r_.data, *cv_options, calibrated_fit, {}, nominal);
    const std::vector<int> frames = frameParameters(r_.model, r_.candidates);
    if (!frames.empty()) {
      const FitFunction frames_fit =
          makeCalibrationFit(r_.model, frames, o().analysis, solverOptionsOf(o()), start());
      r_.cross_validation_frames_only =
          crossValidate(r_.data, *cv_options, frames_fit, {}, nominal);
    }
    r_.log.note(crossValidationLine() + "\n");
    if (!r_.weights) return;
    r_.cross_validation_given_weights =
        crossValidate(r_.data_given_weights, *cv_options, calibrated_fit, {}, nominal);
    const CrossValidationResult& g = *r_.cross_validation_given_weights;
    if (g.usable() && r_.cross_validation->usable()) r_.log.note(weightsChangeLine() + "\n");
  }

  void noteVerdict() {
    std::string text = "verdict:\n";
    for (const std::string& line : r_.verdict()) text += "  " + line + "\n";
    r_.log.note(text);
  }

  /// Frames only -> calibrated, on held-out poses.
  std::string crossValidationLine() const {
    const CrossValidationResult& cv = *r_.cross_validation;
    std::string line = fmt::format(
        "cross-validation ({}, {} folds of whole configurations: {} configurations, {} "
        "measurements{}), error on held-out poses:",
        crossValidationSchemeName(cv.scheme), cv.fold_count, cv.group_count, cv.pose_count,
        r_.run.selection ? "; nested: the parameter set chosen again inside every fold" : "");
    const std::optional<CrossValidationResult>& frames_only = r_.cross_validation_frames_only;
    if (frames_only && frames_only->usable()) {
      line += fmt::format(" frames only rms {:.4f} mm, max {:.4f} mm", frames_only->after.rms_mm,
                          frames_only->after.max_mm);
      if (frames_only->orientation_after.count > 0) {
        line +=
            fmt::format(" (orientation rms {:.4f} deg)", frames_only->orientation_after.rms_deg);
      }
      line += " ->";
    }
    if (!cv.usable()) return line + " failed: " + cv.message;
    line +=
        fmt::format(" calibrated rms {:.4f} mm, max {:.4f} mm", cv.after.rms_mm, cv.after.max_mm);
    if (cv.orientation_after.count > 0) {
      line += fmt::format(" (orientation rms {:.4f} deg)", cv.orientation_after.rms_deg);
    }
    return line;
  }

  /// What the estimated weights changed on the held-out poses.
  std::string weightsChangeLine() const {
    const CrossValidationResult& given = *r_.cross_validation_given_weights;
    const CrossValidationResult& cv = *r_.cross_validation;
    std::string change = fmt::format(
        "held-out poses, weighted by the stated or default sigmas -> by the estimated ones: "
        "position rms {:.4f} -> {:.4f} mm",
        given.after.rms_mm, cv.after.rms_mm);
    if (cv.orientation_after.count > 0) {
      change += fmt::format(", orientation rms {:.4f} -> {:.4f} deg",
                            given.orientation_after.rms_deg, cv.orientation_after.rms_deg);
    }
    return change;
  }

  CalibrationWorkflowResult r_;
};

}  // namespace

std::optional<CrossValidationOptions> CrossValidationRequest::resolve(int configurations) const {
  switch (kind) {
    case Kind::kNone:
      return std::nullopt;
    case Kind::kGiven:
      return given;
    case Kind::kAuto:
      break;
  }
  if (configurations < 10) return std::nullopt;
  CrossValidationOptions cv;
  cv.scheme = CrossValidationScheme::kKFold;
  cv.folds = 5;
  return cv;
}

std::vector<JointErrorFamily> JointErrorSetting::familiesFor(ParameterSelection selection) const {
  switch (mode) {
    case Mode::kNone:
      return {};
    case Mode::kGiven:
      return families;
    case Mode::kAuto:
      break;
  }
  if (selection != ParameterSelection::kCrossValidation) return {};
  return {JointErrorFamily::kGravityRegressor, JointErrorFamily::kHarmonic};
}

void CalibrationWorkflowOptions::validate() const {
  analysis.validate();
  SolverOptions checked = solver_options;
  checked.scaling = analysis.scaling;
  checked.validate();
  if (cross_validation.kind == CrossValidationRequest::Kind::kGiven) {
    cross_validation.given.validate();
  }
  if (!only.empty() && !free.empty()) {
    throw InputError(fmt::format("{} and {} cannot be used together", settingName(spelling, "only"),
                                 settingName(spelling, "free")));
  }
#ifndef KINCAL_HAVE_CERES
  if (solver == SolverChoice::kCeres) {
    throw InputError(settingName(spelling, "solver") +
                     " 'ceres' not available; this kincal was built without Ceres; expected "
                     "kincal");
  }
#endif
  if (selection == ParameterSelection::kPrior && solver != SolverChoice::kKincal) {
    throw InputError(fmt::format(
        "{} prior needs {} kincal: the Ceres comparator solves plain least squares, without "
        "the prior",
        settingName(spelling, "select"), settingName(spelling, "solver")));
  }
}

std::string workflowStatusName(WorkflowStatus status) {
  switch (status) {
    case WorkflowStatus::kCalibrated:
      return "calibrated";
    case WorkflowStatus::kFramesNotFound:
      return "frames not found";
    case WorkflowStatus::kSolverFailed:
      return "solver failed";
    case WorkflowStatus::kPoorFit:
      return "poor fit";
    case WorkflowStatus::kImplausible:
      return "implausible";
  }
  return "unknown";
}

std::string CalibrationWorkflowResult::statusText() const {
  if (status == WorkflowStatus::kFramesNotFound)
    return "frames: " + frameStatusName(frames->status);
  if (status == WorkflowStatus::kPoorFit) return "poor fit";
  if (status == WorkflowStatus::kImplausible) return "implausible";
  return statusName(run.result.status);
}

KinematicModel CalibrationWorkflowResult::calibratedModel() const {
  KinematicModel out = withCorrections(model, run.result.error);
  // The joint error families the calibration does not hold (left out by the data, or none of
  // their terms identified) are not written.
  std::vector<JointErrorFamily> unused;
  for (JointErrorFamily family : jointErrorFamilies(model)) {
    bool identified = false;
    for (int k : jointErrorParameters(model, family)) {
      identified = identified || std::find(run.result.parameters.begin(),
                                           run.result.parameters.end(),
                                           k) != run.result.parameters.end();
    }
    if (!identified) unused.push_back(family);
  }
  if (!unused.empty()) out = withoutJointErrorFamilies(out, unused);
  out.name = model.name + "-calibrated";
  out.description = "calibrated from " + measured.source + " (" + std::to_string(data.size()) +
                    " measurements); " + model.description;
  return out;
}

namespace {

/// How a person finds measurement `i` in the file: its pose label, else its line.
std::string poseName(const MeasurementSet& data, int i) {
  const Measurement& m = data.measurements[static_cast<size_t>(i)];
  if (!m.pose.empty()) {
    return m.source_line > 0 ? fmt::format("pose {} (line {})", m.pose, m.source_line)
                             : "pose " + m.pose;
  }
  return m.source_line > 0 ? fmt::format("pose {} (line {})", i + 1, m.source_line)
                           : fmt::format("pose {}", i + 1);
}

std::string whatLine(const CalibrationWorkflowResult& r) {
  return fmt::format(
      "Calibrated {} from {}: {} measurements ({}), {} parameters identified "
      "(--select {}).",
      r.given_model.name, r.measured.source, r.data.size(),
      hasOrientation(r.data) ? "positions and orientations" : "positions",
      r.run.result.parameters.size(), parameterSelectionName(r.options.selection));
}

std::string heldOutLine(const CalibrationWorkflowResult& r) {
  const ErrorStatistics fitted_before = statisticsOf(r.fitted.before.position_mm);
  const ErrorStatistics fitted_after = statisticsOf(r.fitted.after.position_mm);
  if (!r.cross_validation || !r.cross_validation->usable()) {
    return fmt::format(
        "No held-out figure (no cross-validation ran: it needs 10 configurations "
        "for auto, or --cross-validate loo); fitted poses: position RMS {:.3f} -> "
        "{:.3f} mm, which says little about other poses.",
        fitted_before.rms_mm, fitted_after.rms_mm);
  }
  const CrossValidationResult& cv = *r.cross_validation;
  const bool baseline = r.cross_validation_frames_only && r.cross_validation_frames_only->usable();
  const CrossValidationResult& before = baseline ? *r.cross_validation_frames_only : cv;
  const double before_rms = baseline ? before.after.rms_mm : cv.before.rms_mm;
  std::string line = fmt::format(
      "Held out ({}, whole configurations): position RMS {:.3f} -> {:.3f} mm ({} -> "
      "calibrated)",
      crossValidationSchemeName(cv.scheme), before_rms, cv.after.rms_mm,
      baseline ? "frames only" : "nominal");
  if (cv.orientation_after.count > 0) {
    const double o_before =
        baseline ? before.orientation_after.rms_deg : cv.orientation_before.rms_deg;
    line += fmt::format(", orientation RMS {:.3f} -> {:.3f} deg", o_before,
                        cv.orientation_after.rms_deg);
  }
  return line + ".";
}

std::string trustLine(const CalibrationWorkflowResult& r) {
  std::string line = r.fit_quality.poor
                         ? "Trust: the fit does NOT explain the measurements (" +
                               r.fit_quality.message + "), kept as asked"
                         : fmt::format(
                               "Trust: the fit explains the measurements ({:.2g} sigma "
                               "typical)",
                               r.fit_quality.position_robust_ratio);
  if (!r.plausibility.plausible) {
    line +=
        "; the calibrated robot is NOT plausible (" + r.plausibility.message + "), kept as asked";
  } else {
    line += fmt::format("; the calibrated geometry is plausible (point-cloud scale {:.4f})",
                        r.plausibility.scale);
  }
  const size_t causes = r.plausibility.namedCauses().size();
  if (causes > 0)
    line += fmt::format("; {} large error{} with a known cause (above)", causes,
                        causes == 1 ? "" : "s");
  return line + ".";
}

/// What to look at next: errors that grew, measurements that look wrong.
std::vector<std::string> nextLines(const CalibrationWorkflowResult& r) {
  std::vector<std::string> lines;
  if (r.cross_validation && r.cross_validation->usable() && !r.cross_validation->poses.empty()) {
    const CrossValidationResult& cv = *r.cross_validation;
    const auto worst = std::max_element(
        cv.poses.begin(), cv.poses.end(),
        [](const HeldOutPose& a, const HeldOutPose& b) { return a.error_mm < b.error_mm; });
    const bool baseline =
        r.cross_validation_frames_only && r.cross_validation_frames_only->usable();
    const ErrorStatistics& before = baseline ? r.cross_validation_frames_only->after : cv.before;
    if (cv.after.max_mm > before.max_mm) {
      lines.push_back(
          fmt::format("Look next: the largest held-out error grew, {:.3f} -> {:.3f} "
                      "mm, at {}: check that measurement, or measure more poses "
                      "near it.",
                      before.max_mm, cv.after.max_mm, poseName(r.data, worst->pose)));
    }
    if (cv.after.rms_mm > before.rms_mm) {
      lines.push_back(
          "Look next: the calibration predicts held-out poses worse than the "
          "frames alone: identify fewer parameters (--only, --select paper) or "
          "measure more poses.");
    }
  }
  const ErrorStatistics b = statisticsOf(r.fitted.before.position_mm);
  const ErrorStatistics a = statisticsOf(r.fitted.after.position_mm);
  if (a.max_mm > b.max_mm || a.p95_mm > b.p95_mm) {
    lines.push_back(fmt::format(
        "Look next: on the fitted poses the p95 and max grew ({:.3f} -> {:.3f}, {:.3f} -> {:.3f} "
        "mm) while the RMS fell: {}.",
        b.p95_mm, a.p95_mm, b.max_mm, a.max_mm,
        r.options.solver_options.loss.loss != RobustLoss::kNone
            ? "the robust loss lets a few poses keep large errors rather than bend the fit"
            : "a few poses disagree with the rest"));
  }
  if (!r.suspicious.empty()) {
    lines.push_back(
        fmt::format("Look next: {} measurement{} look{} wrong (the warnings, and "
                    "the report's suspicious measurements).",
                    r.suspicious.size(), r.suspicious.size() == 1 ? "" : "s",
                    r.suspicious.size() == 1 ? "s" : ""));
  }
  if (lines.empty()) lines.push_back("Look next: nothing stands out.");
  if (lines.size() > 3) lines.resize(3);
  return lines;
}

}  // namespace

std::vector<std::string> CalibrationWorkflowResult::verdict() const {
  std::vector<std::string> lines = {whatLine(*this)};
  if (!usable()) {
    lines.push_back("Not usable: " + message);
    return lines;
  }
  lines.push_back(heldOutLine(*this));
  lines.push_back(trustLine(*this));
  for (const std::string& next : nextLines(*this)) lines.push_back(next);
  return lines;
}

nlohmann::json CalibrationWorkflowResult::toJson() const {
  using kincal::toJson;
  if (status == WorkflowStatus::kPoorFit) {
    return {{"command", "calibrate"},
            {"model", model.name},
            {"data", measured.source},
            {"status", "poor fit"},
            {"fit_quality", toJson(fit_quality)},
            {"diagnosis", toJson(*diagnosis)},
            {"calibration", toJson(run.result, model)},
            {"frames", frames ? toJson(*frames, model) : nlohmann::json()}};
  }
  nlohmann::json doc;
  doc["command"] = "calibrate";
  doc["model"] = model.name;
  doc["data"] = measured.source;
  doc["measurements"] = data.size();
  doc["equations"] = residualRows(data);
  doc["solver"] = solverName(options.solver);
  doc["robust_loss"] = robustLossName(options.solver_options.loss);
  doc["parameters"] = parametersToJson(model);
  if (frames) doc["frames"] = toJson(*frames, model);
  if (status == WorkflowStatus::kFramesNotFound) return doc;
  doc["identifiability"] = toJson(run.analysis);
  doc["parameter_selection"] = parameterSelectionName(options.selection);
  if (run.selection) doc["selection"] = toJson(*run.selection, model);
  doc["calibration"] = toJson(run.result, model);
  if (!joint_error_summary.empty()) doc["joint_errors"] = joint_error_summary.toJson();
  doc["fit_quality"] = toJson(fit_quality);
  doc["start_quality"] = toJson(start_quality);
  if (weights) doc["weights"] = toJson(*weights);
  if (diagnosis) doc["diagnosis"] = toJson(*diagnosis);
  if (status == WorkflowStatus::kSolverFailed) return doc;
  doc["plausibility"] = toJson(plausibility);
  if (better_model) {
    doc["plausibility"]["better_model"] = {{"name", *better_model},
                                           {"rms_after_frames_mm", better_model_rms_mm},
                                           {"named_rms_after_frames_mm", named_model_rms_mm}};
  }
  if (status == WorkflowStatus::kImplausible) {
    doc["status"] = "implausible";
    return doc;
  }
  doc["fitted"] = accuracyJson(fitted.before, fitted.after);
  doc["uncertainty"] = toJson(uncertainty);
  doc["suspicious_measurements"] = toJson(suspicious);
  if (validation_accuracy) {
    doc["validation"] = accuracyJson(validation_accuracy->before, validation_accuracy->after);
    doc["validation"]["data"] = validation->source;
  }
  if (cross_validation_given_weights) {
    doc["cross_validation_given_weights"] = toJson(*cross_validation_given_weights);
  }
  if (cross_validation) {
    doc["cross_validation"] = toJson(*cross_validation);
    doc["cross_validation"]["nested_selection"] = run.selection.has_value();
  }
  if (cross_validation_frames_only) {
    doc["cross_validation_frames_only"] = toJson(*cross_validation_frames_only);
  }
  doc["verdict"] = verdict();
  return doc;
}

CalibrationWorkflowResult runCalibrationWorkflow(const KinematicModel& model,
                                                 const MeasurementSet& measured,
                                                 const CalibrationWorkflowOptions& options,
                                                 const std::optional<MeasurementSet>& validation,
                                                 const WorkflowListener& listener) {
  options.validate();
  options.plausibility.validate();
  return Workflow(model, measured, options, validation, listener).run();
}

}  // namespace kincal
