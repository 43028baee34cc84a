"""kinfilter bench: its JSON document's schema, the table, and the CLI command."""

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np

import pytest

from kinfilter import bench
from kinfilter.cli import main
import kinfilter
from kinfilter.evaluation import opensim_arm, peers, streams

from conftest import keraal_kinect_path

NUMBER = (int, float)
# The document's schema: a key's type, or a nested schema; the streams map every stream's name to
# STREAM_SCHEMA.
FRAME_FIGURES = {"median": NUMBER, "p90": NUMBER, "p99": NUMBER}
ACCURACY_SCHEMA = {"arm_error_cm": NUMBER, "right_arm_error_cm": NUMBER, "error_ratio": NUMBER, "worst_error_ratio": NUMBER,
                   "jitter_m_s2": NUMBER, "jitter_ratio": NUMBER, "lag_ms": NUMBER}
STREAM_SCHEMA = {"description": str, "frame_us": FRAME_FIGURES, "learner_us_per_frame": NUMBER,
                 "frames_per_s": NUMBER, "ratio_to_default": {**FRAME_FIGURES, "frames_per_s": NUMBER},
                 "accuracy": (type(None), ACCURACY_SCHEMA)}
RECORDING_SCHEMA = {"recording": str, "body_id": (type(None), int), "profile": str, "frames": int, "reference": (type(None), str), "streams": dict}
DOCUMENT_SCHEMA = {"schema": str, "machine": {"cpu": str, "cores": int, "system": str, "python": str, "kinfilter": str},
                   "repeats": int, "default_stream": str, "recordings": list}


def _check(value, schema, where):
    if isinstance(schema, dict):
        assert isinstance(value, dict) and set(value) == set(schema), f"{where}: keys {sorted(value)}"
        for key, inner in schema.items():
            _check(value[key], inner, f"{where}.{key}")
    elif isinstance(schema, tuple) and any(isinstance(s, dict) for s in schema):
        if value is not None:
            _check(value, next(s for s in schema if isinstance(s, dict)), where)
    else:
        assert isinstance(value, schema) and not isinstance(value, bool), f"{where}: {value!r}"
        if isinstance(value, float):
            assert math.isfinite(value), where


@pytest.fixture(scope="module")
def document(tmp_path_factory):
    """The CLI's JSON for a paired KERAAL trial (its Vicon reference beside it)."""
    out = tmp_path_factory.mktemp("bench") / "bench.json"
    assert main(["bench", str(keraal_kinect_path("CTK")), "--repeats", "2", "--json", str(out)]) == 0
    return json.loads(out.read_text())


def test_bench_json_follows_the_schema(document):
    _check(document, DOCUMENT_SCHEMA, "document")
    assert document["schema"] == bench.SCHEMA and document["repeats"] == 2
    [entry] = document["recordings"]
    _check(entry, RECORDING_SCHEMA, "recording")
    assert entry["reference"] == "G3-Vicon-CTK-P1T1-Unknown-C-0.txt"
    assert set(entry["streams"]) >= set(streams.kinfilter_variants()) | set(peers.PEERS)
    for name, stream in entry["streams"].items():
        _check(stream, STREAM_SCHEMA, name)
        figures = stream["frame_us"]
        assert 0 < figures["median"] <= figures["p90"] <= figures["p99"], name
        assert stream["accuracy"] is not None, name
    default = entry["streams"][document["default_stream"]]
    assert default["ratio_to_default"] == {"median": 1.0, "p90": 1.0, "p99": 1.0, "frames_per_s": 1.0}
    # The learner runs only where lengths are learned.
    assert default["learner_us_per_frame"] > 0
    assert entry["streams"]["fixed_lengths"]["learner_us_per_frame"] == 0
    # make test installs OpenSim's wheel, so its stream is part of the run.
    assert entry["streams"][bench.OPENSIM_STREAM]["description"] == opensim_arm.DESCRIPTION


def test_opensim_arm_keeps_its_bones_its_elbow_range_and_follows_the_tracker():
    recording = kinfilter.read(keraal_kinect_path("CTK"))
    positions, frame_ns = opensim_arm.ArmIK(recording).run()
    assert len(frame_ns) == len(recording.timestamps_s) and min(frame_ns) > 0
    names = list(recording.joint_names)
    shoulder, elbow, wrist = (positions[:, names.index(j)] for j in opensim_arm.ARM)
    for a, b in ((shoulder, elbow), (elbow, wrist)):
        length = np.linalg.norm(b - a, axis=1)
        # Rigid segments: only the solver's rounding changes a bone's length.
        assert length.std() < 1e-9
    upper, fore = elbow - shoulder, wrist - elbow
    flexion = np.arccos(np.clip(np.sum(upper * fore, axis=1) / np.linalg.norm(upper, axis=1)
                                / np.linalg.norm(fore, axis=1), -1, 1))
    # The pin's range, with the solver's tolerance.
    assert flexion.max() <= opensim_arm.ELBOW_FLEXION_RANGE_RAD[1] + 1e-6
    raw = recording.positions_m[:, [names.index(j) for j in opensim_arm.ARM]]
    gap_m = np.linalg.norm(positions[:, [names.index(j) for j in opensim_arm.ARM]] - raw, axis=2)
    assert gap_m.mean() < 0.05  # a fit, not a copy and not a model lost elsewhere
    assert gap_m.mean() > 1e-4
    others = [i for i, n in enumerate(names) if n not in opensim_arm.ARM]
    np.testing.assert_array_equal(positions[:, others], recording.positions_m[:, others])


def test_bench_table_has_a_row_per_stream(document, capsys):
    text = bench.table(document)
    for name in document["recordings"][0]["streams"]:
        assert any(line.startswith(name + " ") for line in text.splitlines()), name


def test_bench_without_a_reference_or_opensim_times_the_rest(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(opensim_arm, "available", lambda: False)
    lone = tmp_path / "G3-Kinect-CTK-P1T1-Unknown-C-0.txt"
    lone.write_bytes(keraal_kinect_path("CTK").read_bytes())
    assert main(["bench", str(lone), "--repeats", "1"]) == 0
    out = capsys.readouterr().out
    assert "no reference" in out and "holt_kinect_sdk" in out and bench.OPENSIM_STREAM not in out


def test_bench_times_each_body_of_a_file_of_several_or_the_one_named(tmp_path, capsys, azure_two_bodies):
    several = azure_two_bodies
    out = tmp_path / "bench.json"
    assert main(["bench", str(several), "--repeats", "1", "--json", str(out)]) == 0
    entries = json.loads(out.read_text())["recordings"]
    for entry in entries:
        _check(entry, RECORDING_SCHEMA, "recording")
    frames = {body: len(kinfilter.read(several, body_id=body).timestamps_s) for body in (1, 2)}
    assert [(e["recording"], e["body_id"], e["frames"]) for e in entries] == [
        (several.name, body, frames[body]) for body in (1, 2)]
    assert f"{several.name} body 2 ({frames[2]} frames, azure_kinect; no reference)" in capsys.readouterr().out
    assert main(["bench", str(several), "--repeats", "1", "--body", "2", "--json", str(out)]) == 0
    assert [e["body_id"] for e in json.loads(out.read_text())["recordings"]] == [2]
    # --body names a body of the file, and applies to Azure Kinect files only.
    assert main(["bench", str(several), "--repeats", "1", "--body", "7"]) == 2
    assert "7" in capsys.readouterr().err
    assert main(["bench", str(keraal_kinect_path("CTK")), "--repeats", "1", "--body", "1"]) == 2
    assert "--body: applies to" in capsys.readouterr().err


def test_bench_errors_name_the_argument(tmp_path, capsys):
    assert main(["bench", str(keraal_kinect_path("CTK")), "--repeats", "0"]) == 2
    assert "repeats: expected at least 1, got 0" in capsys.readouterr().err
    missing = tmp_path / "missing.txt"
    assert main(["bench", str(missing), "--repeats", "1"]) == 2
    assert "missing.txt" in capsys.readouterr().err
    vicon = keraal_kinect_path("CTK").with_name("G3-Vicon-CTK-P1T1-Unknown-C-0.txt")
    assert main(["bench", str(vicon), "--repeats", "1"]) == 2
    assert "expected a tracker recording" in capsys.readouterr().err


def test_default_recordings_are_the_three_keraal_trials():
    assert [p.name for p in bench.default_recordings()] == [keraal_kinect_path(t).name for t in ("CTK", "ELK", "RTK")]


def test_benchmarks_readme_is_rendered_from_the_committed_json():
    root = Path(__file__).resolve().parents[2] / "benchmarks"
    rendered = subprocess.run([sys.executable, str(root / "render_readme.py"), str(root / "bench.json"),
                               str(root / "bench_filter.json")], capture_output=True, text=True, check=True).stdout
    assert rendered == (root / "README.md").read_text()
    _check(json.loads((root / "bench.json").read_text()), DOCUMENT_SCHEMA, "benchmarks/bench.json")
