#include "kincal/campaign/simulation.hpp"

#include "kincal/model/joint_errors.hpp"

#include <cmath>
#include <algorithm>
#include <sstream>

#include "kincal/model/forward_kinematics.hpp"
#include "kincal/input_error.hpp"
#include "kincal/model/units.hpp"

namespace kincal {
namespace {

double parseNumber(const std::string& text, const std::string& whole) {
  try {
    size_t used = 0;
    const double value = std::stod(text, &used);
    if (used == text.size() && std::isfinite(value)) return value;
  } catch (const std::exception&) {
  }
  throw InputError("noise model '" + whole + "': '" + text + "' is not a number");
}

}  // namespace

Eigen::VectorXd drawParameterErrors(const KinematicModel& model, const ParameterErrorSpec& spec,
                                    Random& rng) {
  Eigen::VectorXd error(parameterCount(model));
  for (size_t k = 0; k < model.chain.size(); ++k) {
    const double bound = model.chain[k].isRotation() ? spec.angle_rad : spec.length_mm;
    error[static_cast<Eigen::Index>(k)] = rng.uniform(-bound, bound);
  }
  return error;
}

KinematicModel withSimulatedJointErrors(const KinematicModel& model,
                                        const SimulatedJointErrors& spec, Random& rng,
                                        Eigen::VectorXd* true_error) {
  if (!spec.any()) return model;
  JointErrorRequest request;
  request.gravity_base_m_s2 = spec.gravity_base_m_s2;
  if (spec.deflection_rad > 0.0) {
    request.families.push_back(JointErrorFamily::kGravityKnownMasses);
    for (size_t k = 0; k < model.chain.size(); ++k) {
      if (model.chain[k].joint < 0) continue;
      LinkMass m;
      m.link = model.joints[static_cast<size_t>(model.chain[k].joint)].name + "_body";
      m.frame = static_cast<int>(k);
      m.mass_kg = rng.uniform(2.0, 30.0);
      m.com_mm = Eigen::Vector3d(rng.uniform(-300.0, 300.0), rng.uniform(-300.0, 300.0),
                                 rng.uniform(-300.0, 300.0));
      request.masses.push_back(m);
    }
  }
  if (spec.harmonic_rad > 0.0) request.families.push_back(JointErrorFamily::kHarmonic);
  const KinematicModel out = withJointErrorTerms(model, request, {});
  const Eigen::Index before = true_error->size();
  true_error->conservativeResize(parameterCount(out));
  for (Eigen::Index k = before; k < true_error->size(); ++k) {
    const ElementaryTransform& t = out.chain[static_cast<size_t>(k)];
    const JointErrorTerm& term = out.joint_errors.terms[static_cast<size_t>(t.term)];
    (*true_error)[k] = term.family == JointErrorFamily::kHarmonic
                           ? rng.uniform(-spec.harmonic_rad, spec.harmonic_rad)
                           : spec.deflection_rad * rng.uniform(0.5, 1.0);
  }
  return out;
}

std::vector<Eigen::VectorXd> randomConfigurations(const KinematicModel& model, int count,
                                                  Random& rng) {
  std::vector<Eigen::VectorXd> qs;
  qs.reserve(static_cast<size_t>(std::max(count, 0)));
  for (int i = 0; i < count; ++i) {
    Eigen::VectorXd q(jointCount(model));
    for (int j = 0; j < q.size(); ++j) {
      const Joint& joint = model.joints[static_cast<size_t>(j)];
      const double fallback = joint.type == JointType::kRevolute ? kPi : 1000.0;
      const double lo = joint.lower > -1e299 ? joint.lower : -fallback;
      const double hi = joint.upper < 1e299 ? joint.upper : fallback;
      q[j] = rng.uniform(lo, hi);
    }
    qs.push_back(std::move(q));
  }
  return qs;
}

NoiseModel NoiseModel::parse(const std::string& text) {
  if (text == "none") return none();
  std::vector<std::string> parts;
  std::stringstream in(text);
  std::string part;
  while (std::getline(in, part, ':')) parts.push_back(part);
  if (parts.size() == 3 && parts[0] == "uniform") {
    const double lo = parseNumber(parts[1], text);
    const double hi = parseNumber(parts[2], text);
    if (!(lo <= hi)) throw InputError("noise model '" + text + "': the lower bound exceeds the upper");
    return uniform(lo, hi);
  }
  if (parts.size() == 2 && parts[0] == "gaussian") {
    const double sigma = parseNumber(parts[1], text);
    if (!(sigma >= 0.0)) throw InputError("noise model '" + text + "': sigma must not be negative");
    return gaussian(sigma);
  }
  throw InputError("noise model '" + text +
                   "' not understood; expected none, uniform:LO:HI or gaussian:SIGMA (mm)");
}

std::string NoiseModel::describe() const {
  std::ostringstream out;
  switch (kind) {
    case Kind::kNone:
      return "none";
    case Kind::kUniform:
      out << "uniform in [" << a << ", " << b << "] mm per coordinate";
      return out.str();
    case Kind::kGaussian:
      out << "gaussian, sigma " << a << " mm per coordinate";
      return out.str();
  }
  return "?";
}

double NoiseModel::draw(Random& rng) const {
  switch (kind) {
    case Kind::kNone:
      return 0.0;
    case Kind::kUniform:
      return rng.uniform(a, b);
    case Kind::kGaussian:
      return a * rng.gaussian();
  }
  return 0.0;
}

MeasurementSet simulateMeasurements(const KinematicModel& model,
                                    const Eigen::VectorXd& true_error,
                                    const std::vector<Eigen::VectorXd>& configurations,
                                    const NoiseModel& noise, Random& rng) {
  MeasurementSet data;
  data.source = "simulated " + model.name + ", noise " + noise.describe();
  data.measurements.reserve(configurations.size());
  for (const Eigen::VectorXd& q : configurations) {
    Measurement m;
    m.q = q;
    m.p_world_tcp_mm = forwardKinematics(model, q, true_error).translation();
    for (int c = 0; c < 3; ++c) m.p_world_tcp_mm[c] += noise.draw(rng);
    data.measurements.push_back(std::move(m));
  }
  return data;
}

MeasurementSet simulateInstrument(const KinematicModel& model, const Eigen::VectorXd& true_error,
                                  const std::vector<Eigen::VectorXd>& configurations,
                                  const SimulatedInstrument& instrument, Random& rng,
                                  std::vector<int>* outliers) {
  MeasurementSet data;
  data.source = "simulated " + model.name + ", noise " + instrument.position_noise.describe() +
                (instrument.measure_orientation ? ", with orientation" : "");
  for (const Eigen::VectorXd& q : configurations) {
    for (int target : instrument.targets) {
      Measurement m;
      m.q = q;
      m.target = target;
      const Eigen::Isometry3d T = forwardKinematics(model, q, true_error, target);
      m.p_world_tcp_mm = T.translation();
      for (int c = 0; c < 3; ++c) m.p_world_tcp_mm[c] += instrument.position_noise.draw(rng);
      m.sigma_position_mm = instrument.sigma_position_mm;
      if (instrument.measure_orientation) {
        m.has_orientation = true;
        Eigen::Vector3d w;
        for (int c = 0; c < 3; ++c) w[c] = instrument.orientation_noise_rad * rng.gaussian();
        const double angle = w.norm();
        const Eigen::Matrix3d noise =
            angle > 0.0 ? Eigen::AngleAxisd(angle, w / angle).toRotationMatrix()
                        : Eigen::Matrix3d::Identity();
        m.R_world_tcp = noise * T.linear();
        m.sigma_orientation_rad = instrument.sigma_orientation_rad;
      }
      if (instrument.outlier_fraction > 0.0 && rng.uniform() < instrument.outlier_fraction) {
        Eigen::Vector3d direction(rng.gaussian(), rng.gaussian(), rng.gaussian());
        direction.normalize();
        m.p_world_tcp_mm +=
            rng.uniform(instrument.outlier_min_mm, instrument.outlier_max_mm) * direction;
        if (outliers != nullptr) outliers->push_back(data.size());
      }
      data.measurements.push_back(std::move(m));
    }
  }
  return data;
}

}  // namespace kincal
