// kincal Python module, stage identify: kincal.identification_jacobian, kincal.analyze,
// kincal.calibrate (through kincal._calibrate and CalibrationResult) and kincal.evaluate.
#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include <fmt/core.h>

#include <functional>
#include <map>
#include <memory>

#include "arrays.hpp"
#include "bindings.hpp"
#include "kincal/identify/frame_registration.hpp"
#include "kincal/identify/identifiability.hpp"
#include "kincal/identify/calibration_pipeline.hpp"
#include "kincal/identify/calibration_workflow.hpp"
#include "kincal/io/builtin_models.hpp"
#include "kincal/io/setting_text.hpp"
#include "kincal/identify/model_selection.hpp"
#include "kincal/identify/observability.hpp"
#include "kincal/input_error.hpp"
#include "kincal/io/json_report.hpp"
#include "kincal/measure/error_statistics.hpp"
#include "kincal/measure/measurement_residuals.hpp"
#include "kincal/model/forward_kinematics.hpp"
#include "kincal/model/jacobian.hpp"

namespace kincal::python {
namespace {

/// The keyword arguments of kincal.calibrate, as the kincal program's options: text settings
/// parsed by the same functions (io/setting_text.hpp), spelled as Python spells them.
struct CalibrateArguments {
  CalibrationWorkflowOptions options;
  std::optional<MeasurementSet> validation;
};

/// A dict of keyword arguments onto the workflow's settings: the one place where calibrate's
/// options meet the C++ struct. An option added to the program is one line here and one in
/// kincal/__init__.py.
CalibrateArguments calibrateArgumentsFrom(const py::dict& options) {
  using Setter = std::function<void(CalibrateArguments&, const py::handle&)>;
  using O = CalibrationWorkflowOptions;
  const auto names = [](const py::handle& v) {
    if (py::isinstance<py::str>(v)) return std::vector<std::string>{v.cast<std::string>()};
    return v.cast<std::vector<std::string>>();
  };
  const auto text = [](const py::handle& v) { return v.cast<std::string>(); };
  const auto set = [](auto member) {
    return [member](CalibrateArguments& a, const py::handle& v) { member(a.options, v); };
  };
  static const std::map<std::string, Setter> setters = {
      {"register", set([text](O& o, const py::handle& v) { o.register_frames = frameRegistrationSetting(text(v), "register"); })},
      {"robust", set([text](O& o, const py::handle& v) { o.solver_options.loss = robustLossSetting(text(v), "robust"); })},
      {"threshold", set([](O& o, const py::handle& v) { o.analysis.condition_threshold = v.cast<double>(); })},
      {"scaling", set([text](O& o, const py::handle& v) { o.analysis.scaling = columnScalingSetting(text(v), "scaling"); })},
      {"solver", set([text](O& o, const py::handle& v) { o.solver = solverSetting(text(v), "solver"); })},
      {"reanalyze", set([](O& o, const py::handle& v) { o.reanalyze = v.cast<bool>(); })},
      {"cross_validate", set([text](O& o, const py::handle& v) { o.cross_validation = crossValidationRequestSetting(text(v), "cross_validate"); })},
      {"mu0", set([](O& o, const py::handle& v) { o.solver_options.mu0 = v.cast<double>(); })},
      {"lambda_", set([](O& o, const py::handle& v) { o.solver_options.lambda = v.cast<double>(); })},
      {"max_iterations", set([](O& o, const py::handle& v) { o.solver_options.max_iterations = v.cast<int>(); })},
      {"free", set([names](O& o, const py::handle& v) { o.free = names(v); })},
      {"fix", set([names](O& o, const py::handle& v) { o.fix = names(v); })},
      {"only", set([names](O& o, const py::handle& v) { o.only = names(v); })},
      {"validation", [](CalibrateArguments& a, const py::handle& v) { a.validation = v.cast<MeasurementSet>(); }},
      {"select", set([text](O& o, const py::handle& v) { o.selection = parameterSelectionSetting(text(v), "select"); })},
      {"weights", set([text](O& o, const py::handle& v) { o.weights = weightsSetting(text(v), "weights"); })},
      {"orientation_frame", set([text](O& o, const py::handle& v) { o.orientation_frame = orientationFrameSetting(text(v), "orientation_frame"); })},
      {"accept_poor_fit", set([](O& o, const py::handle& v) { o.accept_poor_fit = v.cast<bool>(); })},
      {"accept_implausible", set([](O& o, const py::handle& v) { o.accept_implausible = v.cast<bool>(); })},
      {"joint_errors", set([names](O& o, const py::handle& v) {
         std::string list;
         for (const std::string& n : names(v)) list += (list.empty() ? "" : ",") + n;
         const JointErrorRequest request = o.joint_errors.request;
         o.joint_errors = jointErrorsSetting(list, "joint_errors");
         o.joint_errors.request = request; })},
      {"gravity", set([](O& o, const py::handle& v) {
         const std::vector<double> g = v.cast<std::vector<double>>();
         std::string xyz;
         for (double x : g) xyz += (xyz.empty() ? "" : ",") + fmt::format("{}", x);
         o.joint_errors.request.gravity_base_m_s2 = gravitySetting(xyz, "gravity"); })},
      {"harmonic_orders", set([](O& o, const py::handle& v) {
         std::string orders;
         for (int n : v.cast<std::vector<int>>()) orders += (orders.empty() ? "" : ",") + std::to_string(n);
         o.joint_errors.request.harmonic_orders = harmonicOrdersSetting(orders, "harmonic_orders"); })},
  };
  CalibrateArguments arguments;
  arguments.options.spelling = SettingSpelling::kPython;
  for (const std::string& name : builtinModelNames()) {
    arguments.options.alternatives.push_back(builtinModel(name));
  }
  for (const auto& item : options) {
    const std::string key = py::str(item.first);
    if (item.second.is_none()) continue;  // None: the default
    const auto found = setters.find(key);
    if (found == setters.end()) {
      std::string known;
      for (const auto& [name, setter] : setters) known += (known.empty() ? "" : ", ") + name;
      throw py::type_error("calibrate() got an unexpected option '" + key + "'; expected one of: " + known);
    }
    try {
      found->second(arguments, item.second);
    } catch (const py::cast_error&) {
      throw py::type_error("calibrate(): option '" + key + "' has the wrong type (" +
                           py::str(py::type::of(item.second)).cast<std::string>() + ")");
    }
  }
  arguments.options.validate();
  return arguments;
}

/// Above this RMS error (mm) of the nominal model the measurements are in a frame of their own:
/// the frames are found in closed form before the candidates are fitted (as `kincal analyze`).
constexpr double kRegisterAboveRms_mm = 10.0;

/// The selection curve of measured data: its JSON (none when the frames could not be found)
/// and its text.
struct SelectionCurve {
  std::optional<nlohmann::json> json;
  std::string text;
};

SelectionCurve selectionCurve(KinematicModel model, const MeasurementSet& data,
                              const std::vector<int>& candidates,
                              const IdentifiabilityOptions& analysis) {
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(parameterCount(model));
  if (statisticsOf(measurementErrors(model, zero, data).position_mm).rms_mm >
      kRegisterAboveRms_mm) {
    FrameEstimate frames;
    model = withRegisteredFrames(model, data, {}, &frames);
    if (!frames.usable()) return {std::nullopt, "no selection curve: the frames could not be found\n"};
  }
  CalibrationRunOptions run;  // as `calibrate --select cv` chooses
  run.analysis = analysis;
  const ModelSelection selection =
      selectModel(model, data, candidates, selectionOptions(model, run));
  return {toJson(selection, model), selection.curveText() + selection.briefReport(model)};
}

py::object analyze(const KinematicModel& model, const py::object& q_or_data, double threshold,
                   const std::string& scaling, const std::vector<std::string>& free,
                   const std::vector<std::string>& fix) {
  IdentifiabilityOptions options;
  options.condition_threshold = threshold;
  options.scaling = columnScalingSetting(scaling, "scaling");
  options.validate();
  std::vector<Eigen::VectorXd> qs;
  std::string source = "arrays";
  const MeasurementSet* data_given = nullptr;
  if (py::isinstance<MeasurementSet>(q_or_data)) {
    const MeasurementSet& data = q_or_data.cast<const MeasurementSet&>();
    data_given = &data;
    checkMeasurementsFor(model, data);
    qs = configurations(data);
    source = data.source;
  } else {
    qs = configurationsArgument(q_or_data, model, "q");
  }
  const std::vector<int> candidates = candidateParameters(model, free, fix, "free", "fix");
  IdentifiabilityResult r;
  ObservabilityIndices indices;
  std::optional<SelectionCurve> selection;
  {
    py::gil_scoped_release release;
    r = analyzeIdentifiability(model, identificationJacobian(model, qs, Rows::kPosition),
                               candidates, options, rowsPerPose(Rows::kPosition));
    indices = observabilityOfPoses(model, qs, r.identifiable, options.scaling);
    if (data_given != nullptr) selection = selectionCurve(model, *data_given, candidates, options);
  }
  nlohmann::json report = analysisJson(model, static_cast<int>(qs.size()), source, nullptr,
                                       options, r, indices);
  if (selection && selection->json) report["selection"] = *selection->json;
  py::dict arrays;
  arrays["identifiable"] = namesOf(model, r.identifiable);
  arrays["removed"] = namesOf(model, r.removed);
  arrays["singular_values"] = toArray(r.singular_values);
  arrays["condition_initial"] = r.condition_initial;
  arrays["condition_final"] = r.condition_final;
  arrays["summary"] = r.briefReport();
  if (selection) arrays["selection_text"] = selection->text;
  return record("Analysis", toPython(report), arrays);
}

py::object evaluate(const KinematicModel& model, const MeasurementSet& data) {
  checkMeasurementsFor(model, data);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(parameterCount(model));
  const nlohmann::json report = evaluationJson(model, data);
  py::dict arrays;
  arrays["residuals_mm"] = positionDifferences(model, zero, data);
  arrays["error_norms_mm"] = toArray(positionErrorNorms(model, zero, data));
  return record("Evaluation", toPython(report), arrays);
}

}  // namespace

void bindIdentify(py::module_& m) {
  m.def(
      "identification_jacobian",
      [](const KinematicModel& model, const py::object& q, const py::object& errors, bool orientation) {
        const auto qs = configurationsArgument(q, model, "q");
        const Eigen::VectorXd error = errors.is_none() ? Eigen::VectorXd::Zero(parameterCount(model))
                                                       : parameterErrorsArgument(model, errors, "errors");
        Eigen::MatrixXd J;
        {
          py::gil_scoped_release release;
          J = identificationJacobian(model, qs, error, orientation ? Rows::kPose : Rows::kPosition);
        }
        return toArray(J);
      },
      py::arg("model"), py::arg("q"), py::arg("errors") = py::none(), py::arg("orientation") = false,
      R"(The identification Jacobian d(TCP)/d(parameter errors) (paper Eq. 8-14).

q: (n, dof) joint values (rad, mm). errors: parameter errors (mm, rad) to evaluate at; None:
nominal. orientation: False: 3 rows per pose (position, mm); True: 6 (position mm, then the
world-frame rotation vector, rad). Returns (3n or 6n, len(model.parameters)) float64, columns in
mm/mm or mm/rad (position rows) and 0 or rad/rad (orientation rows).)");
  m.def("analyze", &analyze, py::arg("model"), py::arg("q_or_data"), py::kw_only(),
        py::arg("threshold") = 100.0, py::arg("scaling") = "paper",
        py::arg("free") = std::vector<std::string>(), py::arg("fix") = std::vector<std::string>(),
        R"(Which parameters the poses can identify (paper Sec. 4), as `kincal analyze` reports it.

q_or_data: (n, dof) joint values (rad, mm) or kincal.Measurements. threshold: parameters are
removed while the column-scaled condition number k(J) is above it. scaling: 'paper',
'unit-norm' or 'none'. free / fix: parameter names added to / removed from the model's default
free set. Returns an Analysis record: identifiable and removed (names), singular_values,
condition_initial, condition_final, identifiability (with the elimination steps and their
reasons), observability (O1..O5, D; of the identifiable set) and, for Measurements, selection
(the estimated held-out error, mm, of every candidate set on the elimination path, as
`kincal analyze --data`; the frames are found first when the nominal model is over 10 mm rms
off) with selection_text; to_dict() is the program's JSON.)");
  m.def("evaluate", &evaluate, py::arg("model"), py::arg("data"),
        R"(Position errors of model on the measurements, as `kincal evaluate` reports them.

Returns an Evaluation record: errors (statistics, mm), per_pose, residuals_mm ((n, 3) measured
minus modelled, mm) and error_norms_mm ((n,), mm); to_dict() is the program's JSON.)");
  bindCalibrationResult(m);
  m.def(
      "_calibrate",
      [](const KinematicModel& model, const MeasurementSet& data, const py::dict& options) {
        checkMeasurementsFor(model, data);
        const CalibrateArguments arguments = calibrateArgumentsFrom(options);
        if (arguments.validation) checkMeasurementsFor(model, *arguments.validation);
        std::shared_ptr<CalibrationWorkflowResult> result;
        {
          py::gil_scoped_release release;
          result = std::make_shared<CalibrationWorkflowResult>(
              runCalibrationWorkflow(model, data, arguments.options, arguments.validation));
        }
        for (const std::string& w : result->warnings()) warnPython(w);
        return result;
      },
      py::arg("model"), py::arg("data"), py::arg("options"),
      "kincal.calibrate() without its keyword arguments: options is a dict of them.");
}

}  // namespace kincal::python
