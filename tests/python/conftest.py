"""Shared fixtures: the real recordings (found through kinfilter.datasets, never copied into the
project) and the OpenNI2 sandbox."""

import json
import os
import shutil
import subprocess
import sys
import textwrap
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from kinfilter import datasets

KERAAL_TRIALS = datasets.KERAAL_TRIALS
# Algorithms 1 and 2 as published: no tests of the observations beyond the tracker's confidence,
# no smoother, Eq. (3)'s lengths without the prior. Tests of the paper's own stages (IK, limits,
# self-collision, the learner) run with these.
ALGORITHM_1 = {"trust_enabled": False, "smoother_span_s": 0.0, "length_prior_weight": 0.0}


def pytest_configure(config):
    """With the recordings' folder given ($KINFILTER_DATA, as the Makefile sets it), no test
    downloads: a recording missing from it is an error, not a fetch."""
    if os.environ.get(datasets.DATA_ENV):
        os.environ[datasets.OFFLINE_ENV] = "1"


def recording_path(name: str) -> Path:
    """A real recording by its registry name, e.g. ``"azure_kinect/azure_positions.csv"``."""
    return datasets.path(name)


def standing_kinect_v2() -> np.ndarray:
    """(25, 3) the standing Kinect v2 pose the C++ tests start from too
    (kinfilter/evaluation/standing_kinect_v2.csv), metres, in the profile's joint order."""
    from kinfilter.evaluation import simulate

    return simulate.standing_pose().positions_m[0]


def keraal_kinect_path(trial: str) -> Path:
    return datasets.keraal("Kinect", trial)


@pytest.fixture(scope="session")
def azure_two_bodies(tmp_path_factory) -> Path:
    """The Azure Kinect recording as an offline-processor JSON of two bodies (derived.py)."""
    import derived

    return derived.azure_offline_processor(tmp_path_factory.mktemp("azure_json"))


@pytest.fixture(scope="session", params=KERAAL_TRIALS)
def keraal_positions(request) -> np.ndarray:
    """(T, 25, 3) Kinect v2 joint positions in metres from one KERAAL trial."""
    import kinfilter

    return kinfilter.read(keraal_kinect_path(request.param)).positions_m


@pytest.fixture(scope="session")
def azure_recording():
    """The Azure Kinect recording: positions (T, 32, 3) m, confidence (T, 32) mapped by the
    profile's levels (NONE 0, LOW 0.5, MEDIUM 1), timestamps (T,) s."""
    import kinfilter

    azure = kinfilter.read(recording_path("azure_kinect/azure_positions.csv"))
    return azure.positions_m, azure.confidence, azure.timestamps_s


@pytest.fixture(scope="session")
def azure_filtered():
    """The Azure Kinect recording and its filtered trajectory (default config)."""
    import kinfilter

    azure = kinfilter.read(recording_path("azure_kinect/azure_positions.csv"))
    trajectory = kinfilter.Filter(azure.profile).filter_sequence(azure.positions_m, azure.confidence, azure.timestamps_s)
    return azure, trajectory


@pytest.fixture(scope="session")
def written(tmp_path_factory, azure_filtered):
    """The filtered Azure Kinect recording written once in every output format: format -> path."""
    import kinfilter

    recording, trajectory = azure_filtered
    folder = tmp_path_factory.mktemp("written")
    return {name: kinfilter.write(folder / f"azure.{name}", trajectory, recording.profile)
            for name in kinfilter.OUTPUT_FORMATS}


# OpenNI2 with the project's test driver ---------------------------------------------------
# No camera is attached here, so capture is tested through the real OpenNI2 with a driver of
# known frames (tests/drivers). OpenNI2 loads its drivers from OpenNI2/Drivers beside the
# libOpenNI2 it was loaded from, so a private folder holds a link to the system's library, the
# test driver and the system's file driver (for .oni playback); the drivers' CMake project
# builds the doubles and assembles that folder, for these tests as for the C++ ones. Which
# libOpenNI2 a process uses is fixed at its first capture call, so each capture test runs in its
# own interpreter: that keeps them independent and shows that the process exits cleanly.

REPO = Path(__file__).resolve().parent.parent.parent
SCRIPT_TIMEOUT_S = 120


@dataclass(frozen=True)
class OpenNI2Sandbox:
    library: Path  # the private libOpenNI2.so.0
    nite: Path  # the NiTE2 test double


def _tool(name: str) -> str:
    found = shutil.which(name, path=os.path.dirname(sys.executable)) or shutil.which(name)
    if found is None:
        pytest.fail(f"{name} is needed to build the capture test drivers")
    return found


@pytest.fixture(scope="session")
def openni2_sandbox(tmp_path_factory) -> OpenNI2Sandbox:
    from kinfilter import _core

    if not _core.built_with_openni2():
        pytest.fail("kinfilter was built without OpenNI2; install libopenni2-dev (make install does)")
    build = tmp_path_factory.mktemp("drivers-build")
    cmake = _tool("cmake")
    configure = [cmake, "-S", str(REPO / "tests" / "drivers"), "-B", str(build), "-DCMAKE_BUILD_TYPE=Release"]
    ninja = shutil.which("ninja", path=os.path.dirname(sys.executable))
    if ninja:
        configure += ["-G", "Ninja", f"-DCMAKE_MAKE_PROGRAM={ninja}"]
    for command in (configure, [cmake, "--build", str(build), "-j", "2"]):
        done = subprocess.run(command, capture_output=True, text=True, timeout=600)
        assert done.returncode == 0, done.stdout + done.stderr
    # The drivers' project assembled the sandbox (tests/drivers/openni2_sandbox.cmake).
    return OpenNI2Sandbox(library=build / "openni2" / "libOpenNI2.so.0", nite=build / "nite" / "libNiTE2.so")


@pytest.fixture
def run_capture(openni2_sandbox, tmp_path):
    """Runs a script body in a fresh interpreter on the sandboxed OpenNI2; the body fills the dict
    ``result``, which comes back decoded. The interpreter must exit with status 0."""

    def run(body: str, **values) -> dict:
        script = tmp_path / "capture_script.py"
        script.write_text(
            "import json, sys\n"
            "import numpy as np\n"
            "import kinfilter\n"
            "from kinfilter import capture\n"
            f"capture.use_openni2({str(openni2_sandbox.library)!r})\n"
            f"NITE = {str(openni2_sandbox.nite)!r}\n"
            f"TMP = {str(tmp_path)!r}\n"
            + "".join(f"{k} = {v!r}\n" for k, v in values.items())
            + "result = {}\n"
            + textwrap.dedent(body)
            + "\nprint(json.dumps(result))\n")
        done = subprocess.run([sys.executable, str(script)], capture_output=True, text=True,
                              timeout=SCRIPT_TIMEOUT_S, cwd=tmp_path)
        assert done.returncode == 0, f"exit status {done.returncode}\n{done.stdout}\n{done.stderr}"
        return json.loads(done.stdout.strip().splitlines()[-1])

    return run
