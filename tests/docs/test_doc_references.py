"""The files and Python names the README, docs/*.md and the crates' READMEs mention still exist.

Scanned in README.md, every docs/*.md and crates/*/README.md, outside fenced code blocks: inline
code spans and link targets. What each must resolve to:

- a link that is not a URL: the file or folder it points at, relative to the Markdown file that
  holds it (as GitHub resolves it), its ``#anchor`` dropped;
- a path in a code span that starts with a source folder (``python/``, ``crates/``, ``examples/``,
  ``scripts/``, ``benches/``, ``tests/``, ``docs/``, ``envs/``, ``.ci/``): that path from the repo
  root (in a crate's README also ``src/``, from the crate's folder or the root), after dropping a
  ``:line`` or pytest ``::test`` suffix (the test must then be defined in the file) and trailing
  punctuation. A Cargo example by name (``examples/step_loop``,
  ``target/release/examples/step_loop``) must be some ``crates/*/examples/<name>.rs``;
- a bare ``.py``, ``.rs`` or ``.toml`` file name (``tasks.py``, ``Cargo.toml``): some file of that
  name in the source tree (which one the sentence around it says);
- a dotted name ``aaria.x.y`` anywhere in a code span (``aaria.identify.fit``,
  ``help(aaria.AariaReachEnv)``, ``aaria.Imu(spec=...)``), or ``Name.x`` where ``Name`` is a class
  ``aaria`` exports (``Robot.simulate``): import the longest importable module prefix, then getattr
  the rest. A name is skipped only when importing it needs an optional dependency (an extra of
  the package) that is not installed and is not one the tests always have (torch, gymnasium,
  stable-baselines3, scipy).

Not checked: paths under folders a user or a build makes (``data/swing``, ``out/shards/``), globs
(``*``) and placeholders (``<name>``, ``{slot}``).
"""

from __future__ import annotations

import importlib
import re
from collections.abc import Iterator
from pathlib import Path

from aaria._optional import EXTRAS
from aaria.errors import MissingDependencyError

ROOT = Path(__file__).resolve().parents[2]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md")), *sorted((ROOT / "crates").glob("*/README.md"))]
SOURCE_FOLDERS = ("python", "crates", "examples", "scripts", "benches", "tests", "docs", "envs", ".ci")
#: Installed wherever the tests run: a name needing one of them never skips.
TEST_DEPENDENCIES = {"torch", "gymnasium", "stable_baselines3", "scipy", "numpy"}

SPAN = re.compile(r"`([^`]+)`")
LINK = re.compile(r"\[[^\]]*\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)")
FOLDERS = "|".join(re.escape(f) for f in (*SOURCE_FOLDERS, "src"))  # src/: in a crate's README
PATH = re.compile(rf"(?<![\w./*-])(?:(?:{FOLDERS})/|target/[\w-]+/examples/)[^\s`'\"(),;\[\]]*")
BARE_FILE = re.compile(r"(?<![\w./*<{-])[\w-][\w.-]*\.(?:py|rs|toml)(?![\w/*])")
DOTTED = re.compile(r"(?<![\w./-])([A-Za-z_]\w*)((?:\.[A-Za-z_]\w*)+)")


def lines_of(text: str, start: int) -> int:
    return text.count("\n", 0, start) + 1


def prose(path: Path) -> str:
    """The file's text with fenced code blocks blanked (line numbers kept)."""
    out: list[str] = []
    fenced = False
    for line in path.read_text(encoding="utf-8").splitlines():
        if line.lstrip().startswith(("```", "~~~")):
            fenced = not fenced
            out.append("")
        else:
            out.append("" if fenced else line)
    return "\n".join(out)


def spans(path: Path) -> Iterator[tuple[int, str]]:
    """(line, text) of every inline code span; a span may wrap onto the next line."""
    text = prose(path)
    for m in SPAN.finditer(text):
        yield lines_of(text, m.start()), " ".join(m.group(1).split())


def links(path: Path) -> Iterator[tuple[int, str]]:
    """(line, target) of every Markdown link outside code."""
    text = SPAN.sub(lambda m: re.sub(r"[^\n]", " ", m.group(0)), prose(path))
    for m in LINK.finditer(text):
        yield lines_of(text, m.start()), m.group(1)


def source_files() -> set[str]:
    """Names of the files in the source tree (not target/, .git/, caches)."""
    skip = {"target", ".git", "__pycache__", ".pytest_cache", ".ruff_cache", "node_modules"}
    names: set[str] = set()
    for folder in [ROOT, *(ROOT / f for f in SOURCE_FOLDERS)]:
        paths = folder.iterdir() if folder == ROOT else folder.rglob("*")
        names.update(p.name for p in paths if p.is_file() and not skip.intersection(p.relative_to(ROOT).parts))
    return names


def cargo_example(path: str) -> bool:
    name = path.rstrip("/").rsplit("/", 1)[-1]
    return bool(list(ROOT.glob(f"crates/*/examples/{name}.rs")))


def path_problem(path: str, bases: tuple[Path, ...] = (ROOT,)) -> str | None:
    """Why a repo path named in a code span does not resolve from any of `bases`, or None."""
    path = path.rstrip(".,:;!?")
    if any(c in path for c in "*<>{}"):
        return None  # a glob or a placeholder
    path, _, test = path.partition("::")
    test = test.rsplit("::", 1)[-1].split("[")[0]  # a method of a test class; parameters dropped
    path = re.sub(r":\d+(?:-\d+)?$", "", path)
    if path.startswith("target/"):
        return None if cargo_example(path) else "no such Cargo example"
    found = next((base / path for base in bases if (base / path).exists()), None)
    if found is None:
        if path.startswith("examples/") and "." not in path.rsplit("/", 1)[-1] and cargo_example(path):
            return None
        return "no such file or folder"
    if test and not re.search(rf"^\s*(?:async\s+)?def {re.escape(test)}\(", found.read_text(encoding="utf-8"), re.MULTILINE):
        return f"no test {test} in it"
    return None


def link_problem(doc: Path, target: str) -> str | None:
    if re.match(r"[a-z][\w+.-]*:", target) or target.startswith("#"):
        return None  # a URL (https:, mailto:) or an anchor in the same file
    target = target.split("#", 1)[0]
    return None if (doc.parent / target).exists() else "no such file or folder"


class Missing(Exception):
    """An optional dependency the tests need not have is not installed."""


def missing_dependency(exc: BaseException) -> str | None:
    """The optional dependency whose absence `exc` reports (through its causes), or None."""
    optional = False
    cause: BaseException | None = exc
    while cause is not None:
        optional |= isinstance(cause, MissingDependencyError)
        name = cause.name if isinstance(cause, ImportError) else None
        if name and not name.startswith("aaria"):
            top = name.split(".")[0]
            return top if optional or top in EXTRAS else None
        cause = cause.__cause__
    return None


def resolve(dotted: str) -> object:
    """The object `dotted` names: the longest importable module prefix, then attributes."""
    parts = dotted.split(".")
    for i in range(len(parts), 0, -1):
        module = ".".join(parts[:i])
        try:
            obj: object = importlib.import_module(module)
        except ImportError as exc:
            if exc.name and (exc.name == module or module.startswith(f"{exc.name}.")):
                continue  # not a module: an attribute of a shorter prefix
            missing = missing_dependency(exc)
            if missing and missing not in TEST_DEPENDENCIES:
                raise Missing(missing) from exc
            raise
        for attr in parts[i:]:
            obj = getattr(obj, attr)
        return obj
    raise ImportError(dotted)


def symbol_problem(dotted: str) -> str | None:
    try:
        resolve(dotted)
    except Missing:
        return None
    except (ImportError, AttributeError) as exc:
        return f"does not resolve ({type(exc).__name__}: {exc})"
    return None


def references() -> Iterator[tuple[str, str, str | None]]:
    """(where, what, problem) of every checked reference of the docs."""
    import aaria

    classes = {n for n in dir(aaria) if n[:1].isupper() and isinstance(getattr(aaria, n), type)}
    files = source_files()
    for doc in DOCS:
        name = doc.relative_to(ROOT).as_posix()
        crate = doc.parent if doc.parent.parent == ROOT / "crates" else None
        bases = (ROOT,) if crate is None else (crate, ROOT)
        for line, target in links(doc):
            yield f"{name}:{line}", f"link ({target})", link_problem(doc, target)
        for line, span in spans(doc):
            where = f"{name}:{line}"
            for m in PATH.finditer(span):
                if crate is None and m.group(0).startswith("src/"):
                    continue  # a crate's src/, which the sentence around it names
                yield where, f"`{span}`: {m.group(0)}", path_problem(m.group(0), bases)
            for m in BARE_FILE.finditer(span):
                yield where, f"`{span}`: {m.group(0)}", None if m.group(0) in files else "no file of that name"
            for m in DOTTED.finditer(span):
                head, rest = m.group(1), m.group(2)
                if head == "aaria":
                    yield where, f"`{span}`: {head}{rest}", symbol_problem(head + rest)
                elif head in classes:
                    yield where, f"`{span}`: {head}{rest}", symbol_problem(f"aaria.{head}{rest}")


def test_docs_name_only_paths_and_symbols_that_exist() -> None:
    checked = list(references())
    assert len(checked) > 300, "the scan found almost nothing: has the docs' layout changed?"
    bad = [f"{where}: {what}: {problem}" for where, what, problem in checked if problem]
    assert not bad, f"{len(bad)} of {len(checked)} references in the docs do not resolve:\n" + "\n".join(bad)
