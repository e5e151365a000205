"""kincal: kinematic calibration of serial robots, on numpy arrays.

    import kincal
    model = kincal.load_model("irb140-paper")
    sim = kincal.simulate(model, poses=30, seed=1)
    result = kincal.calibrate(model, sim.measurements)
    if result.usable:
        calibrated = result.calibrated_model
        print(result.summary())

Units: lengths in mm and angles in rad everywhere (joint values in rad for revolute and mm for
prismatic joints), unless a name says otherwise (`_deg`). Arrays: joint values (n, dof),
positions (n, 3), poses (n, 4, 4), all float64. Bad input raises kincal.InputError (a
ValueError) with the kincal program's 'file:line: message' text; a numerical failure is a
result whose `status` says so. Every result has to_dict(), the program's JSON for the same
inputs. docs/python.md has a tour.
"""

from ._kincal import (  # noqa: F401  (re-exported)
    CalibrationResult,
    InputError,
    Measurements,
    Model,
    analyze,
    builtin_models,
    calibrate_sockets,
    compare_plans,
    compensate,
    evaluate,
    identification_jacobian,
    load_model,
    plan,
    read_measurements,
    simulate,
    study,
)
from . import _kincal
from ._records import Record  # noqa: F401

__all__ = [
    "CalibrationResult", "InputError", "Measurements", "Model", "Record", "analyze",
    "builtin_models", "calibrate", "calibrate_sockets", "compare_plans", "compensate", "evaluate",
    "identification_jacobian", "load_model", "plan", "read_measurements", "simulate", "study",
]

__version__ = "0.1.0"


def calibrate(model, data, *, register="auto", robust="none", threshold=100.0, scaling="paper",
              solver="kincal", reanalyze=True, cross_validate="auto", mu0=1e-3, lambda_=5.0,
              max_iterations=100, free=(), fix=(), only=(), validation=None, select="cv",
              weights="auto", orientation_frame="auto", accept_poor_fit=False,
              accept_implausible=False, joint_errors="auto", gravity=(0.0, 0.0, -1.0),
              harmonic_orders=(1, 2)):
    """Identifies the parameter errors of `model` from `data`, as `kincal calibrate` does.

    model: kincal.Model. data: kincal.Measurements (from arrays or read_measurements).
    register: find the world (and tool) frame in closed form first: 'auto' (when the nominal
      model is more than 10 mm rms off), 'none', 'world' or 'world+tool'.
    robust: loss, 'none' (least squares), 'huber[:C]' or 'cauchy[:C]' (C in sigmas, default 3).
    threshold: parameters are removed while the column-scaled condition number is above it.
    scaling: column scaling, 'paper', 'unit-norm' or 'none'.
    solver: 'kincal' (Levenberg-Marquardt) or 'ceres'.
    reanalyze: repeat the identifiability analysis at the estimate and solve again when the
      identifiable set changes.
    cross_validate: accuracy on held-out poses: 'none', 'auto' (kfold:5 from 10 configurations),
      'holdout[:FRACTION]', 'kfold[:K]' or 'loo'.
    mu0, lambda_, max_iterations: Levenberg-Marquardt's initial damping, damping factor (the
      paper: 2.5 < lambda < 10) and iteration limit.
    free, fix: parameter names added to / removed from the model's default free set.
    only: identify only these parameters (and the frames, when found in closed form).
    validation: kincal.Measurements of poses not used for fitting, reported on in to_dict().
    select: how the parameter set is chosen: 'cv' (the prefix of the elimination path with the
      lowest estimated held-out position error, mm; result.selection holds the curve) or
      'paper' (remove parameters while the condition number is above threshold).
    weights: 'auto' estimates the sigmas the data does not state (mm, rad) from the residuals
      (variance components; result.weights) and solves again from the nominal start; 'stated'
      keeps the stated or default sigmas.
    orientation_frame: measured orientations in a frame of their own, turned against the
      position frame: 'auto' (estimated when the tool rotation alone leaves over 1 deg rms),
      'none' or 'estimate'.
    accept_poor_fit: keep a fit that does not explain the measurements (typical residual over
      20 sigma, or orientations over 3 deg rms). When False such a fit is returned with status
      'poor fit' (usable False) and result.diagnosis ranking the likely set-up mistakes.
    accept_implausible: keep a calibrated robot that is not plausible (the measured points at
      another scale than the model's: a length unit; or identified errors far beyond the
      tolerances and the nominal geometry: another robot than the one named). When False such
      a result has status 'implausible' (usable False), to_dict()["plausibility"] says why and
      names a built-in robot the data fit better, and result.diagnosis ranks the likely
      mistakes.
    joint_errors: pose-dependent joint errors: 'auto' (with select 'cv', gravity deflection and
      joint harmonics, each kept only when it predicts held-out configurations better), 'none'
      (the geometry alone), or a list of 'gravity', 'harmonics' and 'known-masses' kept
      whatever the data say. to_dict()["joint_errors"] gives each joint's error over the data
      (rad) and what each family gained.
    gravity: the direction of gravity in the robot's base frame, (x, y, z); (0, 0, -1) upright.
    harmonic_orders: the orders n of the joint harmonics sin(n q), cos(n q).

    The measurement standard deviations (mm, rad) weight the residuals. The GIL is released
    while the calibration runs. Returns a kincal.CalibrationResult; a numerical failure is its
    status (usable False), not an exception. Bad options raise kincal.InputError or TypeError.
    """
    if not isinstance(model, _kincal.Model):
        raise TypeError("calibrate(model, data): model must be a kincal.Model (kincal.load_model "
                        f"or kincal.builtin_models), not {type(model).__name__}")
    if not isinstance(data, _kincal.Measurements):
        raise TypeError("calibrate(model, data): data must be kincal.Measurements "
                        "(kincal.Measurements(q, positions) from arrays, or "
                        f"kincal.read_measurements), not {type(data).__name__}")

    def names(value):
        return [value] if isinstance(value, str) else list(value)

    options = {
        "register": register, "robust": robust, "threshold": threshold, "scaling": scaling,
        "solver": solver, "reanalyze": reanalyze, "cross_validate": cross_validate, "mu0": mu0,
        "lambda_": lambda_, "max_iterations": max_iterations, "free": names(free),
        "fix": names(fix), "only": names(only), "validation": validation, "select": select,
        "weights": weights, "orientation_frame": orientation_frame,
        "accept_poor_fit": accept_poor_fit, "accept_implausible": accept_implausible,
        "joint_errors": names(joint_errors), "gravity": list(gravity),
        "harmonic_orders": list(harmonic_orders),
    }
    return _kincal._calibrate(model, data, options)
