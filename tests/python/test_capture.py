"""Capture through the real OpenNI2 with the project's test driver (tests/drivers), each test in
its own interpreter (see conftest). The driver's frame n, pixel (x, y): depth 500 + x + 40 y + 7 n
mm, colour (4 x, 8 y, n mod 256), timestamp n * 33333 us; FOV 1.0 x 0.75 rad; 32 x 24."""

import math
import re
import subprocess
import sys

import numpy as np
import pytest

import kinfilter
from kinfilter import _core, capture

from conftest import keraal_kinect_path

CAMERA = "kinfilter-test://camera"
WIDTH, HEIGHT = 32, 24
PERIOD_S = 33333e-6


def expected_depth(n: int) -> np.ndarray:
    y, x = np.mgrid[0:HEIGHT, 0:WIDTH]
    return 500 + x + 40 * y + 7 * n


def test_live_frames_carry_the_drivers_known_values(run_capture):
    r = run_capture("""
        with capture.open(CAMERA) as s:
            result["streams"] = [(st.sensor, st.mode.width_px, st.mode.height_px, st.mode.fps_hz,
                                  st.mode.pixel_format, len(st.supported_modes)) for st in s.streams]
            frames = [s.read(5.0) for _ in range(6)]
        result["index"] = [f.index for f in frames]
        result["t_s"] = [f.t_s for f in frames]
        result["unit"] = frames[0].depth_unit_m
        result["depth"] = [f.depth.tolist() for f in frames]
        result["color"] = [None if f.color is None else f.color.tolist() for f in frames]
        result["devices"] = [d.uri for d in capture.devices()]
    """, CAMERA=CAMERA)
    assert r["devices"] == [CAMERA]
    assert r["streams"] == [["depth", 32, 24, 30, "depth_1_mm", 2], ["color", 32, 24, 30, "rgb888", 2]]
    assert r["index"] == list(range(r["index"][0], r["index"][0] + 6))  # consecutive, none lost
    assert r["unit"] == 0.001
    for n, t_s, depth in zip(r["index"], r["t_s"], r["depth"]):
        np.testing.assert_array_equal(depth, expected_depth(n))
        assert t_s == pytest.approx(n * PERIOD_S, abs=1e-9)
    assert np.all(np.diff(r["t_s"]) > 0)
    colors = [np.array(c) for c in r["color"] if c is not None]
    assert colors, "no colour frame came with any of six depth frames"
    for n, c in zip(r["index"], r["color"]):
        if c is None:
            continue
        c = np.array(c)
        y, x = np.mgrid[0:HEIGHT, 0:WIDTH]
        np.testing.assert_array_equal(c[..., 0], 4 * x)
        np.testing.assert_array_equal(c[..., 1], 8 * y)
        # The newest colour frame at the depth frame: the same one or the one before.
        assert n - 1 <= int(c[0, 0, 2]) <= n


def test_record_then_play_back_exactly_the_same_frames(run_capture):
    r = run_capture("""
        path = TMP + "/take.oni"
        with capture.open(CAMERA + "?color=0", record_to=path, frame_limit=FRAMES) as s:
            live = [s.read(5.0) for _ in range(FRAMES)]
        info = capture.info(path)
        with capture.open(path) as p:
            played = list(p)
            stats = p.stats
        result["live_index"] = [f.index for f in live]
        result["info"] = [info.frame_count, info.nominal_duration_s, list(map(list, info.streams))]
        result["played_index"] = [f.index for f in played]
        result["played_t"] = [f.t_s for f in played]
        result["same_depth"] = [bool(np.array_equal(a.depth, b.depth)) for a, b in zip(live, played)]
        result["stats"] = [stats.captured, stats.delivered, stats.dropped, stats.skipped]
        held = capture.record(CAMERA, TMP + "/cli.oni", FRAMES)
        result["record"] = [held, capture.info(TMP + "/cli.oni").frame_count]
    """, CAMERA=CAMERA, FRAMES=12)
    assert r["live_index"] == list(range(1, 13))
    # The streams stop on the limit's frame, and the recorder takes what the device delivered
    # until then: on a loaded machine a frame or two more than the session gave (capture.hpp).
    held = r["info"][0]
    assert 12 <= held <= 14
    assert r["info"] == [held, pytest.approx(held / 30), [["depth", 32, 24, 30, "depth_1_mm", held]]]
    assert r["played_index"] == list(range(1, held + 1))
    assert r["same_depth"] == [True] * 12  # the session's frames are the file's first
    assert np.all(np.diff(r["played_t"]) > 0)
    assert r["stats"] == [held, held, 0, 0]
    assert 12 <= r["record"][0] <= 14 and r["record"][0] == r["record"][1]


def test_every_open_of_a_recording_plays_it_from_its_first_frame(run_capture):
    r = run_capture("""
        path = TMP + "/take.oni"
        capture.record(CAMERA, path, FRAMES, color=False)
        def first_frames(times, **options):
            firsts = []
            for _ in range(times):
                # The session of the round before is still bound to s while the next opens.
                with capture.open(path, **options) as s:
                    firsts.append(s.read(5.0).index)
            return firsts
        result["before_end"] = first_frames(3)
        result["recorded"] = capture.info(path).frame_count
        with capture.open(path) as s:
            result["whole"] = [f.index for f in s]
        result["after_end"] = first_frames(3)
        # NiTE2's tracker runs on each session's device and is shut down before it closes.
        result["tracked"] = first_frames(2, skeletons=capture.nite_skeletons(NITE))
    """, CAMERA=CAMERA, FRAMES=12)
    assert r["before_end"] == [1, 1, 1]
    # Every frame the file holds, once (the recorder's own count is the subject of
    # test_record_then_play_back_exactly_the_same_frames).
    assert r["whole"] == list(range(1, r["recorded"] + 1))
    assert r["after_end"] == [1, 1, 1]
    # With NiTE2 the player starts at frame 1 too, but on a loaded machine the capture thread,
    # busy with the tracker, can miss the first frames: OpenNI2 keeps only a stream's newest
    # frame (`CaptureStats.skipped`). A session that resumed an old player would start where
    # that one had got to.
    assert all(1 <= first <= 3 for first in r["tracked"]), r["tracked"]


def test_a_folder_is_a_capture_error_saying_so(run_capture, tmp_path):
    r = run_capture("""
        import os
        def error(call):
            try:
                call()
            except capture.CaptureError as e:
                return str(e)
            except Exception as e:
                return f"{type(e).__name__}: {e}"
            return "no error"
        os.mkdir(TMP + "/folder.oni")
        result["open"] = error(lambda: capture.open(TMP))
        result["open_oni"] = error(lambda: capture.open(TMP + "/folder.oni"))
        result["info"] = error(lambda: capture.info(TMP))
    """)
    for key in ("open", "info"):
        assert r[key] == f"{tmp_path} is a folder; expected a .oni recording or a device URI"
    assert r["open_oni"] == f"{tmp_path}/folder.oni is a folder; expected a .oni recording or a device URI"


def test_a_supported_depth_mode_can_be_chosen_and_others_are_refused(run_capture):
    r = run_capture("""
        with capture.open(CAMERA, color=False, depth_mode_px=(64, 48)) as s:
            frame = s.read(5.0)
            result["mode"] = [s.streams[0].mode.width_px, s.streams[0].mode.height_px]
            result["shape"] = list(frame.depth.shape)
            result["corner"] = int(frame.depth[47, 63]) - 7 * frame.index
        try:
            capture.open(CAMERA, depth_mode_px=(640, 480))
        except capture.CaptureError as e:
            result["refused"] = str(e)
    """, CAMERA=CAMERA)
    assert r["mode"] == [64, 48]
    assert r["shape"] == [48, 64]
    assert r["corner"] == 500 + 63 + 40 * 47
    assert r["refused"] == f"the depth stream of {CAMERA} has no 640x480 mode; it has 32x24, 64x48"


def test_a_mirroring_device_is_turned_to_plain_images_or_refused(run_capture):
    # A mirrored image would give the filter a mirror-image body; the driver's mirror=1 streams
    # stop mirroring when asked, its mirror=2 streams will not.
    r = run_capture("""
        with capture.open(CAMERA + "?mirror=1&frames=3") as s:
            result["read"] = [s.read(5.0).index for _ in range(3)]
        try:
            capture.open(CAMERA + "?mirror=2&color=0")
        except capture.CaptureError as e:
            result["refused"] = str(e)
    """, CAMERA=CAMERA)
    assert r["read"] == [1, 2, 3]
    assert r["refused"] == (f"the depth stream of {CAMERA}?mirror=2&color=0 mirrors its images and will not "
                            "stop: a mirrored image gives a mirror-image body, which the filter's model would fit "
                            "wrongly; record or capture with mirroring off")


def test_world_coordinates_of_known_pixels_match_openni2s_converter(run_capture):
    pixels = [(0, 0), (16, 12), (31, 23), (5, 20)]
    r = run_capture("""
        with capture.open(CAMERA, color=False, start=False) as s:
            fov = (s.streams[0].horizontal_fov_rad, s.streams[0].vertical_fov_rad)
            result["world"] = [list(s.depth_to_world(x, y, 1.5)) for x, y in PIXELS]
            result["back"] = [list(s.world_to_depth(s.depth_to_world(x, y, 1.5))) for x, y in PIXELS]
        result["fov"] = fov
    """, CAMERA=CAMERA, PIXELS=pixels)
    assert r["fov"] == pytest.approx([1.0, 0.75])
    # OpenNI2's converter is a pinhole over the stream's field of view:
    # x = (u / W - 1/2) z 2 tan(hfov / 2), y = (1/2 - v / H) z 2 tan(vfov / 2).
    for (u, v), world in zip(pixels, r["world"]):
        z = 1.5
        expected = [(u / WIDTH - 0.5) * z * 2 * math.tan(0.5), (0.5 - v / HEIGHT) * z * 2 * math.tan(0.375), z]
        # float32 inside OpenNI2: 1e-6 m is about 8 ulp at 1.5 m.
        assert world == pytest.approx(expected, abs=1e-6)
    for (u, v), back in zip(pixels, r["back"]):
        assert back == pytest.approx([u, v, 1.5], abs=1e-4)  # float32 round trip, 1e-4 px


def test_depth_images_for_the_filter_carry_openni2s_own_camera_model(run_capture):
    pixels = [(0, 0), (16, 12), (31, 23), (5.5, 20.25)]
    r = run_capture("""
        with capture.open(CAMERA, color=False) as s:
            k = s.depth_intrinsics
            frame = s.read(5.0)
            depth = s.depth_image(frame)
            result["openni2"] = [list(s.depth_to_world(u, v, 1.5)) for u, v in PIXELS]
            result["openni2_back"] = [list(s.world_to_depth(s.depth_to_world(u, v, 1.5))) for u, v in PIXELS]
        result["ours"] = [list(k.depth_to_world(u, v, 1.5)) for u, v in PIXELS]
        result["ours_back"] = [list(k.world_to_depth(s.depth_to_world(u, v, 1.5))) for u, v in PIXELS]
        result["size"] = [k.width_px, k.height_px]
        result["same_pixels"] = bool(np.array_equal(depth.depth_mm, frame.depth))
        result["kind"] = type(depth).__name__
        with capture.open(CAMERA, start=False) as s:
            try:
                kinfilter._core.depth_intrinsics(s.streams[1])
            except capture.CaptureError as e:
                result["colour"] = str(e)
    """, CAMERA=CAMERA, PIXELS=pixels)
    assert r["size"] == [WIDTH, HEIGHT]
    # OpenNI2 converts in float32 millimetres: 1e-6 m at 1.5 m, 1e-4 px.
    np.testing.assert_allclose(r["ours"], r["openni2"], atol=1e-6)
    np.testing.assert_allclose(r["ours_back"], r["openni2_back"], atol=1e-4)
    assert r["same_pixels"] and r["kind"] == "DepthImage"
    assert r["colour"] == "depth_intrinsics: expected a depth stream, got the color stream"


def test_a_blocked_read_lets_python_threads_run_and_stop_ends_it(run_capture):
    r = run_capture("""
        import threading
        s = capture.open(CAMERA + "?frames=0", color=False)  # a device that never sends a frame
        waiting = threading.Event()
        def stop_it():
            waiting.wait(30.0)
            s.stop()  # needs the GIL while the main thread is blocked in read()
        helper = threading.Thread(target=stop_it)
        helper.start()
        waiting.set()
        try:
            s.read(60.0)
            result["read"] = "a frame"
        except capture.CaptureError as e:
            result["read"] = str(e)
        helper.join()
        result["running"] = s.running
    """, CAMERA=CAMERA)
    # Had read() held the GIL, the helper could not stop the session and read would time out.
    assert r["read"].endswith("all 0 frames have been read")
    assert r["running"] is False


def test_failures_are_capture_errors_with_the_reason(run_capture):
    r = run_capture("""
        def error(call):
            try:
                call()
            except capture.CaptureError as e:
                return str(e)
            return "no error"
        open(TMP + "/random.oni", "wb").write(bytes(range(256)) * 40)
        result["no_device"] = error(lambda: capture.open("nosuch://device"))
        result["missing"] = error(lambda: capture.open(TMP + "/missing.oni"))
        result["corrupt"] = error(lambda: capture.open(TMP + "/random.oni"))
        result["info_corrupt"] = error(lambda: capture.info(TMP + "/random.oni"))
        result["held"] = capture.record(CAMERA, TMP + "/short.oni", 3)
        with capture.open(TMP + "/short.oni") as s:
            result["frames"] = len(list(s))
            result["eof"] = error(lambda: s.read(1.0))
        with capture.open(CAMERA + "?frames=2", color=False) as s:
            s.read(5.0), s.read(5.0)
            result["timeout"] = error(lambda: s.read(0.3))
        result["not_started"] = error(lambda: capture.open(CAMERA, start=False).read(0.1))
        result["nite_missing"] = error(lambda: capture.nite_skeletons(TMP + "/none/libNiTE2.so"))
    """, CAMERA=CAMERA)
    assert r["no_device"].startswith("no OpenNI2 device at nosuch://device")
    assert "missing.oni cannot be opened: No such file or directory" in r["missing"]
    assert "random.oni is not a readable .oni file" in r["corrupt"]
    assert "random.oni is not a readable .oni file" in r["info_corrupt"]
    assert r["frames"] == r["held"] >= 3
    assert r["eof"].startswith("end of ") and r["eof"].endswith(f"short.oni: all {r['held']} frames have been read")
    assert r["timeout"] == f"no frame from {CAMERA}?frames=2 within 0.3 s"
    assert "has not been started" in r["not_started"]
    assert r["nite_missing"].startswith("NiTE2 is not installed: cannot load")
    assert "not shipped with kinfilter" in r["nite_missing"]


def test_a_truncated_recording_is_refused_at_open_unless_only_its_end_record_is_cut(run_capture):
    r = run_capture("""
        y, x = np.mgrid[0:24, 0:32]
        expected = lambda n: 500 + x + 40 * y + 7 * n
        result["held"] = capture.record(CAMERA, TMP + "/whole.oni", 40, color=False)
        data = open(TMP + "/whole.oni", "rb").read()
        # Every record of an .oni file starts with b"NIR\\0"; the recorder ends the file with the
        # frames, a seek table over them, an end record (a bare 28-byte record header), then zeros
        # to the file's end.
        end_record = data.rfind(b"NIR\\0")
        result["after_end_record"] = set(data[end_record + 28:]) == {0}
        result["outcomes"] = []
        for keep in (int(0.05 * len(data)), int(0.3 * len(data)), end_record - 1, end_record,
                     int(0.95 * len(data))):
            path = TMP + f"/cut{keep}.oni"
            open(path, "wb").write(data[:keep])
            try:
                with capture.open(path) as s:
                    frames = list(s)
                    claimed = s.streams[0].frame_count
                good = all(np.array_equal(f.depth, expected(f.index)) for f in frames)
                result["outcomes"].append(["read", len(frames), claimed, good])
            except capture.CaptureError as e:
                result["outcomes"].append(["error", str(e)])
    """, CAMERA=CAMERA)
    assert r["after_end_record"] is True
    # OpenNI2's player reads the seek table when it opens a file: a cut into the frames (at 5 %
    # and 30 % of the file) or into the table itself (its last byte gone) is refused at open;
    # without the end record and the zeros after it every frame is still read, whole.
    for outcome in r["outcomes"][:3]:
        assert outcome[0] == "error", outcome
        assert outcome[1].startswith("recording ") and "is not a readable .oni file" in outcome[1]
    assert r["outcomes"][3:] == [["read", r["held"], r["held"], True]] * 2


def test_exit_with_open_sessions_is_clean(run_capture):
    r = run_capture("""
        live = capture.open(CAMERA)
        live.read(5.0)
        rec = capture.open(CAMERA + "?color=0", record_to=TMP + "/left_open.oni")
        rec.read(5.0)
        result["running"] = live.running and rec.running
    """, CAMERA=CAMERA)
    assert r["running"] is True


def nite_double_skeletons(depth_mm: float) -> dict:
    """The NiTE2 double's two users (tests/drivers/test_nite.cpp) in the tracker frame of a depth
    frame whose pixel (0, 0) holds depth_mm: user id -> (positions_m (15, 3), confidence (15,))."""
    j = np.arange(15)
    one = np.stack([100.0 * j, 50.0 * j, np.full(15, depth_mm)], axis=1) * 1e-3
    two = np.stack([-80.0 * j, 20.0 + 30.0 * j, np.full(15, depth_mm + 500.0)], axis=1) * 1e-3
    return {1: (one, np.where(j == 7, 0.5, 1.0)), 2: (two, np.where(j == 4, 0.0, 1.0))}


def test_nite2_tracks_the_sessions_own_device_and_pairs_its_frames_by_index(run_capture):
    r = run_capture("""
        source = capture.nite_skeletons(NITE)
        result["profile"] = source.profile.name
        def take(session, count):
            frames = [session.read(5.0) for _ in range(count)]
            return [[f.index, int(f.depth[0, 0]),
                     [[k.user_id, k.positions_m.tolist(), k.confidence.tolist()] for k in f.skeletons]]
                    for f in frames]
        # Not the default device (kinfilter-test://camera, whose depth starts at 500 mm).
        with capture.open(CAMERA + "?color=0&base_mm=900", skeletons=source) as s:
            result["live"] = take(s, 8)
        capture.record(CAMERA + "?base_mm=1300", TMP + "/take.oni", 10, color=False)
        with capture.open(TMP + "/take.oni", skeletons=source) as s:  # the same source, again
            result["file"] = take(s, 9)
        f = kinfilter.Filter(source.profile.name)
        tracked = [k for _, _, users in result["live"] for k in users if k[0] == 1]
        poses = [f.update(np.array(p), np.array(c)) for _, p, c in tracked]
        result["tracked"] = len(tracked)
        result["poses"] = sum(p is not None for p in poses)
    """, CAMERA=CAMERA)
    assert r["profile"] == "openni"
    for frames, base_mm in ((r["live"], 900), (r["file"], 1300)):
        assert [d for _, d, _ in frames] == [base_mm + 7 * n for n, _, _ in frames]  # that device's
        # Tracking is asked for on the first tracker frame read, so frame 1 has nobody tracked;
        # the double makes no tracker frame for frames 3, 6, ...: theirs is not the next one's.
        untracked = [users for n, _, users in frames if n == 1 or n % 3 == 0]
        assert len(untracked) >= 3 and all(users == [] for users in untracked)
        with_skeletons = [(d, users) for n, d, users in frames if users]
        # Each depth frame waits at most 0.1 s for its tracker frame, which the double makes as the
        # frame comes: only a capture thread stalled that long would leave a frame without.
        assert len(with_skeletons) >= 3
        for depth_mm, users in with_skeletons:
            # Paired by frame index: the skeletons of this depth frame, not the newest ones.
            expected = nite_double_skeletons(depth_mm)
            assert [u for u, _, _ in users] == [1, 2]
            for user_id, positions, confidence in users:
                np.testing.assert_allclose(positions, expected[user_id][0], atol=1e-9)
                assert confidence == expected[user_id][1].tolist()
    assert r["poses"] == r["tracked"] - 2  # the filter takes them, two frames behind (cubic)


def test_pipeline_capture_thread_and_filter_lose_nothing_below_the_queue_bound(run_capture):
    rows = np.loadtxt(keraal_kinect_path("CTK")).reshape(-1, 25, 7)[:, :, :3]
    r = run_capture("""
        # Below the bound: three times the bound's frames at 30 fps, the consumer filtering each as
        # it comes. A frame is dropped only once the consumer is BOUND frames (over a second)
        # behind; the filter takes well under a millisecond a frame, so it never is, even on a
        # loaded machine. A consumer that did not read during capture would lose 2 BOUND frames.
        source = capture.keraal_skeletons(SKELETONS)
        f = kinfilter.Filter("kinect_v2")
        poses, skeletons, index, t_s = [], [], [], []
        with capture.open(CAMERA + "?color=0", frame_limit=3 * BOUND, queue_capacity=BOUND,
                          skeletons=source) as s:
            for frame in s:
                k = frame.skeletons[0]
                skeletons.append(k.positions_m.tolist())
                index.append(frame.index)
                t_s.append(frame.t_s)
                pose = f.update(k.positions_m, k.confidence, t_s=frame.t_s)
                if pose is not None:
                    poses.append(pose.t_s)
            below = s.stats
        result["below"] = [below.captured, below.delivered, below.dropped]
        result["index"] = index
        result["t_s"] = t_s
        result["skeletons"] = skeletons
        result["poses"] = poses
        # Above it: nobody reads until BOUND + EXTRA frames were captured; the oldest EXTRA go.
        source = capture.keraal_skeletons(SKELETONS)
        total = BOUND + EXTRA
        with capture.open(CAMERA + f"?color=0&frames={total}", frame_limit=total, queue_capacity=BOUND,
                          skeletons=source) as s:
            result["waited"] = s.wait_captured(total, 30.0)
            kept = list(s)
            above = s.stats
        result["above"] = [above.captured, above.delivered, above.dropped, above.skipped]
        result["kept"] = [fr.index for fr in kept]
        result["kept_rows"] = [fr.skeletons[0].positions_m[0].tolist() for fr in kept]
    """, CAMERA=CAMERA, BOUND=32, EXTRA=5, SKELETONS=str(keraal_kinect_path("CTK")))
    assert r["below"] == [96, 96, 0]
    # A frame the sensor replaced before the capture thread read it (stats.skipped) would leave a
    # gap in the indices; the skeletons still go by index, from the first frame's.
    index = np.array(r["index"])
    assert np.all(np.diff(index) > 0)
    np.testing.assert_array_equal(np.array(r["skeletons"]), rows[index - index[0]])
    assert r["poses"] == pytest.approx(r["t_s"][:94])  # cubic: 2 frames behind
    assert r["waited"] is True
    assert r["above"] == [37, 32, 5, 0]
    assert r["kept"] == list(range(6, 38))
    np.testing.assert_array_equal(np.array(r["kept_rows"]), rows[5:37, 0])


def test_keraal_rows_follow_the_frame_index_across_frames_the_device_skipped(run_capture):
    rows = np.loadtxt(keraal_kinect_path("ELK")).reshape(-1, 25, 7)[:, :, :3]
    r = run_capture("""
        # The driver never delivers frames 4, 8, 12, ...: OpenNI2 counts them as skipped.
        with capture.open(CAMERA + "?color=0&skip_every=4", frame_limit=12,
                          skeletons=capture.keraal_skeletons(SKELETONS)) as s:
            frames = list(s)
            result["skipped"] = s.stats.skipped
        result["index"] = [f.index for f in frames]
        result["skeletons"] = [f.skeletons[0].positions_m.tolist() for f in frames]
    """, CAMERA=CAMERA, SKELETONS=str(keraal_kinect_path("ELK")))
    index = np.array(r["index"])
    assert len(index) == 12 and not np.any(index % 4 == 0)
    assert r["skipped"] == index[-1] - index[0] + 1 - 12 >= 3
    # Row k with the frame of index (first index) + k: by call count, frame 5 would get row 3.
    np.testing.assert_array_equal(np.array(r["skeletons"]), rows[index - index[0]])


def test_options_and_skeleton_files_are_checked_before_any_device_opens(tmp_path):
    with pytest.raises(ValueError, match="queue_capacity: expected at least 1, got 0"):
        _core.CaptureOptions(queue_capacity=0)
    with pytest.raises(ValueError, match=r"playback_speed: expected > 0 .*got -1"):
        _core.CaptureOptions(playback_speed=-1.0)
    with pytest.raises(ValueError, match="frame_limit: expected >= 0"):
        _core.CaptureOptions(frame_limit=-2)
    with pytest.raises(ValueError, match="depth_width_px, depth_height_px: expected both 0 .* got 64 x 0"):
        _core.CaptureOptions(depth_width_px=64)
    bad = tmp_path / "short_row.txt"
    bad.write_text("1 2 3\n")
    with pytest.raises(ValueError, match=re.escape(f"'{bad}': line 1: expected 175 numbers") + ".*got 3$"):
        capture.keraal_skeletons(bad)
    source = capture.keraal_skeletons(keraal_kinect_path("RTK"))
    assert source.frame_count == len(np.loadtxt(keraal_kinect_path("RTK")))
    assert source.profile.name == "kinect_v2"
    assert issubclass(kinfilter.CaptureError, RuntimeError)


def test_cli_lists_records_and_describes(openni2_sandbox, tmp_path):
    def cli(*args):
        done = subprocess.run([sys.executable, "-m", "kinfilter", "capture", *args,
                               "--openni2", str(openni2_sandbox.library)],
                              capture_output=True, text=True, timeout=120)
        return done.returncode, done.stdout, done.stderr

    code, out, _ = cli("list")
    assert code == 0
    assert f"OpenNI2: {openni2_sandbox.library}" in out
    assert f"{CAMERA}\tkinfilter\ttest device" in out
    take = tmp_path / "take.oni"
    code, out, _ = cli("record", CAMERA, str(take), "--frames", "9")
    held = re.fullmatch(rf"recorded (\d+) depth frames from {CAMERA} to {re.escape(str(take))}\n", out)
    assert code == 0 and held, out
    held = int(held.group(1))  # at least 9: the file's own count (see test_record_then_play_back...)
    assert 9 <= held <= 11
    code, out, _ = cli("info", str(take))
    assert code == 0
    lines = out.splitlines()
    assert lines[:2] == [f"{take}: {held} depth frames, {held / 30:.3f} s at the recorded rate",
                         f"  depth  32x24 @ 30 Hz depth_1_mm, {held} frames"]
    color = re.fullmatch(r"  color  32x24 @ 30 Hz rgb888, (\d+) frames", lines[2])
    assert len(lines) == 3 and color and abs(int(color.group(1)) - held) <= 1, lines
    code, out, err = cli("info", str(tmp_path / "none.oni"))
    assert code == 2 and out == ""
    assert err.startswith("kinfilter: recording ") and "No such file or directory" in err


@pytest.mark.parametrize("args, message", [
    (["record", "", "x.oni", "--frames", "0"],
     "kinfilter capture record: argument --frames: expected at least 1 frame, got 0"),
    (["record", "", "x.oni", "--frames", "many"],
     "kinfilter capture record: argument --frames: expected a whole number of frames, got 'many'"),
    (["record", "", "x.oni", "--frames", "3", "--timeout", "-1"],
     "kinfilter capture record: argument --timeout: expected seconds >= 0, got -1"),
    (["record", "", "x.txt", "--frames", "3"],
     "kinfilter capture record: argument out: expected a file name ending in .oni, got 'x.txt'"),
    (["record", "", "x.oni"], "kinfilter capture record: the following arguments are required: --frames"),
    (["info", "take.txt"],
     "kinfilter capture info: argument file: expected a file name ending in .oni, got 'take.txt'"),
])
def test_cli_argument_errors_are_one_line_naming_the_option(tmp_path, args, message):
    done = subprocess.run([sys.executable, "-m", "kinfilter", "capture", *args], capture_output=True, text=True,
                          timeout=120, cwd=tmp_path)
    assert (done.returncode, done.stdout, done.stderr) == (2, "", message + "\n")
    assert not any(tmp_path.iterdir())  # refused before anything was opened or written
