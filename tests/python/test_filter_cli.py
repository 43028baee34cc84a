"""``kinfilter filter`` as a user runs it: real recordings in, every output format out, batches,
processes, and one-line errors with exit status 2."""

import filecmp
import shutil
import subprocess
import sys

import numpy as np
import pytest

import kinfilter
from kinfilter.cli import main

from conftest import REPO, SCRIPT_TIMEOUT_S, keraal_kinect_path, recording_path

AZURE = recording_path("azure_kinect/azure_positions.csv")
CMU = recording_path("cmu_mocap/scaled_131_01.bvh")


def _kinfilter(*args, cwd=None):
    """The installed command in its own process, as a user runs it."""
    return subprocess.run([sys.executable, "-m", "kinfilter", *map(str, args)], capture_output=True, text=True,
                          timeout=SCRIPT_TIMEOUT_S, cwd=cwd)


@pytest.mark.parametrize("suffix", kinfilter.OUTPUT_FORMATS)
def test_filter_azure_kinect_to_every_format(tmp_path, capsys, suffix):
    out = tmp_path / f"x.{suffix}"
    assert main(["filter", str(AZURE), "--out", str(out)]) == 0
    assert f"-> {out} (1105 frames, azure_kinect)" in capsys.readouterr().out
    recording = kinfilter.read(AZURE)
    expected = kinfilter.Filter("azure_kinect").filter_sequence(recording.positions_m, recording.confidence,
                                                                recording.timestamps_s)
    np.testing.assert_allclose(kinfilter.read(out).positions_m, expected.positions_m, atol=1e-4, rtol=0)
    assert [p.name for p in tmp_path.iterdir()] == [out.name]  # no temporary left beside it


def test_a_file_of_several_bodies_gives_one_output_per_body(tmp_path, capsys, azure_two_bodies):
    """Azure Kinect's offline-processor JSON with two bodies: one file each, the body's own filter."""
    source = azure_two_bodies
    assert kinfilter.formats.body_ids(source) == [1, 2]
    assert main(["filter", str(source), "--out", str(tmp_path / "x.npz")]) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["x.body1.npz", "x.body2.npz"]
    for body in (1, 2):
        recording = kinfilter.read(source, body_id=body)
        expected = kinfilter.Filter("azure_kinect").filter_sequence(recording.positions_m, recording.confidence,
                                                                    recording.timestamps_s)
        np.testing.assert_allclose(kinfilter.read(tmp_path / f"x.body{body}.npz").positions_m, expected.positions_m,
                                   atol=1e-12, rtol=0)
    assert main(["filter", str(source), "--body", "2", "--out", str(tmp_path / "two.npz")]) == 0
    assert (tmp_path / "two.npz").exists() and not (tmp_path / "two.body2.npz").exists()


def test_a_csv_of_several_bodies_goes_through_multi_filter_one_filter_per_run_of_an_id(tmp_path, capsys):
    """An Azure Kinect CSV of two bodies made from the real one: body 1 away for 6.7 s (past
    retire_after_s) and back, body 2 the same person 1.5 m to the side for a while. Body 1's
    output is two filters' runs, one after the other, as kinfilter.MultiFilter retires and
    restarts it; a single Filter over all its frames gives another result."""
    lines = AZURE.read_text().splitlines()
    header = lines[0].split(";")
    x_columns = [i for i, name in enumerate(header) if name.endswith(" (x)")]
    rows = []
    for k, line in enumerate(lines[1:]):
        values = line.split(";")
        if k < 600 or k >= 800:
            rows.append(";".join(values))
        if 100 <= k < 700:
            shifted = [str(float(v) + 1500.0) if i in x_columns else v for i, v in enumerate(values)]
            shifted[1] = "2"
            rows.append(";".join(shifted))
    source = tmp_path / "two.csv"
    source.write_text("\n".join([lines[0]] + rows) + "\n")
    assert kinfilter.formats.body_ids(source) == [1, 2]
    assert main(["filter", str(source), "--out", str(tmp_path / "x.npz")]) == 0
    assert "x.body1.npz (905 frames, azure_kinect); " in capsys.readouterr().out

    def own(recording, frames):
        return kinfilter.Filter("azure_kinect").filter_sequence(
            recording.positions_m[frames], recording.confidence[frames], recording.timestamps_s[frames]).positions_m

    one, two = kinfilter.read(source, body_id=1), kinfilter.read(source, body_id=2)
    runs = np.concatenate([own(one, slice(0, 600)), own(one, slice(600, None))])
    np.testing.assert_allclose(kinfilter.read(tmp_path / "x.body1.npz").positions_m, runs, atol=1e-12, rtol=0)
    assert not np.allclose(own(one, slice(None)), runs, atol=1e-3)  # one Filter across the gap differs
    np.testing.assert_allclose(kinfilter.read(tmp_path / "x.body2.npz").positions_m, own(two, slice(None)),
                               atol=1e-12, rtol=0)


def test_filter_keraal_and_the_cmu_bvh_and_say_the_unit(tmp_path, capsys):
    frames = len(kinfilter.read(keraal_kinect_path("CTK")).timestamps_s)
    assert main(["filter", str(keraal_kinect_path("CTK")), "--out", str(tmp_path / "k.bvh")]) == 0
    assert main(["filter", str(CMU), "--out", str(tmp_path / "walk.trc")]) == 0
    captured = capsys.readouterr()
    assert f"k.bvh ({frames} frames, kinect_v2)" in captured.out
    assert "BVH unit taken as m (1 m) from the skeleton's size" in captured.err and "'cmu' skeleton" in captured.err
    assert kinfilter.read(tmp_path / "walk.trc").positions_m.shape == (995, 25, 3)
    assert main(["filter", str(CMU), "--unit", "m", "--out", str(tmp_path / "given.trc")]) == 0
    assert "unit taken as" not in capsys.readouterr().err
    assert (tmp_path / "given.trc").read_bytes().replace(b"given.trc", b"walk.trc") == (tmp_path / "walk.trc").read_bytes()
    assert main(["filter", str(CMU), "--unit", "0.5", "--out", str(tmp_path / "half.trc")]) == 0
    half = kinfilter.read(tmp_path / "half.trc")
    assert np.median(np.ptp(half.positions_m[..., 1], axis=1)) < 0.6 * np.median(
        np.ptp(kinfilter.read(tmp_path / "walk.trc").positions_m[..., 1], axis=1))  # a smaller walker


def test_config_output_rate_and_format_option(tmp_path, capsys):
    config = tmp_path / "my.toml"
    kinfilter.Config(interpolation="linear").save(config)
    out = tmp_path / "resampled.data"
    assert main(["filter", str(AZURE), "--out", str(out), "--format", "npz", "--config", str(config),
                 "--output-rate", "60"]) == 0
    back = kinfilter.read(out, format="kinfilter_npz")
    np.testing.assert_allclose(np.diff(back.timestamps_s), 1 / 60.0, atol=1e-9)
    recording = kinfilter.read(AZURE)
    expected = kinfilter.Filter("azure_kinect", kinfilter.Config(interpolation="linear", output_rate_hz=60.0))
    np.testing.assert_allclose(back.positions_m, expected.filter_sequence(
        recording.positions_m, recording.confidence, recording.timestamps_s).positions_m, atol=1e-12)


@pytest.fixture
def recordings_folder(tmp_path):
    folder = tmp_path / "recordings"
    folder.mkdir()
    for trial in ("CTK", "ELK", "RTK"):
        shutil.copy(keraal_kinect_path(trial), folder)
    shutil.copy(AZURE, folder)
    shutil.copy(CMU, folder)
    return folder


def test_a_folder_with_two_processes_gives_the_files_one_by_one_gives(recordings_folder, tmp_path, capsys):
    assert main(["filter", str(recordings_folder), "--out", str(tmp_path / "two"), "--format", "trc",
                 "--jobs", "2"]) == 0
    (tmp_path / "one").mkdir()
    for source in sorted(recordings_folder.iterdir()):
        assert main(["filter", str(source), "--out", str(tmp_path / "one" / f"{source.stem}.trc")]) == 0
    names = sorted(p.name for p in (tmp_path / "two").iterdir())
    assert names == sorted(f"{p.stem}.trc" for p in recordings_folder.iterdir())
    match, mismatch, errors = filecmp.cmpfiles(tmp_path / "one", tmp_path / "two", names, shallow=False)
    assert (mismatch, errors) == ([], [])


def test_a_batch_goes_on_past_a_bad_file_and_exits_2(recordings_folder, tmp_path):
    lines = keraal_kinect_path("RTK").read_text().splitlines()
    (recordings_folder / "G3-Kinect-RTK-P1T1-Unknown-C-0.txt").write_text("\n".join(lines[:-1] + [lines[-1][:40]]))
    (recordings_folder / "notes.txt").write_text("recorded on Tuesday\n")
    out = tmp_path / "out"
    result = _kinfilter("filter", recordings_folder, "--out", out, "--format", "c3d", "--jobs", "2")
    assert result.returncode == 2
    assert "Traceback" not in result.stderr
    errors = [line for line in result.stderr.splitlines() if line.startswith("kinfilter: error:")]
    assert len(errors) == 2
    assert (f"G3-Kinect-RTK-P1T1-Unknown-C-0.txt': line {len(lines)}: expected 175 numbers (25 joints x 7), "
            "got 5") in errors[0]
    assert "notes.txt" in errors[1] and "cannot tell the format" in errors[1]
    assert "kinfilter: 2 of 6 recordings failed" in result.stderr
    written = sorted(p.name for p in out.iterdir())
    assert written == ["G3-Kinect-CTK-P1T1-Unknown-C-0.c3d", "G3-Kinect-ELK-P1T1-Unknown-C-0.c3d",
                       "azure_positions.c3d", "scaled_131_01.c3d"]  # nothing half-written for the failures


@pytest.mark.parametrize("args,message", [
    (["filter", str(AZURE), "--out", "x.mp4"], "format: expected one of ['csv'"),
    (["filter", str(AZURE), str(CMU), "--out", "both"], "--format: several recordings go into the folder"),
    (["filter", str(AZURE), "--out", "x.csv", "--config", str(AZURE.parent)], str(AZURE.parent)),
    (["filter", str(AZURE), "--out", "x.csv", "--output-rate", "-3"], "output_rate_hz"),
    (["filter", str(recording_path("keraal/G3-Vicon-CTK-P1T1-Unknown-C-0.txt")), "--out", "x.csv"],
     "fit no profile or named mapping; pass --profile"),
    (["filter", str(AZURE), "--profile", "kinect_v2", "--out", "x.csv"], "--profile kinect_v2: the file says"),
    (["filter", str(CMU), "--unit", "furlong", "--out", "x.csv"], "--unit: expected a unit name"),
    (["filter", str(AZURE), "--body", "3", "--out", "x.csv"], "--body: expected one of the file's bodies [1]"),
    (["filter", "no_such.txt", "--out", "x.csv"], "path: expected an existing file, got nothing at 'no_such.txt'"),
    (["filter", str(AZURE), "--input-format", "bvh", "--out", "x.csv"], "azure_positions.csv': line 1: a BVH file"),
    (["filter", str(keraal_kinect_path("CTK").parent), "--out", "x.csv"], "--format: several recordings go into the folder"),
    (["filter", str(AZURE), "--out", "x.csv", "--jobs", "0"], "--jobs: expected at least 1 process"),
])
def test_errors_are_one_line_with_status_2(tmp_path, args, message):
    result = _kinfilter(*args, cwd=tmp_path)
    assert result.returncode == 2, result.stderr
    assert message in result.stderr
    assert len(result.stderr.strip().splitlines()) <= 2 and "Traceback" not in result.stderr
    assert not (tmp_path / "x.csv").exists()


def test_version():
    result = _kinfilter("--version")
    assert result.returncode == 0 and result.stdout.strip() == f"kinfilter {kinfilter.__version__}"


def _in_a_terminal(args, cwd):
    """Output of the command run in a pseudo-terminal of 120 columns (tqdm draws only in a terminal)."""
    import fcntl
    import os
    import pty
    import struct
    import termios

    pid, fd = pty.fork()
    if pid == 0:  # the child: a terminal of a real width, then the command
        fcntl.ioctl(1, termios.TIOCSWINSZ, struct.pack("HHHH", 40, 120, 0, 0))
        os.chdir(cwd)
        os.execv(sys.executable, [sys.executable, "-m", "kinfilter", *map(str, args)])
    chunks = []
    while True:
        try:
            data = os.read(fd, 65536)
        except OSError:  # the child closed the terminal
            break
        if not data:
            break
        chunks.append(data)
    _, status = os.waitpid(pid, 0)
    return os.waitstatus_to_exitcode(status), b"".join(chunks).decode(errors="replace").replace("\r", "\n")


def test_a_batch_shows_a_progress_bar_in_a_terminal(recordings_folder, tmp_path):
    code, text = _in_a_terminal(["filter", recordings_folder, "--out", tmp_path / "out", "--format", "npz"], tmp_path)
    assert code == 0
    bars = [line for line in text.splitlines() if "%|" in line]
    assert any("0/5" in line for line in bars) and any("100%|" in line and "5/5" in line for line in bars)


def test_the_readme_opens_with_read_filter_write_that_runs(tmp_path):
    readme = (REPO / "README.md").read_text()
    snippet = readme.split("```python\n", 1)[1].split("```", 1)[0]
    assert len([line for line in snippet.splitlines() if line and not line.startswith("import")]) == 3
    shutil.copy(AZURE, tmp_path / "my_recording.csv")
    result = subprocess.run([sys.executable, "-c", snippet], cwd=tmp_path, capture_output=True, text=True,
                            timeout=SCRIPT_TIMEOUT_S)
    assert result.returncode == 0, result.stderr
    assert kinfilter.read(tmp_path / "filtered.bvh").positions_m.shape == (1105, 32, 3)
    command = readme.split("```python\n", 1)[1].split("```sh\n", 1)[1].split("```", 1)[0].strip()
    assert command == "kinfilter filter my_recording.csv --out filtered.bvh"
    result = _kinfilter(*command.split()[1:], cwd=tmp_path)
    assert result.returncode == 0, result.stderr


def test_profile_names_the_layout_of_a_file_that_does_not_say(tmp_path, capsys):
    kinect = tmp_path / "kinect.trc"
    assert main(["filter", str(keraal_kinect_path("CTK")), "--out", str(kinect)]) == 0
    lines = kinect.read_text().splitlines()
    markers = [f"M{k}" for k in range(1, 26)]  # the joints in Kinect v2 order, under other names
    lines[3] = "Frame#\tTime\t" + "\t\t\t".join(markers)
    anonymous = tmp_path / "anonymous.trc"
    anonymous.write_text("\n".join(lines) + "\n")
    assert kinfilter.read(anonymous).profile is None
    assert main(["filter", str(anonymous), "--out", str(tmp_path / "named.npz")]) == 2
    assert "fit no profile or named mapping; pass --profile" in capsys.readouterr().err
    assert main(["filter", str(anonymous), "--profile", "kinect_v2", "--out", str(tmp_path / "named.npz")]) == 0
    named = kinfilter.read(tmp_path / "named.npz")
    assert named.profile == "kinect_v2" and named.positions_m.shape[1] == 25


def test_one_output_into_a_folder_not_there_yet_makes_it(tmp_path, capsys):
    out = tmp_path / "new" / "deeper" / "x.csv"
    assert main(["filter", str(AZURE), "--out", str(out)]) == 0
    assert kinfilter.read(out).positions_m.shape == (1105, 32, 3)


@pytest.mark.parametrize("args,message", [
    (["--out", "."], "--out: '.' is a folder; one recording goes into a file (such as 'azure_positions.csv'), "
                     "several into a folder with --format"),
    (["--profile", "nosuch", "--out", "x.csv"], "--profile: expected one of ['azure_kinect', 'blazepose', "
                                                "'kinect_v2', 'openni'], got 'nosuch'"),
])
def test_argument_errors_name_the_argument_not_the_file(tmp_path, args, message):
    result = _kinfilter("filter", AZURE, *args, cwd=tmp_path)
    assert (result.returncode, result.stderr) == (2, f"kinfilter: error: {message}\n")
    assert not any(tmp_path.iterdir())


def test_a_writer_that_cannot_write_names_the_output(tmp_path):
    """The C3D writer without ezc3d: the output is at fault, not the input."""
    blocked = ("import sys; sys.modules['ezc3d'] = None; from kinfilter.cli import main; "
               f"sys.exit(main(['filter', {str(AZURE)!r}, '--out', 'x.c3d']))")
    result = subprocess.run([sys.executable, "-c", blocked], capture_output=True, text=True, cwd=tmp_path,
                            timeout=SCRIPT_TIMEOUT_S)
    assert result.returncode == 2
    assert result.stderr == "kinfilter: error: 'x.c3d': C3D files need ezc3d: pip install 'kinfilter[c3d]' (or pip install ezc3d)\n"
    assert not any(tmp_path.iterdir())


def test_the_command_line_speaks_in_flags_and_tells_a_batchs_shared_note_once(tmp_path):
    folder = tmp_path / "walks"
    folder.mkdir()
    for name in ("a", "b", "c"):
        shutil.copy(CMU, folder / f"{name}.bvh")
    result = _kinfilter("filter", folder, "--out", tmp_path / "out", "--format", "csv")
    assert result.returncode == 0, result.stderr
    notes = [line for line in result.stderr.splitlines() if line.startswith("kinfilter: note: ")]
    assert notes == [f"kinfilter: note: {folder / 'a.bvh'}: BVH unit taken as m (1 m) from the skeleton's size; "
                     "pass --unit if it is another; joints mapped from the 'cmu' skeleton onto the 'kinect_v2' profile",
                     "kinfilter: note: the same for 2 more recording(s)"]
    several = _kinfilter("view", AZURE, "--body", "3", cwd=tmp_path)
    assert "body_id" not in several.stderr and "--body" in several.stderr, several.stderr


def test_help_reads_as_plain_text():
    top = _kinfilter("--help").stdout
    assert "``" not in top and "kinfilter COMMAND --help" in top
    unit = _kinfilter("filter", "--help").stdout
    assert "or its length in metres such as 0.0254" in " ".join(unit.split())


def test_printed_recordings_poses_and_trajectories_are_one_line_summaries():
    recording = kinfilter.read(AZURE)
    t = recording.timestamps_s
    assert repr(recording) == f"Recording(azure_kinect, 1105 frames x 32 joints, {t[0]:.3f}-{t[-1]:.3f} s)"
    f = kinfilter.Filter(recording.profile)
    poses = [f.update(p, c, t) for p, c, t in zip(recording.positions_m[:4], recording.confidence[:4],
                                                   recording.timestamps_s[:4])]
    assert repr(poses[-1]) == f"Pose(t_s={poses[-1].t_s:.3f}, 32 joints)"
    trajectory = f.flush()
    assert repr(trajectory).startswith(f"Trajectory({len(trajectory.timestamps_s)} poses x 32 joints, ")
