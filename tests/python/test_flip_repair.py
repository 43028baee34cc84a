"""The whole-body flip repair (the ``swap_repair`` stage, TrustConfig.flip_margin_share) on real
recordings: a tracker's flip of every left/right label on a KERAAL trial is undone, the
recordings as they are keep their labels, and so does a walker who turns round (CMU 131)."""

import numpy as np
import pytest

import kinfilter
from kinfilter import _core, datasets
from kinfilter.evaluation import flips, simulate

SWAP_REPAIRED = int(_core.JointFlag.swap_repaired)
KINECT = _core.profile("kinect_v2")
CMU_WALK = "cmu_mocap/scaled_131_01.bvh"
FLIPPED = slice(80, 110)  # 30 frames of CTK (197 in all) in which the arms move


def joint(name: str) -> int:
    return KINECT.joint_index(name)


def mirrored(positions: np.ndarray, frames: slice) -> np.ndarray:
    """The positions with every joint named Left exchanged with its Right namesake (shoulders and
    hips included) in ``frames``: a tracker that took the front for the back."""
    return flips.exchanged(positions, KINECT.name, frames)


def filtered(recording, positions=None) -> kinfilter.Trajectory:
    positions = recording.positions_m if positions is None else positions
    return kinfilter.Filter(recording.profile).filter_sequence(positions, recording.confidence,
                                                                recording.timestamps_s)


def repaired_joints(trajectory) -> int:
    return int(np.count_nonzero(np.asarray(trajectory.flags) & SWAP_REPAIRED))


def test_a_whole_body_flip_is_repaired():
    # KERAAL's data here holds only the three C-0 trials the defaults were tuned on, so none is
    # held out: the flip is made on CTK, the well-tracked one.
    ctk = kinfilter.read(datasets.keraal("Kinect", "CTK"))
    reference = filtered(ctk).positions_m[FLIPPED]
    trajectory = filtered(ctk, mirrored(ctk.positions_m, FLIPPED))
    poses = trajectory.positions_m[FLIPPED]
    right = reference[:, joint("HipRight")] - reference[:, joint("HipLeft")]
    wrist = poses[:, joint("WristLeft")] - reference[:, joint("SpineShoulder")]
    on_left = np.mean(np.einsum("ij,ij->i", wrist, right) < 0.0)
    arms = [joint(f"{part}{side}") for part in ("Shoulder", "Elbow", "Wrist") for side in ("Left", "Right")]
    arm_error_m = np.linalg.norm(poses[:, arms] - reference[:, arms], axis=-1).mean()
    assert on_left >= 0.95
    assert arm_error_m <= 0.06
    flags = np.asarray(trajectory.flags) & SWAP_REPAIRED
    assert flags[FLIPPED, joint("HipLeft")].all() and flags[FLIPPED, joint("WristRight")].all()
    assert not np.delete(flags, np.arange(FLIPPED.start, FLIPPED.stop), axis=0).any()


@pytest.mark.parametrize("trial", datasets.KERAAL_TRIALS)
def test_the_keraal_trials_as_they_are_keep_their_labels(trial):
    assert repaired_joints(filtered(kinfilter.read(datasets.keraal("Kinect", trial)))) == 0


def turned(bvh, start_s: float, turn_s: float):
    """The CMU recording with its walker turned about the vertical through the pelvis by half a
    turn over ``turn_s`` from ``start_s`` on, and every frame after it half turned."""
    positions = bvh.positions_m.copy()
    t_s = bvh.timestamps_s - bvh.timestamps_s[0]
    angle = np.pi * np.clip((t_s - start_s) / turn_s, 0.0, 1.0)
    c, s = np.cos(angle), np.sin(angle)
    pelvis = positions[:, KINECT.pelvis:KINECT.pelvis + 1]
    x, z = (positions - pelvis)[..., 0], (positions - pelvis)[..., 2]
    positions[..., 0] = pelvis[..., 0] + c[:, None] * x + s[:, None] * z
    positions[..., 2] = pelvis[..., 2] - s[:, None] * x + c[:, None] * z
    return kinfilter.Recording(positions, bvh.confidence, bvh.timestamps_s, bvh.profile, bvh.joint_names)


def every_fourth(recording):
    """The 120 Hz recording at a Kinect's 30 Hz: four times the turn between two frames."""
    return kinfilter.Recording(recording.positions_m[::4], recording.confidence[::4],
                               recording.timestamps_s[::4], recording.profile, recording.joint_names)


def test_the_cmu_walk_keeps_its_labels():
    # 131_01 turns by some 110 degrees and back as it walks (its hips' heading).
    walk = simulate.cmu_clean(kinfilter.read(datasets.path(CMU_WALK)))
    assert repaired_joints(filtered(walk)) == 0
    assert repaired_joints(filtered(every_fourth(walk))) == 0


@pytest.mark.parametrize("turn_s", [2.0, 0.5])
def test_a_walker_turning_round_keeps_their_labels(turn_s):
    # The CMU walk with a half turn added (at 90 and at 360 degrees/s), seen by the camera at
    # 30 Hz: the labels must turn with the body, as the walker's own do.
    bvh = kinfilter.read(datasets.path(CMU_WALK))
    walk = every_fourth(simulate.cmu_clean(turned(bvh, 3.0, turn_s)))
    assert repaired_joints(filtered(walk)) == 0


def test_the_ablations_flip_case_shows_what_the_whole_body_test_repairs():
    clean = simulate.cmu_clean(kinfilter.read(datasets.path(CMU_WALK), format="bvh"))
    case = flips.run(clean, "CMU 131_01, seen from the side")
    rate_hz = 1.0 / float(np.median(np.diff(clean.timestamps_s)))
    assert case.spans == flips.SPANS and case.frames == pytest.approx(flips.SPANS * flips.SPAN_S * rate_hz, abs=flips.SPANS)
    on_left, error = case.left_wrist_on_left_percent, case.arm_error_cm
    assert on_left["raw"] == 0.0  # every flipped frame has the left wrist on the right
    assert on_left["adaptive_lengths"] >= 95.0 and error["adaptive_lengths"] <= 6.0
    assert on_left["without_whole_body_flip_test"] < on_left["adaptive_lengths"]
    assert error["without_whole_body_flip_test"] > error["adaptive_lengths"]
    assert case.swap_repaired_joints["adaptive_lengths"] > 0
