"""identification_jacobian, analyze, calibrate and evaluate: against finite differences, a
simulated robot with known errors, and the kincal program's JSON on the same inputs."""

import threading

import numpy as np
import pytest

import kincal
from conftest import REPO, UR10E, UR10E_CLI_CSV, UR10E_RENAME


def test_jacobian_matches_finite_differences(paper_model):
    q = np.random.default_rng(2).uniform(-1.5, 1.5, (4, 6))
    J = kincal.identification_jacobian(paper_model, q)
    assert J.shape == (12, 30) and J.dtype == np.float64
    h = 1e-6
    for k in range(30):
        e = np.zeros(30)
        e[k] = h
        plus = paper_model.fk(q, errors=e)[:, :3, 3]
        minus = paper_model.fk(q, errors=-e)[:, :3, 3]
        np.testing.assert_allclose(J[:, k], ((plus - minus) / (2 * h)).reshape(-1), atol=1e-5)
    J6 = kincal.identification_jacobian(paper_model, q, orientation=True)
    assert J6.shape == (24, 30)
    np.testing.assert_allclose(J6[0:3], J[0:3], atol=1e-12)


def test_analyze_equals_the_program(paper_model, cli, tmp_path, json_close):
    csv = tmp_path / "m.csv"
    cli("simulate", "--model", "irb140-paper", "--poses", "30", "--seed", "3", "-o", csv)
    _, theirs = cli("analyze", "--model", "irb140-paper", "--data", csv, "--json",
                    tmp_path / "a.json", json_path=tmp_path / "a.json")
    data = kincal.read_measurements(str(csv), paper_model)
    ours = kincal.analyze(paper_model, data)
    json_close(ours.to_dict(), theirs, rel=1e-9, abs_=1e-12)
    assert len(ours.identifiable) == 24
    assert ours.identifiable == theirs["identifiability"]["identifiable"]
    assert ours.singular_values.dtype == np.float64
    assert ours.identifiability.elimination_steps[0].explanation
    # The selection curve of the measured poses, as the program prints it.
    chosen = ours.selection.candidates[ours.selection.chosen]
    assert chosen.parameter_count == len(chosen.parameters) > 0
    assert "parameter set chosen by cross-validation" in ours.selection_text
    # From the joint values alone, the same analysis.
    json_close(kincal.analyze(paper_model, data.q).identifiability.to_dict(),
               theirs["identifiability"])
    with pytest.raises(kincal.InputError, match="scaling 'wide' not understood"):
        kincal.analyze(paper_model, data.q, scaling="wide")


def test_calibration_recovers_known_errors(paper_model):
    sim = kincal.simulate(paper_model, poses=40, seed=7, noise="none")
    r = kincal.calibrate(paper_model, sim.measurements, cross_validate="none")
    assert r.status == "converged" and r.usable
    assert r.errors.shape == (30,) and r.errors.dtype == np.float64
    # The parameters the analysis removes keep their true errors: a small residual remains.
    assert r.to_dict()["calibration"]["final_errors"]["max_mm"] < 0.01
    q = kincal.simulate(paper_model, poses=20, seed=8).measurements.q
    truth = sim.true_model.fk(q)[:, :3, 3]
    before = np.linalg.norm(paper_model.fk(q)[:, :3, 3] - truth, axis=1)
    after = np.linalg.norm(r.calibrated_model.fk(q)[:, :3, 3] - truth, axis=1)
    assert before.mean() > 1.0 and after.max() < 0.01


def test_calibrate_equals_the_program_on_the_ur10e(ur10e_model, ur10e_data, cli, tmp_path,
                                                   json_close):
    csv = str(UR10E / "calibration.csv")
    out = tmp_path / "c.yaml"
    _, theirs = cli("calibrate", "--model", UR10E / "robot.urdf", "--urdf-base", "base_link",
                    "--urdf-tip", "wrist_3_link", "--data", csv, *UR10E_CLI_CSV,
                    "--robust", "cauchy", "--cross-validate", "loo", "-o", out, "--no-report",
                    "--json", tmp_path / "c.json", json_path=tmp_path / "c.json")
    r = kincal.calibrate(ur10e_model, ur10e_data, robust="cauchy", cross_validate="loo")
    json_close(r.to_dict(), theirs, rel=1e-9, abs_=1e-9)
    assert r.usable and r.status == theirs["calibration"]["status"]
    # The calibrated model is the one the program wrote.
    q = ur10e_data.q
    np.testing.assert_allclose(r.calibrated_model.fk(q), kincal.load_model(str(out)).fk(q),
                               atol=1e-6)
    assert r.residuals_after.shape == (23, 3)
    np.testing.assert_allclose(np.linalg.norm(r.residuals_after, axis=1), r.errors_after_mm)
    assert r.cross_validation.to_dict() == r.to_dict()["cross_validation"]


def test_calibration_from_arrays_equals_from_csv(ur10e_model, ur10e_data, json_close):
    d = ur10e_data
    arrays = kincal.Measurements(d.q, d.positions, orientations=d.orientations, sigma=2.0,
                                 sigma_orientation=np.deg2rad(0.2), source=d.source)
    a = kincal.calibrate(ur10e_model, arrays, cross_validate="none")
    b = kincal.calibrate(ur10e_model, d, cross_validate="none")
    np.testing.assert_array_equal(a.errors, b.errors)
    # The same but for the lines the measurements came from.
    json_close(a.to_dict(), b.to_dict(), ignore=("line", "source_line", "lines"))


def test_paper_calibration_equals_the_program(paper_model, cli, tmp_path, json_close):
    csv = tmp_path / "m.csv"
    cli("simulate", "--model", "irb140-paper", "--poses", "30", "--seed", "1", "-o", csv)
    _, theirs = cli("calibrate", "--model", "irb140-paper", "--data", csv, "-o",
                    tmp_path / "c.yaml", "--no-report", "--json", tmp_path / "c.json",
                    "--threshold", "50", "--lambda", "4", "--fix", "base.rz",
                    json_path=tmp_path / "c.json")
    data = kincal.read_measurements(str(csv), paper_model)
    r = kincal.calibrate(paper_model, data, threshold=50, lambda_=4, fix=["base.rz"])
    json_close(r.to_dict(), theirs, rel=1e-9, abs_=1e-9)
    assert "base.rz" not in r.parameters
    assert [h.iteration for h in r.history] == list(range(len(r.history)))


def test_paper_selection_equals_the_program(paper_model, cli, tmp_path, json_close):
    csv = tmp_path / "m.csv"
    cli("simulate", "--model", "irb140-paper", "--poses", "30", "--seed", "4", "-o", csv)
    data = kincal.read_measurements(str(csv), paper_model)
    _, theirs = cli("calibrate", "--model", "irb140-paper", "--data", csv, "-o",
                    tmp_path / "c.yaml", "--no-report", "--json", tmp_path / "c.json",
                    "--select", "paper", json_path=tmp_path / "c.json")
    r = kincal.calibrate(paper_model, data, select="paper")
    json_close(r.to_dict(), theirs, rel=1e-9, abs_=1e-9)
    assert r.to_dict()["parameter_selection"] == "paper" and r.selection is None
    assert r.cross_validation.nested_selection is False
    # The paper's rule keeps what the condition number allows: the set of the analysis.
    assert r.parameters == theirs["identifiability"]["identifiable"]
    # The default chooses by cross-validation and carries its curve.
    cv = kincal.calibrate(paper_model, data)
    assert cv.to_dict()["parameter_selection"] == "cv"
    assert cv.selection is not None and cv.cross_validation.nested_selection is True
    with pytest.raises(kincal.InputError, match="select 'aic' not understood"):
        kincal.calibrate(paper_model, data, select="aic")


def test_weights_from_the_data_equal_the_program(ur10e_model, cli, tmp_path, json_close):
    # Without stated sigmas the program estimates them from the residuals (variance components).
    csv = str(UR10E / "calibration.csv")
    unstated = UR10E_CLI_CSV[:6]  # rename and units, no sigmas
    _, theirs = cli("calibrate", "--model", UR10E / "robot.urdf", "--urdf-base", "base_link",
                    "--urdf-tip", "wrist_3_link", "--data", csv, *unstated,
                    "--cross-validate", "none", "-o", tmp_path / "c.yaml", "--no-report",
                    "--json", tmp_path / "c.json", json_path=tmp_path / "c.json")
    data = kincal.read_measurements(csv, ur10e_model, rename=UR10E_RENAME, length_unit="m",
                                    angle_unit="rad")
    r = kincal.calibrate(ur10e_model, data, cross_validate="none")
    json_close(r.to_dict(), theirs, rel=1e-9, abs_=1e-9)
    assert r.weights is not None and "weights" in theirs
    estimated = [c for c in r.weights.components if c.estimated]
    assert estimated and all(c.sigma > 0 and c.standard_error > 0 for c in estimated)
    # weights="stated" keeps the default sigmas: nothing is estimated, another fit.
    kept = kincal.calibrate(ur10e_model, data, cross_validate="none", weights="stated")
    assert kept.weights is None and "weights" not in kept.to_dict()
    assert not np.array_equal(kept.errors, r.errors)


def test_a_poor_fit_is_a_status_with_its_diagnosis(cli, tmp_path, json_close):
    # Joint j2 of this file turns the other way: no geometry explains it.
    csv = REPO / "tests" / "data" / "bad" / "setup" / "flipped_joint.csv"
    ur5 = kincal.load_model("ur5")
    data = kincal.read_measurements(str(csv), ur5)
    done, theirs = cli("calibrate", "--model", "ur5", "--data", csv, "-o", tmp_path / "c.yaml",
                       "--no-report", "--json", tmp_path / "c.json",
                       json_path=tmp_path / "c.json", check=False)
    assert done.returncode == 3
    r = kincal.calibrate(ur5, data)
    assert r.status == "poor fit" and not r.usable
    assert "does not explain the measurements" in r.message
    assert r.fit_quality.poor and r.fit_quality.position_robust_ratio > 20
    assert r.diagnosis.mistake_found
    assert r.diagnosis.ranked[0].id == "flip:j2" and r.diagnosis.ranked[0].fix == "--flip-joints j2"
    json_close(r.to_dict(), theirs, rel=1e-9, abs_=1e-9)
    # Accepted, the fit is kept with a warning, and equals the program's --accept-poor-fit.
    _, accepted = cli("calibrate", "--model", "ur5", "--data", csv, "-o", tmp_path / "a.yaml",
                      "--no-report", "--json", tmp_path / "a.json", "--accept-poor-fit",
                      json_path=tmp_path / "a.json")
    with pytest.warns(UserWarning, match="accept_poor_fit"):
        kept = kincal.calibrate(ur5, data, accept_poor_fit=True)
    assert kept.usable and kept.status == accepted["calibration"]["status"]
    assert kept.diagnosis.ranked[0].id == "flip:j2"
    json_close(kept.to_dict(), accepted, rel=1e-9, abs_=1e-9)


def test_numerical_failure_is_a_status(paper_model):
    sim = kincal.simulate(paper_model, poses=4, seed=2)
    r = kincal.calibrate(paper_model, sim.measurements)
    assert r.status == "invalid problem" and not r.usable
    assert "fewer than the" in r.message
    assert "uncertainty" not in r.to_dict()


def test_calibrate_options_are_checked(paper_model):
    data = kincal.simulate(paper_model, poses=12, seed=2).measurements
    with pytest.raises(kincal.InputError, match="register 'both' not understood"):
        kincal.calibrate(paper_model, data, register="both")
    with pytest.raises(kincal.InputError, match="scaling 'x' not understood"):
        kincal.calibrate(paper_model, data, scaling="x")
    with pytest.raises(kincal.InputError, match="cross_validate kfold: 'x' is not a positive number"):
        kincal.calibrate(paper_model, data, cross_validate="kfold:x")
    with pytest.raises(kincal.InputError, match="fix: model 'irb140-paper' has no parameter 'j7.a'"):
        kincal.calibrate(paper_model, data, fix=["j7.a"])
    with pytest.raises(kincal.InputError, match="weights 'given' not understood; expected auto"):
        kincal.calibrate(paper_model, data, weights="given")
    with pytest.raises(kincal.InputError, match="orientation_frame 'x' not understood"):
        kincal.calibrate(paper_model, data, orientation_frame="x")
    with pytest.raises(TypeError, match="option 'accept_poor_fit' has the wrong type"):
        kincal.calibrate(paper_model, data, accept_poor_fit="yes")
    with pytest.raises(kincal.InputError):
        kincal.calibrate(paper_model, data, lambda_=0.5)
    with pytest.raises(TypeError, match="unexpected option 'lamda'"):
        kincal._kincal._calibrate(paper_model, data, {"lamda": 3})
    with pytest.raises(TypeError):
        kincal.calibrate(paper_model, np.zeros((3, 6)))


def test_evaluate_equals_the_program(paper_model, cli, tmp_path, json_close):
    csv = tmp_path / "m.csv"
    cli("simulate", "--model", "irb140-paper", "--poses", "12", "--seed", "9", "-o", csv)
    _, theirs = cli("evaluate", "--model", "irb140-paper", "--data", csv, "--json",
                    tmp_path / "e.json", json_path=tmp_path / "e.json")
    ours = kincal.evaluate(paper_model, kincal.read_measurements(str(csv), paper_model))
    json_close(ours.to_dict(), theirs)
    assert ours.residuals_mm.shape == (12, 3)
    np.testing.assert_allclose(np.linalg.norm(ours.residuals_mm, axis=1), ours.error_norms_mm)


def test_calibrate_releases_the_gil(paper_model):
    """Two calibrations in two threads give the results of one alone: the GIL is released and
    nothing is shared."""
    data = kincal.simulate(paper_model, poses=30, seed=4).measurements
    alone = kincal.calibrate(paper_model, data, cross_validate="kfold:5").errors
    results = [None, None]

    def work(i):
        results[i] = kincal.calibrate(paper_model, data, cross_validate="kfold:5").errors

    threads = [threading.Thread(target=work, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for r in results:
        np.testing.assert_array_equal(r, alone)


def test_ceres_selection_equals_the_program(paper_model, cli, tmp_path, json_close):
    """The Ceres comparator with the default choice: the candidates are the prefixes alone (Ceres
    solves no prior), in Python as in the program."""
    csv = tmp_path / "m.csv"
    cli("simulate", "--model", "irb140-paper", "--poses", "30", "--seed", "5", "-o", csv)
    _, theirs = cli("calibrate", "--model", "irb140-paper", "--data", csv, "-o",
                    tmp_path / "c.yaml", "--no-report", "--json", tmp_path / "c.json",
                    "--solver", "ceres", "--weights", "stated", json_path=tmp_path / "c.json")
    data = kincal.read_measurements(str(csv), paper_model)
    r = kincal.calibrate(paper_model, data, solver="ceres", weights="stated")
    json_close(r.to_dict(), theirs, rel=1e-7, abs_=1e-7)
    assert all(c["prior_scale"] is None for c in r.to_dict()["selection"]["candidates"])
    with pytest.raises(kincal.InputError, match="select prior needs solver kincal"):
        kincal.calibrate(paper_model, data, solver="ceres", select="prior")


def test_an_implausible_robot_is_a_status_with_its_reason(tmp_path, cli, json_close):
    """Positions in metres under mm columns fit well and are refused, in Python as in the
    program: status 'implausible', usable False, the unit named, and the program's JSON."""
    csv = REPO / "tests" / "data" / "bad" / "plausibility" / "ur5_metres_as_mm.csv"
    model = kincal.load_model("ur5")
    with pytest.warns(UserWarning, match="were the positions measured in metres"):
        data = kincal.read_measurements(str(csv), model)
    r = kincal.calibrate(model, data, cross_validate="none")
    assert r.status == "implausible" and not r.usable
    assert "metres read as millimetres" in r.message
    doc = r.to_dict()
    assert doc["plausibility"]["unit_mistake"] == "metres read as millimetres"
    assert doc["diagnosis"]["ranked"][0]["fix"].startswith("--length-unit m")
    done, theirs = cli("calibrate", "--model", "ur5", "--data", csv, "--cross-validate", "none",
                       "-o", tmp_path / "c.yaml", "--json", tmp_path / "c.json",
                       json_path=tmp_path / "c.json", check=False)
    assert done.returncode == 3 and not (tmp_path / "c.yaml").exists()
    json_close(doc, theirs)
    accepted = kincal.calibrate(model, data, cross_validate="none", accept_implausible=True)
    assert accepted.usable
    assert any("accept_implausible" in w for w in accepted.warnings)
    assert "implausible" not in repr(accepted)
    assert "not usable" in repr(r)


def test_joint_errors_are_chosen_and_reported_as_the_program(paper_model, cli, tmp_path,
                                                              json_close):
    """A robot whose joints give way under gravity: Python and the program keep the gravity
    family, say so in to_dict()["joint_errors"], and forward kinematics of the calibrated
    model carries the deflection."""
    csv = tmp_path / "m.csv"
    cli("simulate", "--model", "irb140-paper", "--poses", "60", "--seed", "4", "--noise",
        "gaussian:0.02", "--joint-deflection-mrad", "2", "-o", csv)
    _, theirs = cli("calibrate", "--model", "irb140-paper", "--data", csv, "-o",
                    tmp_path / "c.yaml", "--no-report", "--json", tmp_path / "c.json",
                    "--cross-validate", "none", json_path=tmp_path / "c.json")
    data = kincal.read_measurements(str(csv), paper_model)
    r = kincal.calibrate(paper_model, data, cross_validate="none")
    doc = r.to_dict()
    json_close(doc, theirs)
    families = doc["joint_errors"]["families"]
    assert families[0]["added"] is None and families[1]["added"] == "gravity"
    assert families[1]["kept"]
    assert any(j["largest"] > 5e-4 for j in doc["joint_errors"]["joints"])
    none = kincal.calibrate(paper_model, data, cross_validate="none", joint_errors="none")
    assert "joint_errors" not in none.to_dict()
    with pytest.raises(kincal.InputError, match="joint_errors 'wobble'"):
        kincal.calibrate(paper_model, data, joint_errors="wobble")
    with pytest.raises(kincal.InputError, match="gravity"):
        kincal.calibrate(paper_model, data, gravity=(0, 0, 0))
