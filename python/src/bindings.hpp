// kincal Python module: one binding function per stage of the library, called by module.cpp.
//
//   PYBIND11_MODULE(_kincal, m) { bindModel(m); bindMeasurements(m); ... }
//
// The Python package (kincal/__init__.py) wraps these in functions with keyword arguments and
// results with named fields; the names here start with an underscore where the package wraps
// them.
#pragma once

#include <pybind11/pybind11.h>

namespace kincal::python {

namespace py = pybind11;

void bindModel(py::module_& m);         ///< Model, load_model, builtin_models
void bindMeasurements(py::module_& m);  ///< Measurements, read_measurements
void bindIdentify(py::module_& m);      ///< identification_jacobian, analyze, calibrate, evaluate
void bindCampaign(py::module_& m);      ///< simulate, plan, study
void bindDeploy(py::module_& m);        ///< compensate

}  // namespace kincal::python

#include <Eigen/Core>
#include <string>

#include "kincal/model/kinematic_model.hpp"

namespace kincal::python {

/// Parameter errors (mm, rad) from an array of parameterCount(model) values or a dict
/// {parameter name: value}; InputError names a wrong size, NaN or unknown name.
Eigen::VectorXd parameterErrorsArgument(const KinematicModel& model, const py::handle& errors,
                                        const std::string& name);

}  // namespace kincal::python

#include "kincal/measure/measurement.hpp"

namespace kincal::python {

/// Throws InputError when `data` is empty or does not fit `model`: a pose with another number
/// of joint values, a target the model does not have. Every function taking both calls it.
void checkMeasurementsFor(const KinematicModel& model, const MeasurementSet& data);

}  // namespace kincal::python
