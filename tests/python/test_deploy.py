"""compensate: the commanded joints put the calibrated robot where the nominal program meant,
and equal the kincal program's on the same targets."""

import numpy as np
import pytest

import kincal


@pytest.fixture(scope="module")
def models(tmp_path_factory):
    nominal = kincal.load_model("irb140")
    errors = np.random.default_rng(21).uniform(-5e-4, 5e-4, len(nominal.parameters))
    calibrated = nominal.with_corrections(errors)
    path = tmp_path_factory.mktemp("models") / "calibrated.yaml"
    calibrated.save(str(path))
    return nominal, kincal.load_model(str(path)), path


def joint_targets(nominal, n=6):
    return np.random.default_rng(22).uniform(-0.6, 0.6, (n, nominal.dof)) + [0, 0.3, 0.2, 0, 0.8, 0]


def test_compensated_joints_reach_the_intended_pose(models):
    nominal, calibrated, _ = models
    q = joint_targets(nominal)
    r = kincal.compensate(nominal, calibrated, q=q)
    assert r.ok and r.q_command.shape == q.shape and r.q_command.dtype == np.float64
    np.testing.assert_allclose(calibrated.fk(r.q_command), nominal.fk(q), atol=1e-8)
    np.testing.assert_allclose(r.joint_change, r.q_command - q, atol=1e-15)


def test_compensate_equals_the_program(models, cli, tmp_path, json_close):
    nominal, calibrated, path = models
    q = joint_targets(nominal)
    program = tmp_path / "program.csv"
    names = [j.name + "_deg" for j in nominal.joints]
    program.write_text(",".join(names) + "\n" + "".join(
        ",".join(repr(v) for v in np.rad2deg(row)) + "\n" for row in q))
    _, theirs = cli("compensate", "--nominal", "irb140", "--calibrated", path, "--targets",
                    program, "-o", tmp_path / "out.csv", "--json", tmp_path / "c.json",
                    json_path=tmp_path / "c.json")
    q_read = np.deg2rad(np.loadtxt(program, delimiter=",", skiprows=1))
    ours = kincal.compensate(nominal, calibrated, q=q_read)
    json_close(ours.to_dict(), theirs, rel=1e-7, abs_=1e-9, ignore=("program", "output", "line"))


def test_cartesian_targets(models):
    nominal, calibrated, _ = models
    q = joint_targets(nominal, 4)
    T = nominal.fk(q)
    r = kincal.compensate(nominal, calibrated, positions=T[:, :3, 3],
                          orientations=T[:, :3, :3], q=q + 0.01)
    assert r.ok, r.status
    np.testing.assert_allclose(calibrated.fk(r.q_command), T, atol=1e-7)
    with pytest.raises(kincal.InputError, match="TCP targets need a start"):
        kincal.compensate(nominal, calibrated, positions=T[:, :3, 3])


def test_failure_is_a_status(models):
    nominal, calibrated, _ = models
    far = nominal.with_corrections({nominal.parameter_names[8]: 0.3})
    r = kincal.compensate(nominal, far, q=joint_targets(nominal, 3), max_joint_change_deg=0.001)
    assert not r.ok and r.failed and "large change" in " ".join(r.status).replace("_", " ")
