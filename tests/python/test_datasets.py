"""kinfilter.datasets: the registry matches the real files, the search order ($KINFILTER_DATA,
the cache, a download), a download checked by its SHA-256 (from a server on the loopback), and
the errors; the project holds no recording by others."""

import functools
import http.server
import os
import subprocess
import threading

import pytest

from kinfilter import datasets
from kinfilter.cli import main

from conftest import REPO

CTK = "keraal/G3-Kinect-CTK-P1T1-Unknown-C-0.txt"


def test_the_registry_matches_the_recordings_and_each_has_a_pinned_source():
    for name, sha256 in datasets.FILES.items():
        assert datasets.sha256_of(datasets.path(name)) == sha256, name
        source = datasets.SOURCES[name.split("/", 1)[0]]
        assert len(source.commit) == 40 and int(source.commit, 16) >= 0, name
        assert datasets._url(name).startswith(f"https://raw.githubusercontent.com/{source.repository}/{source.commit}/")


def test_the_tests_never_download_while_the_recordings_folder_is_given():
    assert os.environ[datasets.DATA_ENV] and os.environ[datasets.OFFLINE_ENV] == "1"


def test_git_holds_no_recording_by_others():
    tracked = subprocess.run(["git", "ls-files"], cwd=REPO, capture_output=True, text=True, check=True).stdout.split()
    names = {path.rsplit("/", 1)[-1] for path in tracked}
    published = {name.rsplit("/", 1)[-1] for name in datasets.FILES}
    assert not names & published
    assert not [p for p in tracked if p.endswith((".npz", ".bvh", ".c3d", ".trc", ".png")) and not p.startswith("docs/")]


@pytest.fixture
def elsewhere(tmp_path, monkeypatch):
    """No recordings folder, an empty cache of our own, downloads allowed."""
    monkeypatch.delenv(datasets.DATA_ENV)
    monkeypatch.delenv(datasets.OFFLINE_ENV)
    monkeypatch.setenv(datasets.CACHE_ENV, str(tmp_path / "cache"))
    return tmp_path


@pytest.fixture
def server(tmp_path, monkeypatch):
    """An HTTP server on the loopback serving a folder laid out as the registry's names; the
    registry's URLs point at it. Yields the folder."""
    folder = tmp_path / "served"
    folder.mkdir()
    handler = functools.partial(http.server.SimpleHTTPRequestHandler, directory=str(folder))
    handler.log_message = lambda *args: None
    httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=httpd.serve_forever, daemon=True)
    thread.start()
    monkeypatch.setattr(datasets, "_url", lambda name: f"http://127.0.0.1:{httpd.server_port}/{name}")
    yield folder
    httpd.shutdown()
    httpd.server_close()


def _serve(folder, name, content):
    (folder / name).parent.mkdir(parents=True, exist_ok=True)
    (folder / name).write_bytes(content)


@pytest.fixture(scope="session")
def ctk_bytes():
    """The real recording's bytes, read while the recordings folder is still given."""
    return datasets.path(CTK).read_bytes()


def test_a_download_is_checked_kept_in_the_cache_and_then_read_from_there(ctk_bytes, elsewhere, server, capsys):
    content = ctk_bytes
    _serve(server, CTK, content)
    fetched = datasets.path(CTK)
    assert fetched == elsewhere / "cache" / CTK and fetched.read_bytes() == content
    assert f"downloading {CTK}" in capsys.readouterr().err
    (server / CTK).unlink()  # from now on only the cache has it
    assert datasets.path(CTK) == fetched and datasets.where(CTK) == fetched


def test_a_download_with_the_wrong_checksum_is_refused_and_not_kept(elsewhere, server):
    _serve(server, CTK, b"not the recording\n")
    with pytest.raises(datasets.DatasetError, match=rf"cannot download recording {CTK} from http://127.0.0.1:\d+/"
                                                    rf"{CTK}: .*SHA256"):
        datasets.path(CTK)
    assert not (elsewhere / "cache" / CTK).exists()


def test_a_cached_file_that_changed_is_fetched_again(ctk_bytes, elsewhere, server):
    good = ctk_bytes
    _serve(server, CTK, good)
    (elsewhere / "cache" / "keraal").mkdir(parents=True)
    (elsewhere / "cache" / CTK).write_bytes(b"truncated")
    assert datasets.where(CTK) is None
    assert datasets.path(CTK).read_bytes() == good


def test_offline_and_absent_is_an_error_that_says_how_to_get_it(elsewhere, monkeypatch):
    monkeypatch.setenv(datasets.OFFLINE_ENV, "1")
    with pytest.raises(datasets.DatasetError, match=rf"{CTK} is not on this machine .*KINFILTER_OFFLINE forbids "
                                                    r"downloading it from https://raw.githubusercontent.com/"):
        datasets.path(CTK)
    with pytest.raises(KeyError, match=r"no recording named 'keraal/nothing.txt'; the registry holds: "):
        datasets.path("keraal/nothing.txt")


def test_fetch_into_a_folder_checks_what_is_there(tmp_path, capsys):
    folder = tmp_path / "data"
    (folder / "keraal").mkdir(parents=True)
    (folder / CTK).write_bytes(b"a different file\n")
    assert main(["data", "--fetch", "--into", str(folder)]) == 2
    assert f"{folder / CTK}: SHA-256 " in capsys.readouterr().err
    assert main(["data", "--into", str(folder)]) == 2
    assert "--into: only with --fetch" in capsys.readouterr().err


def test_kinfilter_data_lists_each_recording_its_place_and_licence(capsys):
    assert main(["data"]) == 0
    out = capsys.readouterr().out
    for name in datasets.FILES:
        if not name.startswith("uiprmd/"):
            assert f"{name}: {datasets.path(name)}" in out
    # A dataset of hundreds of files is one line: how many, and how many are here.
    assert "uiprmd/: 890 files, 890 of them on this machine\n" in out
    for dataset, source in datasets.SOURCES.items():
        assert f"{dataset}: {source.credit}; {source.licence}" in out
