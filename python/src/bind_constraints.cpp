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
#include "kincal/identify/constraint_workflow.hpp"
#include "kincal/io/setting_text.hpp"
#include "kincal/model/units.hpp"
#include "kincal/input_error.hpp"
#include "kincal/io/socket_data.hpp"
#include "kincal/io/urdf.hpp"
#include "kincal/measure/constraint_compliance.hpp"
#include "kincal/measure/constraint_fit_quality.hpp"
#include "kincal/measure/constraint_metrics.hpp"

namespace kincal::python {
namespace {

/// The settings of calibrate_sockets that are not the workflow's: how the rows are read.
struct SocketReading {
  std::optional<double> socket_distance_mm;
  std::string angle_unit = "rad";
  double contact_sigma_mm = kDefaultContactSigma_mm;
  double distance_sigma_mm = 0.1;
};

ConstraintSet readSockets(const KinematicModel& model, const std::string& sockets,
                          const SocketReading& s) {
  SocketReadOptions read;
  const std::optional<AngleUnit> unit = parseAngleUnit(s.angle_unit);
  if (!unit) throw InputError("angle_unit '" + s.angle_unit + "' not understood; expected rad or deg");
  read.angle_scale = radiansPer(*unit);
  if (s.socket_distance_mm) read.socket_distance_mm = *s.socket_distance_mm;
  read.contact_sigma_mm = s.contact_sigma_mm;
  read.distance_sigma_mm = s.distance_sigma_mm;
  return readSocketFolder(sockets, model, read);
}

/// The link masses of `urdf` (imported with the model's base and tip), for the compliance.
GravityModel complianceGravity(const std::optional<std::string>& urdf,
                               const std::optional<std::string>& base,
                               const std::optional<std::string>& tip) {
  if (!urdf) return {};
  UrdfImportOptions options;
  if (base) options.base_link = *base;
  if (tip) options.tip_link = *tip;
  return readUrdfGravity(*urdf, options);
}

/// The record of a run: the workflow's JSON, with the arrays a script uses.
py::object socketRecord(const ConstraintWorkflowResult& r) {
  py::dict arrays;
  arrays["status"] = r.statusText();
  arrays["usable"] = r.usable();
  arrays["message"] = r.message;
  arrays["warnings"] = r.warnings();
  arrays["errors"] = toArray(r.run.result.error);
  arrays["calibrated_model"] = r.usable() ? py::cast(r.calibratedModel()) : py::object(py::none());
  const Eigen::VectorXd& compliance = r.run.result.compliance.compliance;
  arrays["compliance"] = compliance.size() > 0 ? py::object(toArray(compliance)) : py::object(py::none());
  return record("SocketCalibration", toPython(r.toJson()), arrays);
}

}  // namespace

void bindConstraints(py::module_& m) {
  m.def(
      "calibrate_sockets",
      [](const KinematicModel& model, const std::string& sockets,
         std::optional<double> socket_distance_mm, const std::vector<std::string>& train,
         const std::vector<std::string>& test, double outliers, double threshold,
         const std::string& select, std::optional<std::string> joint_compliance,
         std::optional<std::string> urdf_base, std::optional<std::string> urdf_tip,
         const std::string& angle_unit, double contact_sigma_mm, double distance_sigma_mm,
         int max_iterations, bool accept_poor_fit, const std::vector<std::string>& free,
         const std::vector<std::string>& fix, const std::string& cross_validate,
         const std::vector<std::string>& joint_errors, std::optional<std::string> masses_urdf) {
        const ConstraintSet all = readSockets(
            model, sockets, {socket_distance_mm, angle_unit, contact_sigma_mm, distance_sigma_mm});
        ConstraintWorkflowOptions o;
        o.spelling = SettingSpelling::kPython;
        o.rule = constraintRuleSetting(select, "select");
        o.condition_threshold = threshold;
        o.max_iterations = max_iterations;
        o.outlier_factor = outliers;
        o.compliance_gravity = complianceGravity(joint_compliance, urdf_base, urdf_tip);
        o.free = free;
        o.fix = fix;
        o.train = train;
        o.test = test;
        o.cross_validation = constraintCrossValidationSetting(cross_validate, "cross_validate");
        o.accept_poor_fit = accept_poor_fit;
        std::string families;
        for (const std::string& f : joint_errors) families += (families.empty() ? "" : ",") + f;
        o.joint_errors = jointErrorsSetting(families.empty() ? "auto" : families, "joint_errors");
        if (o.joint_errors.mode == JointErrorSetting::Mode::kGiven && masses_urdf) {
          o.joint_errors.request.masses = complianceGravity(masses_urdf, urdf_base, urdf_tip).masses;
        }
        ConstraintWorkflowResult r;
        {
          py::gil_scoped_release release;
          r = runConstraintWorkflow(model, all, sockets, o);
        }
        for (const std::string& w : r.warnings()) warnPython(w);
        return socketRecord(r);
      },
      py::arg("model"), py::arg("sockets"), py::kw_only(),
      py::arg("socket_distance_mm") = py::none(), py::arg("train") = std::vector<std::string>(),
      py::arg("test") = std::vector<std::string>(),
      py::arg("outliers") = 0.0, py::arg("threshold") = 100.0, py::arg("select") = "cv",
      py::arg("joint_compliance") = py::none(), py::arg("urdf_base") = py::none(),
      py::arg("urdf_tip") = py::none(), py::arg("angle_unit") = "rad",
      py::arg("contact_sigma_mm") = kDefaultContactSigma_mm, py::arg("distance_sigma_mm") = 0.1,
      py::arg("max_iterations") = 200, py::arg("accept_poor_fit") = false,
      py::arg("free") = std::vector<std::string>(), py::arg("fix") = std::vector<std::string>(),
      py::arg("cross_validate") = "auto", py::arg("joint_errors") = std::vector<std::string>(),
      py::arg("masses_urdf") = py::none(),
      R"(Calibrates `model` from ball-in-socket recordings, as `kincal calibrate --sockets` does
(the same library workflow, identify/constraint_workflow.hpp).

sockets: a folder of tool positions, each with hole_<k>.csv files (one configuration per line,
joint values in angle_unit, 'rad' or 'deg'), or one tool position's folder.
socket_distance_mm: the known distance between consecutive sockets (None: no length
reference). train: the tool positions to fit (empty: all); the others are held out and
reported as `test`, or only those named in test. outliers: 0 (none) or the factor on the
median distance of one outlier pass. select: how the parameters are chosen, as the program's
--select: "cv" (every parameter but exact redundancies, with a Gaussian prior of the
tolerance, widened while the cross-validation says so), "prior" (the tolerance, no choice) or
"paper" (removed while the condition number is above threshold). free, fix: parameter names
added to / removed from the model's default free set. cross_validate: as the program's
--cross-validate, "auto" (by tool position when several are trained on, else by
configuration), "none", "positions" or "kfold[:K]". joint_compliance: the path of a URDF whose
links carry <inertial> masses (imported with urdf_base, urdf_tip, as the model was): each
joint's compliance under gravity (rad/(N m)) is fitted with the geometry. joint_errors: the
pose-dependent joint error families to add to the model, a list of "gravity", "harmonics" and
"known-masses" (the masses of masses_urdf, a URDF path imported like the model), as the
program's --joint-errors LIST; empty: the geometry alone. A fit that does not
explain its rows (contacts or known distances over 20 sigma: a set-up mistake such as a joint
unit) is not usable, status 'poor fit', unless accept_poor_fit. Returns a SocketCalibration
record: usable, status, message, warnings, errors (parameter errors, mm, rad), compliance (per
joint, rad/(N m), or None), calibrated_model (or None), and to_dict(), the program's JSON
(identifiability, selection, calibration with joint_compliance, fit_quality, train, test,
cross_validation; consistency figures in mm).)");
}

}  // namespace kincal::python
