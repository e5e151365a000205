"""simulate, plan and study against the kincal program's outputs for the same seeds; the
study's progress callback."""

import numpy as np
import pytest

import kincal


def test_simulate_equals_the_program(paper_model, cli, tmp_path, json_close):
    csv = tmp_path / "m.csv"
    _, theirs = cli("simulate", "--model", "irb140-paper", "--poses", "15", "--seed", "11",
                    "--outliers", "0.2", "--orientation-noise-deg", "0.01", "-o", csv,
                    "--json", tmp_path / "s.json", json_path=tmp_path / "s.json")
    sim = kincal.simulate(paper_model, poses=15, seed=11, outliers=0.2, orientation_noise_deg=0.01)
    json_close(sim.to_dict(), theirs, ignore=("measurements", "true_model"))
    assert sim.outlier_rows == theirs["outlier_rows"] and sim.outlier_rows
    np.testing.assert_allclose(sim.true_error, [e["true_error"] for e in theirs["true_errors"]])
    written = kincal.read_measurements(str(csv), paper_model)
    np.testing.assert_allclose(sim.measurements.q, written.q, atol=1e-12)
    np.testing.assert_allclose(sim.measurements.positions, written.positions, atol=1e-9)
    np.testing.assert_allclose(sim.measurements.orientations, written.orientations, atol=1e-9)
    q = sim.measurements.q
    np.testing.assert_allclose(sim.true_model.fk(q), paper_model.fk(q, errors=sim.true_error),
                               atol=1e-9)


def test_simulate_refuses_bad_settings(paper_model):
    with pytest.raises(kincal.InputError, match="poses must be at least 1"):
        kincal.simulate(paper_model, poses=0)
    with pytest.raises(kincal.InputError, match="outliers must be a fraction"):
        kincal.simulate(paper_model, outliers=2.0)
    with pytest.raises(kincal.InputError):
        kincal.simulate(paper_model, noise="pink:1")
    with pytest.raises(kincal.InputError, match=r"world: shape \(3,\); expected shape \(6,\)"):
        kincal.simulate(paper_model, world=[1, 2, 3])


def test_plan_equals_the_program(cli, tmp_path, json_close):
    model = kincal.load_model("irb140")
    _, theirs = cli("plan", "--model", "irb140", "--poses", "10", "--candidates", "300",
                    "--seed", "3", "--box", "-800,800,-800,800,0,1200", "-o", tmp_path / "p.csv", "--json",
                    tmp_path / "p.json", json_path=tmp_path / "p.json")
    ours = kincal.plan(model, poses=10, candidates=300, seed=3, box=[-800, 800, -800, 800, 0, 1200])
    json_close(ours.to_dict(), theirs)
    assert ours.q.shape == (10, 6) and ours.usable
    p = model.fk(ours.q)[:, :3, 3]
    np.testing.assert_allclose(ours.targets.positions, p, atol=1e-9)
    assert (p[:, 2] >= 0).all() and (np.abs(p[:, :2]) <= 800).all()
    with pytest.raises(kincal.InputError, match="criterion 'e' not understood"):
        kincal.plan(model, criterion="e")
    with pytest.raises(kincal.InputError, match="reach_mm needs tracker"):
        kincal.plan(model, reach_mm=1000)


SMALL_STUDY = dict(trials=3, poses=20, validation_poses=30, planning_trials=2,
                   planning_pose_counts=[10, 12], planning_candidates=60)


def test_study_equals_the_program(paper_model, cli, tmp_path, json_close):
    _, theirs = cli("study", "--model", "irb140-paper", "--seed", "2", "--trials", "3",
                    "--poses", "20", "--validation-poses", "30", "--planning-trials", "2",
                    "--planning-pose-counts", "10,12", "--planning-candidates", "60",
                    "--no-figures", "--quiet", "--out", tmp_path / "study",
                    json_path=tmp_path / "study" / "study.json")
    calls = []
    ours = kincal.study(paper_model, seed=2, progress=lambda d, t: calls.append((d, t)),
                        **SMALL_STUDY)
    json_close(ours.to_dict(), theirs)
    assert (tmp_path / "study" / "summary.txt").read_text().strip() == ours.summary.strip()
    total = calls[-1][1]
    assert calls[0] == (0, total) and calls[-1] == (total, total)
    assert [d for d, _ in calls] == sorted(d for d, _ in calls)
    assert ours.errors_after_mm.shape == (20,)
    assert ours.errors_after_mm.mean() < ours.errors_before_mm.mean()


def test_study_progress_can_stop_it(paper_model):
    def stop(done, total):
        if done >= 1:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        kincal.study(paper_model, progress=stop, planning=False, trials=3, poses=20,
                     validation_poses=30)
    with pytest.raises(TypeError, match="progress: not callable"):
        kincal.study(paper_model, progress=3, planning=False, trials=1)


def test_compare_plans_equals_the_program(cli, tmp_path, json_close):
    model = kincal.load_model("irb140")
    cli("plan", "--model", "irb140", "--compare", "--out", tmp_path / "cmp", "--trials", "2",
        "--pose-counts", "10,12", "--candidates", "120", "--validation-poses", "40", "--quiet")
    import json
    theirs = json.loads((tmp_path / "cmp" / "planned_vs_random.json").read_text())
    calls = []
    ours = kincal.compare_plans(model, trials=2, pose_counts=[10, 12], candidates=120,
                                validation_poses=40, progress=lambda d, t: calls.append((d, t)))
    json_close(ours.to_dict(), theirs)
    assert calls[-1] == (2, 2)
    assert len(ours.rows) == 2 and ours.rows[0].planned_mean_mm > 0
