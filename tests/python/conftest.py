"""Shared fixtures of the kincal Python tests: the kincal program of the same build (to compare
with its JSON on the same inputs), the example data, and a recursive comparison of JSON-like
documents with a tolerance for floating-point values."""

import json
import math
import os
import pathlib
import subprocess

import numpy as np
import pytest

import kincal

REPO = pathlib.Path(__file__).resolve().parents[2]
UR10E = REPO / "data" / "examples" / "ur10e"
# The UR10e export's column names and units, as in data/examples/ur10e/calibrate.sh.
UR10E_RENAME = {
    "x1": "x", "y1": "y", "z1": "z", "phix1": "roll", "phiy1": "pitch", "phiz1": "yaw",
    "shoulder_pan_joint": "q1", "shoulder_lift_joint": "q2", "elbow_joint": "q3",
    "wrist_1_joint": "q4", "wrist_2_joint": "q5", "wrist_3_joint": "q6",
}
UR10E_CLI_CSV = [
    "--rename", ",".join(f"{k}={v}" for k, v in UR10E_RENAME.items()),
    "--length-unit", "m", "--angle-unit", "rad",
    "--sigma-position-mm", "2", "--sigma-orientation-deg", "0.2",
]



def _cli_path():
    path = os.environ.get("KINCAL_CLI") or str(REPO / "build" / "apps" / "kincal" / "kincal")
    if not pathlib.Path(path).is_file():
        pytest.exit(f"the kincal program is not at {path}; set KINCAL_CLI", returncode=2)
    return path


@pytest.fixture(scope="session")
def cli():
    """run(args, json_path=None) -> (completed process, parsed JSON or None)."""
    path = _cli_path()

    def run(*args, json_path=None, check=True):
        done = subprocess.run([path, *map(str, args)], capture_output=True, text=True)
        if check and done.returncode != 0:
            raise AssertionError(f"kincal {' '.join(map(str, args))} exited {done.returncode}:\n"
                                 f"{done.stderr}")
        document = None
        if json_path is not None and pathlib.Path(json_path).exists():
            document = json.loads(pathlib.Path(json_path).read_text())
        return done, document

    return run


@pytest.fixture(scope="session")
def paper_model():
    return kincal.load_model("irb140-paper")


@pytest.fixture(scope="session")
def ur10e_model():
    return kincal.load_model(str(UR10E / "robot.urdf"), urdf_base="base_link",
                             urdf_tip="wrist_3_link")


@pytest.fixture(scope="session")
def ur10e_data(ur10e_model):
    return kincal.read_measurements(str(UR10E / "calibration.csv"), ur10e_model,
                                    rename=UR10E_RENAME, length_unit="m", angle_unit="rad",
                                    sigma_position_mm=2.0, sigma_orientation_deg=0.2)


def assert_json_close(ours, theirs, path="$", rel=1e-9, abs_=1e-9, ignore=()):
    """Recursive equality of JSON documents; floats to rel/abs; keys in `ignore` skipped."""
    if isinstance(theirs, dict):
        assert isinstance(ours, dict), f"{path}: {type(ours).__name__}, expected an object"
        keys = (set(ours) | set(theirs)) - set(ignore)
        for key in sorted(keys):
            assert key in ours, f"{path}.{key}: missing in the Python result"
            assert key in theirs, f"{path}.{key}: not in the program's JSON"
            assert_json_close(ours[key], theirs[key], f"{path}.{key}", rel, abs_, ignore)
    elif isinstance(theirs, list):
        assert isinstance(ours, list), f"{path}: {type(ours).__name__}, expected a list"
        assert len(ours) == len(theirs), f"{path}: {len(ours)} items, expected {len(theirs)}"
        for i, (a, b) in enumerate(zip(ours, theirs)):
            assert_json_close(a, b, f"{path}[{i}]", rel, abs_, ignore)
    elif isinstance(theirs, float) or isinstance(ours, float):
        assert isinstance(ours, (int, float)) and not isinstance(ours, bool), f"{path}: {ours!r}"
        if math.isnan(theirs):
            assert math.isnan(ours), f"{path}: {ours}, expected NaN"
        else:
            assert ours == pytest.approx(theirs, rel=rel, abs=abs_), f"{path}: {ours} != {theirs}"
    else:
        assert ours == theirs, f"{path}: {ours!r} != {theirs!r}"


@pytest.fixture(scope="session")
def json_close():
    return assert_json_close


def rng():
    return np.random.default_rng(12)
