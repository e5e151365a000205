"""The package's surface: every public name has a docstring that states units and is in the
.pyi stub with the keyword arguments it takes; the examples run."""

import ast
import re
import inspect
import pathlib
import subprocess
import sys

import pytest

import kincal
from conftest import REPO

STUB = pathlib.Path(kincal.__file__).with_name("__init__.pyi")


def stub_definitions():
    tree = ast.parse(STUB.read_text())
    return {node.name: node for node in tree.body
            if isinstance(node, (ast.FunctionDef, ast.ClassDef))}


def test_every_public_name_is_in_the_stub_with_a_docstring():
    stub = stub_definitions()
    for name in kincal.__all__:
        assert name in stub, f"{name} missing from {STUB.name}"
        doc = getattr(kincal, name).__doc__
        assert doc and len(doc) > 20, f"kincal.{name} has no docstring"


@pytest.mark.parametrize("name", ["load_model", "read_measurements", "identification_jacobian",
                                  "analyze", "evaluate", "simulate", "plan", "compare_plans", "study",
                                  "compensate", "calibrate"])
def test_docstrings_state_units_and_the_stub_has_the_keywords(name):
    function = getattr(kincal, name)
    doc = function.__doc__
    assert any(unit in doc for unit in ("mm", "rad", "deg", "file:line")), name
    stub_args = {a.arg for a in stub_definitions()[name].args.args + stub_definitions()[name].args.kwonlyargs}
    if name == "calibrate":
        actual = set(inspect.signature(function).parameters)
    else:  # pybind11 functions: the names from the signature line of the docstring
        actual = set(re.findall(r"[(,]\s*(\w+)\s*:", doc.splitlines()[0]))
    assert actual == stub_args, f"{name}: stub {sorted(stub_args)} != {sorted(actual)}"


def test_properties_have_docstrings():
    for cls in (kincal.Model, kincal.Measurements, kincal.CalibrationResult):
        for name, member in vars(cls).items():
            if isinstance(member, property):
                assert member.__doc__, f"{cls.__name__}.{name} has no docstring"


def run_example(name, *args, cwd):
    done = subprocess.run([sys.executable, str(REPO / "examples" / "python" / name), *args],
                          capture_output=True, text=True, cwd=cwd)
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_ur10e_example(tmp_path):
    out = run_example("ur10e_calibration.py", str(tmp_path / "out"), cwd=tmp_path)
    assert "held-out poses (leave-one-out)" in out
    assert (tmp_path / "out" / "ur10e-calibrated.urdf").is_file()


def test_residuals_figure_example(tmp_path):
    run_example("residuals_figure.py", str(tmp_path / "r.png"), cwd=tmp_path)
    assert (tmp_path / "r.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_paper_study_example(tmp_path):
    out = run_example("paper_study.py", "--trials", "2", "--no-planning", "--out",
                      str(tmp_path / "s.json"), cwd=tmp_path)
    assert "mean error at the 30 points" in out and (tmp_path / "s.json").is_file()
