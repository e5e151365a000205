// kincal Python module, the constraint path: kincal.calibrate_sockets, calibration from
// ball-in-socket recordings (no instrument), optionally with the joints' compliance under
// gravity, as `kincal calibrate --sockets` does.
#include <pybind11/stl.h>

#include <optional>
#include <string>
#include <vector>

#include "arrays.hpp"
#include "bindings.hpp"
#include "kincal/identify/constraint_calibration.hpp"
#include "kincal/identify/constraint_identifiability.hpp"
#include "kincal/identify/constraint_pipeline.hpp"
#include "kincal/input_error.hpp"
#include "kincal/io/socket_data.hpp"
#include "kincal/io/urdf.hpp"
#include "kincal/measure/constraint_compliance.hpp"
#include "kincal/measure/constraint_fit_quality.hpp"
#include "kincal/measure/constraint_metrics.hpp"

namespace kincal::python {
namespace {

/// The settings of calibrate_sockets, in the order of its keyword arguments.
struct SocketSettings {
  std::optional<double> socket_distance_mm;
  std::vector<std::string> train;
  std::vector<std::string> test;  ///< with train: the held-out positions (empty: all others)
  double outliers = 0.0;
  double threshold = 100.0;
  std::string select = "cv";
  std::optional<std::string> joint_compliance;  ///< URDF with the link masses
  std::optional<std::string> urdf_base, urdf_tip;
  std::string angle_unit = "rad";
  double contact_sigma_mm = kDefaultContactSigma_mm;
  double distance_sigma_mm = 0.1;
  int max_iterations = 200;
  bool accept_poor_fit = false;
};

ConstraintSet readSockets(const KinematicModel& model, const std::string& sockets,
                          const SocketSettings& s) {
  SocketReadOptions read;
  if (s.angle_unit == "deg") {
    read.angle_scale = 3.14159265358979323846 / 180.0;
  } else if (s.angle_unit != "rad") {
    throw InputError("angle_unit '" + s.angle_unit + "': expected 'rad' or 'deg'");
  }
  if (s.socket_distance_mm) read.socket_distance_mm = *s.socket_distance_mm;
  read.contact_sigma_mm = s.contact_sigma_mm;
  read.distance_sigma_mm = s.distance_sigma_mm;
  ConstraintSet set = readSocketFolder(sockets, model, read);
  validateConstraintSet(set, model);
  return set;
}

GravityModel gravityFor(const SocketSettings& s) {
  if (!s.joint_compliance) return {};
  UrdfImportOptions urdf;
  if (s.urdf_base) urdf.base_link = *s.urdf_base;
  if (s.urdf_tip) urdf.tip_link = *s.urdf_tip;
  return readUrdfGravity(*s.joint_compliance, urdf);
}

py::object calibrateSockets(const KinematicModel& model, const std::string& sockets,
                            const SocketSettings& s) {
  const ConstraintSet all = readSockets(model, sockets, s);
  const GravityModel gravity = gravityFor(s);
  const PositionSplit split = splitByPosition(all, s.train, s.test);
  const ConstraintSet& train = split.train;
  const ConstraintSet& test = split.test;
  const ConstraintRunOptions options = constraintRunOptions(
      parseConstraintRule(s.select, "select"), s.threshold, s.max_iterations, s.outliers, gravity);

  ConstraintRun run;
  {
    py::gil_scoped_release release;
    run = runConstraintCalibration(model, train, defaultFreeParameters(model), options);
  }
  const ConstraintCalibrationResult& result = run.result;
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(parameterCount(model));
  const auto real = [&](const ConstraintSet& set) {
    return deflectedConstraintSet(model, set, result.compliance);
  };
  nlohmann::json report = {{"command", "calibrate --sockets"},
                           {"model", model.name},
                           {"sockets", sockets},
                           {"train_positions", toolPositions(train)},
                           {"identifiability", toJson(run.analysis)},
                           {"selection", selectionJson(run, options, model)},
                           {"calibration", toJson(result, model)}};
  py::dict arrays;
  bool usable = result.usable();
  arrays["status"] = statusName(result.status);
  if (usable) {
    const ConstraintSet fitted = real(result.fitted);
    const ConstraintFitQuality quality =
        assessConstraintFitQuality(fitted, constraintConsistency(model, fitted, result.error));
    report["fit_quality"] = toJson(quality);
    if (quality.poor && !s.accept_poor_fit) {
      usable = false;
      arrays["status"] = "poor fit";
    }
  }
  arrays["usable"] = usable;
  arrays["errors"] = toArray(result.error);
  if (usable) {
    report["train"] = {{"before", toJson(constraintConsistency(model, train, zero))},
                       {"after", toJson(constraintConsistency(model, real(train), result.error))}};
    if (!test.groups.empty()) {
      report["test_positions"] = toolPositions(test);
      report["test"] = {{"before", toJson(constraintConsistency(model, test, zero))},
                        {"after", toJson(constraintConsistency(model, real(test), result.error))}};
    }
    arrays["calibrated_model"] = py::cast(withCorrections(model, result.error));
  } else {
    arrays["calibrated_model"] = py::none();
  }
  arrays["compliance"] = result.compliance.compliance.size() > 0
                             ? py::object(toArray(result.compliance.compliance))
                             : py::object(py::none());
  return record("SocketCalibration", toPython(report), arrays);
}

}  // namespace

void bindConstraints(py::module_& m) {
  m.def(
      "calibrate_sockets",
      [](const KinematicModel& model, const std::string& sockets,
         std::optional<double> socket_distance_mm, const std::vector<std::string>& train,
         const std::vector<std::string>& test,
         double outliers, double threshold, const std::string& select,
         std::optional<std::string> joint_compliance,
         std::optional<std::string> urdf_base, std::optional<std::string> urdf_tip,
         const std::string& angle_unit, double contact_sigma_mm, double distance_sigma_mm,
         int max_iterations, bool accept_poor_fit) {
        SocketSettings s;
        s.socket_distance_mm = socket_distance_mm;
        s.train = train;
        s.test = test;
        s.outliers = outliers;
        s.threshold = threshold;
        s.select = select;
        s.joint_compliance = std::move(joint_compliance);
        s.urdf_base = std::move(urdf_base);
        s.urdf_tip = std::move(urdf_tip);
        s.angle_unit = angle_unit;
        s.contact_sigma_mm = contact_sigma_mm;
        s.distance_sigma_mm = distance_sigma_mm;
        s.max_iterations = max_iterations;
        s.accept_poor_fit = accept_poor_fit;
        return calibrateSockets(model, sockets, s);
      },
      py::arg("model"), py::arg("sockets"), py::kw_only(),
      py::arg("socket_distance_mm") = py::none(), py::arg("train") = std::vector<std::string>(),
      py::arg("test") = std::vector<std::string>(),
      py::arg("outliers") = 0.0, py::arg("threshold") = 100.0, py::arg("select") = "cv",
      py::arg("joint_compliance") = py::none(), py::arg("urdf_base") = py::none(),
      py::arg("urdf_tip") = py::none(), py::arg("angle_unit") = "rad",
      py::arg("contact_sigma_mm") = kDefaultContactSigma_mm, py::arg("distance_sigma_mm") = 0.1,
      py::arg("max_iterations") = 200, py::arg("accept_poor_fit") = false,
      R"(Calibrates `model` from ball-in-socket recordings, as `kincal calibrate --sockets` does.

sockets: a folder of tool positions, each with hole_<k>.csv files (one configuration per line,
joint values in angle_unit), or one tool position's folder. socket_distance_mm: the known
distance between consecutive sockets (None: no length reference). train: the tool positions
to fit (empty: all); the others are held out and reported as `test`, or only those named in
test. outliers: 0 (none) or the
factor on the median distance of one outlier pass. select: how the parameters are chosen, as
the program's --select: "cv" (every parameter but exact redundancies, with a Gaussian prior of
the tolerance, widened while the cross-validation says so), "prior" (the tolerance, no choice)
or "paper" (removed while the condition number is above threshold). joint_compliance: the path of a URDF whose links carry
<inertial> masses (imported with urdf_base, urdf_tip, as the model was): each joint's
compliance under gravity (rad/(N m)) is fitted with the geometry. A fit that does not explain
its rows (contacts or known distances over 20 sigma: a set-up mistake such as a joint unit) is
not usable, status 'poor fit', unless accept_poor_fit. Returns a
SocketCalibration record: usable, status, errors (parameter errors, mm, rad), compliance
(per joint, rad/(N m), or None), calibrated_model (or None), and to_dict() with
identifiability, selection, calibration (joint_compliance included), fit_quality, train and
test figures (mm) as the program's JSON.)");
}

}  // namespace kincal::python
