"""MkDocs hooks that write the two reference pages made from the code at build time, so they
cannot drift from it: the configuration reference from kinfilter.Config (itself made from the
C++ FilterConfig::fields() and the learner's knobs), and the C++ reference from the `///`
comments of cpp/include/kinfilter/*.hpp. A page asks for one by a marker line; a marker that is
not there, or a header with nothing documented, fails the build."""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

from mkdocs.exceptions import PluginError

REPO = Path(__file__).resolve().parent.parent
HEADERS = REPO / "cpp" / "include" / "kinfilter"
CONFIG_MARKER = "<!-- generated: configuration table -->"
CPP_MARKER = "<!-- generated: C++ headers -->"
MARKERS = {"reference/configuration.md": CONFIG_MARKER, "reference/cpp.md": CPP_MARKER}

# The bindings append a number's range to its doc as Range::describe() writes it
# (config_fields.hpp): ", WHAT in [low, high]NOTE" or "(low, high]"; the learner's knobs the same.
_RANGE = re.compile(r"^(?P<meaning>.*?),? (?P<what>[\w/ ]+?) in (?P<range>[\[(][^\]]*\])(?P<note>(?: \(.*\))?)$")


def on_page_markdown(markdown: str, page, config, files) -> str:
    marker = MARKERS.get(page.file.src_uri)
    if marker is None:
        return markdown
    if marker not in markdown:
        raise PluginError(f"{page.file.src_uri}: the line {marker} is missing")
    table = configuration_table() if marker == CONFIG_MARKER else cpp_reference()
    return markdown.replace(marker, table)


# --- The configuration reference --------------------------------------------------------------

def split_range(doc: str) -> tuple:
    """(meaning, range) of a knob's doc, the range "" where it states none."""
    match = _RANGE.match(doc)
    if not match:
        return doc, ""
    return match["meaning"], f"{match['range']}{match['note']}"


def _cell(text: str) -> str:
    return text.replace("|", "\\|")


def configuration_table() -> str:
    """One table a group of knobs (the core's own, the learner's, then each nested C++ config's
    as its TOML table), one row a knob of kinfilter.Config: name, unit, default, range, meaning."""
    from kinfilter import Config, _core

    nested_docs = dict(_core.FilterConfig.fields)
    groups: dict = {}
    defaults = Config()
    for field in dataclasses.fields(Config):
        core = field.metadata["core"]
        if len(core) > 1:
            group = f"`[{core[0]}]`: {nested_docs[core[0]]}"
        elif core:
            group = "The C++ core (top-level keys)"
        else:
            group = "The learner (Algorithm 2, Python; top-level keys)"
        groups.setdefault(group, []).append(field)
    out = []
    for group, fields in groups.items():
        out += [f"### {group}", "", "| knob | unit | default | range | meaning |", "|---|---|---|---|---|"]
        for field in fields:
            meaning, allowed = split_range(field.metadata["doc"])
            value = getattr(defaults, field.name)
            if field.type == "bool":
                allowed = "true, false"
            elif field.type == "str":
                allowed = allowed or "see meaning"
            default = f"`{value!r}`" if isinstance(value, str) else f"`{str(value).lower() if isinstance(value, bool) else value}`"
            out.append(f"| `{field.name}` | {field.metadata['unit']} | {default} | {_cell(allowed) or '—'} | "
                       f"{_cell(meaning)} |")
        out.append("")
    return "\n".join(out + multi_filter_table())


def multi_filter_table() -> list:
    """The rows of kinfilter.MultiFilter's keyword arguments, from the C++
    MultiFilterConfig::fields() (cpp/include/kinfilter/multi_filter.hpp): not Config knobs, one
    setting of the whole stream each."""
    from kinfilter import _core
    from kinfilter.config import _UNITS

    defaults = _core.MultiFilterConfig()
    out = ["### `kinfilter.MultiFilter(...)` keyword arguments (C++ `MultiFilterConfig`)", "",
           "| knob | unit | default | range | meaning |", "|---|---|---|---|---|"]
    for name, doc in _core.MultiFilterConfig.fields:
        meaning, allowed = split_range(doc)
        unit = next((u for suffix, u in _UNITS.items() if name.endswith(suffix)), "")
        out.append(f"| `{name}` | {unit} | `{getattr(defaults, name)}` | {_cell(allowed) or '—'} | {_cell(meaning)} |")
    out.append("")
    return out


# --- The C++ reference ------------------------------------------------------------------------

_OPENS_SCOPE = re.compile(r"^(?:template\s*<.*>\s*)?(struct|class|namespace|enum class|enum)\s+([\w:]+)")


def _escape_prose(text: str) -> str:
    """Markdown of a `///` comment: text outside backticks has its <, > and * shown as written."""
    parts = text.split("`")
    for k in range(0, len(parts), 2):
        parts[k] = parts[k].replace("<", "&lt;").replace(">", "&gt;").replace("*", "\\*")
    return "`".join(parts)


def _comment_markdown(lines: list) -> str:
    """A `///` block as Markdown: its paragraphs joined, its "- " items kept as a list."""
    out, paragraph = [], []
    for line in lines:
        if line.lstrip().startswith("- ") or not line.strip():
            if paragraph:
                out.append(" ".join(paragraph))
                paragraph = []
            if not line.strip():
                out.append("")
                continue
            out.append("")
            paragraph = [line.strip()]
            continue
        paragraph.append(line.strip())
    if paragraph:
        out.append(" ".join(paragraph))
    text = "\n".join(out).replace("\n\n- ", "\n- ")
    return _escape_prose(text.strip())


def _code_of(line: str) -> str:
    """A line without its // comment (a // inside a string literal is rare in these headers)."""
    return re.sub(r"\s*//.*$", "", line) if '"' not in line else line


def header_entries(text: str) -> tuple:
    """(file doc, [(scope, declaration, doc)]) of a header: each public declaration at namespace
    scope or in a struct or class, its `///` comment (empty where it has none), in order.
    Function bodies are skipped; a declaration is shown up to its `;` or its `{`."""
    lines = text.splitlines()
    file_doc, entries, comment = "", [], []
    scopes: list = []  # (name, brace depth inside it, public)
    depth, k = 0, 0
    while k < len(lines):
        stripped = lines[k].strip()
        if stripped.startswith("///"):
            comment.append(stripped[3:].removeprefix(" ").removeprefix("<").strip() if stripped.startswith("///<")
                           else stripped[3:].removeprefix(" "))
            k += 1
            continue
        if comment and comment[0].startswith("@file"):
            file_doc = _comment_markdown(comment[1:])
            comment = []
        if not stripped or stripped.startswith(("#", "//")):
            if not stripped:
                comment = []
            k += 1
            continue
        if stripped in ("public:", "private:", "protected:") and scopes and scopes[-1][1] == depth:
            name, inner, _ = scopes[-1]
            scopes[-1] = (name, inner, stripped == "public:")
            k += 1
            continue
        # A declaration: its lines up to a ';' or an opening '{' at this depth.
        start, declaration = k, []
        while k < len(lines):
            code = _code_of(lines[k])
            declaration.append(code.rstrip())
            if "{" in code or code.rstrip().endswith(";") or code.rstrip().endswith("}"):
                break
            k += 1
        text_of = "\n".join(declaration)
        head = text_of.split("{", 1)[0].rstrip() if "{" in text_of else text_of
        opened = text_of.count("{") - text_of.count("}")
        visible = all(public for _, _, public in scopes) and depth == (scopes[-1][1] if scopes else 0)
        scope_match = _OPENS_SCOPE.match(head.strip())
        if head.strip().startswith("template <>"):
            visible = False  # a specialization (enum_names<E>) is the enum's own business
        if visible and not head.strip().startswith("namespace") and head.strip() not in ("};", "}", ""):
            # A brace-initialised member ends in ';' and is shown whole; a body is left out.
            shown = text_of if text_of.rstrip().endswith(";") and opened == 0 else head
            if scope_match and opened > 0 and scope_match[1] in ("enum", "enum class"):
                shown = None  # an enum's values are shown with it, below
            if shown is not None:
                entries.append((_scope_name(scopes), _dedent(shown), _comment_markdown(comment)))
        if scope_match and opened > 0:
            kind, name = scope_match[1], scope_match[2]
            if kind.startswith("enum"):
                # The whole enum, its values and their comments, as one declaration.
                body = [lines[j] for j in range(start, len(lines))]
                end = next(j for j, line in enumerate(body) if "}" in _code_of(line))
                if visible:
                    entries.append((_scope_name(scopes), _dedent("\n".join(body[:end + 1])),
                                    _comment_markdown(comment)))
                k = start + end + 1
                comment = []
                continue
            scopes.append((f"{kind} {name}" if kind == "namespace" else name, depth + opened,
                           kind != "class"))
        depth += opened
        while scopes and depth < scopes[-1][1]:
            scopes.pop()
        comment = []
        k += 1
    return file_doc, entries


def _scope_name(scopes: list) -> str:
    return "::".join(name for name, _, _ in scopes if not name.startswith("namespace "))


def _dedent(text: str) -> str:
    lines = text.splitlines()
    indent = min((len(line) - len(line.lstrip()) for line in lines if line.strip()), default=0)
    return "\n".join(line[indent:] for line in lines)


def cpp_reference() -> str:
    """A section a public header, in name order: its @file comment, then each declaration as
    code with its `///` comment, members under their struct or class."""
    headers = sorted(HEADERS.glob("*.hpp"))
    if not headers:
        raise PluginError(f"no headers in {HEADERS}")
    out = []
    for header in headers:
        file_doc, entries = header_entries(header.read_text(encoding="utf-8"))
        if not file_doc:
            raise PluginError(f"{header.name}: no /// @file comment")
        out += [f"## {header.name}", "", f"`#include <kinfilter/{header.name}>`", "", file_doc, ""]
        # Undocumented declarations that follow each other in one scope share one code block.
        groups: list = []
        for scope, declaration, doc in entries:
            if groups and not doc and not groups[-1][2] and groups[-1][0] == scope:
                groups[-1][1].append(declaration)
            else:
                groups.append((scope, [declaration], doc))
        shown_scope = None
        for scope, declarations, doc in groups:
            if scope and scope != shown_scope:
                out += [f"in `{scope}`:", ""]
            shown_scope = scope
            out += ["```cpp", *declarations, "```", ""]
            if doc:
                out += [doc, ""]
            if declarations[-1].endswith("static auto fields()"):
                out += ["Each field's name, unit, default, range and meaning: the "
                        "[configuration reference](configuration.md), made from this list.", ""]
    return "\n".join(out)
