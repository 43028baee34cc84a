"""Input nobody should send, and faults: nothing non-finite comes out, a mistake in units is
refused, a time gap costs bounded work, and every error names the argument."""

import subprocess
import sys

import numpy as np
import pytest

import kinfilter
from kinfilter import _core

from conftest import keraal_kinect_path


@pytest.fixture(scope="module")
def frames():
    """(40, 25, 3) Kinect v2 frames in metres of a real KERAAL trial."""
    return kinfilter.read(keraal_kinect_path("CTK")).positions_m[:40].copy()


# A joint with one bad coordinate, in y or z as well as in x: the core judged only the first
# before (so a NaN in y came out), and a coordinate beyond 1 km (1e12) is as missing as NaN.
@pytest.mark.parametrize("axis", [0, 1, 2])
@pytest.mark.parametrize("bad", [np.nan, np.inf, 1e12])
def test_one_bad_coordinate_never_reaches_the_output(frames, axis, bad):
    spoiled = frames.copy()
    spoiled[5:30, 7, axis] = bad  # the left hand, for 25 frames
    streamed = kinfilter.Filter("kinect_v2")
    poses = [streamed.update(frame, t_s=k / 30.0) for k, frame in enumerate(spoiled)]
    tail = streamed.flush()
    out = np.concatenate([np.array([p.positions_m for p in poses if p is not None]), tail.positions_m])
    assert np.isfinite(out).all()
    batch = kinfilter.Filter("kinect_v2").filter_sequence(spoiled)
    assert np.isfinite(batch.positions_m).all()
    # The spoiled hand is not taken for observed while it is spoiled.
    observed = (batch.flags[5:30, 7] & int(_core.JointFlag.observed)) != 0
    assert not observed.any()


@pytest.mark.parametrize("scale, units", [(1000.0, "millimetres"), (100.0, "centimetres")])
def test_a_first_frame_in_other_units_is_refused_and_changes_nothing(frames, scale, units):
    f = kinfilter.Filter("kinect_v2")
    with pytest.raises(ValueError, match=r"positions: the first frame's limb bones measure .* m \(median\), "
                                         r"beyond any human's .*millimetres\?"):
        f.update(frames[0] * scale, t_s=0.0)
    with pytest.raises(ValueError, match=r"frame 0: positions: .*millimetres\?"):
        f.filter_sequence(frames * scale)
    # As a filter that never saw them: the learner and the stream untouched.
    fresh = kinfilter.Filter("kinect_v2")
    for k, frame in enumerate(frames[:10]):
        a, b = f.update(frame, t_s=k / 30.0), fresh.update(frame, t_s=k / 30.0)
        assert (a is None) == (b is None)
        if a is not None:
            np.testing.assert_array_equal(a.positions_m, b.positions_m)
    assert f.bone_lengths_m == fresh.bone_lengths_m


def test_a_long_gap_at_an_output_rate_gives_bounded_poses(frames):
    f = kinfilter.Filter("kinect_v2", config={"output_rate_hz": 100.0})
    t = np.arange(len(frames)) / 30.0
    t[20:] += 1000.0  # a 1000 s gap: filled, it was 100,000 poses
    traj = f.filter_sequence(frames, timestamps=t)
    span_s = (t[19] - t[0]) + (t[-1] - t[20])
    assert len(traj.timestamps_s) <= span_s * 100.0 + 2  # each side's samples, nothing between
    assert np.isfinite(traj.positions_m).all()
    assert not ((traj.timestamps_s > t[19]) & (traj.timestamps_s < t[20])).any()
    # Each side on its own clock: the stream after the gap starts at its first frame.
    assert t[20] in traj.timestamps_s


def test_max_gap_s_is_a_knob_with_a_range():
    assert kinfilter.Config().max_gap_s == 0.2
    with pytest.raises(ValueError, match=r"config.max_gap_s = 0, expected seconds in \(0, 3600\]"):
        kinfilter.Config(max_gap_s=0.0)


def test_a_time_beyond_any_float_names_t_s(frames):
    f = kinfilter.Filter("kinect_v2")
    with pytest.raises(ValueError, match=r"t_s = 1000000.*, expected a finite time in seconds"):
        f.update(frames[0], t_s=10**400)


@pytest.mark.parametrize("field", ["output_rate_hz", "fit_iterations", "height_m", "learn_frames"])
def test_a_config_value_beyond_any_number_names_the_field(field):
    with pytest.raises(ValueError, match=rf"config.{field} = 1000000.*, expected"):
        kinfilter.Config(**{field: 10**400})


def test_ragged_nested_lists_name_positions(frames):
    ragged = frames[0].tolist()
    ragged[3] = ragged[3][:2]
    f = kinfilter.Filter("kinect_v2")
    with pytest.raises(ValueError, match=r"^positions: expected a rectangular array of numbers"):
        f.update(ragged)
    sequence = frames[:3].tolist()
    sequence[1] = sequence[1][:24]
    with pytest.raises(ValueError, match=r"^positions: expected a rectangular array of numbers"):
        f.filter_sequence(sequence)


@pytest.mark.parametrize("learn", [True, False])
def test_a_joint_count_that_is_not_the_profiles_blames_positions(frames, learn):
    f = kinfilter.Filter("kinect_v2", learn=learn)
    frames_24 = np.ascontiguousarray(np.concatenate([frames] * 5)[:, :24])  # 200 frames
    with pytest.raises(ValueError, match=r"^positions: expected shape \(T, 25, 3\), got \(200, 24, 3\)"):
        f.filter_sequence(frames_24, np.ones((200, 25)))


@pytest.mark.parametrize("frame", ["zeros", "one_point", "all_nan", "underflowing"])
def test_degenerate_frames_warn_nothing(frames, frame):
    # pytest turns any warning into an error (filterwarnings = error). Coordinates of 1e-300
    # have squares that underflow to 0: the learner's trunk axis was 0 / 0 there.
    bad = {"zeros": np.zeros((25, 3)), "one_point": np.full((25, 3), 1.5),
           "all_nan": np.full((25, 3), np.nan),
           "underflowing": np.random.default_rng(0).random((25, 3)) * 1e-300}[frame]
    sequence = np.concatenate([bad[None].repeat(5, 0), frames[:10], bad[None].repeat(5, 0)])
    f = kinfilter.Filter("kinect_v2")
    for k, positions in enumerate(sequence):
        f.update(positions, t_s=k / 30.0)
    assert np.isfinite(f.flush().positions_m).all()
    assert np.isfinite(kinfilter.Filter("kinect_v2").filter_sequence(sequence).positions_m).all()


def test_a_failed_eval_run_leaves_no_report_folder_it_made(tmp_path):
    out = tmp_path / "report"
    missing = tmp_path / "G3-Kinect-CTK-P1T1-Unknown-C-0.txt"
    run = subprocess.run([sys.executable, "-m", "kinfilter", "eval", "keraal", str(missing),
                          str(missing), "--out", str(out)], capture_output=True, text=True)
    assert run.returncode == 2, run.stderr
    assert "kinfilter: error:" in run.stderr
    assert not out.exists()
    # A folder that was there before stays.
    out.mkdir()
    run = subprocess.run([sys.executable, "-m", "kinfilter", "eval", "keraal", str(missing),
                          str(missing), "--out", str(out)], capture_output=True, text=True)
    assert run.returncode == 2 and out.is_dir()
