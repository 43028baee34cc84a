"""UI-PRMD on its real files ($KINFILTER_DATA/uiprmd): the reader's forward kinematics (lengths,
camera frame, the rotation order against the Vicon markers), its errors, the registry, and
``kinfilter eval uiprmd`` on one subject's one exercise."""

import gzip
import json
import shutil

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import kinfilter
from kinfilter import datasets
from kinfilter.cli import main
from kinfilter.evaluation import alignment
from kinfilter.evaluation.metrics import ARM_JOINTS
from kinfilter.evaluation.uiprmd_truth import segment_poses, subject_truth
from kinfilter.formats import guess_format, uiprmd

from conftest import recording_path

REPETITION = "m07_s03_e04"  # shoulder abduction: the arms through their range
UNOBSERVED = ("HandLeft", "HandTipLeft", "ThumbLeft", "HandRight", "HandTipRight", "ThumbRight")


def _kinect(name=REPETITION):
    return recording_path(f"uiprmd/Kinect/Positions/{name}_positions.txt.gz")


def _vicon(name=REPETITION):
    return recording_path(f"uiprmd/Vicon/Positions/{name}_positions.txt.gz")


@pytest.fixture(scope="module")
def kinect():
    return kinfilter.read(_kinect(), format="uiprmd")


def test_the_reader_gives_kinect_v2_joints_and_marks_the_missing_ones_not_tracked(kinect):
    assert kinect.profile == "kinect_v2" and kinect.positions_m.shape[1:] == (25, 3)
    np.testing.assert_allclose(np.diff(kinect.timestamps_s), 1 / 30)
    names = list(kinect.joint_names)
    for joint in names:
        missing = joint in UNOBSERVED
        assert np.isnan(kinect.joint(joint)).all() == missing, joint
        assert (kinect.confidence[:, names.index(joint)] == (0.0 if missing else 1.0)).all(), joint


def test_forward_kinematics_keeps_the_stored_bones_and_they_hold_within_the_kinects_precision(kinect):
    offsets_m = np.loadtxt(_kinect(), delimiter=",").reshape(-1, 22, 3) / 100
    for file_joint, name in enumerate(uiprmd.KINECT_V2_NAMES):
        parent = uiprmd.PARENTS[file_joint]
        if name is None or parent < 0 or uiprmd.KINECT_V2_NAMES[parent] is None:
            continue
        length = np.linalg.norm(kinect.joint(name) - kinect.joint(uiprmd.KINECT_V2_NAMES[parent]), axis=1)
        # A rotation keeps a length: the rebuilt bone is the stored offset to rounding.
        np.testing.assert_allclose(length, np.linalg.norm(offsets_m[:, file_joint], axis=1), atol=1e-9)
    for a, b in (("ShoulderLeft", "ElbowLeft"), ("ElbowLeft", "WristLeft"), ("ShoulderRight", "ElbowRight"),
                 ("ElbowRight", "WristRight")):
        # The Kinect's own arm bones vary by 0.5-2 cm over a repetition; 3 cm would be a broken chain.
        assert np.linalg.norm(kinect.joint(b) - kinect.joint(a), axis=1).std() < 0.03, (a, b)


def test_the_camera_frame_has_depth_of_two_to_three_metres_and_the_left_at_negative_x(kinect):
    assert 2.0 < np.median(kinect.joint("SpineBase")[:, 2]) < 3.0
    for side in ("Shoulder", "Hip", "Wrist"):
        assert (kinect.joint(f"{side}Left")[:, 0] < kinect.joint(f"{side}Right")[:, 0]).all(), side
    assert (kinect.joint("Head")[:, 1] > kinect.joint("SpineBase")[:, 1] + 0.4).all()  # y up


def test_the_rotation_order_is_rz_rx_ry():
    angles = np.random.default_rng(3).uniform(-170, 170, (20, 3))
    expected = Rotation.from_euler("ZXY", angles[:, [2, 0, 1]], degrees=True).as_matrix()
    np.testing.assert_allclose(uiprmd._rotations(angles), expected, atol=1e-12)


@pytest.fixture(scope="module")
def subject_03_truth():
    names = [f"m07_s03_e{e:02d}" for e in range(1, 11)] + [f"m09_s03_e{e:02d}" for e in range(1, 11)]
    return subject_truth({n: kinfilter.read(_vicon(n), format="uiprmd_vicon") for n in names})


def _fit_residual_m(kinect, truth, name=REPETITION):
    joints = truth.joints[name]
    raw = {j: kinect.joint(j) for j in ARM_JOINTS}
    return alignment.align(kinect.timestamps_s, raw, truth.timestamps_s[name], {j: joints[j] for j in ARM_JOINTS},
                           ARM_JOINTS, max_shift_s=1.0).residual_m


def test_the_rebuilt_joints_fit_the_vicon_centres_and_unrotated_offsets_do_not(kinect, subject_03_truth, monkeypatch):
    assert max(subject_03_truth.residuals_m[j] for j in ("ElbowLeft", "ElbowRight")) < 0.015
    # The README's ~6.6 cm rms over all joints; the arms after a rigid fit leave 4-6 cm. (On the
    # arms alone the six Euler orders all leave 5-7 cm: the order is test_the_rotation_order's.)
    assert _fit_residual_m(kinect, subject_03_truth) < 0.07
    monkeypatch.setattr(uiprmd, "_rotations", lambda a: np.broadcast_to(np.eye(3), a.shape[:-1] + (3, 3)).copy())
    assert _fit_residual_m(kinfilter.read(_kinect(), format="uiprmd"), subject_03_truth) > 0.15  # 27 cm


def test_the_vicon_reader_marks_a_lost_marker_missing(tmp_path):
    rows = np.loadtxt(_vicon(), delimiter=",")
    rows[4, 3 * 10:3 * 11] = 0.0  # LUPA of frame 4 lost
    path = tmp_path / f"{REPETITION}_positions.txt"
    np.savetxt(path, rows, delimiter=",", fmt="%.6f")
    markers = kinfilter.read(path)  # guessed by its name and its 117 columns
    assert markers.joint_names[10] == "LUPA" and len(markers.joint_names) == 39
    assert np.isnan(markers.positions_m[4, 10]).all() and markers.confidence[4, 10] == 0
    assert np.isfinite(markers.positions_m[5]).all()
    np.testing.assert_allclose(markers.positions_m[0, 0], rows[0, :3] / 1000)
    np.testing.assert_allclose(np.diff(markers.timestamps_s), 0.01)


def test_guessing_the_formats():
    assert guess_format(_kinect()) == "uiprmd" and guess_format(_vicon()) == "uiprmd_vicon"
    assert kinfilter.read(_kinect()).profile == "kinect_v2"
    with pytest.raises(ValueError, match="format: cannot tell the format"):
        guess_format(recording_path(f"uiprmd/Kinect/Angles/{REPETITION}_angles.txt.gz"))


@pytest.fixture
def layout(tmp_path):
    """A UI-PRMD Kinect folder of one repetition, uncompressed, to spoil."""
    for kind in ("Positions", "Angles"):
        (tmp_path / "Kinect" / kind).mkdir(parents=True)
        source = recording_path(f"uiprmd/Kinect/{kind}/{REPETITION}_{kind.lower()}.txt.gz")
        (tmp_path / "Kinect" / kind / f"{REPETITION}_{kind.lower()}.txt").write_bytes(gzip.decompress(source.read_bytes()))
    return tmp_path / "Kinect" / "Positions" / f"{REPETITION}_positions.txt"


def test_an_uncompressed_copy_reads_the_same(layout, kinect):
    np.testing.assert_array_equal(kinfilter.read(layout, format="uiprmd").positions_m, kinect.positions_m)


def test_a_missing_angles_file_is_named(layout):
    (layout.parent.parent / "Angles" / f"{REPETITION}_angles.txt").unlink()
    with pytest.raises(ValueError, match=rf"path: .*{REPETITION}_positions.txt' needs its Angles file, and "
                                         rf"'.*Angles/{REPETITION}_angles.txt' does not exist"):
        kinfilter.read(layout, format="uiprmd")


def test_a_row_of_the_wrong_column_count_names_the_file_and_line(layout):
    lines = layout.read_text().splitlines()
    lines[2] = ",".join(lines[2].split(",")[:65])
    layout.write_text("\n".join(lines) + "\n")
    with pytest.raises(ValueError, match=rf"{REPETITION}_positions.txt': line 3: a UI-PRMD Kinect positions row has "
                                         r"66 numbers, got 65"):
        kinfilter.read(layout, format="uiprmd")


def test_angles_of_another_length_and_a_cut_gzip_are_named(layout, tmp_path):
    angles = layout.parent.parent / "Angles" / f"{REPETITION}_angles.txt"
    angles.write_text("\n".join(angles.read_text().splitlines()[:-2]) + "\n")
    with pytest.raises(ValueError, match=rf"{REPETITION}_angles.txt': expected \d+ frames, those of .*, got \d+"):
        kinfilter.read(layout, format="uiprmd")
    cut = tmp_path / f"{REPETITION}_positions.txt.gz"
    data = _vicon().read_bytes()
    cut.write_bytes(data[:len(data) // 2])
    with pytest.raises(ValueError, match=rf"{REPETITION}_positions.txt.gz': not a readable gzip file"):
        kinfilter.read(cut, format="uiprmd_vicon")


def test_a_file_not_named_as_uiprmd_names_them_is_refused(tmp_path, layout):
    other = tmp_path / "repetition.txt"
    shutil.copy(layout, other)
    with pytest.raises(ValueError, match=r"path: expected a UI-PRMD Kinect file named mXX_sYY_eZZ_positions"):
        kinfilter.read(other, format="uiprmd")


def test_the_registry_holds_every_file_of_the_three_subjects_pinned():
    names = [n for n in datasets.FILES if n.startswith("uiprmd/")]
    assert len(names) == 300 + 300 + 290  # subject 03's exercise 3 has no Vicon files
    folder = datasets.path(names[0]).parents[2]
    on_disk = {str(p.relative_to(folder.parent)) for p in folder.glob("*/*/*.gz")}
    assert on_disk == set(names)
    assert datasets._url(f"uiprmd/Kinect/Positions/{REPETITION}_positions.txt.gz") == (
        "https://raw.githubusercontent.com/niemasd/UI-PRMD-Analysis/2c5bf130697b4dd7c6aafc1e75f5cb4b60f651c3/"
        f"data/Segmented%20Movements/Kinect/Positions/{REPETITION}_positions.txt.gz")


def test_kinfilter_eval_uiprmd_on_one_subjects_one_exercise(tmp_path, capsys):
    folder = _kinect().parents[2]
    out = tmp_path / "report"
    assert main(["eval", "uiprmd", str(folder), "--out", str(out), "--subjects", "3", "--exercises", "7"]) == 0
    printed = capsys.readouterr().out
    assert "UI-PRMD: 10 pairs evaluated, 0 left out" in printed
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["pairs_evaluated"] == 10 and sorted(metrics["per_pair"]) == [f"m07_s03_e{e:02d}" for e in range(1, 11)]
    overall = metrics["overall"]
    assert f"arm joints {overall['arm_ratio']:.2f}" in printed
    # Measured at 0.86 of raw on the arm joints and 0.2 for the jitter: the filter gains, and smooths.
    assert overall["arm_ratio"] < 1.0 and overall["jitter_ratio"] < 0.5
    assert all(0.005 < overall["raw_error_m"][j] < 0.15 for j in ARM_JOINTS)
    assert list(metrics["score_residuals_mm"]) == ["03"]
    assert "## Per exercise" in (out / "report.md").read_text()


def test_kinfilter_eval_uiprmd_refuses_what_it_cannot_run(tmp_path, capsys):
    folder = _kinect().parents[2]
    with pytest.raises(SystemExit) as stopped:
        main(["eval", "uiprmd", str(folder), "--out", str(tmp_path / "a"), "--subjects", "two"])
    assert stopped.value.code == 2
    assert "--subjects: expected comma-separated numbers" in capsys.readouterr().err
    assert main(["eval", "uiprmd", str(folder), "--out", str(tmp_path / "b"), "--exercises", "3", "--subjects", "3"]) == 2
    assert "error: exercises: no pair of exercises ['03']" in capsys.readouterr().err  # subject 03 has no Vicon of it
    assert main(["eval", "uiprmd", str(tmp_path), "--out", str(tmp_path / "c")]) == 2
    assert "folder: expected a UI-PRMD folder" in capsys.readouterr().err
    assert not (tmp_path / "c").exists()


def test_segment_poses_follow_a_rigid_body_through_a_lost_marker():
    rng = np.random.default_rng(5)
    shape = rng.normal(size=(4, 3)) * 0.1
    rotations = Rotation.random(40, random_state=2).as_matrix()
    origins = rng.normal(size=(40, 3))
    markers = np.einsum("tij,mj->tmi", rotations, shape - shape.mean(axis=0)) + origins[:, None]
    markers[10:20, 1] = np.nan  # three of four left: still a pose
    markers[30:, 1:3] = np.nan  # two left: none
    found, found_origins = segment_poses(markers)
    relative = np.einsum("tij,kj->tik", found[:30], found[0])  # the same turn from frame 0 on
    np.testing.assert_allclose(relative, np.einsum("tij,kj->tik", rotations[:30], rotations[0]), atol=1e-12)
    np.testing.assert_allclose(found_origins[:30], origins[:30], atol=1e-12)
    assert np.isnan(found[30:]).all() and np.isnan(found_origins[30:]).all()
