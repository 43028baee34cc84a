"""Every ```python and ```sh block of the README and of the documentation site (docs/**/*.md)
runs, as a user would paste it, so a renamed argument or command breaks the build and not the
user. Each block runs in a folder of its own holding the files its text names as a user's own
(`my_recording.csv`, `recordings/`, `skeletons.txt`, `take.oni`, `my_video.avi`), made from the shared
recordings and the project's OpenNI2 test device, with the package's commands first on PATH and
$KINFILTER_DATA naming the recordings. Where a device is needed, OpenNI2 and NiTE2 are the test
driver and the NiTE2 stand-in of tests/drivers, found on the loader's path as a user's own
installation would be. Blocks a user runs but a test cannot (installing from PyPI, sudo, a live
camera, an interactive viewer) are fenced as ```console, which this module does not run, but
each `kinfilter` command line in them must parse as the command's arguments do; two blocks run
in other tests, and RUN_ELSEWHERE says which (and checks that it does)."""

import os
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import astronaut_video
from conftest import REPO, keraal_kinect_path, recording_path

PAGES = [REPO / "README.md", *sorted((REPO / "docs").rglob("*.md"))]
RUN = ("python", "sh")
_BLOCK = re.compile(r"^```(\w*)[^\n]*\n(.*?)^```", flags=re.S | re.M)

# Blocks that a longer test runs: (page, the block's first line) -> (test file, what it checks).
RUN_ELSEWHERE = {
    ("README.md", "examples/live/without_a_camera.sh"): (
        "test_live.py", "test_the_readmes_steps_for_live_without_a_camera_run_and_mediapipe_keeps_quiet"),
    ("README.md", "prefix=$HOME/.local build=build/release"): (
        "test_cpp_examples.py", "test_the_script_holds_the_readmes_lines"),
}


def blocks():
    """(page relative to the repository, line, language, text) of every fenced block."""
    found = []
    for page in PAGES:
        text = page.read_text(encoding="utf-8")
        for match in _BLOCK.finditer(text):
            line = text[:match.start()].count("\n") + 1
            found.append((str(page.relative_to(REPO)), line, match.group(1), match.group(2)))
    return found


RUNNABLE = [b for b in blocks() if b[2] in RUN and (b[0], b[3].splitlines()[0]) not in RUN_ELSEWHERE]


def _shown_commands():
    """(page, line, arguments) of every `kinfilter` command line in the blocks not run."""
    found = []
    for page, line, language, text in blocks():
        if language != "console":
            continue
        for offset, command in enumerate(text.splitlines()):
            command = command.removeprefix("$ ")
            if command.startswith("kinfilter "):
                found.append((page, line + 1 + offset, shlex.split(command, comments=True)[1:]))
    return found


def test_every_kinfilter_command_shown_but_not_run_parses(monkeypatch):
    from kinfilter.cli import command_line

    shown = _shown_commands()
    assert len(shown) >= 5, shown
    for page, line, arguments in shown:
        monkeypatch.setattr(sys, "stderr", sys.stdout)  # argparse's message, in the failure's output
        try:
            command_line().parse_args(arguments)
        except SystemExit as error:
            pytest.fail(f"{page}:{line}: kinfilter {' '.join(arguments)} does not parse (exit {error.code})")


def test_every_block_is_run_here_elsewhere_or_fenced_as_not_run():
    languages = {language for _, _, language, _ in blocks()}
    # python and sh run; console is shown, not run; cpp, cmake and text are not shell or Python.
    assert languages <= {"python", "sh", "console", "cpp", "cmake", "text"}, languages
    for (page, first), (test_file, test_name) in RUN_ELSEWHERE.items():
        assert any(b[0] == page and b[3].splitlines()[0] == first for b in blocks()), (page, first)
        assert f"def {test_name}(" in (REPO / "tests" / "python" / test_file).read_text(), test_name
    assert len(RUNNABLE) >= 15


@pytest.fixture(scope="session")
def user_files(tmp_path_factory, openni2_sandbox):
    """The files the pages name as a user's own, made once: an Azure Kinect CSV, a folder of the
    three KERAAL Kinect trials, a KERAAL skeleton file, a take recorded from the test device, and
    a video of the same photograph (astronaut_video)."""
    folder = tmp_path_factory.mktemp("user_files")
    shutil.copy(recording_path("azure_kinect/azure_positions.csv"), folder / "my_recording.csv")
    (folder / "recordings").mkdir()
    for trial in ("CTK", "ELK", "RTK"):
        shutil.copy(keraal_kinect_path(trial), folder / "recordings")
    shutil.copy(keraal_kinect_path("CTK"), folder / "skeletons.txt")
    # The take: a person (the photograph examples/live/without_a_camera.sh serves) for 30 frames.
    scene = folder / "scene"
    done = subprocess.run([sys.executable, str(REPO / "tests" / "python" / "astronaut_scene.py"), str(scene)],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    camera = (f"kinfilter-test://astronaut?color_file={scene / 'astronaut.ppm'}"
              f"&depth_file={scene / 'astronaut_depth.pgm'}")
    done = subprocess.run([sys.executable, "-c", "from kinfilter import capture; "
                           f"capture.use_openni2({str(openni2_sandbox.library)!r}); "
                           f"capture.record({camera!r}, {str(folder / 'take.oni')!r}, 30)"],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    astronaut_video.write_video(folder / "my_video.avi", 30)
    return folder


@pytest.fixture(scope="session")
def block_env(openni2_sandbox):
    env = dict(os.environ)
    env["PATH"] = f"{os.path.dirname(sys.executable)}{os.pathsep}{env['PATH']}"
    # The test driver's OpenNI2 and the NiTE2 stand-in where a user's own would be found.
    env["LD_LIBRARY_PATH"] = os.pathsep.join(
        [str(openni2_sandbox.library.parent), str(openni2_sandbox.nite.parent)]
        + ([env["LD_LIBRARY_PATH"]] if env.get("LD_LIBRARY_PATH") else []))
    env["MPLBACKEND"] = "Agg"
    for name in ("DISPLAY", "WAYLAND_DISPLAY"):  # the viewer writes a .rrd instead of opening
        env.pop(name, None)
    return env


@pytest.mark.parametrize("page, line, language, text", RUNNABLE,
                         ids=[f"{page}:{line}" for page, line, _, _ in RUNNABLE])
def test_the_block_runs(page, line, language, text, user_files, block_env, tmp_path):
    for name in ("my_recording.csv", "skeletons.txt", "take.oni", "my_video.avi"):
        shutil.copy(user_files / name, tmp_path / name)
    shutil.copytree(user_files / "recordings", tmp_path / "recordings")
    command = [sys.executable, "-c", text] if language == "python" else ["bash", "-euo", "pipefail", "-c", text]
    done = subprocess.run(command, cwd=tmp_path, capture_output=True, text=True, timeout=600, env=block_env)
    assert done.returncode == 0, f"{page}:{line}\n{text}\n--- stdout\n{done.stdout[-3000:]}\n--- stderr\n{done.stderr[-3000:]}"
