#!/usr/bin/env python3
"""Calibrates the UR10e of data/examples/ur10e from its CSV (a FIGAROH-style export: positions in
m, angles in rad, its own column names), as data/examples/ur10e/calibrate.sh does with the
kincal program.

    python3 examples/python/ur10e_calibration.py [OUT_FOLDER]
"""
import pathlib
import sys

import kincal

here = pathlib.Path(__file__).resolve().parents[2] / "data" / "examples" / "ur10e"
out = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "ur10e-calibration")
out.mkdir(parents=True, exist_ok=True)

model = kincal.load_model(str(here / "robot.urdf"), urdf_base="base_link", urdf_tip="wrist_3_link")
data = kincal.read_measurements(
    str(here / "calibration.csv"), model, length_unit="m", angle_unit="rad",
    sigma_position_mm=2.0, sigma_orientation_deg=0.2,
    rename={"x1": "x", "y1": "y", "z1": "z", "phix1": "roll", "phiy1": "pitch", "phiz1": "yaw",
            "shoulder_pan_joint": "q1", "shoulder_lift_joint": "q2", "elbow_joint": "q3",
            "wrist_1_joint": "q4", "wrist_2_joint": "q5", "wrist_3_joint": "q6"})
result = kincal.calibrate(model, data, robust="cauchy", cross_validate="loo")
print(result.summary())
if not result.usable:
    sys.exit(f"calibration failed ({result.status}): {result.message}")

report = result.to_dict()
fitted, cv = report["fitted"], result.cross_validation
print(f"fitted poses: rms {fitted['before']['rms_mm']:.3f} -> {fitted['after']['rms_mm']:.3f} mm")
print(f"held-out poses (leave-one-out): rms {cv.after.rms_mm:.3f} mm")
sigmas = {s.name: s.standard_error for s in result.uncertainty.parameters} \
    if result.uncertainty.status == "ok" else {}
for name, value in zip(result.model.parameter_names, result.errors):
    if name in result.parameters:
        print(f"  {name:<22} {value:+.6f} +- {sigmas.get(name, float('nan')):.6f}")
result.calibrated_model.save(str(out / "ur10e-calibrated.yaml"))
result.calibrated_model.to_urdf(str(out / "ur10e-calibrated.urdf"))
print(f"wrote {out}/ur10e-calibrated.yaml and .urdf")
