"""kincal.Model and kincal.load_model: parameters, joints, forward kinematics against the
program's simulation, corrections, YAML and URDF round trips, bad arrays."""

import json

import numpy as np
import pytest

import kincal


def test_builtin_models_match_the_program(cli, tmp_path):
    done, _ = cli("models")
    for name in kincal.builtin_models():
        assert name in done.stdout


def test_parameters_and_joints(paper_model, cli, tmp_path):
    m = paper_model
    assert (m.name, m.dof, len(m.parameters)) == ("irb140-paper", 6, 30)
    assert m.parameter_names == [p.name for p in m.parameters]
    assert [p.index for p in m.parameters] == list(range(30))
    assert {p.unit for p in m.parameters} == {"mm", "rad"}
    assert m.joints[0].type == "revolute" and m.joints[0].unit == "rad"
    # The program's JSON lists the same parameters (calibrate --json "parameters").
    _, report = cli("analyze", "--model", "irb140-paper", "--poses", "10",
                    "--json", tmp_path / "a.json", json_path=tmp_path / "a.json")
    assert [p.to_dict() for p in m.parameters] == report["parameters"]


def test_fk_shapes_and_dtypes(paper_model):
    q = np.zeros((5, 6))
    T = paper_model.fk(q)
    assert T.shape == (5, 4, 4) and T.dtype == np.float64
    single = paper_model.fk(np.zeros(6))
    assert single.shape == (4, 4)
    np.testing.assert_allclose(single, T[0])
    np.testing.assert_allclose(T[:, 3], np.tile([0, 0, 0, 1.0], (5, 1)))
    # A list of ints is a configuration too.
    np.testing.assert_allclose(paper_model.fk([0, 0, 0, 0, 0, 0]), single)


def test_fk_of_the_true_robot_is_what_the_program_simulated(paper_model, cli, tmp_path):
    csv = tmp_path / "m.csv"
    cli("simulate", "--model", "irb140-paper", "--poses", "8", "--seed", "5", "--noise", "none",
        "-o", csv)
    true_model = kincal.load_model(str(tmp_path / "m.true.yaml"))
    data = kincal.read_measurements(str(csv), paper_model)
    T = true_model.fk(data.q)
    np.testing.assert_allclose(T[:, :3, 3], data.positions, atol=1e-8)


def test_with_corrections_equals_fk_with_errors(paper_model):
    errors = np.random.default_rng(3).uniform(-1e-3, 1e-3, 30)
    q = np.random.default_rng(4).uniform(-1, 1, (4, 6))
    corrected = paper_model.with_corrections(errors)
    np.testing.assert_allclose(corrected.fk(q), paper_model.fk(q, errors=errors), atol=1e-10)
    by_name = paper_model.with_corrections({"j2.a": 0.5})
    expected = np.zeros(30)
    expected[paper_model.parameter_names.index("j2.a")] = 0.5
    np.testing.assert_allclose(by_name.fk(q), paper_model.fk(q, errors=expected), atol=1e-10)


def test_save_and_urdf_round_trip(paper_model, tmp_path):
    errors = np.random.default_rng(5).uniform(-1e-3, 1e-3, 30)
    calibrated = paper_model.with_corrections(errors)
    q = np.random.default_rng(6).uniform(-1, 1, (6, 6))
    calibrated.save(str(tmp_path / "c.yaml"))
    np.testing.assert_allclose(kincal.load_model(str(tmp_path / "c.yaml")).fk(q), calibrated.fk(q),
                               atol=1e-9)
    calibrated.to_urdf(str(tmp_path / "c.urdf"))
    assert calibrated.to_urdf().startswith("<?xml")
    from_urdf = kincal.load_model(str(tmp_path / "c.urdf"))
    np.testing.assert_allclose(from_urdf.fk(q), calibrated.fk(q), atol=1e-6)


@pytest.mark.parametrize("q, error", [
    (np.zeros((2, 5)), kincal.InputError),
    (np.zeros((2, 6, 1)), kincal.InputError),
    (np.full((1, 6), np.nan), kincal.InputError),
    (np.full((1, 6), np.inf), kincal.InputError),
    (np.array([["a"] * 6]), TypeError),
    (np.zeros((1, 6), dtype=complex), TypeError),
    (np.zeros((1, 6), dtype=bool), TypeError),
    ([[0, 0], [0, 0, 0]], TypeError),
    ("abc", TypeError),
    (None, kincal.InputError),
])
def test_fk_refuses_bad_arrays(paper_model, q, error):
    with pytest.raises(error) as info:
        paper_model.fk(q)
    assert "q" in str(info.value)


def test_bad_array_messages(paper_model):
    q = np.zeros((3, 6))
    q[2, 4] = np.nan
    with pytest.raises(kincal.InputError, match=r"^q\[2, 4\]: nan is not a finite number"):
        paper_model.fk(q)
    with pytest.raises(kincal.InputError, match=r"q: shape \(2, 5\); expected shape \(n, 6\)"):
        paper_model.fk(np.zeros((2, 5)))
    with pytest.raises(kincal.InputError, match=r"errors: shape \(3,\); expected shape \(30,\)"):
        paper_model.with_corrections(np.zeros(3))
    with pytest.raises(kincal.InputError, match="has no parameter 'j9.a'"):
        paper_model.with_corrections({"j9.a": 1.0})
    with pytest.raises(kincal.InputError, match="has no target 'smr'"):
        paper_model.fk(np.zeros(6), target="smr")


def test_load_model_errors_are_the_programs(cli, tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("kincal_model: 1\nname: x\nunits: {length: mm, angle: deg}\njoints: []\n"
                   "chain:\n  - row: base\n    transforms: [{tq: 0}]\n")
    with pytest.raises(kincal.InputError) as info:
        kincal.load_model(str(bad))
    assert isinstance(info.value, ValueError)
    assert info.value.file == str(bad) and info.value.line > 0
    assert str(info.value) == f"{info.value.file}:{info.value.line}: {info.value.message}"
    done, _ = cli("evaluate", "--model", bad, "--data", tmp_path / "none.csv", check=False)
    assert done.returncode == 2
    assert str(info.value) in done.stderr
    with pytest.raises(kincal.InputError, match="not a file and not a built-in model"):
        kincal.load_model("no-such-robot")


def test_lint_warnings_are_python_warnings():
    with pytest.warns(UserWarning, match="kincal: irb140-paper: .*parallel"):
        kincal.load_model("irb140-paper")


def test_with_target_adds_a_free_offset(paper_model):
    m = paper_model.with_target("smr1", offset_tcp_mm=[10.0, 0.0, 5.0])
    assert m.targets == ["smr1"] and "target.smr1.x" in m.free_parameters
    q = np.random.default_rng(9).uniform(-1, 1, (3, 6))
    T = m.fk(q)
    p = m.fk(q, target="smr1")[:, :3, 3]
    np.testing.assert_allclose(p, T[:, :3, 3] + np.einsum("nij,j->ni", T[:, :3, :3], [10, 0, 5]),
                               atol=1e-9)
    with pytest.raises(kincal.InputError):
        m.with_target("smr1")
