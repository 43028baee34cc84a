"""The evaluation layer: alignment, SCoRE, the error table, peers, simulator, CLI and reports."""

import html
import json

import numpy as np
import pytest

import kinfilter
from kinfilter.cli import main
from kinfilter.evaluation import ablation, aggregate, alignment, experiment1, experiment2, render, score, simulate
from kinfilter.evaluation.metrics import (AggregateMetrics, AlignmentMetrics, BoneLength, CategoryShares,
                                          Experiment1Metrics, Experiment2Metrics, FrameCounts, GroupShare, JointError,
                                          OtherAlignment, SimulatedMetrics, TrialMetrics, to_json)

from conftest import keraal_kinect_path, recording_path
from metrics_json import from_json


def _rotation(axis, angle):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k


KNOWN = np.eye(4)
KNOWN[:3, :3] = _rotation([0.3, -1.0, 0.4], 1.1)
KNOWN[:3, 3] = [0.7, -2.1, 0.95]


def _arm_motion(t):
    """Six joints moving smoothly and differently over time, (N, 6, 3) metres."""
    base = np.array([[0.2, 1.4, 0.0], [0.25, 1.1, 0.1], [0.3, 0.9, 0.3],
                     [-0.2, 1.4, 0.0], [-0.25, 1.1, 0.05], [-0.3, 0.85, 0.2]])
    phase = np.arange(6)[:, None] * 0.7 + np.array([0.0, 1.3, 2.1])
    amplitude = np.array([0.02, 0.08, 0.2, 0.02, 0.1, 0.25])[:, None]
    return base + amplitude * np.sin(2 * np.pi * 0.4 * t[:, None, None] * (1 + 0.3 * np.arange(3)) + phase)


def test_alignment_recovers_a_known_rigid_transform_and_shift():
    names = list(experiment1.ARM_JOINTS)
    t_ref = np.arange(600) / 60.0
    truth = _arm_motion(t_ref)
    shift_s = 5 / 60.0
    t_tracker = np.arange(290) / 30.0 + 0.5
    # The tracker at t + shift sees what the reference saw at t, in its own frame.
    inverse = np.linalg.inv(KNOWN)
    tracker = alignment.apply_transform(inverse, _arm_motion(t_tracker - shift_s))
    for method in alignment.ALIGNMENT_METHODS:
        found = alignment.align(t_tracker, {n: tracker[:, i] for i, n in enumerate(names)}, t_ref,
                                {n: truth[:, i] for i, n in enumerate(names)}, names, method=method)
        assert found.shift_s == pytest.approx(shift_s, abs=1e-9)
        # Cubic-spline resampling of 30 Hz samples leaves sub-millimetre error on this motion.
        np.testing.assert_allclose(found.transform, KNOWN, atol=2e-3)
        assert found.residual_m < 1e-3


def test_four_point_transform_is_eq_5_and_rejects_coplanar_points():
    p = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]])
    q = alignment.apply_transform(KNOWN, p)
    np.testing.assert_allclose(alignment.four_point_transform(p, q), KNOWN, atol=1e-12)
    np.testing.assert_allclose(alignment.rigid_fit(p, q), KNOWN, atol=1e-12)
    with pytest.raises(ValueError, match="coplanar"):
        alignment.four_point_transform(np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]]), q)


def test_score_recovers_a_known_joint_centre_on_synthetic_rigid_bodies():
    rng = np.random.default_rng(3)
    frames = 300
    t = np.arange(frames) / 60.0
    centre = np.stack([0.1 * np.sin(t), 1.0 + 0.05 * np.cos(2 * t), 0.2 * t], axis=1)
    local_a, local_b = np.array([0.05, -0.12, 0.03]), np.array([-0.04, 0.15, 0.02])
    rot_a = np.array([_rotation([1, 0.2, 0], 0.6 * np.sin(1.3 * s)) @ _rotation([0, 0, 1], 0.3 * s) for s in t])
    rot_b = np.array([ra @ _rotation([0.1, 1, 0.3], 1.2 * np.sin(2.1 * s) + 0.4) @ _rotation([1, 0, 0], 0.5 * np.cos(s))
                      for ra, s in zip(rot_a, t)])
    # Each segment's frame origin sits where the centre is, minus the rotated local offset.
    x_a = centre - np.einsum("tij,j->ti", rot_a, local_a) + rng.normal(0, 2e-4, (frames, 3))
    x_b = centre - np.einsum("tij,j->ti", rot_b, local_b) + rng.normal(0, 2e-4, (frames, 3))
    fit = score.fit_joint_centre(rot_a, x_a, rot_b, x_b)
    np.testing.assert_allclose(fit.local_a_m, local_a, atol=1e-3)
    np.testing.assert_allclose(fit.local_b_m, local_b, atol=1e-3)
    assert np.max(np.linalg.norm(fit.positions_m - centre, axis=1)) < 2e-3
    assert fit.residual_m < 1e-3
    # Two bodies that share no point leave a residual far above the acceptance threshold.
    loose = score.fit_joint_centre(rot_a, x_a, rot_b, x_b + 0.3 * np.sin(5 * t)[:, None])
    assert loose.residual_m > score.MAX_RESIDUAL_M


def test_score_on_keraal_keeps_millimetre_residuals_at_elbows_and_wrists():
    truth = score.ground_truth(kinfilter.read(recording_path("keraal/G3-Vicon-CTK-P1T1-Unknown-C-0.txt")))
    for joint in ("ElbowLeft", "ElbowRight", "WristLeft", "WristRight"):
        assert 0.5e-3 < truth.residuals_m[joint] < 5e-3
        assert joint in truth.joints
    assert all(truth.residuals_m[j] > score.MAX_RESIDUAL_M for j in truth.rejected)


def test_error_table_of_a_stream_against_itself_is_zero(keraal_positions):
    names = list(kinfilter.Filter("kinect_v2").joint_names)
    truth = {j: keraal_positions[:, names.index(j)] for j in experiment1.ARM_JOINTS}
    table = experiment1.error_table(keraal_positions, names, truth)
    assert set(table) == set(truth)
    for entry in table.values():
        assert entry.error == JointError(0.0, 0.0) and entry.offset_removed_mean_cm == 0.0
        assert entry.frames == len(keraal_positions)
    moved = keraal_positions.copy()
    moved[:, names.index("ElbowLeft")] += [0.03, 0.0, 0.04]
    shifted = experiment1.error_table(moved, names, truth)["ElbowLeft"]
    assert shifted.error.mean_cm == pytest.approx(5.0)
    assert shifted.offset_removed_mean_cm == pytest.approx(0.0, abs=1e-9)


def test_the_ground_truth_low_pass_filters_each_joint_on_its_own():
    # Joints a metre apart moving slowly: a low-pass along time keeps each where it is. (Once it
    # ran over the frames' joints in a row, and the jitter reference was a blend of joints.)
    t = np.arange(300) / 60.0
    wave = np.stack([np.sin(np.pi * t), np.cos(np.pi * t), np.zeros_like(t)], axis=-1)
    series = np.stack([wave + [j, 0.0, 0.0] for j in range(4)], axis=1)
    series[100:110, 2] = np.nan  # a joint lost for a while keeps its gap and the others nothing
    smooth = experiment1.low_pass(t, series, experiment1.GROUND_TRUTH_ACCELERATION_CUTOFF_HZ)
    assert np.isnan(smooth[100:110, 2]).all() and np.isfinite(np.delete(smooth, 2, axis=1)).all()
    np.testing.assert_allclose(smooth[20:-20, [0, 1, 3]], series[20:-20, [0, 1, 3]], atol=1e-3)


def test_experiment2_categories_follow_theta():
    joint = np.array([2.0, 2.2, 2.5, 2.8, np.nan])
    reference = np.full(5, 2.5)
    assert experiment2.categories(joint, reference, 0.1).tolist() == [2, 2, 1, 0, -1]


def test_experiment2_labels_against_the_torso_by_distance_from_the_camera():
    names = ["ShoulderLeft", "ShoulderRight", "HipLeft", "HipRight", "WristLeft", "WristRight"]
    torso = np.array([[-0.2, 0.4, 2.5], [0.2, 0.4, 2.5], [-0.1, 0.0, 2.5], [0.1, 0.0, 2.5]])
    hands = np.array([[[0.3, 0.2, 2.75], [0.3, 0.2, 2.32]],     # behind; in front
                      [[0.0, 0.2, 2.55], [-0.3, 0.2, 2.46]]])   # aligned; aligned
    positions = np.concatenate([np.tile(torso, (2, 1, 1)), hands], axis=1)
    camera = np.array([0.0, 0.0, 0.0])
    labels = experiment2.label_joints(positions, names, camera, experiment2.TORSO_JOINTS, 0.1,
                                      ["WristLeft", "WristRight"])
    assert labels["WristLeft"].tolist() == [0, 1]
    assert labels["WristRight"].tolist() == [2, 1]
    moved = experiment2.label_joints(positions - [0.0, 0.0, 2.5], names, camera - [0.0, 0.0, 2.5],
                                     experiment2.TORSO_JOINTS, 0.1, ["WristLeft"])
    assert moved["WristLeft"].tolist() == [0, 1]  # only the camera's place matters


def test_simulated_hidden_hand_sits_on_the_occluder_with_confidence_one_half():
    clean = simulate.cmu_clean(kinfilter.read(recording_path("cmu_mocap/scaled_131_01.bvh")))
    trial = simulate.simulate(clean, source="CMU walk")
    hand = clean.joint_names.index("WristLeft")
    hidden = trial.events["hidden"][:, hand]
    assert hidden.sum() > 50  # the far hand of a side view passes behind the torso
    shown = hidden & np.isfinite(trial.tracked.positions_m[:, hand]).all(axis=1) & ~trial.events["swapped"][:, hand]
    assert np.all(trial.tracked.confidence[shown, hand] == 0.5)
    clean_depth = np.linalg.norm(clean.positions_m[shown, hand], axis=1)
    tracked_depth = np.linalg.norm(trial.tracked.positions_m[shown, hand], axis=1)
    assert np.all(tracked_depth < clean_depth - 0.02)  # reported on the front surface, nearer
    for mode in ("hand_noise", "held_object", "dropped", "swapped", "elbow_wobble"):
        assert trial.events[mode].any(), mode


def test_cli_eval_keraal_writes_the_three_reports_and_the_metrics_schema(tmp_path, capsys):
    out = tmp_path / "report"
    vicon = recording_path("keraal/G3-Vicon-CTK-P1T1-Unknown-C-0.txt")
    assert main(["eval", "keraal", str(keraal_kinect_path("CTK")), str(vicon), "--out", str(out)]) == 0
    for name in ("metrics.json", "report.md", "report.html", "fig6_forearm_right.png"):
        assert (out / name).stat().st_size > 0, name
    data = json.loads((out / "metrics.json").read_text())
    # The file is the typed result written out: read back into the objects, it writes itself again.
    metrics = from_json(TrialMetrics, data)
    assert to_json(metrics) == data
    # The top-level layout readers of metrics.json rely on.
    assert list(data) == ["trial", "kinect_file", "vicon_file", "frames", "streams", "frames_compared",
                          "offset_removed_mean_cm", "descriptions", "alignment", "warnings", "score_residuals_mm",
                          "score_rejected", "bone_lengths", "limb_length_errors_mm", "jitter_acceleration_error_m_s2",
                          "lag_ms", "cost_us_per_frame", "experiment2", "simulated", "goals", "ablation"]
    e1 = metrics.experiment1
    for stream in ("raw", "fixed_lengths", "adaptive_lengths", "adaptive_lengths_paper", "fixed_lengths_paper",
                   "one_euro_mediapipe", "one_euro_default", "holt_kinect_sdk"):
        assert set(e1.streams[stream]) >= {"ElbowRight", "WristRight", "ShoulderRight", "ElbowLeft", "WristLeft"}
        for entry in e1.streams[stream].values():
            assert entry.mean_cm > 0 and entry.sd_cm >= 0
        assert stream in e1.lag_ms
    assert e1.lag_ms["raw"] == 0.0
    assert 0 < e1.alignment.residual_m < 0.2
    assert 0 < e1.score_residuals_mm["ElbowRight"] < 5
    assert metrics.simulated.simulated is True
    report = (out / "report.md").read_text()
    for goal in ("elbow mean error", "wrists and shoulders", "bone-length SD", "hands in the right category"):
        assert goal in report
    assert "SIMULATED" in report
    assert "ElbowRight" in capsys.readouterr().out
    assert e1.warnings == ()
    # Each stage's part: every stage scored, and the smoother is what takes the jitter down.
    stages = metrics.ablation
    references = [name for name, _, _ in ablation.TRUTH_LENGTHS]
    assert list(stages) == [name for name, _, _ in ablation.STAGES] + references
    # The truth-lengths references run on the ground truth's arm lengths, and nothing else differs.
    for reference in references:
        exact = e1.bone_lengths[reference]
        for bone, truth in e1.bone_lengths["ground_truth"].items():
            if bone.startswith(("upper_arm", "forearm")):
                assert exact[bone].model_final_mm == pytest.approx(truth.mean_mm, abs=1e-6), bone
        assert exact["thigh_left"].model_final_mm == e1.bone_lengths["adaptive_lengths"]["thigh_left"].model_final_mm
    # The ground truth has no model, and a stream without one none either.
    assert "model_final_mm" not in data["bone_lengths"]["ground_truth"]["forearm_left"]
    assert e1.bone_lengths["raw"]["forearm_left"].model_final_mm is None
    assert stages["adaptive_lengths"].jitter_ratio < 0.6 * stages["stage_model_confidence"].jitter_ratio
    assert "Each stage's part" in report


def test_a_cut_reference_is_reported_as_such(tmp_path):
    vicon = tmp_path / "G3-Vicon-CTK-cut.txt"
    rows = (recording_path("keraal/G3-Vicon-CTK-P1T1-Unknown-C-0.txt")).read_text().splitlines()
    vicon.write_text("\n".join(rows[:200]) + "\n")  # 3.3 s of the 6.6 s of Kinect frames
    out = tmp_path / "report"
    assert main(["eval", "keraal", str(keraal_kinect_path("CTK")), str(vicon), "--out", str(out)]) == 0
    metrics = from_json(TrialMetrics, json.loads((out / "metrics.json").read_text()))
    assert any("the reference covers 3.32 s of the tracker's 6.53 s" in w for w in metrics.experiment1.warnings)
    assert "Warning: the reference covers" in (out / "report.md").read_text()


def test_cli_eval_on_a_missing_file_fails_with_a_message(tmp_path, capsys):
    assert main(["eval", "keraal", str(tmp_path / "none.txt"), str(tmp_path / "none.txt"), "--out", str(tmp_path)]) == 2
    assert "path" in capsys.readouterr().err


def test_aggregate_pools_the_trials_frames():
    rng = np.random.default_rng(1)
    samples = [rng.normal(5.0, 1.0, 40), rng.normal(9.0, 2.0, 120)]

    def trial(name, errors):
        entry = JointError(float(errors.mean()), float(errors.std()))
        bones = {b: BoneLength(0.0, 0.0, 0.0) for b in aggregate.ARM_BONES}
        fit = AlignmentMetrics("fit", 0.0, 0.0, 1.0, {}, OtherAlignment("paper", 0.0, 0.0))
        first = Experiment1Metrics(
            FrameCounts(errors.size, errors.size),
            {"raw": {"ElbowLeft": entry}, "adaptive_lengths": {"ElbowLeft": entry}},
            {"ElbowLeft": errors.size}, {}, {}, fit, (), {}, (), {"raw": bones, "adaptive_lengths": bones},
            {"adaptive_lengths": {"forearm_right": -30.0, "thigh_left": 90.0}}, {}, {"raw": 0.0}, {})
        second = Experiment2Metrics("torso", 0.1, {}, {"raw": CategoryShares(GroupShare(10, 50.0)),
                                                       "adaptive_lengths": CategoryShares(GroupShare(30, 90.0))})
        return TrialMetrics(name, "kinect.txt", "vicon.txt", first, second, SimulatedMetrics("none", 0, {}, {}, {}, {}),
                            (), {})

    pooled = aggregate.aggregate([trial("a", samples[0]), trial("b", samples[1])])
    both = np.concatenate(samples)
    assert pooled.streams["raw"]["ElbowLeft"].mean_cm == pytest.approx(both.mean())
    assert pooled.streams["raw"]["ElbowLeft"].sd_cm == pytest.approx(both.std())
    assert pooled.experiment2.streams["adaptive_lengths"].hands.correct_percent == pytest.approx(90.0)
    assert pooled.experiment2.streams["adaptive_lengths"].hands.frames == 60
    # The learned arm lengths' goal reads the arm bones alone.
    lengths_goal = pooled.stage_goals[-1]
    assert lengths_goal.goal.startswith("learned arm lengths")
    assert lengths_goal.measured == 30.0 and lengths_goal.status == "missed"
    # The aggregate's file: its layout, and the objects read back from it write it again.
    data = json.loads(json.dumps(to_json(pooled)))
    assert list(data) == ["trials", "streams", "lag_ms", "alignment", "score_residuals_mm", "experiment2", "per_trial",
                          "stage_goals", "bone_lengths", "goals"]
    assert data["stage_goals"][-1] == {"goal": lengths_goal.goal, "target": lengths_goal.target, "measured": 30.0,
                                       "status": "missed"}
    assert data["goals"][-1]["detail"] == ""
    assert data["bone_lengths"]["raw"]["forearm_left"] == {"sd_after_learning_mm": 0.0}
    assert to_json(from_json(AggregateMetrics, data)) == data


def test_report_blocks_render_as_markdown_and_escaped_html(tmp_path):
    blocks = [render.Heading(1, "A <title>"), render.Paragraph("x & y"),
              render.Table(["a", "b"], [[1, "<2>"], [3.5, "–"]], ["met", None]), render.Figure("f.png", "a 'plot'")]
    render.write_report(tmp_path, SimulatedMetrics("none", 0, {}, {}, {}, {}), blocks)
    assert (tmp_path / "report.md").read_text() == ("# A <title>\n\nx & y\n\n| a | b |\n|---|---|\n| 1 | <2> |\n"
                                                    "| 3.5 | – |\n\n![a 'plot'](f.png)\n")
    page = (tmp_path / "report.html").read_text()
    assert "<title>A &lt;title&gt;</title>" in page
    assert ("<body>\n<h1>A &lt;title&gt;</h1>\n<p>x &amp; y</p>\n<table><thead><tr><th>a</th><th>b</th></tr></thead>"
            '<tbody><tr class="met"><td>1</td><td>&lt;2&gt;</td></tr><tr><td>3.5</td><td>–</td></tr></tbody></table>\n'
            '<figure><img src="f.png" alt=""><figcaption>a &#x27;plot&#x27;</figcaption></figure>\n</body>') in page
    assert json.loads((tmp_path / "metrics.json").read_text())["simulated"] is True


def test_cli_eval_refuses_a_file_as_its_report_folder(tmp_path, capsys):
    taken = tmp_path / "report.txt"
    taken.write_text("")
    vicon = recording_path("keraal/G3-Vicon-CTK-P1T1-Unknown-C-0.txt")
    with pytest.raises(SystemExit) as stop:
        main(["eval", "keraal", str(keraal_kinect_path("CTK")), str(vicon), "--out", str(taken)])
    assert stop.value.code == 2
    assert "argument --out: expected a folder for the report, got the file" in capsys.readouterr().err


def test_demo_offline_with_no_recording_says_so_and_runs_on_the_simulated_tracker(tmp_path, monkeypatch, capsys):
    from matplotlib.image import imread

    from kinfilter import datasets

    monkeypatch.setenv(datasets.DATA_ENV, str(tmp_path / "no_data"))
    monkeypatch.setenv(datasets.CACHE_ENV, str(tmp_path / "empty_cache"))
    monkeypatch.setenv(datasets.OFFLINE_ENV, "1")
    out = tmp_path / "demo"
    assert main(["demo", "--out", str(out)]) == 0
    printed = capsys.readouterr().out.splitlines()
    assert printed[0] == ("kinfilter demo: the KERAAL CTK recording is not on this machine and could not be "
                          "downloaded, so the demo runs on a simulated tracker; get the real one with `kinfilter data "
                          "--fetch`, or set $KINFILTER_DATA to a folder that holds keraal/")
    assert printed[1].startswith("SIMULATED: the synthetic performer") and printed[-1] == f"report: {out / 'report.html'}"
    metrics = from_json(SimulatedMetrics, json.loads((out / "metrics.json").read_text()))
    assert metrics.frames == 360 and all(metrics.events_frames[mode] > 0 for mode in metrics.events_frames)
    # Every stream scored, and the model's lengths beat the simulated tracker's where it matters.
    assert metrics.streams["adaptive_lengths"]["WristLeft"].mean_cm < metrics.streams["raw"]["WristLeft"].mean_cm
    assert f'<img src="{metrics.figure}"' in (out / "report.html").read_text()
    assert imread(out / metrics.figure).shape[0] > 100


def test_the_synthetic_performer_keeps_its_bones_and_turns_its_far_arm_behind_the_trunk():
    clean = simulate.synthetic_clean()
    names = list(clean.joint_names)
    for a, b in (("ShoulderLeft", "ElbowLeft"), ("ElbowRight", "WristRight"), ("SpineBase", "SpineMid"),
                 ("SpineShoulder", "ShoulderLeft"), ("WristLeft", "HandTipLeft")):
        lengths = np.linalg.norm(clean.positions_m[:, names.index(a)] - clean.positions_m[:, names.index(b)], axis=1)
        assert np.ptp(lengths) < 1e-9, (a, b)
    assert clean.timestamps_s[1] == pytest.approx(1 / 30.0)
    assert simulate.simulate(clean).events["hidden"].any()


def test_demo_report_shows_the_poses_in_pictures_the_html_references(tmp_path, capsys):
    from matplotlib.image import imread

    out = tmp_path / "demo"
    assert main(["demo", "--out", str(out)]) == 0
    # Its verdict: the goals the defaults are held to (the README's) that the one trial measures.
    verdict = [line.split(": ")[1] for line in capsys.readouterr().out.splitlines() if line.startswith("goal: ")]
    assert verdict == ["CTK", "jitter on every trial (the largest)", "added lag against raw on every trial (the largest)",
                       "learned arm lengths against SCoRE's, mean |difference| over every arm bone of every trial"]
    html_text = (out / "report.html").read_text()
    pictures = sorted(out.glob("*.png"))
    names = {p.name for p in pictures}
    assert {"poses_telling_frames.png", "arm_joint_trajectories.png", "fig6_forearm_right.png"} <= names
    for picture in pictures:
        assert picture.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", picture.name
        assert f'<img src="{picture.name}"' in html_text, picture.name
    # The pose picture draws the filtered skeleton in its colour (#1f6fd1) and the raw one in its grey.
    pixels = (imread(out / "poses_telling_frames.png")[..., :3] * 255).round().astype(int)
    for colour in ("#1f6fd1", "#8c8c8c"):
        rgb = np.array([int(colour[i:i + 2], 16) for i in (1, 3, 5)])
        assert np.count_nonzero((np.abs(pixels - rgb) <= 2).all(axis=-1)) > 500, colour
    # No Python reprs, one length unit, and the goals coloured by whether they are met.
    report_md = (out / "report.md").read_text()
    for text in (report_md, html_text):
        assert "{'" not in text and "['" not in text
        assert "(cm)" not in text and " cm" not in text
    metrics = from_json(TrialMetrics, json.loads((out / "metrics.json").read_text()))
    for goal in metrics.goals:
        row_class = "met" if goal.status == "met" else "missed" if goal.status.startswith("missed") else "unmeasured"
        assert f'<tr class="{row_class}"><td>{html.escape(goal.goal)}</td>' in html_text
    assert "tr.met td{background:" in html_text and "tr.missed td{background:" in html_text
