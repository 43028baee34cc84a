"""The README's C++ lines as a user runs them: the library installed under a prefix of their own,
the four embedding examples built against it through CMAKE_PREFIX_PATH and run
(examples/cpp/embed/build_and_run.sh, which holds the README's lines)."""

import os
import shutil
import subprocess
import sys

from conftest import REPO

SCRIPT = REPO / "examples" / "cpp" / "embed" / "build_and_run.sh"


def _readme_cpp_lines() -> list:
    section = (REPO / "README.md").read_text().split("## Using it from C++ (no Python)", 1)[1]
    return section.split("```sh\n", 1)[1].split("```", 1)[0].strip().splitlines()


def test_the_script_holds_the_readmes_lines():
    lines = _readme_cpp_lines()
    assert lines[0] == "prefix=$HOME/.local build=build/release"
    script = SCRIPT.read_text().splitlines()
    assert "prefix=${1:-$HOME/.local} build=${2:-build/release}" in script
    for line in lines[1:]:
        assert line in script, line


def test_the_library_installs_under_a_users_prefix_and_the_examples_build_and_run_against_it(tmp_path):
    prefix, build = tmp_path / "prefix", tmp_path / "build"
    # The venv's cmake and ninja, as `pip install cmake` gives a user whose Debian cmake is older.
    env = dict(os.environ, PATH=f"{os.path.dirname(sys.executable)}{os.pathsep}{os.environ['PATH']}",
               CMAKE_GENERATOR="Ninja")
    assert shutil.which("cmake", path=env["PATH"]), "cmake is needed: pip install cmake"
    done = subprocess.run(["bash", str(SCRIPT), str(prefix), str(build)], capture_output=True, text=True,
                          timeout=1800, env=env)
    assert done.returncode == 0, done.stdout[-4000:] + done.stderr[-4000:]
    assert len(list(prefix.glob("lib*/**/cmake/kinfilter/kinfilterConfig.cmake"))) == 1
    for expected in ("bone lengths exact", "retired the body that left", "learned bone lengths kept",
                     "capture: "):
        assert expected in done.stdout, expected
