// The diagnosis of set-up mistakes: each mistake is injected into simulated 6-D data of a UR5
// with known errors, and the hypothesis that undoes it must rank first.
#include "kincal/identify/setup_diagnosis.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cstdlib>
#include <functional>
#include <map>
#include <string>

#include "kincal/campaign/simulation.hpp"
#include "kincal/identify/frame_registration.hpp"
#include "kincal/input_error.hpp"
#include "kincal/io/builtin_models.hpp"
#include <fmt/format.h>
#include "kincal/model/orientation.hpp"
#include "kincal/model/units.hpp"

namespace kincal {
namespace {

using Inject = std::function<void(Measurement&)>;

// The orientation values a file in `convention` holds for R (what the reader keeps).
void keepValues(Measurement& m, const std::string& convention) {
  m.orientation_convention = convention;
  if (convention == "rpy") {
    const Eigen::Vector3d v = rollPitchYawFromRotation(m.R_world_tcp);
    m.orientation_values = {v[0], v[1], v[2]};
  } else {
    const Eigen::Quaterniond q(m.R_world_tcp);
    m.orientation_values = {q.w(), q.x(), q.y(), q.z()};
  }
}

// A UR5 with paper-sized errors, a tracker 3 m away turned 120 deg, a 6-D probe 100 mm off the
// flange: 30 poses, the orientations as a file in `convention` gives them.
MeasurementSet simulated(std::uint64_t seed, const std::string& convention) {
  Random rng(seed);
  const KinematicModel nominal = builtinModel("ur5");
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(3000.0, 500.0, -200.0);
  T.linear() = Eigen::Matrix3d(Eigen::AngleAxisd(120.0 * kDegToRad, Eigen::Vector3d::UnitZ()));
  const KinematicModel truth = withToolOffset(withWorldFrame(nominal, T), {40, -30, 100});
  SimulatedInstrument probe;
  probe.position_noise = NoiseModel::gaussian(0.05);
  probe.measure_orientation = true;
  probe.orientation_noise_rad = 2e-4;
  MeasurementSet data = simulateInstrument(truth, drawParameterErrors(nominal, {}, rng),
                                           randomConfigurations(nominal, 30, rng), probe, rng);
  for (Measurement& m : data.measurements) keepValues(m, convention);
  return data;
}

struct Mistake {
  std::string id;          // the hypothesis that must rank first
  std::string convention;  // of the simulated file
  Inject inject;
  bool tool_known = false;  // the calibration trusts the model's TCP (--register world)
};

std::vector<Mistake> mistakes() {
  std::vector<Mistake> out;
  const char* names[] = {"j1", "j2", "j3", "j4", "j5", "j6"};
  for (int j = 0; j < 6; ++j) {
    out.push_back({std::string("flip:") + names[j], "rpy", [j](Measurement& m) { m.q[j] = -m.q[j]; }});
  }
  for (int j = 1; j < 5; ++j) {
    for (int degrees : {90, -90, 180}) {
      out.push_back({fmt::format("offset:{}:{:+d}", names[j], degrees), "rpy",
                     [j, degrees](Measurement& m) { m.q[j] += degrees * kDegToRad; }});
    }
  }
  for (const auto& [a, b] : {std::pair{0, 1}, std::pair{1, 2}, std::pair{2, 4}, std::pair{3, 5}}) {
    out.push_back({std::string("swap:") + names[a] + ":" + names[b], "rpy",
                   [a = a, b = b](Measurement& m) { std::swap(m.q[a], m.q[b]); }});
  }
  out.push_back({"unit:deg-as-rad", "rpy", [](Measurement& m) { m.q *= kRadToDeg; }});
  out.push_back({"unit:mm-as-m", "rpy", [](Measurement& m) { m.p_world_tcp_mm *= 1000.0; }});
  out.push_back({"unit:m-as-mm", "rpy", [](Measurement& m) { m.p_world_tcp_mm /= 1000.0; }});
  out.push_back({"orientation:ypr", "rpy", [](Measurement& m) {
                   const std::vector<double> v = m.orientation_values;  // roll, pitch, yaw
                   m.orientation_values = {v[2], v[1], v[0]};           // written y, p, r
                   m.R_world_tcp = rotationFromRollPitchYaw(v[2], v[1], v[0]);
                 }});
  out.push_back({"orientation:axis-angle", "rpy", [](Measurement& m) {
                   const Eigen::AngleAxisd a(m.R_world_tcp);
                   const Eigen::Vector3d w = a.angle() * a.axis();
                   m.orientation_values = {w[0], w[1], w[2]};
                   m.R_world_tcp = rotationFromRollPitchYaw(w[0], w[1], w[2]);
                 }});
  out.push_back({"orientation:xyzw", "quaternion", [](Measurement& m) {
                   const std::vector<double> q = m.orientation_values;  // w, x, y, z
                   m.orientation_values = {q[1], q[2], q[3], q[0]};     // written x, y, z, w
                   m.R_world_tcp = Eigen::Quaterniond(q[1], q[2], q[3], q[0])
                                       .normalized()
                                       .toRotationMatrix();
                 }});
  out.push_back({"orientation:frame", "rpy", [](Measurement& m) {
                   m.R_world_tcp = Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitZ()) *
                                   m.R_world_tcp;
                 }});
  return out;
}

// The measured point is 60 mm from the TCP the model states and the calibration trusts.
Mistake otherTarget() {
  return {"tcp:other", "rpy", nullptr, true};
}

int seedsPerMistake() {
  const char* text = std::getenv("KINCAL_DIAGNOSIS_SEEDS");
  return text != nullptr ? std::max(1, std::atoi(text)) : 1;
}

TEST(SetUpDiagnosis, TheInjectedMistakeRanksFirst) {
  const KinematicModel nominal = builtinModel("ur5");
  std::vector<Mistake> all = mistakes();
  all.push_back(otherTarget());
  const int seeds = seedsPerMistake();
  std::map<std::string, int> first;
  for (const Mistake& mistake : all) {
    for (int s = 0; s < seeds; ++s) {
      MeasurementSet data = simulated(1000 + static_cast<std::uint64_t>(s), mistake.convention);
      KinematicModel model = nominal;
      DiagnosisOptions options;
      if (mistake.tool_known) {
        // The model states the probe's true offset plus 60 mm: the file measured another point.
        model = withToolOffset(nominal, Eigen::Vector3d(40, -30, 160));
        options.estimate_tool = false;
      } else {
        for (Measurement& m : data.measurements) mistake.inject(m);
      }
      const SetUpDiagnosis d = diagnoseSetUp(model, data, options);
      ASSERT_FALSE(d.ranked.empty());
      // First, or tied with the first: a mistake the data cannot tell from another (on a UR5,
      // j1 turning the other way and j2's zero half a turn off) ranks with it.
      const bool tied = std::find(d.tied_with_best.begin(), d.tied_with_best.end(),
                                  mistake.id) != d.tied_with_best.end();
      if (tied && d.mistake_found) {
        ++first[mistake.id];
      } else {
        ADD_FAILURE() << mistake.id << " seed " << s << ": ranked first " << d.ranked.front().id
                      << "\n" << describeDiagnosis(d, 3);
      }
    }
  }
  for (const Mistake& mistake : all) {
    std::printf("%-24s first in %d of %d\n", mistake.id.c_str(), first[mistake.id], seeds);
    EXPECT_GE(first[mistake.id], (95 * seeds + 99) / 100) << mistake.id;
  }
}

TEST(SetUpDiagnosis, CleanDataFindsNoMistake) {
  const MeasurementSet data = simulated(77, "rpy");
  const SetUpDiagnosis d = diagnoseSetUp(builtinModel("ur5"), data);
  EXPECT_FALSE(d.mistake_found) << describeDiagnosis(d);
  EXPECT_LT(d.as_given.position_rms_mm, 5.0);
  const std::string text = describeDiagnosis(d, 3);
  EXPECT_NE(text.find("no tested mistake"), std::string::npos) << text;
  DiagnosisOptions bad;
  bad.improvement = 0.0;
  EXPECT_THROW(diagnoseSetUp(builtinModel("ur5"), data, bad), InputError);
}

}  // namespace
}  // namespace kincal
