// kincal Python module, stage campaign: kincal.simulate, kincal.plan and kincal.study.
#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include <fmt/core.h>

#include <algorithm>

#include "arrays.hpp"
#include "bindings.hpp"
#include "kincal/campaign/planning_comparison.hpp"
#include "kincal/campaign/pose_planning.hpp"
#include "kincal/campaign/simulation.hpp"
#include "kincal/campaign/study.hpp"
#include "kincal/identify/frame_registration.hpp"
#include "kincal/input_error.hpp"
#include "kincal/model/orientation.hpp"
#include "kincal/model/units.hpp"

namespace kincal::python {
namespace {

using Progress = std::function<void(int, int)>;

/// A Python callable progress(done, total) as the library's callback: called with the GIL held;
/// what it raises (KeyboardInterrupt included) ends the work and is raised to the caller.
Progress progressCallback(const py::object& progress) {
  if (progress.is_none()) return {};
  if (!PyCallable_Check(progress.ptr())) throw py::type_error("progress: not callable; expected f(done, total)");
  return [progress](int done, int total) {
    py::gil_scoped_acquire acquire;
    if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    progress(done, total);
  };
}

py::object simulate(const KinematicModel& input, int poses, std::uint64_t seed,
                    const std::string& noise_text, double length_error_mm, double angle_error_rad,
                    const py::object& orientation_noise_deg, double outliers,
                    const py::object& world) {
  if (poses < 1) throw InputError("poses must be at least 1 (got " + std::to_string(poses) + ")");
  if (!(length_error_mm >= 0) || !(angle_error_rad >= 0)) {
    throw InputError("length_error_mm and angle_error_rad must not be negative");
  }
  if (!(outliers >= 0.0 && outliers <= 1.0)) {
    throw InputError(fmt::format("outliers must be a fraction in [0, 1] (got {})", outliers));
  }
  KinematicModel model = input;
  if (!world.is_none()) {
    const Eigen::VectorXd w = vectorArgument(world, "world", 6, "x, y, z in mm and rx, ry, rz in deg");
    Eigen::Isometry3d T_world_base = Eigen::Isometry3d::Identity();
    T_world_base.translation() = w.head<3>();
    T_world_base.linear() = rotationFromRollPitchYaw(w[3] * kDegToRad, w[4] * kDegToRad, w[5] * kDegToRad);
    model = withWorldFrame(model, T_world_base);
  }
  const NoiseModel noise = NoiseModel::parse(noise_text);
  SimulatedInstrument instrument;
  instrument.position_noise = noise;
  if (!orientation_noise_deg.is_none()) {
    const double sigma_deg = orientation_noise_deg.cast<double>();
    if (!(sigma_deg >= 0.0)) throw InputError("orientation_noise_deg must not be negative");
    instrument.measure_orientation = true;
    instrument.orientation_noise_rad = sigma_deg * kDegToRad;
  }
  instrument.outlier_fraction = outliers;
  Random rng(seed);
  const Eigen::VectorXd true_error = drawParameterErrors(model, {length_error_mm, angle_error_rad}, rng);
  const auto qs = randomConfigurations(model, poses, rng);
  std::vector<int> outlier_rows;
  MeasurementSet data = simulateInstrument(model, true_error, qs, instrument, rng, &outlier_rows);
  data.source = fmt::format("{} simulated poses of {} (seed {})", poses, model.name, seed);
  KinematicModel true_robot = withCorrections(model, true_error);
  true_robot.name = model.name + "-true";
  true_robot.description =
      fmt::format("simulated true robot: {} with random errors (seed {})", model.name, seed);

  nlohmann::json report;
  report["command"] = "simulate";
  report["model"] = model.name;
  report["seed"] = seed;
  report["poses"] = poses;
  report["noise"] = noise.describe();
  nlohmann::json errors = nlohmann::json::array();
  for (int k = 0; k < parameterCount(model); ++k) {
    const ElementaryTransform& t = model.chain[static_cast<size_t>(k)];
    errors.push_back({{"name", t.parameter_name}, {"unit", parameterUnit(t.motion)}, {"true_error", true_error[k]}});
  }
  report["true_errors"] = errors;
  report["outlier_rows"] = outlier_rows;
  py::dict arrays;
  arrays["measurements"] = data;
  arrays["model"] = model;
  arrays["true_model"] = true_robot;
  arrays["true_error"] = toArray(true_error);
  return record("Simulation", toPython(report), arrays);
}

Eigen::Vector3d threeNumbers(const py::object& values, const std::string& name, const std::string& unit) {
  return vectorArgument(values, name, 3, unit);
}

PoseConstraints constraintsFrom(const py::object& box, const py::object& tracker,
                                const py::object& reach_mm, const py::object& cone_axis,
                                const py::object& cone_half_angle_deg,
                                double min_joint_distance_deg) {
  PoseConstraints c;
  if (!box.is_none()) {
    const Eigen::VectorXd b = vectorArgument(box, "box", 6, "xmin, xmax, ymin, ymax, zmin, zmax in mm");
    c.tcp_box = TcpBox{{b[0], b[2], b[4]}, {b[1], b[3], b[5]}};
  }
  const bool reach = !reach_mm.is_none();
  const bool cone = !cone_axis.is_none();
  if (cone != !cone_half_angle_deg.is_none()) {
    throw InputError("cone_axis and cone_half_angle_deg must be given together");
  }
  if (tracker.is_none()) {
    if (reach) throw InputError("reach_mm needs tracker=(x, y, z) (mm), the tracker's position");
    if (cone) throw InputError("cone_axis and cone_half_angle_deg need tracker=(x, y, z) (mm)");
  } else {
    if (!reach && !cone) throw InputError("tracker needs reach_mm or cone_axis with cone_half_angle_deg");
    TrackerConstraint t;
    t.position_mm = threeNumbers(tracker, "tracker", "x, y, z in mm");
    if (reach) t.reach_mm = reach_mm.cast<double>();
    if (cone) {
      t.cone_axis = threeNumbers(cone_axis, "cone_axis", "ax, ay, az");
      t.cone_half_angle_rad = cone_half_angle_deg.cast<double>() * kDegToRad;
    }
    c.tracker = t;
  }
  c.min_joint_distance_rad = min_joint_distance_deg * kDegToRad;
  c.validate();
  return c;
}

PlanOptions planOptionsFrom(int poses, std::uint64_t seed, const std::string& criterion,
                            const std::string& start, int candidates, const py::object& box,
                            const py::object& tracker, const py::object& reach_mm,
                            const py::object& cone_axis, const py::object& cone_half_angle_deg,
                            double min_joint_distance_deg) {
  PlanOptions p;
  p.poses = poses;
  p.seed = seed;
  p.candidates = candidates;
  if (!parsePlanCriterion(criterion, &p.criterion)) {
    throw InputError("criterion '" + criterion + "' not understood; expected d, o1, o3, o4 or i");
  }
  if (start == "greedy") {
    p.start = PlanStart::kGreedy;
  } else if (start == "random") {
    p.start = PlanStart::kRandom;
  } else {
    throw InputError("start '" + start + "' not understood; expected greedy or random");
  }
  if (poses < 1) throw InputError("poses must be at least 1");
  if (candidates < poses) {
    throw InputError(fmt::format("candidates {} must be at least poses {}", candidates, poses));
  }
  p.constraints = constraintsFrom(box, tracker, reach_mm, cone_axis, cone_half_angle_deg,
                                  min_joint_distance_deg);
  p.validate();
  return p;
}

py::object plan(const KinematicModel& model, int poses, std::uint64_t seed,
                const std::string& criterion, const std::string& start, int candidates,
                const py::object& box, const py::object& tracker, const py::object& reach_mm,
                const py::object& cone_axis, const py::object& cone_half_angle_deg,
                double min_joint_distance_deg) {
  const PlanOptions p = planOptionsFrom(poses, seed, criterion, start, candidates, box, tracker,
                                        reach_mm, cone_axis, cone_half_angle_deg,
                                        min_joint_distance_deg);
  PlanResult r;
  {
    py::gil_scoped_release release;
    r = planPoses(model, p);
  }
  if (r.status == PlanStatus::kInfeasible || r.status == PlanStatus::kInvalidProblem) {
    throw InputError(r.message);
  }
  nlohmann::json report;
  report["command"] = "plan";
  report["model"] = model.name;
  report["seed"] = seed;
  report["plan"] = toJson(r);
  py::dict arrays;
  arrays["status"] = planStatusName(r.status);
  arrays["message"] = r.message;
  arrays["usable"] = r.usable();
  arrays["q"] = rowsToArray(configurations(r.targets), jointCount(model));
  arrays["targets"] = r.targets;
  arrays["summary"] = r.briefReport();
  return record("Plan", toPython(report), arrays);
}

py::object comparePlans(const KinematicModel& model, const std::vector<int>& pose_counts,
                        int trials, std::uint64_t seed, const std::string& noise,
                        int validation_poses, const std::string& criterion,
                        const std::string& start, int candidates, const py::object& box,
                        const py::object& tracker, const py::object& reach_mm,
                        const py::object& cone_axis, const py::object& cone_half_angle_deg,
                        double min_joint_distance_deg, const py::object& progress) {
  PlanningComparisonOptions options;
  options.plan = planOptionsFrom(PlanOptions().poses, seed, criterion, start, candidates, box,
                                 tracker, reach_mm, cone_axis, cone_half_angle_deg,
                                 min_joint_distance_deg);
  options.seed = seed;
  options.trials = trials;
  options.pose_counts = pose_counts;
  options.noise = NoiseModel::parse(noise);
  options.validation_poses = validation_poses;
  options.validate();
  const Progress on_progress = progressCallback(progress);
  PlanningComparisonResult r;
  {
    py::gil_scoped_release release;
    r = comparePlannedWithRandom(model, options, on_progress);
  }
  py::dict arrays;
  arrays["summary"] = r.briefReport();
  arrays["planned_poses_matching_30"] = r.plannedPosesMatching(30);
  return record("PlanComparison", toPython(toJson(r)), arrays);
}

py::object study(const KinematicModel& model, std::uint64_t seed, int trials, int poses,
                 int validation_poses, const std::string& noise, double length_error_mm,
                 double angle_error_rad, double threshold, const std::vector<int>& point_counts,
                 bool planning, int planning_trials, const std::vector<int>& planning_pose_counts,
                 int planning_candidates, const py::object& progress,
                 const py::object& planning_progress) {
  StudyOptions options;
  options.seed = seed;
  options.trials = trials;
  options.poses = poses;
  options.validation_poses = validation_poses;
  options.point_counts = point_counts;
  options.noise = NoiseModel::parse(noise);
  options.errors = {length_error_mm, angle_error_rad};
  options.identifiability.condition_threshold = threshold;
  options.planning.run = planning;
  options.planning.trials = planning_trials;
  options.planning.pose_counts = planning_pose_counts;
  options.planning.candidates = planning_candidates;
  if (!(threshold > 1.0)) throw InputError("threshold must be above 1");
  options.validate();
  const Progress on_progress = progressCallback(progress);
  const Progress on_planning = progressCallback(planning_progress);
  StudyResult r;
  {
    py::gil_scoped_release release;
    r = runStudy(model, options, on_progress, on_planning);
  }
  py::dict arrays;
  arrays["summary"] = summaryText(r, model);
  arrays["usable"] = r.calibration.usable();
  arrays["measurements"] = r.measurements;
  arrays["true_error"] = toArray(r.true_error);
  arrays["errors"] = toArray(r.calibration.error);
  std::vector<double> before, after, vs_true;
  for (const PointDeviation& d : r.points) {
    before.push_back(d.nominal_vs_measured_mm);
    after.push_back(d.vs_measured_mm);
    vs_true.push_back(d.vs_true_mm);
  }
  arrays["errors_before_mm"] = toArray(before);
  arrays["errors_after_mm"] = toArray(after);
  arrays["errors_vs_true_mm"] = toArray(vs_true);
  return record("Study", toPython(toJson(r, model)), arrays);
}

}  // namespace

void bindCampaign(py::module_& m) {
  m.def("simulate", &simulate, py::arg("model"), py::kw_only(), py::arg("poses") = 30,
        py::arg("seed") = 1, py::arg("noise") = "uniform:0:1", py::arg("length_error_mm") = 1.0,
        py::arg("angle_error_rad") = 0.0005, py::arg("orientation_noise_deg") = py::none(),
        py::arg("outliers") = 0.0, py::arg("world") = py::none(),
        R"(Measurements of a simulated robot with known errors (paper Sec. 5), as `kincal simulate`.

poses: random joint configurations within the limits. noise: per coordinate, mm: 'none',
'uniform:LO:HI' or 'gaussian:SIGMA'. The true errors are uniform in +-length_error_mm (mm) and
+-angle_error_rad (rad). orientation_noise_deg: measure orientations too (6-D), with this
Gaussian noise per axis (deg). outliers: fraction of measurements given a gross error of 10 to
50 mm. world: (x, y, z mm, rx, ry, rz deg), the robot base in the instrument frame. The same
seed gives the same data as the program. Returns a Simulation record: measurements
(kincal.Measurements), model (the simulated model, with the world frame), true_model,
true_error ((len(parameters),) mm and rad), true_errors, outlier_rows.)");
  m.def("plan", &plan, py::arg("model"), py::kw_only(), py::arg("poses") = 12, py::arg("seed") = 1,
        py::arg("criterion") = "d", py::arg("start") = "greedy", py::arg("candidates") = 2000,
        py::arg("box") = py::none(), py::arg("tracker") = py::none(),
        py::arg("reach_mm") = py::none(), py::arg("cone_axis") = py::none(),
        py::arg("cone_half_angle_deg") = py::none(), py::arg("min_joint_distance_deg") = 0.0,
        R"(Chooses the poses to measure (`kincal plan`): poses maximising an observability criterion.

criterion: 'd' (log det J^T J), 'o1', 'o3', 'o4' or 'i' (mean prediction variance). start:
'greedy' or 'random'. candidates: size of the random candidate pool. box: TCP inside (xmin,
xmax, ymin, ymax, zmin, zmax) mm. tracker: (x, y, z) mm with reach_mm (mm) and/or cone_axis and
cone_half_angle_deg (deg). min_joint_distance_deg: between poses (deg). Returns a Plan record:
q ((poses, dof), rad and mm), targets (kincal.Measurements with the NOMINAL TCP positions),
status, usable, plan (the program's JSON). Infeasible constraints raise kincal.InputError.)");
  m.def("compare_plans", &comparePlans, py::arg("model"), py::kw_only(),
        py::arg("pose_counts") = PlanningComparisonOptions().pose_counts,
        py::arg("trials") = 10, py::arg("seed") = 1, py::arg("noise") = "gaussian:0.05",
        py::arg("validation_poses") = 300, py::arg("criterion") = "d",
        py::arg("start") = "greedy", py::arg("candidates") = 2000, py::arg("box") = py::none(),
        py::arg("tracker") = py::none(), py::arg("reach_mm") = py::none(),
        py::arg("cone_axis") = py::none(), py::arg("cone_half_angle_deg") = py::none(),
        py::arg("min_joint_distance_deg") = 0.0, py::arg("progress") = py::none(),
        R"(Planned against random poses in simulation (`kincal plan --compare`).

For each of `trials` true robots, calibrates from N planned and N random poses for each N of
pose_counts and measures the calibrated models on validation_poses poses against the true
robot (errors in mm). noise: instrument noise, mm ('gaussian:SIGMA', 'uniform:LO:HI' or
'none'). The planner's options are plan()'s. progress(done, total) is called after each trial
(where the program draws its progress bar); the GIL is released meanwhile. Returns a
PlanComparison record: rows (random and planned mean, rms and max validation errors per N,
mm), summary (str), planned_poses_matching_30; to_dict() is the program's
planned_vs_random.json.)");
  m.def("study", &study, py::arg("model"), py::kw_only(), py::arg("seed") = 1,
        py::arg("trials") = 30, py::arg("poses") = 30, py::arg("validation_poses") = 200,
        py::arg("noise") = "uniform:0:1", py::arg("length_error_mm") = 1.0,
        py::arg("angle_error_rad") = 0.0005, py::arg("threshold") = 100.0,
        py::arg("point_counts") = StudyOptions().point_counts, py::arg("planning") = true,
        py::arg("planning_trials") = StudyPlanningOptions().trials,
        py::arg("planning_pose_counts") = StudyPlanningOptions().pose_counts,
        py::arg("planning_candidates") = StudyPlanningOptions().candidates,
        py::arg("progress") = py::none(), py::arg("planning_progress") = py::none(),
        R"(The paper's simulated calibration campaign (`kincal study`, Figs 2-6) in one call.

seed: the same seed gives the same study as the program. trials: calibrations per number of
points (point_counts) in the sweep (Fig. 3). poses: points of the main calibration.
validation_poses: independent poses for errors against the true robot. noise (mm),
length_error_mm (mm), angle_error_rad (rad), threshold: as in simulate() and analyze().
planning: run the planned-against-random comparison (Fig. 6) with planning_trials,
planning_pose_counts and planning_candidates. progress(done, total) is called as the sweep's
calibrations finish, planning_progress(done, total) as the comparison's trials do; the GIL is
released meanwhile. Returns a Study record: summary (str), errors_before_mm / errors_after_mm
((poses,), mm, against the measurements), errors_vs_true_mm, true_error, errors, measurements,
and the program's study.json fields (identifiability, calibration, sweep, planning, ...).)");
}

}  // namespace kincal::python
