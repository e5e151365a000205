"""kincal.calibrate_sockets: ball-in-socket recordings from Python, as `kincal calibrate
--sockets` does: a simulated robot is recovered on tool positions it was not trained on, the
real Panda's figures and joint compliance equal the program's for the same inputs, and a URDF
without link masses is refused."""

import numpy as np
import pytest

import kincal

from conftest import REPO

PANDA = REPO / "data" / "examples" / "panda_sockets"


def test_simulated_sockets_recover_the_held_out_positions(cli, tmp_path):
    cli("simulate", "--model", "irb140", "--sockets", tmp_path / "sockets", "--socket-positions",
        "4", "--socket-configurations", "15", "--seed", "4")
    model = kincal.load_model("irb140")
    r = kincal.calibrate_sockets(model, str(tmp_path / "sockets"), socket_distance_mm=50.0,
                                 train=["position_1", "position_2"], threshold=1e5,
                                 select="paper")
    assert r.usable
    report = r.to_dict()
    assert report["test_positions"] == ["position_3", "position_4"]
    assert report["test"]["before"]["consistency_mm"] > 0.1
    assert report["test"]["after"]["consistency_mm"] < 1e-6
    assert r.compliance is None
    assert r.errors.shape == (len(model.parameters),)
    assert r.calibrated_model.name == model.name


def test_real_panda_with_compliance_equals_the_program(cli, tmp_path, json_close):
    urdf = str(PANDA / "panda_inertial.urdf")
    model = kincal.load_model(urdf, urdf_tip="ball_link")
    ours = kincal.calibrate_sockets(model, str(PANDA / "panda_2"), socket_distance_mm=50.0,
                                    train=["front_center"], outliers=3.0,
                                    joint_compliance=urdf, urdf_tip="ball_link",
                                    cross_validate="none")
    _, theirs = cli("calibrate", "--model", urdf, "--urdf-tip", "ball_link", "--sockets",
                    PANDA / "panda_2", "--socket-distance", "50mm", "--train", "front_center",
                    "--outliers", "3", "--joint-compliance", "--cross-validate", "none", "-o",
                    tmp_path / "cal.yaml", "--json", tmp_path / "r.json",
                    json_path=tmp_path / "r.json")
    mine = ours.to_dict()
    assert mine["selection"]["rule"] == "cv"
    json_close(mine, theirs)  # the whole document: one workflow behind both
    assert ours.compliance.shape == (7,)
    assert ours.compliance[0] == 0.0  # joint 1: a vertical axis, no gravity torque
    assert set(mine["calibration"]["joint_compliance"]) == {"panda_joint2", "panda_joint3",
                                                           "panda_joint4"}
    assert mine["test"]["after"]["consistency_mm"] < mine["test"]["before"]["consistency_mm"] / 10


def test_compliance_needs_the_link_masses():
    urdf = str(PANDA / "panda.urdf")
    model = kincal.load_model(urdf, urdf_tip="ball_link")
    with pytest.raises(kincal.InputError, match="<inertial> mass"):
        kincal.calibrate_sockets(model, str(PANDA / "panda_1"), socket_distance_mm=50.0,
                                 joint_compliance=urdf, urdf_tip="ball_link")
    with pytest.raises(kincal.InputError, match="no tool position 'nowhere'"):
        kincal.calibrate_sockets(model, str(PANDA / "panda_1"), train=["nowhere"])


def test_published_protocol_equals_the_program(cli, tmp_path, json_close):
    """Trained on panda_2's front_center and tested on seven of the other eight positions."""
    urdf = str(PANDA / "panda.urdf")
    seven = ["back_left", "back_right", "front_left", "front_right", "mid-high", "mid_left",
             "mid_right"]
    model = kincal.load_model(urdf, urdf_tip="ball_link")
    ours = kincal.calibrate_sockets(model, str(PANDA / "panda_2"), socket_distance_mm=50.0,
                                    train=["front_center"], test=seven,
                                    cross_validate="none").to_dict()
    _, theirs = cli("calibrate", "--model", urdf, "--urdf-tip", "ball_link", "--sockets",
                    PANDA / "panda_2", "--socket-distance", "50mm", "--train", "front_center",
                    "--test", ",".join(seven), "--cross-validate", "none", "--no-report", "-o",
                    tmp_path / "cal.yaml", "--json", tmp_path / "r.json",
                    json_path=tmp_path / "r.json")
    assert ours["test_positions"] == seven
    json_close(ours, theirs)
    with pytest.raises(kincal.InputError, match="also trained on"):
        kincal.calibrate_sockets(model, str(PANDA / "panda_2"), train=["high"], test=["high"])


def test_joints_in_the_wrong_unit_are_a_poor_fit():
    """Radians read as degrees: the fit converges 49 mm short of the distance, and is refused."""
    urdf = str(PANDA / "panda.urdf")
    model = kincal.load_model(urdf, urdf_tip="ball_link")
    r = kincal.calibrate_sockets(model, str(PANDA / "panda_1"), socket_distance_mm=50.0,
                                 train=["front"], angle_unit="deg")
    assert not r.usable
    assert r.status == "poor fit"
    assert r.calibrated_model is None
    assert r.to_dict()["fit_quality"]["distance_ratio"] > 20
    kept = kincal.calibrate_sockets(model, str(PANDA / "panda_1"), socket_distance_mm=50.0,
                                    train=["front"], angle_unit="deg", accept_poor_fit=True)
    assert kept.usable and kept.calibrated_model is not None


def test_cross_validation_by_configuration_equals_the_program(cli, tmp_path, json_close):
    """The default cross-validation of one trained position (5 folds of configurations), with
    free/fix, as the program's --free/--fix: the same workflow, the same document."""
    urdf = str(PANDA / "panda.urdf")
    model = kincal.load_model(urdf, urdf_tip="ball_link")
    ours = kincal.calibrate_sockets(model, str(PANDA / "panda_1"), socket_distance_mm=50.0,
                                    train=["front"], select="paper", fix=["panda_joint1.x"])
    _, theirs = cli("calibrate", "--model", urdf, "--urdf-tip", "ball_link", "--sockets",
                    PANDA / "panda_1", "--socket-distance", "50mm", "--train", "front",
                    "--select", "paper", "--fix", "panda_joint1.x", "--no-report", "-o",
                    tmp_path / "cal.yaml", "--json", tmp_path / "r.json",
                    json_path=tmp_path / "r.json")
    mine = ours.to_dict()
    assert mine["cross_validation"]["folds"]
    json_close(mine, theirs)
    assert "panda_joint1.x" not in mine["identifiability"]["identifiable"]


def test_joint_error_families_on_sockets_equal_the_program(cli, tmp_path, json_close):
    """--joint-errors known-masses,harmonics on the real Panda: the same workflow from Python,
    the families in the calibrated model, the program's JSON."""
    urdf = str(PANDA / "panda_inertial.urdf")
    model = kincal.load_model(urdf, urdf_tip="ball_link")
    ours = kincal.calibrate_sockets(model, str(PANDA / "panda_1"), socket_distance_mm=50.0,
                                    train=["front"], outliers=3.0, cross_validate="none",
                                    joint_errors=["known-masses", "harmonics"],
                                    masses_urdf=urdf, urdf_tip="ball_link")
    _, theirs = cli("calibrate", "--model", urdf, "--urdf-tip", "ball_link", "--sockets",
                    PANDA / "panda_1", "--socket-distance", "50mm", "--train", "front",
                    "--outliers", "3", "--joint-errors", "known-masses,harmonics",
                    "--cross-validate", "none", "-o", tmp_path / "cal.yaml", "--json",
                    tmp_path / "r.json", json_path=tmp_path / "r.json")
    assert ours.usable
    json_close(ours.to_dict(), theirs)
    names = [p.name for p in ours.calibrated_model.parameters]
    assert "panda_joint2.g" in names and "panda_joint2.h1s" in names
    with pytest.raises(kincal.InputError, match="same deflection"):
        kincal.calibrate_sockets(model, str(PANDA / "panda_1"), socket_distance_mm=50.0,
                                 joint_compliance=urdf, urdf_tip="ball_link",
                                 joint_errors=["known-masses"], masses_urdf=urdf)
