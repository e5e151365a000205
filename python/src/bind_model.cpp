// kincal Python module, stage model: kincal.Model, kincal.load_model, kincal.builtin_models.
#include <pybind11/stl.h>

#include <fmt/core.h>

#include "arrays.hpp"
#include "bindings.hpp"
#include "kincal/input_error.hpp"
#include "kincal/io/builtin_models.hpp"
#include "kincal/io/json_report.hpp"
#include "kincal/io/model_yaml.hpp"
#include "kincal/io/urdf.hpp"
#include "kincal/model/forward_kinematics.hpp"
#include "kincal/model/model_lint.hpp"

namespace kincal::python {
namespace {

bool endsWith(const std::string& text, const std::string& end) {
  return text.size() >= end.size() && text.compare(text.size() - end.size(), end.size(), end) == 0;
}

KinematicModel loadModelFor(const std::string& name_or_path, const py::object& urdf_base,
                            const py::object& urdf_tip) {
  KinematicModel model;
  if (endsWith(name_or_path, ".urdf")) {
    UrdfImportOptions options;
    if (!urdf_base.is_none()) options.base_link = urdf_base.cast<std::string>();
    if (!urdf_tip.is_none()) options.tip_link = urdf_tip.cast<std::string>();
    model = readUrdf(name_or_path, options);
  } else {
    if (!urdf_base.is_none() || !urdf_tip.is_none()) {
      throw InputError(name_or_path, 0, "urdf_base and urdf_tip apply to a .urdf file only");
    }
    model = loadModel(name_or_path);
  }
  for (const LintWarning& w : lintModel(model)) warnPython(model.name + ": " + w.message);
  return model;
}

/// The target named `target` (None: the model's TCP) as an index for forwardKinematics.
int targetIndex(const KinematicModel& model, const py::object& target) {
  if (target.is_none()) return -1;
  const std::string name = target.cast<std::string>();
  const int k = findTarget(model, name);
  if (k < 0) {
    std::string known;
    for (const std::string& t : model.targets) known += (known.empty() ? "" : ", ") + t;
    throw InputError("target: model '" + model.name + "' has no target '" + name + "'" +
                     (known.empty() ? "; it has none" : "; its targets are: " + known));
  }
  return k;
}

}  // namespace

Eigen::VectorXd parameterErrorsArgument(const KinematicModel& model, const py::handle& errors,
                                        const std::string& name) {
  if (py::isinstance<py::dict>(errors)) {
    Eigen::VectorXd out = Eigen::VectorXd::Zero(parameterCount(model));
    for (const auto& item : py::reinterpret_borrow<py::dict>(errors)) {
      const std::string key = py::str(item.first);
      const int k = findParameter(model, key);
      if (k < 0) {
        throw InputError(name + ": model '" + model.name + "' has no parameter '" + key + "'");
      }
      out[k] = vectorArgument(py::make_tuple(item.second), name + "['" + key + "']", 1, "mm or rad")[0];
    }
    return out;
  }
  return vectorArgument(errors, name, parameterCount(model),
                        "parameter errors, mm for translations and rad for rotations, indexed "
                        "like Model.parameters");
}

void bindModel(py::module_& m) {
  py::class_<KinematicModel> model(m, "Model", R"(A serial robot: a chain of elementary transforms from the world frame to the TCP.

Lengths are in mm and angles in rad throughout. Load one with kincal.load_model(); a model is a
value: with_corrections() returns a new one.)");
  model
      .def_property_readonly("name", [](const KinematicModel& self) { return self.name; },
                             "The model's name (str).")
      .def_property_readonly("description",
                             [](const KinematicModel& self) { return self.description; },
                             "What the model is (str).")
      .def_property_readonly("dof", &jointCount, "Number of joint variables (int).")
      .def_property_readonly(
          "parameters",
          [](const KinematicModel& self) {
            py::list out;
            for (const auto& p : parametersToJson(self)) out.append(record("Parameter", toPython(p)));
            return out;
          },
          "The error parameters, one per elementary transform, in chain order: records with "
          "index, name, unit ('mm' or 'rad'), nominal (mm or rad) and free_by_default.")
      .def_property_readonly("parameter_names", &parameterNames,
                             "The parameter names in chain order (list of str).")
      .def_property_readonly(
          "free_parameters",
          [](const KinematicModel& self) {
            std::vector<std::string> out;
            for (int k : defaultFreeParameters(self)) {
              out.push_back(self.chain[static_cast<size_t>(k)].parameter_name);
            }
            return out;
          },
          "Names of the parameters a calibration identifies by default (list of str).")
      .def_property_readonly(
          "joints",
          [](const KinematicModel& self) {
            py::list out;
            for (const Joint& j : self.joints) {
              const bool revolute = j.type == JointType::kRevolute;
              py::dict d;
              d["name"] = j.name;
              d["type"] = revolute ? "revolute" : "prismatic";
              d["unit"] = revolute ? "rad" : "mm";
              d["lower"] = j.lower <= -1e300 ? py::object(py::none()) : py::object(py::float_(j.lower));
              d["upper"] = j.upper >= 1e300 ? py::object(py::none()) : py::object(py::float_(j.upper));
              out.append(record("Joint", d));
            }
            return out;
          },
          "The joints: records with name, type ('revolute' or 'prismatic'), unit ('rad' or "
          "'mm') and the limits lower and upper (rad or mm; None when unlimited).")
      .def_property_readonly("targets", [](const KinematicModel& self) { return self.targets; },
                             "Names of the extra targets on the flange (list of str; empty for "
                             "a single TCP).")
      .def(
          "fk",
          [](const KinematicModel& self, const py::object& q, const py::object& errors,
             const py::object& target) {
            bool single = false;
            const auto qs = configurationsArgument(q, self, "q", &single);
            const Eigen::VectorXd error = errors.is_none()
                                              ? Eigen::VectorXd::Zero(parameterCount(self))
                                              : parameterErrorsArgument(self, errors, "errors");
            const int t = targetIndex(self, target);
            const py::ssize_t n = static_cast<py::ssize_t>(qs.size());
            py::array_t<double> out({n, py::ssize_t{4}, py::ssize_t{4}});
            auto view = out.mutable_unchecked<3>();
            for (py::ssize_t i = 0; i < n; ++i) {
              const Eigen::Matrix4d T =
                  forwardKinematics(self, qs[static_cast<size_t>(i)], error, t).matrix();
              for (int r = 0; r < 4; ++r) {
                for (int c = 0; c < 4; ++c) view(i, r, c) = T(r, c);
              }
            }
            if (single) return py::object(out[py::int_(0)]);
            return py::object(out);
          },
          py::arg("q"), py::arg("errors") = py::none(), py::arg("target") = py::none(),
          R"(TCP pose(s) in the world frame.

q: joint values, shape (dof,) or (n, dof), rad for revolute and mm for prismatic joints.
errors: parameter errors (mm, rad), shape (len(parameters),) or a dict {name: value}; None: the
  nominal geometry.
target: name of a target in Model.targets; None: the TCP.
Returns T_world_tcp, shape (4, 4) or (n, 4, 4), translation in mm.)")
      .def(
          "with_corrections",
          [](const KinematicModel& self, const py::object& errors) {
            return withCorrections(self, parameterErrorsArgument(self, errors, "errors"));
          },
          py::arg("errors"),
          R"(The model whose nominal values are nominal + errors: how identified errors become a calibrated model.

errors: shape (len(parameters),) in mm and rad, or a dict {parameter name: value}.)")
      .def(
          "with_target",
          [](const KinematicModel& self, const std::string& name, const py::object& offset) {
            const Eigen::Vector3d offset_mm =
                offset.is_none() ? Eigen::Vector3d::Zero()
                                 : Eigen::Vector3d(vectorArgument(offset, "offset_tcp_mm", 3, "x, y, z in mm, TCP frame"));
            return withTarget(self, name, offset_mm);
          },
          py::arg("name"), py::arg("offset_tcp_mm") = py::none(),
          R"(The model with a target `name` on the flange (an SMR on a nest): a row target.<name> of three translations (mm, in the TCP frame, starting at offset_tcp_mm), free to identify.

Measurement files whose `target` column names it can then be read for this model.)")
      .def(
          "save", [](const KinematicModel& self, const std::string& path) { writeModelYaml(self, path); },
          py::arg("path"), "Writes the model as YAML (mm, deg), atomically.")
      .def("to_yaml", &modelToYaml, "The model as YAML text (mm, deg).")
      .def(
          "to_urdf",
          [](const KinematicModel& self, const py::object& path,
             const py::object& robot_name) -> py::object {
            UrdfExportOptions options;
            if (!robot_name.is_none()) options.robot_name = robot_name.cast<std::string>();
            if (path.is_none()) return py::str(modelToUrdf(self, options));
            writeUrdf(self, path.cast<std::string>(), options);
            return py::none();
          },
          py::arg("path") = py::none(), py::arg("robot_name") = py::none(),
          R"(The model as URDF (m, rad): written atomically to path, or returned as text when path is None.)")
      .def("__repr__", [](const KinematicModel& self) {
        return fmt::format("<kincal.Model '{}': {} joints, {} parameters>", self.name,
                           jointCount(self), parameterCount(self));
      });

  m.def("load_model", &loadModelFor, py::arg("name_or_path"), py::arg("urdf_base") = py::none(),
        py::arg("urdf_tip") = py::none(),
        R"(A built-in model by name (kincal.builtin_models()), a model YAML file or a URDF file.

For a URDF, urdf_base and urdf_tip name the links the chain runs between (default: the root
and the only leaf). Lint warnings are issued as UserWarning. Raises kincal.InputError
('file:line: ...') for a file that cannot be used.)");
  m.def("builtin_models", &builtinModelNames, "Names of the built-in models (list of str).");
}

}  // namespace kincal::python
