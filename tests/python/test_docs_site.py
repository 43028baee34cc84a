"""The documentation site (mkdocs.yml, docs/) builds with `mkdocs build --strict`, and its two
pages written from the code at build time are complete: the configuration reference names
every knob of kinfilter.Config with its default, and the C++ reference every public header and
the documented declarations of each."""

import dataclasses
import html
import os
import re
import subprocess
import sys

import pytest

from conftest import REPO
from kinfilter import Config

sys.path.insert(0, str(REPO / "docs"))
import hooks  # noqa: E402  (docs/hooks.py, the build's own generator)


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    out = tmp_path_factory.mktemp("site")
    env = dict(os.environ, NO_MKDOCS_2_WARNING="1")  # Material's banner about MkDocs 2.0
    done = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "-d", str(out)], cwd=REPO,
                          capture_output=True, text=True, timeout=600, env=env)
    assert done.returncode == 0, done.stdout[-4000:] + done.stderr[-4000:]
    return out


def _text(page) -> str:
    return html.unescape(re.sub(r"<[^>]+>", "", page.read_text(encoding="utf-8")))


def test_the_site_builds_strict_with_every_page_of_the_nav(site):
    for page in ("index.html", "getting-started/index.html", "evaluation/index.html", "guide/model/index.html",
                 "reference/python/index.html", "reference/cpp/index.html", "reference/configuration/index.html"):
        assert (site / page).is_file(), page


def _table_rows(page) -> dict:
    """{first cell: [cells]} of every table row of a built page, as text."""
    rows = {}
    for row in re.findall(r"<tr>(.*?)</tr>", page.read_text(encoding="utf-8"), flags=re.S):
        cells = [html.unescape(re.sub(r"<[^>]+>", "", cell)).strip()
                 for cell in re.findall(r"<td[^>]*>(.*?)</td>", row, flags=re.S)]
        if cells:
            rows[cells[0]] = cells
    return rows


def test_the_configuration_reference_names_every_knob_with_its_default(site):
    rows = _table_rows(site / "reference" / "configuration" / "index.html")
    defaults = Config()
    for field in dataclasses.fields(Config):
        assert field.name in rows, field.name
        name, unit, default, allowed, meaning = rows[field.name]
        value = getattr(defaults, field.name)
        shown = repr(value) if isinstance(value, str) else str(value).lower() if isinstance(value, bool) else str(value)
        assert default == shown, (field.name, default, shown)
        assert unit == field.metadata["unit"] and meaning, field.name
        assert f"{meaning}, " in field.metadata["doc"] + ", " or meaning in field.metadata["doc"], field.name
    # And MultiFilter's keyword arguments, from the C++ MultiFilterConfig::fields().
    from kinfilter import _core

    for name, doc in _core.MultiFilterConfig.fields:
        assert rows[name][2] == str(getattr(_core.MultiFilterConfig(), name)) and rows[name][4] in doc, name
    assert len(rows) == len(dataclasses.fields(Config)) + len(_core.MultiFilterConfig.fields)


def test_a_knobs_range_is_split_from_its_meaning_as_the_core_writes_it():
    assert hooks.split_range("clock assumed, Hz in (0, 1000]") == ("clock assumed", "(0, 1000]")
    assert hooks.split_range("output rate, Hz in [0, 1000] (0: one pose per input frame)") == (
        "output rate", "[0, 1000] (0: one pose per input frame)")
    assert hooks.split_range("\"hold\" or \"predict\"") == ("\"hold\" or \"predict\"", "")


def test_the_cpp_reference_has_every_header_and_its_documented_declarations(site):
    page = _text(site / "reference" / "cpp" / "index.html")
    for header in sorted(hooks.HEADERS.glob("*.hpp")):
        assert f"#include <kinfilter/{header.name}>" in page, header.name
        _, entries = hooks.header_entries(header.read_text(encoding="utf-8"))
        assert entries, header.name
    for declaration in ("class PoseFilter", "std::vector<Pose> flush();", "Performer load_performer(",
                        "struct MultiFilterConfig", "double retire_after_s = 5.0;"):
        assert declaration in page, declaration
    # A private member is not part of the API.
    assert "last_seen_s" not in page


def test_the_figures_come_from_their_scripts(tmp_path):
    """docs/readme_figure.py draws the README's picture from the CTK trial, docs/figures.py the
    evaluation's two from benchmarks/bench.json; each page names its command."""
    for script, args, made in (("readme_figure.py", [tmp_path / "raw_vs_filtered.png"], ["raw_vs_filtered.png"]),
                               ("figures.py", ["--out", tmp_path], ["ablation.png", "cost.png"])):
        done = subprocess.run([sys.executable, str(REPO / "docs" / script), *map(str, args)], capture_output=True,
                              text=True, timeout=300)
        assert done.returncode == 0, done.stderr
        for name in made:
            assert (tmp_path / name).stat().st_size > 10_000, name
            assert (REPO / "docs" / ("img/" if script == "figures.py" else "") / name).is_file(), name
    assert "docs/readme_figure.py" in (REPO / "README.md").read_text()
    assert (REPO / "docs" / "evaluation.md").read_text().count("docs/figures.py") == 2
