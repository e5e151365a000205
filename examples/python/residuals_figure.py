#!/usr/bin/env python3
"""A figure of the UR10e's position residuals before and after calibration, per pose, drawn
with matplotlib from the arrays kincal.calibrate returns.

    python3 examples/python/residuals_figure.py [residuals.png]
"""
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")  # no display needed
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import kincal  # noqa: E402

here = pathlib.Path(__file__).resolve().parents[2] / "data" / "examples" / "ur10e"
png = sys.argv[1] if len(sys.argv) > 1 else "residuals.png"

model = kincal.load_model(str(here / "robot.urdf"), urdf_base="base_link", urdf_tip="wrist_3_link")
data = kincal.read_measurements(
    str(here / "calibration.csv"), model, length_unit="m", angle_unit="rad",
    sigma_position_mm=2.0, sigma_orientation_deg=0.2,
    rename={"x1": "x", "y1": "y", "z1": "z", "phix1": "roll", "phiy1": "pitch", "phiz1": "yaw",
            "shoulder_pan_joint": "q1", "shoulder_lift_joint": "q2", "elbow_joint": "q3",
            "wrist_1_joint": "q4", "wrist_2_joint": "q5", "wrist_3_joint": "q6"})
result = kincal.calibrate(model, data, robust="cauchy", cross_validate="none")

before = np.linalg.norm(result.residuals_before, axis=1)  # mm, measured - modelled
after = np.linalg.norm(result.residuals_after, axis=1)
poses = np.arange(1, len(before) + 1)
fig, ax = plt.subplots(figsize=(8, 4))
ax.bar(poses - 0.2, before, width=0.4, label=f"nominal model (rms {np.sqrt((before**2).mean()):.2f} mm)")
ax.bar(poses + 0.2, after, width=0.4, label=f"calibrated (rms {np.sqrt((after**2).mean()):.2f} mm)")
ax.set_xlabel("pose")
ax.set_ylabel("|measured - modelled position| (mm)")
ax.set_title(f"UR10e, {len(before)} poses: position residuals before and after calibration")
ax.set_yscale("log")
ax.legend()
fig.tight_layout()
fig.savefig(png, dpi=120)
print(f"wrote {png}")
