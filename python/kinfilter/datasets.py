"""The recordings kinfilter's demo, evaluation, benchmarks and tests read, all made by others.

The project and the package hold none of them. :func:`path` finds one by its name in the
registry below (``"keraal/G3-Kinect-CTK-P1T1-Unknown-C-0.txt"``), looking

1. in the folder ``$KINFILTER_DATA``, laid out as the names are (a source checkout's Makefile
   sets it to ``../shared/data`` where that folder exists);
2. in the user's cache, ``$KINFILTER_CACHE`` or else the system's cache folder for kinfilter
   (``~/.cache/kinfilter`` on Linux);
3. at the dataset's public home, pinned to one commit: the file is downloaded into the cache and
   kept only if its SHA-256 is the registry's. ``$KINFILTER_OFFLINE=1`` forbids this step.

Each dataset's licence and citation are in :data:`SOURCES`.
"""

from __future__ import annotations

import hashlib
import os
import sys
import urllib.parse
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Dict, List, Optional

DATA_ENV = "KINFILTER_DATA"
CACHE_ENV = "KINFILTER_CACHE"
OFFLINE_ENV = "KINFILTER_OFFLINE"
DOWNLOAD_TIMEOUT_S = 60


class DatasetError(RuntimeError):
    """A recording that is not on this machine and cannot be downloaded or verified."""


@dataclass(frozen=True)
class Source:
    """Where a dataset's files are published: a public GitHub repository at a pinned commit."""

    repository: str  # owner/name
    commit: str  # the full 40-digit commit the files are taken at
    folder: str  # the folder of the files in that repository
    licence: str
    credit: str  # whom to cite or thank

    def url(self, file_name: str) -> str:
        where = urllib.parse.quote(f"{self.folder}/{file_name}")  # UI-PRMD's folder has a space
        return f"https://raw.githubusercontent.com/{self.repository}/{self.commit}/{where}"


SOURCES: Dict[str, Source] = {
    "keraal": Source(
        "nguyensmai/KeraalDataset", "8e111d5c3e95d4776d74832a897228137f409d94", "draw_skeleton/dataSampleKeraal",
        "BSD-2-Clause",
        "KERAAL rehabilitation dataset: Nguyen, Devanne et al., IJCNN 2024 (group 3, participant P1; "
        "Kinect v2 with simultaneous Vicon/ART targets)"),
    "azure_kinect": Source(
        "justamad/PyMoCapViewer", "863713541d58a15531deedc165322899289c437e", "data", "MIT",
        "PyMoCapViewer's Azure Kinect body-tracking sample (per-joint confidence levels)"),
    "cmu_mocap": Source(
        "yuki-koyama/bvh11", "c9072174fe89e0bf9776a092179b464ea39975e5", "resources", "MIT (file); CMU data free for all uses",
        "CMU Graphics Lab Motion Capture Database, subject 131, scaled to metres by bvh11"),
    "uiprmd": Source(
        "niemasd/UI-PRMD-Analysis", "2c5bf130697b4dd7c6aafc1e75f5cb4b60f651c3", "data/Segmented Movements",
        "PDDL 1.0",
        "UI-PRMD: Vakanski, Jun, Paul, Baker, \"A Data Set of Human Body Movements for Physical Rehabilitation "
        "Exercises\", Data 2018, 3(1):2 (Segmented Movements of subjects 02, 03, 06; Kinect v2 with simultaneous "
        "Vicon markers), as UI-PRMD-Analysis publishes them"),
}

# name (dataset folder / file name) -> SHA-256 of the published file.
FILES: Dict[str, str] = {
    "keraal/G3-Kinect-CTK-P1T1-Unknown-C-0.txt": "9b562d1e324279c13bac2c736f2a9c95c3df5cae422daec5e143481b7ec3d5a4",
    "keraal/G3-Kinect-ELK-P1T1-Unknown-C-0.txt": "d2147e20abdc96b90a0deacaa8a2acfffb9d550f84230cc5b34b602bdc3c3054",
    "keraal/G3-Kinect-RTK-P1T1-Unknown-C-0.txt": "5aceee4a59d5cc7504e9053010814bcef66385c27ddd834ae246e92b6f0d2d84",
    "keraal/G3-Vicon-CTK-P1T1-Unknown-C-0.txt": "038cc11d2867c835f94a452bea30aa108931a3949d3f4778cf897b7f4f009af2",
    "keraal/G3-Vicon-ELK-P1T1-Unknown-C-0.txt": "5885f5fb6393b30de46c03194d1ebce2dcb7aeb8b4483414f27b6c4a88f15546",
    "keraal/G3-Vicon-RTK-P1T1-Unknown-C-0.txt": "289cef9dc74e5862091b6755aa80173b7c678aff29e30ac6bea64e1afca0cd55",
    "azure_kinect/azure_positions.csv": "96bc4d752c92ab917c3949c8598b888abcb33ae3fea4665ba4099d1431164bae",
    "cmu_mocap/scaled_131_01.bvh": "1224da31689926714ad599da2e3705510524b7d219d66061ee5f042170b2b3e4",
}


def _manifest(dataset: str) -> Dict[str, str]:
    """name -> SHA-256 of a dataset with too many files to list here, from the package's
    ``<dataset>.sha256`` (sha256sum's lines, paths inside the dataset's folder; # a comment)."""
    lines = Path(__file__).with_name(f"{dataset}.sha256").read_text(encoding="utf-8").splitlines()
    return {f"{dataset}/{name}": digest for digest, name in
            (line.split(None, 1) for line in lines if line.strip() and not line.startswith("#"))}


# UI-PRMD: Kinect/{Positions,Angles}/mXX_sYY_eZZ_{positions,angles}.txt.gz and Vicon/Positions/...
FILES.update(_manifest("uiprmd"))

KERAAL_TRIALS = ("CTK", "ELK", "RTK")


def keraal(kind: str, trial: str) -> Path:
    """One file of a KERAAL trial: ``kind`` "Kinect" or "Vicon", ``trial`` one of
    :data:`KERAAL_TRIALS`."""
    return path(f"keraal/G3-{kind}-{trial}-P1T1-Unknown-C-0.txt")


def cache_folder() -> Path:
    """Where downloaded recordings are kept: ``$KINFILTER_CACHE``, else the system's cache folder."""
    configured = os.environ.get(CACHE_ENV)
    if configured:
        return Path(configured)
    import pooch

    return Path(pooch.os_cache("kinfilter"))


def _known(name: str) -> str:
    if name not in FILES:
        counts = {dataset: sum(n.startswith(dataset + "/") for n in FILES) for dataset in SOURCES}
        raise KeyError(f"no recording named {name!r}; the registry holds: "
                       f"{', '.join(f'{dataset}/ ({count} files)' for dataset, count in counts.items())}; "
                       f"`kinfilter data` lists them")
    return FILES[name]


def _data_folder() -> Optional[Path]:
    configured = os.environ.get(DATA_ENV)
    return Path(configured) if configured else None


def sha256_of(file: Path) -> str:
    digest = hashlib.sha256()
    with open(file, "rb") as stream:
        for block in iter(lambda: stream.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def where(name: str) -> Optional[Path]:
    """The local path of the recording ``name`` if it is on this machine (:func:`path`'s first two
    places), else None; never downloads."""
    folder = _data_folder()
    if folder is not None and (folder / name).is_file():
        return folder / name
    cached = cache_folder() / name
    return cached if cached.is_file() and sha256_of(cached) == _known(name) else None


def path(name: str) -> Path:
    """The local path of the recording ``name``, downloading it into the cache if need be.

    A file in ``$KINFILTER_DATA`` is taken as it is (that folder may hold more trials than the
    registry names); one in the cache must match the registry's SHA-256. Raises ``KeyError`` for
    a name that is neither in ``$KINFILTER_DATA`` nor in the registry, and :class:`DatasetError`
    when the file cannot be had.
    """
    found = where(name)
    return found if found is not None else _download(name, _known(name), cache_folder() / name)


def _url(name: str) -> str:
    dataset, file_name = name.split("/", 1)
    return SOURCES[dataset].url(file_name)


def _download(name: str, expected: str, target: Path) -> Path:
    folder = _data_folder()
    data_folder = f"${DATA_ENV} ({folder}) does not hold it" if folder is not None else f"${DATA_ENV} is not set"
    if os.environ.get(OFFLINE_ENV, "") not in ("", "0"):
        raise DatasetError(f"recording {name} is not on this machine ({data_folder}, and {target} is absent), "
                           f"and ${OFFLINE_ENV} forbids downloading it from {_url(name)}")
    import pooch

    url = _url(name)
    print(f"kinfilter: downloading {name} ({SOURCES[name.split('/', 1)[0]].licence}) from {url}", file=sys.stderr)
    pooch.get_logger().setLevel("WARNING")  # its own note of the download would repeat the line above
    try:
        fetched = pooch.retrieve(url, known_hash=f"sha256:{expected}", fname=target.name, path=target.parent,
                                 downloader=pooch.HTTPDownloader(timeout=DOWNLOAD_TIMEOUT_S, progressbar=sys.stderr.isatty()))
    except Exception as error:  # pooch raises the HTTP client's errors and ValueError for a wrong hash
        raise DatasetError(f"cannot download recording {name} from {url}: {error}. Put the file at {target}, or "
                           f"set ${DATA_ENV} to a folder that holds {name} ({data_folder})") from error
    return Path(fetched)


def fetch(into: Optional[Path] = None, progress: Callable[[str], None] = lambda message: None) -> List[Path]:
    """Makes every registered recording available and returns their paths. With ``into``, that
    folder ends up holding them all, laid out as their names (files already there are checked
    against the registry and kept; missing ones are downloaded into it); without, :func:`path`'s
    search applies to each."""
    found = []
    for name, expected in FILES.items():
        if into is None:
            found.append(path(name))
        else:
            target = Path(into) / name
            if target.is_file():
                actual = sha256_of(target)
                if actual != expected:
                    raise DatasetError(f"{target}: SHA-256 {actual}, where the registry's {name} has {expected}")
            else:
                _download(name, expected, target)
            found.append(target)
        progress(f"{name}: {found[-1]}")
    return found
