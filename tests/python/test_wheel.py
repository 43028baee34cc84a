"""The packages as users get them: the wheel `make wheel` builds, installed into a fresh venv with
no compiler, run from outside the checkout, with and without OpenNI2 on the machine; and the sdist
`make sdist` makes, built by pip in a fresh venv. The rest of the suite runs the checkout's
editable install, which says nothing about what the wheel carries."""

import json
import os
import re
import shutil
import subprocess
import sys
import tarfile
import textwrap
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from conftest import REPO, recording_path

BVH = "cmu_mocap/scaled_131_01.bvh"
BUNDLED = ("libfcl", "libccd", "liboctomap", "liboctomath")  # FCL and what it links
COMPILERS = ("gcc", "g++", "cc", "c++")
# A recording's kinds of file (in the sdist, CMakeLists.txt and the benchmarks' results are not one).
DATA_SUFFIXES = (".txt", ".csv", ".bvh", ".json", ".npz", ".c3d", ".trc", ".oni")
# The project's own standing pose (the synthetic performer's and the tests' start), which is no recording.
STANDING_POSE = "kinfilter/evaluation/standing_kinect_v2.csv"
OPENNI2_MISSING = re.compile(
    r"OpenNI2 is not available: cannot load libOpenNI2\.so\.0 \(.+\); "
    r"install it \(apt-get install libopenni2-0\) or pass the library's path")


def run(command, timeout_s: float, **options) -> subprocess.CompletedProcess:
    """Runs a step; a failure or a timeout fails the test with the step's output."""
    try:
        done = subprocess.run([str(c) for c in command], capture_output=True, text=True, timeout=timeout_s,
                              **options)
    except subprocess.TimeoutExpired as timeout:
        pytest.fail(f"{' '.join(map(str, command))}: no end after {timeout_s} s\n{timeout.stdout}\n{timeout.stderr}")
    assert done.returncode == 0, (f"{' '.join(map(str, command))}: exit status {done.returncode}\n"
                                  f"{done.stdout}\n{done.stderr}")
    return done


def make(target: str, timeout_s: float) -> None:
    # A make that runs pytest hands its jobserver down in MAKEFLAGS, which this make cannot reach.
    env = {k: v for k, v in os.environ.items() if k not in ("MAKEFLAGS", "MFLAGS", "MAKELEVEL")}
    run(["make", "-C", REPO, target], timeout_s, env=env)


def only(pattern: str) -> Path:
    found = sorted((REPO / "dist").glob(pattern))
    assert len(found) == 1, f"expected one dist/{pattern}, found {[p.name for p in found]}"
    return found[0]


def data_files(sdist_names) -> list:
    return [n for n in sdist_names if n.endswith(DATA_SUFFIXES) and not n.endswith(("/CMakeLists.txt", STANDING_POSE))
            and not re.fullmatch(r"[^/]+/benchmarks/[^/]+\.json", n)]


@dataclass(frozen=True)
class Venv:
    root: Path
    env: dict  # the environment its commands run in
    cwd: Path  # a folder outside the checkout

    @property
    def python(self) -> Path:
        return self.root / "bin" / "python"

    @property
    def site_packages(self) -> Path:
        return self.root / "lib" / f"python{sys.version_info[0]}.{sys.version_info[1]}" / "site-packages"

    def run(self, *command, timeout_s: float = 120) -> subprocess.CompletedProcess:
        return run(command, timeout_s, env=self.env, cwd=self.cwd)


def fresh_venv(folder: Path, path: str) -> Venv:
    """A new venv in ``folder`` whose commands see ``path`` as PATH and nothing of the checkout's
    Python (no PYTHONPATH, no user site)."""
    run([sys.executable, "-m", "venv", folder / "venv"], 120)
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV")}
    env.update(PATH=path, PYTHONNOUSERSITE="1", PIP_DISABLE_PIP_VERSION_CHECK="1")
    cwd = folder / "work"
    cwd.mkdir()
    assert REPO not in cwd.resolve().parents
    return Venv(folder / "venv", env, cwd)


def filter_command(venv: Venv) -> list:
    """`kinfilter filter` of the BVH walk into walk.trc (checked by check_walk)."""
    return [venv.root / "bin" / "kinfilter", "filter", recording_path(BVH), "--out", "walk.trc"]


def check_walk(venv: Venv) -> None:
    """The TRC has a row of finite numbers for each frame of the BVH, each Kinect v2 joint's x, y, z."""
    frames = int(re.search(r"^Frames:\s*(\d+)", recording_path(BVH).read_text(), re.MULTILINE).group(1))
    rows = np.loadtxt(venv.cwd / "walk.trc", skiprows=6)  # the header's five lines and a blank one
    assert rows.shape == (frames, 2 + 3 * 25) and np.isfinite(rows).all()


def filters_the_bvh(venv: Venv) -> None:
    venv.run(*filter_command(venv))
    check_walk(venv)


def imported_from(venv: Venv) -> Path:
    done = venv.run(venv.python, "-c", "import kinfilter; print(kinfilter.__file__)")
    return Path(done.stdout.strip())


@pytest.fixture(scope="module")
def wheel() -> Path:
    # Incremental: make wheel keeps its build folder, so after the first build this is seconds.
    make("wheel", 1800)
    return only("kinfilter-*.whl")


@pytest.fixture(scope="module")
def wheel_venv(wheel, tmp_path_factory) -> Venv:
    """The wheel installed in a fresh venv whose PATH is the venv's bin alone: no compiler, so
    nothing can be built from source on the way (and --only-binary says so to pip too)."""
    folder = tmp_path_factory.mktemp("wheel-venv")
    venv = fresh_venv(folder, str(folder / "venv" / "bin"))
    for compiler in COMPILERS:
        assert shutil.which(compiler, path=venv.env["PATH"]) is None, f"{compiler} is on the venv's PATH"
    venv.run(venv.python, "-m", "pip", "install", "--only-binary", ":all:", wheel, timeout_s=600)
    return venv


def test_the_wheel_is_manylinux_and_carries_only_code_and_the_libraries_outside_the_policy(wheel):
    from elftools.elf.elffile import ELFFile  # auditwheel's own ELF reader

    assert re.fullmatch(r"kinfilter-[0-9.]+-cp\d+-cp\d+-manylinux_2_\d+_x86_64\.whl", wheel.name), wheel.name
    with zipfile.ZipFile(wheel) as archive:
        names = archive.namelist()
        info = next(n for n in names if n.endswith(".dist-info/WHEEL"))
        tags = [line.split(": ", 1)[1] for line in archive.read(info).decode().splitlines() if line.startswith("Tag: ")]
        assert tags and all(re.fullmatch(r"cp\d+-cp\d+-manylinux_2_\d+_x86_64", t) for t in tags), tags
        # The package's code, stubs, py.typed, the registry's hash lists of the recordings it
        # downloads, the module and its libraries, the metadata and licences: no recording (they
        # are not shipped) and nothing of a build.
        allowed = (r"kinfilter/.+\.pyi?", r"kinfilter/py\.typed", r"kinfilter/[a-z_]+\.sha256", re.escape(STANDING_POSE),
                   r"kinfilter/_core\.cpython-[^/]+\.so",
                   r"kinfilter\.libs/lib[^/]+\.so[.0-9]*",
                   r"kinfilter-[^/]+\.dist-info/(METADATA|WHEEL|RECORD|entry_points\.txt|licenses/.+|sboms/.+)")
        others = [n for n in names if not n.endswith("/") and not any(re.fullmatch(a, n) for a in allowed)]
        assert not others, f"the wheel holds files other than the package's code, stubs and licences: {others}"
        libraries = [n for n in names if n.startswith("kinfilter.libs/") and not n.endswith("/")]
        # What auditwheel copied: FCL's libraries; OpenNI2 is loaded at run time, never linked.
        assert sorted(re.match(r"kinfilter\.libs/(lib[a-z]+)-", n).group(1) for n in libraries) == sorted(BUNDLED), \
            libraries
        for name in (n for n in names if re.search(r"\.so[.0-9]*$", n)):
            with archive.open(name) as member:
                elf = ELFFile(member)
                sections = [s.name for s in elf.iter_sections()]
                needed = [t.needed for s in elf.iter_sections() if s.name == ".dynamic"
                          for t in s.iter_tags() if t.entry.d_tag == "DT_NEEDED"]
            assert not [s for s in sections if s == ".symtab" or s.startswith(".debug")], f"{name} is not stripped"
            assert not [n for n in needed if "OpenNI2" in n], f"{name} links OpenNI2: {needed}"


def test_the_installed_wheel_runs_from_outside_the_checkout_with_its_own_libraries(wheel_venv):
    package = imported_from(wheel_venv)
    assert wheel_venv.site_packages / "kinfilter" / "__init__.py" == package
    core = list(package.parent.glob("_core*.so"))
    assert len(core) == 1, core
    ldd = run(["ldd", core[0]], 60).stdout
    assert "not found" not in ldd, ldd
    for library in BUNDLED:
        resolved = re.search(rf"^\s*{library}-[^ ]* => (\S+)", ldd, re.MULTILINE)
        assert resolved, f"ldd does not list {library}:\n{ldd}"
        assert Path(resolved.group(1)).resolve().parent == (wheel_venv.site_packages / "kinfilter.libs").resolve(), ldd
    filters_the_bvh(wheel_venv)


# Hides libOpenNI2 from the dynamic loader in a mount namespace of its own: an overlay over the
# system's library folder (on a tmpfs, which an overlay takes as upper layer wherever /tmp is)
# whose merged view has the library removed. Then runs the checks and prints their results.
HIDE_OPENNI2 = textwrap.dedent("""
    import ctypes, json, os, subprocess, sys
    mount_tool, library, scratch, python, kinfilter, *filter_command = sys.argv[1:]
    folder = os.path.dirname(library)
    def mount(*args):
        done = subprocess.run([mount_tool, *args], capture_output=True, text=True)
        if done.returncode:
            sys.exit(f"mount {' '.join(args)}: {done.stderr.strip()}")
    mount("-t", "tmpfs", "tmpfs", scratch)
    os.mkdir(scratch + "/upper")
    os.mkdir(scratch + "/work")
    mount("-t", "overlay", "overlay", "-o",
          f"lowerdir={folder},upperdir={scratch}/upper,workdir={scratch}/work", folder)
    for name in os.listdir(folder):
        if name.startswith("libOpenNI2.so"):
            os.remove(os.path.join(folder, name))
    result = {"left": [n for n in os.listdir(folder) if n.startswith("libOpenNI2.so")]}
    try:
        ctypes.CDLL("libOpenNI2.so.0")
        result["loader"] = "loaded"
    except OSError as e:
        result["loader"] = str(e)
    def ran(*command):
        done = subprocess.run(command, capture_output=True, text=True, timeout=120)
        return [done.returncode, done.stdout, done.stderr]
    result["python"] = ran(python, "-c", '''
    import json, kinfilter
    from kinfilter import capture
    def error(call):
        try:
            call()
        except capture.CaptureError as e:
            return str(e)
        return "no error"
    print(json.dumps({"devices": error(capture.devices), "open": error(lambda: capture.open("")),
                      "same_class": capture.CaptureError is kinfilter.CaptureError}))
    ''')
    result["capture_list"] = ran(kinfilter, "capture", "list")
    result["live"] = ran(kinfilter, "live")
    result["filter"] = ran(*filter_command)
    print(json.dumps(result))
""")


def test_without_openni2_the_wheel_filters_and_capture_says_how_to_install_it(wheel_venv, tmp_path):
    listed = run(["dpkg", "-L", "libopenni2-0"], 60).stdout.splitlines()
    library = next((Path(p) for p in listed if p.endswith("/libOpenNI2.so.0")), None)
    assert library is not None and library.is_file(), f"dpkg -L libopenni2-0 lists no libOpenNI2.so.0: {listed}"
    script = tmp_path / "hide_openni2.py"
    script.write_text(HIDE_OPENNI2)
    scratch = tmp_path / "overlay"
    scratch.mkdir()
    bin_folder = wheel_venv.root / "bin"
    (wheel_venv.cwd / "walk.trc").unlink(missing_ok=True)  # another test's
    tools = {name: shutil.which(name) for name in ("unshare", "mount")}
    if None in tools.values():
        pytest.fail(f"hiding libOpenNI2 needs unshare and mount (util-linux, mount): found {tools}")
    try:
        done = subprocess.run([tools["unshare"], "-m", "--propagation", "private", sys.executable, script,
                               tools["mount"], library, scratch, bin_folder / "python", bin_folder / "kinfilter",
                               *filter_command(wheel_venv)],
                              capture_output=True, text=True, timeout=300, env=wheel_venv.env, cwd=wheel_venv.cwd)
    except (OSError, subprocess.TimeoutExpired) as error:
        pytest.fail(f"could not hide libOpenNI2 in a mount namespace (unshare -m, root): {error}")
    if done.returncode:
        pytest.fail(f"could not hide libOpenNI2 in a mount namespace (unshare -m and an overlay, as root): "
                    f"exit status {done.returncode}\n{done.stdout}\n{done.stderr}")
    r = json.loads(done.stdout.strip().splitlines()[-1])
    assert r["left"] == [] and "libOpenNI2.so.0" in r["loader"] and r["loader"] != "loaded", r
    code, out, err = r["python"]
    assert code == 0, f"{out}\n{err}"
    errors = json.loads(out)
    assert errors["same_class"]
    for call in ("devices", "open"):
        assert OPENNI2_MISSING.fullmatch(errors[call]), errors[call]
    for command in ("capture_list", "live"):
        code, out, err = r[command]
        # One line naming the library and how to install it; no traceback.
        assert (code, out) == (2, ""), r[command]
        assert err.startswith("kinfilter: ") and OPENNI2_MISSING.fullmatch(err[len("kinfilter: "):].rstrip("\n")), err
        assert err.count("\n") == 1, err
    # The rest of the package does not need OpenNI2.
    code, out, err = r["filter"]
    assert code == 0, f"{out}\n{err}"
    check_walk(wheel_venv)


def test_the_sdist_holds_the_sources_only_and_pip_builds_it(tmp_path):
    # A full build from source, a few minutes: the one check that the sdist holds everything
    # CMake needs and that pip's isolated build (scikit-build-core and pybind11 from PyPI, the
    # Debian -dev packages) works, which is how anyone without a wheel for their Python gets
    # kinfilter.
    make("sdist", 300)
    sdist = only("kinfilter-*.tar.gz")
    with tarfile.open(sdist) as archive:
        names = archive.getnames()
    top = sdist.name[:-len(".tar.gz")]
    assert all(n == top or n.startswith(top + "/") for n in names), names
    inner = [n[len(top) + 1:] for n in names if n != top]
    for folder in ("build/", ".venv/", "dist/"):
        assert not [n for n in inner if n.startswith(folder)], f"the sdist holds {folder}"
    for needed in ("CMakeLists.txt", "pyproject.toml", "cpp/src/pose_filter.cpp", "bindings/module.cpp",
                   "python/kinfilter/__init__.py", "python/kinfilter/_core.pyi", "LICENSE"):
        assert needed in inner, f"the sdist lacks {needed}"
    assert not data_files(names), f"the sdist holds recordings: {data_files(names)}"
    venv = fresh_venv(tmp_path, f"{tmp_path / 'venv' / 'bin'}{os.pathsep}{os.environ['PATH']}")
    venv.run(venv.python, "-m", "pip", "install", sdist, timeout_s=1800)
    assert imported_from(venv) == venv.site_packages / "kinfilter" / "__init__.py"
    filters_the_bvh(venv)
