"""Bad input to every reader: a ValueError that names the file (and the line or frame where one
applies), never a traceback from inside a parser."""

import numpy as np
import pytest

import kinfilter
from kinfilter.formats import FORMAT_NAMES

from conftest import keraal_kinect_path, recording_path

TEXT_FORMATS = ("keraal_kinect", "keraal_vicon", "azure_kinect_csv", "bvh", "trc", "kinfilter_csv")


@pytest.fixture(scope="module")
def samples(written, azure_two_bodies):
    """A real file of every readable format."""
    return {
        "keraal_kinect": keraal_kinect_path("CTK"),
        "keraal_vicon": recording_path("keraal/G3-Vicon-CTK-P1T1-Unknown-C-0.txt"),
        "azure_kinect_csv": recording_path("azure_kinect/azure_positions.csv"),
        "azure_kinect_json": azure_two_bodies,
        "bvh": recording_path("cmu_mocap/scaled_131_01.bvh"),
        "c3d": written["c3d"], "trc": written["trc"], "kinfilter_csv": written["csv"],
        "kinfilter_npz": written["npz"], "kinfilter_json": written["json"],
        # UI-PRMD's own errors (gzip, the Angles file it joins) are test_uiprmd's.
        "uiprmd": recording_path("uiprmd/Kinect/Positions/m01_s02_e01_positions.txt.gz"),
        "uiprmd_vicon": recording_path("uiprmd/Vicon/Positions/m01_s02_e01_positions.txt.gz"),
    }


def _read(path, name):
    return kinfilter.read(path, format=name, **({"body_id": 1} if name == "azure_kinect_json" else {}))


def test_every_sample_reads(samples):
    assert sorted(samples) == sorted(FORMAT_NAMES)
    for name, path in samples.items():
        assert len(_read(path, name).timestamps_s) > 0, name


@pytest.mark.parametrize("name", FORMAT_NAMES)
def test_empty_file(tmp_path, name):
    path = tmp_path / "empty.dat"
    path.write_bytes(b"")
    with pytest.raises(ValueError, match=r"'.*empty.dat': the file is empty"):
        kinfilter.read(path, format=name)


@pytest.mark.parametrize("name", FORMAT_NAMES)
def test_binary_junk(tmp_path, name):
    path = tmp_path / "junk.dat"
    path.write_bytes(np.random.default_rng(1).integers(0, 256, 4096, dtype=np.uint8).tobytes())
    with pytest.raises(ValueError, match=r"junk.dat"):
        kinfilter.read(path, format=name)


@pytest.mark.parametrize("name", FORMAT_NAMES)
def test_a_folder_where_a_file_is_expected(tmp_path, name):
    with pytest.raises(ValueError, match=r"path: expected an existing file, got a folder at"):
        kinfilter.read(tmp_path, format=name)


@pytest.mark.parametrize("name", TEXT_FORMATS)
def test_truncated_last_line_names_the_line(samples, tmp_path, name):
    lines = samples[name].read_text().splitlines()
    last = len(lines)
    path = tmp_path / f"cut{samples[name].suffix}"
    path.write_text("\n".join(lines[:-1] + [lines[-1][:len(lines[-1]) // 2]]))
    with pytest.raises(ValueError, match=rf"cut.*: line {last}: .*got \d+"):
        kinfilter.read(path, format=name)


@pytest.mark.parametrize("name", TEXT_FORMATS)
def test_text_where_a_number_belongs_names_the_line(samples, tmp_path, name):
    lines = samples[name].read_text().splitlines()
    row = len(lines) - 3
    separator = {"azure_kinect_csv": ";", "kinfilter_csv": ",", "trc": "\t"}.get(name)
    fields = lines[row].split(separator)
    fields[3] = "NaN?"
    lines[row] = (separator or " ").join(fields)
    path = tmp_path / f"text{samples[name].suffix}"
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(ValueError, match=rf"text.*: line {row + 1}: expected a number, got 'NaN\?'"):
        kinfilter.read(path, format=name)


@pytest.mark.parametrize("name", ("c3d", "kinfilter_npz", "kinfilter_json", "azure_kinect_json"))
def test_truncated_binary_or_json(samples, tmp_path, name):
    data = samples[name].read_bytes()
    path = tmp_path / f"cut{samples[name].suffix}"
    path.write_bytes(data[:len(data) * 2 // 3])
    with pytest.raises(ValueError, match=r"cut"):
        _read(path, name)


def test_a_cut_c3d_file_is_refused_from_its_header(samples, tmp_path):
    # ezc3d reads a cut file as a shorter one, and spent 28 s on the cut at byte 982 of a file
    # like this one: the header's counts refuse every cut into the frames before ezc3d reads.
    data = samples["c3d"].read_bytes()
    path = tmp_path / "cut.c3d"
    for keep in (1, 511, 982, len(data) // 2, len(data) - 600):
        path.write_bytes(data[:keep])
        with pytest.raises(ValueError, match=r"cut\.c3d': (not a C3D file|truncated: its header declares)"):
            kinfilter.read(path, format="c3d")


def test_truncated_json_names_the_line(samples, tmp_path):
    text = samples["azure_kinect_json"].read_text()
    path = tmp_path / "cut.json"
    path.write_text(text[:len(text) // 2])
    last = len(text[:len(text) // 2].splitlines())
    with pytest.raises(ValueError, match=rf"cut.json': line {last}: not valid JSON"):
        kinfilter.read(path, body_id=1)


@pytest.mark.parametrize("name,other", [("bvh", "keraal_kinect"), ("keraal_kinect", "bvh"),
                                        ("azure_kinect_csv", "kinfilter_csv"), ("trc", "azure_kinect_csv"),
                                        ("kinfilter_json", "azure_kinect_json"), ("c3d", "kinfilter_npz"),
                                        ("kinfilter_npz", "c3d"), ("azure_kinect_json", "kinfilter_json")])
def test_wrong_format_forced(samples, name, other):
    with pytest.raises(ValueError, match=str(samples[other].name).replace(".", r"\.")):
        kinfilter.read(samples[other], format=name)


def test_a_nan_coordinate_is_a_missing_joint_not_an_error(tmp_path):
    lines = keraal_kinect_path("CTK").read_text().splitlines()
    fields = lines[5].split()
    fields[0] = "nan"
    lines[5] = " ".join(fields)
    path = tmp_path / "missing.txt"
    path.write_text("\n".join(lines) + "\n")
    rec = kinfilter.read(path)
    assert np.isnan(rec.positions_m[5, 0, 0]) and np.isfinite(rec.positions_m[4:7, 1:]).all()


def test_azure_kinect_csv_names_the_frame_of_a_bad_level_and_a_clock_that_goes_back(tmp_path):
    lines = (recording_path("azure_kinect/azure_positions.csv")).read_text().splitlines()
    fields = lines[11].split(";")
    fields[2] = "7"  # PELVIS (c): no such level
    path = tmp_path / "levels.csv"
    path.write_text("\n".join(lines[:11] + [";".join(fields)] + lines[12:]) + "\n")
    with pytest.raises(ValueError, match=r"levels.csv': frame 10: confidence levels must be integers in \[0, 3\]"):
        kinfilter.read(path)
    path = tmp_path / "clock.csv"
    path.write_text("\n".join(lines[:5] + [lines[6], lines[5]] + lines[7:]) + "\n")
    with pytest.raises(ValueError, match=r"clock.csv': frame 5: timestamps must increase"):
        kinfilter.read(path)
