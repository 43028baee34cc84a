"""``kinfilter view``: the saved Rerun recording, read back through Rerun's own reader, holds the
raw and filtered skeletons of every frame, every bone of the profile and the time series."""

from collections import defaultdict

import numpy as np
import pytest

import kinfilter
from kinfilter import _core
from kinfilter.cli import main
from kinfilter.view import CONFIDENCE_COLOURS, FLAG_COLOURS, flag_colours

from conftest import keraal_kinect_path, recording_path

AZURE = recording_path("azure_kinect/azure_positions.csv")
# Rerun stores positions as float32: at the recording's 1-3 m that rounds by at most 1.2e-7 m.
POSITION_TOLERANCE_M = 1e-6


def read_rrd(path):
    """{entity path: {component: (frames (N,), values as a list of N numpy arrays)}} of the
    recording's time-indexed data, and the static components by entity."""
    from rerun.chunk import RrdReader

    temporal = defaultdict(dict)
    static = defaultdict(dict)
    for chunk in RrdReader(path).stream():
        batch = chunk.to_record_batch()
        components = [n for n in batch.schema.names if ":" in n]
        for name in components:
            values = [np.asarray(v) for v in batch.column(name).to_pylist()]
            if chunk.is_static:
                static[chunk.entity_path][name] = values[-1]
                continue
            frames = np.asarray(batch.column("frame"))
            old_frames, old_values = temporal[chunk.entity_path].get(name, (np.zeros(0, int), []))
            temporal[chunk.entity_path][name] = (np.r_[old_frames, frames], old_values + values)
    return temporal, static


@pytest.fixture(scope="module")
def azure_rrd(tmp_path_factory):
    out = tmp_path_factory.mktemp("view") / "azure.rrd"
    assert main(["view", str(AZURE), "--filtered", "--save", str(out)]) == 0
    return read_rrd(out)


def stacked(entry):
    frames, values = entry
    order = np.argsort(frames, kind="stable")
    return frames[order], np.stack([values[k] for k in order])


def test_azure_raw_and_filtered_skeletons_hold_every_frame_at_the_trajectorys_positions(azure_rrd):
    temporal, _ = azure_rrd
    recording = kinfilter.read(AZURE)
    filtered = kinfilter.Filter("azure_kinect").filter_sequence(
        recording.positions_m, recording.confidence, recording.timestamps_s)
    frames = len(recording.timestamps_s)
    for stream, positions in (("raw", recording.positions_m), ("filtered", filtered.positions_m)):
        logged_frames, logged = stacked(temporal[f"/skeleton/{stream}"]["Points3D:positions"])
        np.testing.assert_array_equal(logged_frames, np.arange(frames))
        assert logged.shape == (frames, 32, 3)
        np.testing.assert_allclose(logged, positions, rtol=0, atol=POSITION_TOLERANCE_M)


def test_every_bone_of_the_profile_is_drawn_between_its_joints(azure_rrd):
    temporal, _ = azure_rrd
    profile = _core.profile("azure_kinect")
    names = profile.joint_names
    drawn = {(names[a], names[b]) for a, b in profile.bones}
    # Spine, clavicles, hands, feet and face, not only the modelled limbs.
    assert {("SPINE_NAVEL", "SPINE_CHEST"), ("SPINE_CHEST", "CLAVICLE_LEFT"), ("WRIST_RIGHT", "HAND_RIGHT"),
            ("ANKLE_LEFT", "FOOT_LEFT"), ("HEAD", "NOSE")} <= drawn
    _, joints = stacked(temporal["/skeleton/filtered"]["Points3D:positions"])
    _, strips = stacked(temporal["/skeleton/filtered/bones"]["LineStrips3D:strips"])
    strips = np.array([[np.stack(s) for s in frame] for frame in strips])
    assert strips.shape == (len(joints), len(profile.bones), 2, 3)
    bones = np.array(profile.bones)
    np.testing.assert_allclose(strips, joints[:, bones], rtol=0, atol=POSITION_TOLERANCE_M)


def test_joints_are_coloured_by_confidence_raw_and_by_flag_filtered(azure_rrd):
    temporal, _ = azure_rrd
    recording = kinfilter.read(AZURE)
    filtered = kinfilter.Filter("azure_kinect").filter_sequence(
        recording.positions_m, recording.confidence, recording.timestamps_s)

    def rgb(entity):
        packed = stacked(temporal[entity]["Points3D:colors"])[1].astype(np.uint32)
        return np.stack([(packed >> 24) & 255, (packed >> 16) & 255, (packed >> 8) & 255], axis=-1)

    raw = rgb("/skeleton/raw")
    untrusted = recording.confidence == 0.0  # the hands' NONE frames
    assert untrusted.any()
    assert (raw[untrusted] == CONFIDENCE_COLOURS[0][1]).all()
    assert (raw[recording.confidence == 1.0] == CONFIDENCE_COLOURS[-1][1]).all()
    colour = dict(FLAG_COLOURS)
    held = (filtered.flags & int(_core.JointFlag.held)) != 0
    collided = (filtered.flags & int(_core.JointFlag.collision)) != 0
    assert held.any()
    out = rgb("/skeleton/filtered")
    assert (out[held & ~collided & ((filtered.flags & int(_core.JointFlag.limited)) == 0)
                & ((filtered.flags & int(_core.JointFlag.out_of_reach)) == 0)
                & ((filtered.flags & int(_core.JointFlag.distrusted)) == 0)] == colour["held"]).all()
    assert (out[collided] == colour["collision"]).all()


def test_the_models_own_verdicts_show_their_own_colours():
    flag = _core.JointFlag
    distrusted = int(flag.held) | int(flag.corrected) | int(flag.distrusted)
    swapped = int(flag.observed) | int(flag.corrected) | int(flag.swap_repaired)
    colour = dict(FLAG_COLOURS)
    np.testing.assert_array_equal(flag_colours(np.array([[distrusted, swapped]]))[0],
                                  [colour["distrusted"], colour["swap_repaired"]])


def test_a_joint_the_depth_check_moved_shows_its_own_colour():
    flag = _core.JointFlag
    flags = np.array([[int(flag.observed) | int(flag.corrected) | int(flag.depth_repaired), int(flag.observed)]])
    colour = dict(FLAG_COLOURS)
    np.testing.assert_array_equal(flag_colours(flags)[0], [colour["depth_repaired"], colour["observed"]])


def test_time_series_of_bone_lengths_joint_angles_and_flags_share_the_frames(azure_rrd):
    temporal, _ = azure_rrd
    recording = kinfilter.read(AZURE)
    filtered = kinfilter.Filter("azure_kinect").filter_sequence(
        recording.positions_m, recording.confidence, recording.timestamps_s)
    frames = np.arange(len(recording.timestamps_s))
    for stream in ("raw", "filtered"):
        for bone in _core.bone_names():
            logged_frames, _ = stacked(temporal[f"/series/bone_length/{bone}/{stream}"]["Scalars:scalars"])
            np.testing.assert_array_equal(logged_frames, frames)
    # The filtered forearm is the model's: its logged length is the learned bone length.
    _, forearm = stacked(temporal["/series/bone_length/forearm_left/filtered"]["Scalars:scalars"])
    np.testing.assert_allclose(forearm[:, 0], filtered.bone_lengths_m[:, 1], atol=1e-6)
    for index, angle in enumerate(_core.joint_angle_names()):
        _, degrees = stacked(temporal[f"/series/joint_angle_deg/{angle}"]["Scalars:scalars"])
        np.testing.assert_allclose(degrees[:, 0], np.degrees(filtered.joint_angles_rad[:, index]), atol=1e-9)
    _, held = stacked(temporal["/series/flags/held"]["Scalars:scalars"])
    np.testing.assert_array_equal(held[:, 0], ((filtered.flags & int(_core.JointFlag.held)) != 0).sum(axis=1))


def test_without_a_display_view_saves_the_raw_skeleton_beside_the_working_folder(tmp_path, monkeypatch, capsys):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.chdir(tmp_path)
    trial = keraal_kinect_path("CTK")
    assert main(["view", str(trial)]) == 0
    saved = tmp_path / (trial.stem + ".rrd")
    assert f"saved {saved.name}" in capsys.readouterr().out
    temporal, static = read_rrd(saved)
    assert "/skeleton/filtered" not in temporal
    frames, positions = stacked(temporal["/skeleton/raw"]["Points3D:positions"])
    expected = kinfilter.read(trial).positions_m
    np.testing.assert_array_equal(frames, np.arange(len(expected)))
    np.testing.assert_allclose(positions, expected, rtol=0, atol=POSITION_TOLERANCE_M)
    assert list(static["/skeleton/raw"]["Points3D:labels"]) == list(_core.profile("kinect_v2").joint_names)


def test_view_body_shows_the_named_body_of_a_file_of_several(tmp_path, monkeypatch, capsys, azure_two_bodies):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.chdir(tmp_path)
    several = azure_two_bodies
    assert main(["view", str(several)]) == 2
    assert "holds bodies [1, 2]; pass --body one of them" in capsys.readouterr().err
    for body in (1, 2):
        assert main(["view", str(several), "--body", str(body)]) == 0
        saved = tmp_path / f"{several.stem}.body{body}.rrd"
        assert f"saved {saved.name}" in capsys.readouterr().out
        frames, positions = stacked(read_rrd(saved)[0]["/skeleton/raw"]["Points3D:positions"])
        expected = kinfilter.read(several, body_id=body)
        np.testing.assert_array_equal(frames, np.arange(len(expected.timestamps_s)))
        np.testing.assert_allclose(positions, expected.positions_m, rtol=0, atol=POSITION_TOLERANCE_M)


def test_a_recording_with_no_tracker_skeleton_is_an_error_naming_it(tmp_path, capsys):
    targets = recording_path("keraal/G3-Vicon-CTK-P1T1-Unknown-C-0.txt")  # rigid-body targets, no joints
    assert main(["view", str(targets), "--save", str(tmp_path / "x.rrd")]) == 2
    assert "path: " in capsys.readouterr().err
    assert not (tmp_path / "x.rrd").exists()


def test_frames_logged_one_at_a_time_land_where_a_sequence_does(tmp_path):
    """The live path (``Layout.log_frame``) writes the same entities and values as a file's."""
    import rerun as rr

    from kinfilter.view import Layout

    recording = kinfilter.read(AZURE)
    f = kinfilter.Filter("azure_kinect")
    stream = rr.RecordingStream("kinfilter-test", recording_id="live")
    stream.save(tmp_path / "live.rrd")
    layout = Layout(stream, _core.profile("azure_kinect"))
    poses = []
    for k in range(12):
        layout.log_frame("raw", k, recording.timestamps_s[k], recording.positions_m[k], confidence=recording.confidence[k])
        pose = f.update(recording.positions_m[k], recording.confidence[k], recording.timestamps_s[k])
        if pose is not None:
            poses.append(pose)
            # The pose is the frame the spline's delay released: its own time says which.
            frame = int(np.flatnonzero(recording.timestamps_s == pose.t_s)[0])
            layout.log_frame("filtered", frame, pose.t_s, pose.positions_m, flags=pose.flags,
                             joint_angles=pose.joint_angles_rad)
    stream.flush()
    stream.disconnect()
    temporal, _ = read_rrd(tmp_path / "live.rrd")
    frames, raw = stacked(temporal["/skeleton/raw"]["Points3D:positions"])
    np.testing.assert_array_equal(frames, np.arange(12))
    np.testing.assert_allclose(raw, recording.positions_m[:12], rtol=0, atol=POSITION_TOLERANCE_M)
    frames, out = stacked(temporal["/skeleton/filtered"]["Points3D:positions"])
    np.testing.assert_array_equal(frames, np.arange(len(poses)))  # the delay: 2 frames behind
    np.testing.assert_allclose(out, [p.positions_m for p in poses], rtol=0, atol=POSITION_TOLERANCE_M)
    assert "/series/flags/held" in temporal and "/series/joint_angle_deg/elbow_left_flexion" in temporal


def test_the_saved_recording_carries_the_viewers_layout(tmp_path):
    from rerun.chunk import RrdReader

    out = tmp_path / "a.rrd"
    assert main(["view", str(AZURE), "--filtered", "--save", str(out)]) == 0
    assert len(RrdReader(out).blueprints()) == 1


def test_self_collision_shapes_follow_the_filtered_limbs(tmp_path):
    from scipy.spatial.transform import Rotation

    out = tmp_path / "shapes.rrd"
    assert main(["view", str(AZURE), "--shapes", "--save", str(out)]) == 0
    temporal, _ = read_rrd(out)
    recording = kinfilter.read(AZURE)
    filtered = kinfilter.Filter("azure_kinect").filter_sequence(
        recording.positions_m, recording.confidence, recording.timestamps_s)
    shapes = "/skeleton/filtered/shapes"
    frames, spheres = stacked(temporal[f"{shapes}/spheres"]["Ellipsoids3D:centers"])
    np.testing.assert_array_equal(frames, np.arange(len(recording.timestamps_s)))
    names = list(_core.profile("azure_kinect").joint_names)
    head = filtered.positions_m[:, names.index("HEAD")]
    np.testing.assert_allclose(spheres[:, 0], head, atol=POSITION_TOLERANCE_M)
    # Capsules in segment order: the left forearm is the second; it starts at the elbow and,
    # being the model's length, ends at the wrist.
    _, starts = stacked(temporal[f"{shapes}/capsules"]["Capsules3D:translations"])
    _, quaternions = stacked(temporal[f"{shapes}/capsules"]["Capsules3D:quaternions"])
    _, lengths = stacked(temporal[f"{shapes}/capsules"]["Capsules3D:lengths"])
    assert starts.shape[1] == 10  # upper arms, forearms, hands, thighs, shanks
    elbow, wrist = (filtered.positions_m[:, names.index(j)] for j in ("ELBOW_LEFT", "WRIST_LEFT"))
    np.testing.assert_allclose(starts[:, 1], elbow, atol=POSITION_TOLERANCE_M)
    axis = Rotation.from_quat(quaternions[:, 1]).apply([0.0, 0.0, 1.0])
    # The end is built from a float32 quaternion and length as well: a few float32 roundings.
    np.testing.assert_allclose(starts[:, 1] + lengths[:, 1, None] * axis, wrist, atol=1e-5)
    _, boxes = stacked(temporal[f"{shapes}/boxes"]["Boxes3D:half_sizes"])
    assert boxes.shape[1] == 2  # torso and pelvis


def test_filter_view_saves_the_same_layout_beside_the_output(tmp_path, azure_rrd):
    """``kinfilter filter ... --view``: the .rrd beside the output holds what ``kinfilter view
    --filtered`` logs for the same recording."""
    out = tmp_path / "azure.npz"
    assert main(["filter", str(AZURE), "--out", str(out), "--view"]) == 0
    temporal, _ = read_rrd(tmp_path / "azure.rrd")
    viewed, _ = azure_rrd
    assert set(temporal) == set(viewed)
    for stream in ("raw", "filtered"):
        _, logged = stacked(temporal[f"/skeleton/{stream}"]["Points3D:positions"])
        _, expected = stacked(viewed[f"/skeleton/{stream}"]["Points3D:positions"])
        np.testing.assert_array_equal(logged, expected)
    np.testing.assert_allclose(stacked(temporal["/skeleton/filtered"]["Points3D:positions"])[1],
                               kinfilter.read(out).positions_m, rtol=0, atol=POSITION_TOLERANCE_M)
