"""kinfilter.MultiFilter: per body id exactly what a Filter of its own gives on that body's
frames; ids retire and restart by the core's rules; a rejected frame changes nothing."""

import gc
import tracemalloc
import weakref

import numpy as np
import pytest

import kinfilter

from conftest import keraal_kinect_path, recording_path

PERIOD_S = 1 / 30


@pytest.fixture(scope="module")
def people():
    """Two real people: KERAAL CTK, and RTK 1.5 m to the side, cut to a common length; the
    second's confidence drops below the threshold on its left hand now and then, so the Eq. (1)
    path runs too."""
    a = kinfilter.read(keraal_kinect_path("CTK")).positions_m
    b = kinfilter.read(keraal_kinect_path("RTK")).positions_m + np.array([1.5, 0.0, 0.0])
    frames = min(len(a), len(b))
    confidence_b = np.ones((frames, 25))
    confidence_b[::7, kinfilter.Filter("kinect_v2").joint_names.index("WristLeft")] = 0.0
    return a[:frames], b[:frames], confidence_b


def alone(frames, confidences, times, flushed=True):
    """Each pose a Filter of its own gives on one body's frames, and then flushed."""
    f = kinfilter.Filter("kinect_v2")
    poses = [f.update(p, c, t) for p, c, t in zip(frames, confidences, times)]
    return [p for p in poses if p is not None] + (poses_of(f.flush()) if flushed else [])


def poses_of(trajectory):
    return [kinfilter.Pose(trajectory.positions_m[k], trajectory.joint_angles_rad[k], trajectory.flags[k],
                           float(trajectory.timestamps_s[k])) for k in range(len(trajectory.timestamps_s))]


def collect(got, released):
    """Appends one update's {body_id: [Pose, ...]} (or flush's {body_id: Trajectory}) to got."""
    for body_id, poses in released.items():
        got.setdefault(body_id, []).extend(poses_of(poses) if isinstance(poses, kinfilter.Trajectory) else poses)


def assert_same(got, want):
    assert len(got) == len(want)
    for g, w in zip(got, want):
        assert g.t_s == w.t_s
        np.testing.assert_array_equal(g.positions_m, w.positions_m)
        np.testing.assert_array_equal(g.joint_angles_rad, w.joint_angles_rad)
        np.testing.assert_array_equal(g.flags, w.flags)


def test_two_people_swapping_slots_one_away_for_3_s_get_their_own_filters_poses(people):
    a, b, confidence_b = people
    id_a, id_b = 7, 3
    present_b = np.ones(len(a), bool)
    present_b[40:130] = False  # 90 frames, 3 s out of view; back where it left
    multi = kinfilter.MultiFilter("kinect_v2")
    got = {}
    live, frames = [], []
    for k in range(len(a)):
        bodies = [(id_a, a[k], None)]
        if present_b[k]:
            entry = (id_b, b[k], confidence_b[k])
            bodies = [entry] + bodies if (k // 10) % 2 else bodies + [entry]  # slots swap every 10 frames
        collect(got, multi.update(bodies, k * PERIOD_S))
        live.append(multi.ids)
        frames.append(bodies)
    assert set(live) == {(id_b, id_a)}  # ascending; body 3's filter waits out its 3 s away
    # The learner of each body learned that body: 1.5 m apart, two different people's arms.
    assert multi.filter(id_a).bone_lengths_m != multi.filter(id_b).bone_lengths_m
    collect(got, multi.flush())  # the stream ends: what the delays held back comes out
    assert len(multi) == 0
    times = np.arange(len(a)) * PERIOD_S
    want_a = alone(a, [None] * len(a), times)
    want_b = alone(b[present_b], confidence_b[present_b], times[present_b])
    assert_same(got[id_a], want_a)
    assert_same(got[id_b], want_b)
    # The whole recording at once: per id what the stream gave, and what a Filter's
    # filter_sequence gives on that person's own frames.
    batch = kinfilter.MultiFilter("kinect_v2").filter_sequence(frames, times)
    assert sorted(batch) == [id_b, id_a]
    assert_same(poses_of(batch[id_a]), want_a)
    assert_same(poses_of(batch[id_b]), want_b)
    own_b = kinfilter.Filter("kinect_v2").filter_sequence(b[present_b], confidence_b[present_b], times[present_b])
    np.testing.assert_array_equal(batch[id_b].bone_lengths_m, own_b.bone_lengths_m)


def test_a_body_away_longer_than_retire_after_s_gives_up_its_last_poses_and_comes_back_afresh(people):
    a, b, _ = people
    multi = kinfilter.MultiFilter("kinect_v2", retire_after_s=1.0)
    got, frames = {}, []

    def frame(k, bodies):
        collect(got, multi.update(bodies, k * PERIOD_S))
        frames.append(bodies)

    for k in range(40):
        frame(k, [(1, a[k], None), (2, b[k], None)])
    assert multi.ids == (1, 2)
    gone = weakref.ref(multi.filter(2))
    for k in range(40, 80):  # body 2 away 40 frames, 1.33 s
        frame(k, [(1, a[k], None)])
    assert multi.ids == (1,) and len(multi) == 1
    with pytest.raises(KeyError, match="body_id: 2"):
        multi.filter(2)
    assert gone() is None  # nothing holds the retired body's filter
    times = np.arange(120) * PERIOD_S
    first = alone(b[:40], [None] * 40, times[:40])
    assert_same(got[2], first)  # all 40 poses: the 2 the delay held back came out at the retirement
    for k in range(80, 120):
        frame(k, [(1, a[k], None), (2, b[k], None)])
    collect(got, multi.flush())
    again = alone(b[80:120], [None] * 40, times[80:120])
    assert_same(got[2], first + again)
    assert_same(poses_of(kinfilter.MultiFilter("kinect_v2", retire_after_s=1.0).filter_sequence(frames, times)[2]),
                first + again)


def test_an_id_back_far_from_where_it_left_is_another_person_and_starts_over(people):
    a, b, _ = people
    multi = kinfilter.MultiFilter("kinect_v2", restart_distance_m=0.5)
    got = {}
    for k in range(40):
        collect(got, multi.update([(1, a[k], None)], k * PERIOD_S))
    collect(got, multi.update([], 40 * PERIOD_S))
    for k in range(41, 80):  # id 1 now on the person 1.5 m away
        collect(got, multi.update([(1, b[k], None)], k * PERIOD_S))
    collect(got, multi.flush())
    # The first person's filter gives up its held-back poses when the second takes the id.
    assert_same(got[1], alone(a[:40], [None] * 40, np.arange(40) * PERIOD_S)
                + alone(b[41:80], [None] * 39, np.arange(41, 80) * PERIOD_S))


def test_filters_of_ids_that_come_and_go_do_not_pile_up_over_1e5_frames(people):
    a, _, _ = people
    # A short learning phase: a Filter's first learn_frames frames estimate the height, at about
    # 3 times the cost of a later frame, and every id here is young; the bookkeeping is the same.
    def filters_alive():
        return sum(isinstance(o, kinfilter.Filter) for o in gc.get_objects())

    before = filters_alive()
    # Every id is another person here: the same recording under each would otherwise take over
    # the last one's filter (takeover_window_s: 0, never).
    multi = kinfilter.MultiFilter("kinect_v2", {"learn_frames": 3}, retire_after_s=0.5, takeover_window_s=0.0)
    most = 0
    for k in range(100_000):
        body_id = k // 30  # each id seen for 1 s, then never again
        multi.update([(body_id, a[k % len(a)], None)], k * PERIOD_S)
        most = max(most, len(multi))
        if k == 90_000:  # traced over the last 10^4 frames only: tracing doubles the cost of a frame
            tracemalloc.start()
            early, _ = tracemalloc.get_traced_memory()
    late, _ = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    # The one seen now and the one before it, gone for under 0.5 s (the last frame is 10 frames
    # into id 3333's second).
    assert most == 2
    assert multi.ids == (3332, 3333)
    assert filters_alive() - before == 2
    # The Python heap after the last 333 ids is what it was before them: a retired Filter (its
    # learner's arrays, about 9 kB: 333 of them, 3 MB) is not kept. The margin is allocator noise.
    assert late - early < 100_000


@pytest.fixture(scope="module")
def two_sizes():
    """Two recorded performers, 30 fps: KERAAL CTK's (Kinect v2, standing in place) and CMU
    subject 131 walking (131_01 frames 480 on, every 4th of 120 fps), placed 1.5 m to the
    first's side; and the CMU subject standing (its first frames), scaled to 0.8 about its
    pelvis (a person 20 % smaller: 53-81 mm RMS off the KERAAL performer's learned bones)."""
    a = kinfilter.read(keraal_kinect_path("CTK")).positions_m[:105]
    cmu = kinfilter.read(recording_path("cmu_mocap/scaled_131_01.bvh")).positions_m
    pelvis = kinfilter.Filter("kinect_v2").joint_names.index("SpineBase")
    walker = cmu[480::4][:105]
    walker = walker + (a[0, pelvis] - walker[50, pelvis] + np.array([1.5, 0.0, 0.0]))
    small = cmu[:400:4]
    small = (small - small[:1, pelvis:pelvis + 1]) * 0.8
    return a, walker, small, pelvis


def test_two_performers_whose_ids_change_and_swap_keep_their_first_ids_and_filters(two_sizes):
    a, walker, _, _ = two_sizes
    lost = range(60, 65)  # both unseen for 5 frames, 0.17 s, the walker walking on
    frames = []
    for k in range(len(a)):
        if k < lost.start:
            frames.append([(1, a[k], None), (2, walker[k], None)])
        elif k >= lost.stop:  # new ids, in the other order: 11 is the walker, 12 the first
            frames.append([(11, walker[k], None), (12, a[k], None)])
        else:
            frames.append([])
    times = np.arange(len(a)) * PERIOD_S
    multi = kinfilter.MultiFilter("kinect_v2")
    got = {}
    for k, bodies in enumerate(frames):
        collect(got, multi.update(bodies, times[k]))
    assert multi.ids == (1, 2)  # keyed by their first ids
    seen = np.array([k not in lost for k in range(len(a))])
    # The walker's bones are those its own filter learned over all its frames, both ids'.
    own = kinfilter.Filter("kinect_v2")
    for k in np.flatnonzero(seen):
        own.update(walker[k], None, times[k])
    assert multi.filter(2).bone_lengths_m == own.bone_lengths_m
    held = multi.flush()
    np.testing.assert_array_equal(held[1].tracker_ids, [12, 12])
    collect(got, held)
    assert sorted(got) == [1, 2]
    assert_same(got[1], alone(a[seen], [None] * seen.sum(), times[seen]))
    assert_same(got[2], alone(walker[seen], [None] * seen.sum(), times[seen]))
    before = [k for k in np.flatnonzero(seen) if k < lost.start]
    for key, (first, later) in ((1, (1, 12)), (2, (2, 11))):
        ids = [p.tracker_id for p in got[key][:-2]]  # flush's poses came as a Trajectory
        assert ids == [first] * len(before) + [later] * (len(ids) - len(before))
    # The whole recording at once: the same performers, poses and tracker ids.
    batch = kinfilter.MultiFilter("kinect_v2").filter_sequence(frames, times)
    assert sorted(batch) == [1, 2]
    for key, body in ((1, a), (2, walker)):
        assert_same(poses_of(batch[key]), got[key])
        np.testing.assert_array_equal(batch[key].tracker_ids[:len(before)], [key] * len(before))
        np.testing.assert_array_equal(
            batch[key].bone_lengths_m, kinfilter.Filter("kinect_v2").filter_sequence(body[seen], None, times[seen]).bone_lengths_m)
    np.testing.assert_array_equal(batch[2].tracker_ids[len(before):], 11)


@pytest.mark.parametrize("entering, tolerance_m, taken_over", [
    ("same", 0.045, True),     # the first performer back under a new id: its filter goes on
    ("smaller", 0.045, False),  # another, smaller person where the first was heading: a new one
    ("smaller", 0.1, True),     # ... whom bones as loose as 10 cm RMS would have merged
])
def test_a_different_person_entering_where_one_left_is_not_merged(two_sizes, entering, tolerance_m, taken_over):
    a, _, small, pelvis = two_sizes
    # The first performer is seen for 2 s and lost for 3 frames; a new id enters with its root
    # where the first's was: the first performer itself, or the smaller person placed there.
    enters = {"same": a[63:], "smaller": small[:len(a) - 63] + a[62, pelvis]}[entering]
    frames = [[(1, a[k], None)] for k in range(60)] + [[], [], []] + [[(5, p, None)] for p in enters]
    times = np.arange(len(frames)) * PERIOD_S
    multi = kinfilter.MultiFilter("kinect_v2", takeover_bone_tolerance_m=tolerance_m)
    got = {}
    for k, bodies in enumerate(frames):
        collect(got, multi.update(bodies, times[k]))
    assert multi.ids == ((1,) if taken_over else (1, 5))  # an untaken lost body waits out retire_after_s
    collect(got, multi.flush())
    entered = range(63, len(frames))
    if taken_over:
        assert sorted(got) == [1]
        assert_same(got[1], alone(list(a[:60]) + list(enters), [None] * len(times[:60]) + [None] * len(entered),
                                  np.concatenate([times[:60], times[entered.start:]])))
    else:
        assert sorted(got) == [1, 5]
        assert_same(got[1], alone(a[:60], [None] * 60, times[:60]))
        assert_same(got[5], alone(enters, [None] * len(entered), times[entered.start:]))
    batch = kinfilter.MultiFilter("kinect_v2", takeover_bone_tolerance_m=tolerance_m).filter_sequence(frames, times)
    assert sorted(batch) == sorted(got)
    for key in got:
        assert_same(poses_of(batch[key]), got[key])


@pytest.mark.parametrize("bodies, message", [
    ([(2, "P", None), (2, "P", None)], r"bodies\[1\]: body id 2 appears twice"),
    ([(2, "P", None), (1, "SHORT", None)], r"bodies\[1\].positions: expected shape \(25, 3\), got \(24, 3\)"),
    ([(2, "P", None), (1, "P", "BAD")], r"bodies\[1\].confidence\[3\] \(Head\) = 1.5, expected a value in \[0, 1\]"),
    ([(1, "P", None), (2, "MM", None)], r"bodies\[1\].positions: the first frame's limb bones measure"),
    ([(2, "P", None), (1, "P")], r"bodies\[1\]: expected a tuple \(body_id, positions, confidence\)"),
    ([(-1, "P", None)], r"bodies\[0\]: expected a body id, an int >= 0, got -1"),
    ([(2, "TEXT", None)], r"bodies\[0\].positions: expected a real numeric array"),
])
def test_a_rejected_frame_names_the_argument_and_changes_nothing(people, bodies, message):
    a, _, _ = people
    bad_confidence = np.ones(25)
    bad_confidence[3] = 1.5
    stand_in = {"P": a[1], "SHORT": a[1][:24], "BAD": bad_confidence, "TEXT": np.full((25, 3), "x"), "MM": a[1] * 1000}
    bodies = [tuple(stand_in.get(v, v) if isinstance(v, str) else v for v in body) for body in bodies]
    multi = kinfilter.MultiFilter("kinect_v2")
    multi.update([(1, a[0], None)], 0.0)
    with pytest.raises(ValueError, match=message):
        multi.update(bodies, PERIOD_S)
    assert multi.ids == (1,)
    # Body 1's filter saw only frame 0: frames 1 and 2 release the first pose, as for a Filter alone.
    assert multi.update([(1, a[1], None)], PERIOD_S) == {}
    assert_same(multi.update([(1, a[2], None)], 2 * PERIOD_S)[1],
                alone(a[:3], [None] * 3, np.arange(3) * PERIOD_S, flushed=False))


def test_time_must_advance_and_settings_are_checked_by_name(people):
    a, _, _ = people
    multi = kinfilter.MultiFilter("kinect_v2")
    multi.update([(1, a[0], None)], 1.0)
    with pytest.raises(ValueError, match=r"t_s = 1, expected a time after the previous frame's 1 s"):
        multi.update([(1, a[1], None)], 1.0)
    with pytest.raises(ValueError, match="t_s: expected a number of seconds"):
        multi.update([(1, a[1], None)], None)
    # A body as a list serves as well as a tuple; the spline's delay still fills.
    assert multi.update([[1, a[1], None]], 2.0) == {}
    assert list(multi.update([[1, a[2], None]], 3.0)) == [1]
    with pytest.raises(ValueError, match=r"retire_after_s = 0, expected seconds in \(0, 3600\]"):
        kinfilter.MultiFilter("kinect_v2", retire_after_s=0.0)
    with pytest.raises(ValueError, match="profile"):
        kinfilter.MultiFilter("no_such_tracker")
    # An output rate is for filter_sequence; update refuses it before any body is taken in.
    resampled = kinfilter.MultiFilter("kinect_v2", {"output_rate_hz": 60.0})
    with pytest.raises(ValueError, match="config.output_rate_hz = 60.0: a requested output rate applies to filter_sequence"):
        resampled.update([(1, a[0], None)], 0.0)
    assert resampled.ids == ()
    assert len(resampled.filter_sequence([[(1, a[k], None)] for k in range(30)], np.arange(30) * PERIOD_S)[1].timestamps_s) == 59


def test_the_cores_multi_filter_takes_the_same_bodies_and_names_bad_ones(people):
    """kinfilter._core.MultiFilter (fixed lengths, for embedders) through its binding: poses by
    id, each as a PoseFilter of its own gives them."""
    from kinfilter import _core

    a, b, _ = people
    profile = _core.profile("kinect_v2")
    model = _core.BodyModel.from_height(1.75)
    multi = _core.MultiFilter(profile, model, _core.FilterConfig(),
                              multi_config=_core.MultiFilterConfig(retire_after_s=1.0))
    alone = {1: _core.PoseFilter(profile, model, _core.FilterConfig()),
             2: _core.PoseFilter(profile, model, _core.FilterConfig())}
    frames = []
    for k in range(10):
        bodies = [(2, b[k], None), (1, a[k], np.ones(25))]
        got = multi.update(bodies, k * PERIOD_S)
        frames.append(bodies)
        for body_id, positions in ((1, a[k]), (2, b[k])):
            want = alone[body_id].update(positions, None, k * PERIOD_S)
            assert (body_id in got) == bool(want)
            if want:
                np.testing.assert_array_equal(got[body_id][0].positions_m, want[0].positions_m)
    assert multi.ids == [1, 2] and len(multi) == 2
    rest = multi.flush()
    assert len(multi) == 0 and sorted(rest) == [1, 2] and len(rest[1]) == 2  # the cubic spline's 2 frames
    batch = multi.filter_sequence(frames, np.arange(10) * PERIOD_S)
    assert batch[1]["positions_m"].shape == (10, 25, 3)
    np.testing.assert_array_equal(batch[1]["positions_m"][-1], rest[1][-1].positions_m)
    with pytest.raises(ValueError, match=r"bodies\[0\].positions: expected shape \(25, 3\), got \(3,\)"):
        multi.update([(1, np.zeros(3), None)], 1.0)
    with pytest.raises(ValueError, match=r"bodies\[0\]: expected a body id, an int >= 0, got True"):
        multi.update([(True, a[0], None)], 1.0)
    with pytest.raises(ValueError, match=r"frames\[1\]: bodies\[0\].positions: expected shape \(25, 3\)"):
        multi.filter_sequence([[(1, a[0], None)], [(1, np.zeros(3), None)]], [0.0, 1.0])


def test_filter_sequence_names_a_bad_frame_or_time_and_leaves_the_stream_alone(people):
    a, _, _ = people
    multi = kinfilter.MultiFilter("kinect_v2")
    multi.update([(1, a[0], None)], 0.0)
    good = [[(1, a[k], None)] for k in range(3)]
    for frames, timestamps, message in [
        (good[:2] + [[(1, a[2], None), (1, a[2], None)]], [0.0, 0.1, 0.2],
         r"frames\[2\]: bodies\[1\]: body id 1 appears twice"),
        (good[:1] + [[(1, a[1][:24], None)]], [0.0, 0.1],
         r"frames\[1\]: bodies\[0\].positions: expected shape \(25, 3\)"),
        ([good[0], "x"], [0.0, 0.1], r"frames\[1\]: bodies: expected a sequence"),
        (good, [0.0, 0.1, 0.1], r"timestamps\[2\] = 0.1, expected a finite time in seconds after timestamps\[1\]"),
        (good, [0.0, 0.1], r"timestamps: expected shape \(3,\), one per frame, got \(2,\)"),
        (good, [[0.0, 0.1, 0.2]], r"timestamps: expected shape \(3,\), got \(1, 3\)"),
        ("frames", [0.0], "frames: expected a sequence of frames of bodies"),
    ]:
        with pytest.raises(ValueError, match=message):
            multi.filter_sequence(frames, timestamps)
    # The stream in progress is kept apart: its body's second frame is still its second.
    assert multi.filter_sequence(good, [0.0, 0.1, 0.2])[1].positions_m.shape == (3, 25, 3)
    assert multi.update([(1, a[1], None)], PERIOD_S) == {}
    assert multi.ids == (1,)
