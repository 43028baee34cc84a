"""Every writer on filtered real recordings: each output reads back through kinfilter.read to the
same poses, the BVH plays in an independent BVH reader, the C3D opens in ezc3d as written."""

import json

import bvhio
import ezc3d
import numpy as np
import pytest

import kinfilter
from kinfilter.formats import native

from conftest import keraal_kinect_path, recording_path

# The tolerance of the issue: a tenth of a millimetre survives any format's text precision.
READ_BACK_M = 1e-4


@pytest.mark.parametrize("name", kinfilter.OUTPUT_FORMATS)
def test_every_output_reads_back_to_the_filtered_positions(written, azure_filtered, name):
    recording, trajectory = azure_filtered
    back = kinfilter.read(written[name])
    assert back.profile == recording.profile
    assert back.joint_names == recording.joint_names
    assert back.positions_m.shape == trajectory.positions_m.shape
    np.testing.assert_allclose(back.positions_m, trajectory.positions_m, atol=READ_BACK_M, rtol=0)
    # BVH and C3D store a rate, not times: their clock starts at 0.
    start = trajectory.timestamps_s[0] if name in ("bvh", "c3d") else 0.0
    np.testing.assert_allclose(back.timestamps_s, trajectory.timestamps_s - start, atol=1e-3)


@pytest.fixture(scope="module", params=["keraal", "cmu"])
def other_filtered(request, tmp_path_factory):
    """KERAAL Kinect v2 and the CMU walk (mapped onto Kinect v2), filtered."""
    path = keraal_kinect_path("CTK") if request.param == "keraal" else recording_path("cmu_mocap/scaled_131_01.bvh")
    recording = kinfilter.read(path)
    trajectory = kinfilter.Filter(recording.profile).filter_sequence(
        recording.positions_m, recording.confidence, recording.timestamps_s)
    return recording, trajectory, tmp_path_factory.mktemp(request.param)


@pytest.mark.parametrize("name", kinfilter.OUTPUT_FORMATS)
def test_kinect_v2_outputs_read_back(other_filtered, name):
    recording, trajectory, folder = other_filtered
    back = kinfilter.read(kinfilter.write(folder / f"out.{name}", trajectory, recording.profile))
    assert back.profile == "kinect_v2"
    np.testing.assert_allclose(back.positions_m, trajectory.positions_m, atol=READ_BACK_M, rtol=0)


def _bvhio_positions(path, joint_names, frames):
    """(frames, J, 3) world positions from bvhio's own forward kinematics."""
    root = bvhio.readAsHierarchy(str(path))
    layout = root.layout()
    assert sorted(j.Name for j, _, _ in layout) == sorted(joint_names)
    out = np.empty((len(frames), len(joint_names), 3))
    for row, frame in enumerate(frames):
        root.loadPose(frame, recursive=True)
        for joint, _, _ in layout:
            out[row, joint_names.index(joint.Name)] = np.array(joint.PositionWorld)
    return out


def test_bvh_plays_in_bvhio_to_the_filtered_joints(written, azure_filtered, other_filtered):
    for recording, trajectory, path in [azure_filtered + (written["bvh"],),
                                        other_filtered[:2] + (other_filtered[2] / "out.bvh",)]:
        if not path.exists():
            kinfilter.write(path, trajectory, recording.profile)
        frames = np.linspace(0, len(trajectory.timestamps_s) - 1, 12).astype(int)
        played = _bvhio_positions(path, list(recording.joint_names), frames)
        np.testing.assert_allclose(played, trajectory.positions_m[frames], atol=1e-3, rtol=0)


def test_bvh_rest_pose_has_the_learned_bone_lengths_and_rotations_carry_the_limbs(azure_filtered, written):
    recording, trajectory = azure_filtered
    bvh = bvhio.readAsBvh(str(written["bvh"]))
    offsets = {j.Name: np.array(j.Offset) for j, _, _ in bvh.Root.layout()}
    learned = dict(zip(kinfilter.Filter.bone_names, trajectory.bone_lengths_m[-1]))
    np.testing.assert_allclose(np.linalg.norm(offsets["ELBOW_LEFT"]), learned["upper_arm_left"], atol=1e-6)
    np.testing.assert_allclose(np.linalg.norm(offsets["ANKLE_RIGHT"]), learned["shank_right"], atol=1e-6)
    # Once learned, a modelled bone's position channels equal its rest offset: the rotations, not
    # the translations, move the limbs.
    elbow = next(j for j, _, _ in bvh.Root.layout() if j.Name == "ELBOW_LEFT")
    late = np.array([np.array(k.Position) for k in elbow.Keyframes[-100:]])
    np.testing.assert_allclose(late, np.tile(offsets["ELBOW_LEFT"], (100, 1)), atol=1e-3)


def test_c3d_opens_in_ezc3d_with_points_rate_and_units(written, azure_filtered):
    recording, trajectory = azure_filtered
    c3d = ezc3d.c3d(str(written["c3d"]))
    point = c3d["parameters"]["POINT"]
    assert [label.strip() for label in point["LABELS"]["value"]] == list(recording.joint_names)
    assert point["UNITS"]["value"] == ["mm"]
    np.testing.assert_allclose(point["RATE"]["value"][0], 1 / np.median(np.diff(trajectory.timestamps_s)), rtol=1e-6)
    assert c3d["data"]["points"].shape == (4, 32, len(trajectory.timestamps_s))
    np.testing.assert_allclose(c3d["data"]["points"][:3, 5, 10] / 1000.0, trajectory.positions_m[10, 5], atol=1e-6)


def test_csv_has_named_columns_with_units_flags_and_angles(written, azure_filtered):
    recording, trajectory = azure_filtered
    lines = written["csv"].read_text().splitlines()
    header = lines[0].split(",")
    assert header[:4] == ["t_s", "PELVIS_x_m", "PELVIS_y_m", "PELVIS_z_m"]
    assert "WRIST_LEFT_flags" in header and "elbow_left_flexion_rad" in header
    assert len(lines) == 1 + len(trajectory.timestamps_s)
    row = dict(zip(header, lines[20].split(",")))
    assert int(row["HAND_LEFT_flags"]) == trajectory.flags[19, recording.joint_names.index("HAND_LEFT")]
    angle = kinfilter.Filter.joint_angle_names.index("elbow_left_flexion")
    assert float(row["elbow_left_flexion_rad"]) == pytest.approx(trajectory.joint_angles_rad[19, angle], abs=1e-6)


def test_npz_and_json_keep_flags_angles_and_learned_lengths(written, azure_filtered):
    recording, trajectory = azure_filtered
    with np.load(written["npz"]) as data:
        np.testing.assert_array_equal(data["flags"], trajectory.flags)
        np.testing.assert_array_equal(data["bone_lengths"], trajectory.bone_lengths_m)
        assert str(data["profile"]) == "azure_kinect"
    document = json.loads(written["json"].read_text())
    assert document["format"] == native.JSON_FORMAT_TAG
    np.testing.assert_array_equal(document["flags"], trajectory.flags)
    np.testing.assert_allclose(document["joint_angles_rad"], trajectory.joint_angles_rad, atol=1e-6)


def test_trc_header_is_opensims(written, azure_filtered):
    _, trajectory = azure_filtered
    lines = written["trc"].read_text().splitlines()
    assert lines[0].split("\t")[:3] == ["PathFileType", "4", "(X/Y/Z)"]
    settings = dict(zip(lines[1].split("\t"), lines[2].split("\t")))
    assert settings["Units"] == "mm" and int(settings["NumFrames"]) == len(trajectory.timestamps_s)
    assert lines[3].split("\t")[:3] == ["Frame#", "Time", "PELVIS"]
    assert lines[4].split("\t")[2:5] == ["X1", "Y1", "Z1"]


def test_write_leaves_nothing_behind_on_failure(tmp_path, azure_filtered):
    recording, trajectory = azure_filtered
    target = tmp_path / "out.bvh"
    with pytest.raises(ValueError, match="profile: expected one of"):
        kinfilter.write(target, trajectory, "no_such")  # rejected before anything is written
    irregular = type(trajectory)(trajectory.positions_m, trajectory.joint_angles_rad, trajectory.flags,
                                 trajectory.timestamps_s ** 1.5, trajectory.bone_lengths_m)
    with pytest.raises(ValueError, match="constant frame rate.*output rate"):
        kinfilter.write(target, irregular, recording.profile)
    assert list(tmp_path.iterdir()) == []
    with pytest.raises(ValueError, match=r"format: expected one of \['csv'"):
        kinfilter.write(tmp_path / "out.xlsx", trajectory, recording.profile)


def test_every_profile_has_a_hierarchy_naming_each_joint_once():
    from kinfilter.formats.skeletons import HIERARCHIES

    assert sorted(HIERARCHIES) == sorted(kinfilter.profile_names())
    for name, tree in HIERARCHIES.items():
        joints = [joint for joint, _ in tree]
        assert sorted(joints) == sorted(kinfilter.Filter(name).joint_names), name
        assert tree[0][1] == "" and all(parent in joints[:i] for i, (_, parent) in enumerate(tree) if i), name


def test_a_flushed_trajectory_writes_without_bone_lengths_except_as_bvh(tmp_path, azure_filtered):
    recording, _ = azure_filtered
    f = kinfilter.Filter(recording.profile)
    for k in range(10):
        f.update(recording.positions_m[k], recording.confidence[k], recording.timestamps_s[k])
    held = f.flush()
    assert held.bone_lengths_m is None and len(held.timestamps_s) == 2  # the cubic spline's two frames
    back = kinfilter.read(kinfilter.write(tmp_path / "held.npz", held, recording.profile))
    np.testing.assert_allclose(back.positions_m, held.positions_m)
    with pytest.raises(ValueError, match="learned bone lengths"):
        kinfilter.write(tmp_path / "held.bvh", held, recording.profile)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["held.npz"]
