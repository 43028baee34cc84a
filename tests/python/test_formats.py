"""Each reader on its real file in tests/data: shapes, units, clocks, confidences, guessing."""

import csv
from pathlib import Path

import ezc3d
import numpy as np
import pytest

import kinfilter
from kinfilter import datasets
from kinfilter.formats import FORMAT_NAMES, UNITS_M, azure_kinect_json_bodies, guess_format
from kinfilter.formats.bvh import read_bvh
from kinfilter.formats.skeletons import MAPPINGS

from conftest import KERAAL_TRIALS, keraal_kinect_path, recording_path


@pytest.mark.parametrize("trial", KERAAL_TRIALS)
def test_keraal_kinect(trial):
    rec = kinfilter.read(keraal_kinect_path(trial))
    assert rec.profile == "kinect_v2"
    assert rec.positions_m.shape == (len(rec.timestamps_s), 25, 3)
    assert 185 <= len(rec.timestamps_s) <= 205
    np.testing.assert_allclose(np.diff(rec.timestamps_s), 1 / 30.0)
    depth = rec.joint("SpineBase")[:, 2]
    assert np.all((depth > 2.0) & (depth < 3.5))  # metres: the performer 2.6-3.1 m away
    assert rec.orientations.shape == (len(rec.timestamps_s), 25, 4)
    assert np.all(rec.confidence == 1.0)  # the files store no tracking state


@pytest.mark.parametrize("trial", KERAAL_TRIALS)
def test_keraal_vicon_targets(trial):
    path = datasets.keraal("Vicon", trial)
    rec = kinfilter.read(path)
    kinect = kinfilter.read(keraal_kinect_path(trial))
    assert rec.profile is None
    assert rec.positions_m.shape == (len(rec.timestamps_s), 17, 3)
    assert abs(len(rec.timestamps_s) - 2 * len(kinect.timestamps_s)) <= 10  # 60 Hz against 30 Hz
    assert np.all(np.diff(rec.timestamps_s) > 0)
    np.testing.assert_allclose(np.linalg.norm(rec.orientations, axis=2), 1.0, atol=1e-9)
    # Millimetres became metres, and z is up: the head target is above the feet by about a metre.
    height = np.nanmedian(rec.joint("Head")[:, 2] - rec.joint("RightFoot")[:, 2])
    assert 0.3 < height < 2.0
    assert np.nanmax(np.abs(rec.positions_m)) < 5.0


def test_azure_kinect_csv_confidence_units_and_clock():
    path = recording_path("azure_kinect/azure_positions.csv")
    rec = kinfilter.read(path)
    assert rec.profile == "azure_kinect"
    assert rec.positions_m.shape == (1105, 32, 3)
    assert np.all(np.diff(rec.timestamps_s) > 0)
    assert 25 < 1 / np.median(np.diff(rec.timestamps_s)) < 35  # µs became seconds: 30 Hz
    assert 1.0 < np.median(rec.joint("PELVIS")[:, 2]) < 4.0  # mm became metres
    assert np.all((rec.confidence >= 0) & (rec.confidence <= 1))
    with open(path, newline="") as stream:
        rows = list(csv.DictReader(stream, delimiter=";"))
    for joint in ("HAND_LEFT", "HAND_RIGHT"):
        levels = np.array([int(float(r[f"{joint} (c)"])) for r in rows])
        none = levels == 0
        assert np.count_nonzero(none) >= 12  # hands drop to NONE for dozens of frames
        column = rec.confidence[:, rec.joint_names.index(joint)]
        assert np.all(column[none] == 0.0)
        assert np.all(column[~none] > 0.0)


def test_bvh_forward_kinematics_in_metres():
    rec = read_bvh(recording_path("cmu_mocap/scaled_131_01.bvh"), unit_m=1.0, mapped=False)
    assert rec.profile is None
    assert rec.positions_m.shape == (995, 31, 3)
    np.testing.assert_allclose(np.diff(rec.timestamps_s), 1 / 120.0, rtol=1e-4)
    shank = np.linalg.norm(rec.joint("LeftKnee") - rec.joint("LeftAnkle"), axis=1)
    assert 0.3 < shank.mean() < 0.5
    assert shank.std() < 1e-9  # rigid bones: forward kinematics keeps the offsets' lengths
    head_height = rec.joint("Head")[:, 1] - np.minimum(rec.joint("LeftToe")[:, 1], rec.joint("RightToe")[:, 1])
    assert 1.2 < np.median(head_height) < 1.9


def test_cmu_bvh_reads_into_the_kinect_v2_layout_through_the_named_mapping():
    raw = read_bvh(recording_path("cmu_mocap/scaled_131_01.bvh"), unit_m=1.0, mapped=False)
    rec = kinfilter.read(recording_path("cmu_mocap/scaled_131_01.bvh"))
    assert rec.profile == "kinect_v2"
    assert rec.joint_names == tuple(kinfilter.Filter("kinect_v2").joint_names)
    _, source_of = MAPPINGS["cmu"]
    for joint in ("ElbowLeft", "KneeRight", "SpineShoulder"):
        np.testing.assert_array_equal(rec.joint(joint), raw.joint(source_of[joint]))
    assert "'cmu' skeleton" in rec.note and "unit taken as m" in rec.note
    trajectory = kinfilter.Filter(rec.profile).filter_sequence(rec.positions_m, rec.confidence, rec.timestamps_s)
    assert trajectory.positions_m.shape == rec.positions_m.shape


def _scaled_bvh(source: Path, target: Path, factor: float) -> None:
    """The BVH with every length (offsets, position channels) multiplied by ``factor``."""
    lines = source.read_text().splitlines()
    motion = lines.index("MOTION")
    out = []
    for line in lines[:motion]:
        if line.strip().startswith("OFFSET"):
            values = [float(v) * factor for v in line.split()[1:]]
            line = line[:line.index("OFFSET")] + "OFFSET " + " ".join(f"{v:.6f}" for v in values)
        out.append(line)
    out += lines[motion:motion + 3]
    for line in lines[motion + 3:]:
        values = [float(v) for v in line.split()]
        values[:3] = [v * factor for v in values[:3]]  # the root's Xposition Yposition Zposition
        out.append(" ".join(f"{v:.6f}" for v in values))
    target.write_text("\n".join(out) + "\n")


@pytest.mark.parametrize("unit", ["cm", "inch", "cmu", "mm"])
def test_bvh_unit_is_inferred_from_the_skeleton_and_said(tmp_path, unit):
    source = recording_path("cmu_mocap/scaled_131_01.bvh")
    scaled = tmp_path / f"walk_{unit}.bvh"
    _scaled_bvh(source, scaled, 1.0 / UNITS_M[unit])
    rec = kinfilter.read(scaled)
    assert f"unit taken as {unit} " in rec.note
    np.testing.assert_allclose(rec.positions_m, kinfilter.read(source).positions_m, atol=1e-5)
    given = kinfilter.read(scaled, unit_m=UNITS_M["m"])
    assert given.note == "joints mapped from the 'cmu' skeleton onto the 'kinect_v2' profile"
    np.testing.assert_allclose(given.positions_m * UNITS_M[unit], rec.positions_m, atol=1e-5)


def test_azure_kinect_json_one_recording_per_body_id(azure_two_bodies):
    path = azure_two_bodies
    csv_rec = kinfilter.read(recording_path("azure_kinect/azure_positions.csv"))
    assert azure_kinect_json_bodies(path) == [1, 2]
    with pytest.raises(ValueError, match=r"azure_offline_processor.json.*bodies \[1, 2\].*body_id"):
        kinfilter.read(path)
    first = kinfilter.read(path, body_id=1)
    second = kinfilter.read(path, body_id=2)
    assert first.profile == second.profile == "azure_kinect"
    # The file was converted from the CSV (derived.py): body 1 is its first 45 frames,
    # body 2 its frames 315-344 a metre to the side, from the file's 16th frame on.
    np.testing.assert_allclose(first.positions_m, csv_rec.positions_m[:45], atol=1e-9)
    np.testing.assert_allclose(second.positions_m, csv_rec.positions_m[315:345] + [1.0, 0.0, 0.0], atol=1e-9)
    np.testing.assert_allclose(second.timestamps_s, first.timestamps_s[15:])
    np.testing.assert_allclose(first.timestamps_s, csv_rec.timestamps_s[:45] - csv_rec.timestamps_s[0], atol=1e-9)
    with pytest.raises(ValueError, match=r"body_id: expected one of the file's bodies \[1, 2\], got 7"):
        kinfilter.read(path, body_id=7)
    with pytest.raises(ValueError, match="unit_m: applies to"):
        kinfilter.read(path, unit_m=0.01)


def test_guessing_every_format(written, azure_two_bodies):
    files = {
        "keraal_kinect": keraal_kinect_path("CTK"),
        "keraal_vicon": recording_path("keraal/G3-Vicon-CTK-P1T1-Unknown-C-0.txt"),
        "azure_kinect_csv": recording_path("azure_kinect/azure_positions.csv"),
        "azure_kinect_json": azure_two_bodies,
        "bvh": recording_path("cmu_mocap/scaled_131_01.bvh"),
        "c3d": written["c3d"],
        "trc": written["trc"],
        "kinfilter_csv": written["csv"],
        "kinfilter_npz": written["npz"],
        "kinfilter_json": written["json"],
        "uiprmd": recording_path("uiprmd/Kinect/Positions/m01_s02_e01_positions.txt.gz"),
        "uiprmd_vicon": recording_path("uiprmd/Vicon/Positions/m01_s02_e01_positions.txt.gz"),
    }
    assert sorted(files) == sorted(FORMAT_NAMES)
    for name, path in files.items():
        assert guess_format(path) == name


def test_undecidable_or_unknown_format_is_a_value_error_naming_format(tmp_path):
    path = tmp_path / "three.txt"
    path.write_text("1 2 3\n4 5 6\n")
    with pytest.raises(ValueError, match="format"):
        kinfilter.read(path)
    with pytest.raises(ValueError, match="format"):
        kinfilter.read(keraal_kinect_path("CTK"), format="mp4")
    with pytest.raises(ValueError, match="line 1: a KERAAL Vicon/ART row has 119 numbers, got 3"):
        kinfilter.read(path, format="keraal_vicon")


def test_c3d_of_the_cmu_skeletons_joints_reads_into_kinect_v2(tmp_path):
    raw = read_bvh(recording_path("cmu_mocap/scaled_131_01.bvh"), unit_m=1.0, mapped=False)
    c3d = ezc3d.c3d()
    c3d["parameters"]["POINT"]["RATE"]["value"] = [120.0]
    c3d["parameters"]["POINT"]["LABELS"]["value"] = raw.joint_names
    c3d["parameters"]["POINT"]["UNITS"]["value"] = ["mm"]
    points = np.ones((4, len(raw.joint_names), 50))
    points[:3] = raw.positions_m[:50].transpose(2, 1, 0) * 1000.0
    c3d["data"]["points"] = points
    c3d.write(str(tmp_path / "walk.c3d"))
    rec = kinfilter.read(tmp_path / "walk.c3d")
    assert rec.profile == "kinect_v2" and "'cmu' skeleton" in rec.note
    np.testing.assert_allclose(rec.joint("ElbowLeft"), raw.joint("LeftElbow")[:50], atol=1e-6)
    np.testing.assert_allclose(np.diff(rec.timestamps_s), 1 / 120.0)
