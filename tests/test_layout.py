"""The source layout stays as the README's layout table and the crates' READMEs describe it: one
home per concept, crates that depend only downwards, no module that depends back on a module
depending on it (Rust modules by their ``crate::``/``super::`` paths, the Python package by its
imports), and no private name of one Python module used by another."""

from __future__ import annotations

import ast
import re
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
CRATES = sorted(p.parent.name for p in (ROOT / "crates").glob("*/Cargo.toml"))
#: What each crate may depend on among Aaria's crates (the layering of the README).
ALLOWED = {
    "dynamics": set(),
    "imu": set(),
    "robot": {"dynamics", "imu"},
    "env": {"dynamics", "robot"},
    "dataset": {"dynamics", "robot"},
    "render": {"dynamics", "imu", "robot"},
    "python": {"dataset", "dynamics", "env", "imu", "render", "robot"},
}


def strongly_connected(graph: dict[str, set[str]]) -> list[list[str]]:
    """The cycles of `graph` as its strongly connected components of more than one node."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    found: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def rust_modules(src: Path) -> dict[str, Path]:
    """Module path (``lanes::simd``) -> file of every module of a crate's ``src``."""
    out = {}
    for path in src.rglob("*.rs"):
        name = path.relative_to(src).with_suffix("").as_posix().removesuffix("/mod").replace("/", "::")
        out[name] = path
    return out


def rust_module_graph(src: Path) -> dict[str, set[str]]:
    modules = rust_modules(src)
    graph: dict[str, set[str]] = {}
    for name, path in modules.items():
        if name in ("lib", "main"):
            continue
        parent = name.rsplit("::", 1)[0] if "::" in name else ""
        deps = set()
        for line in path.read_text(encoding="utf-8").splitlines():
            if line.strip().startswith("//"):
                continue
            for used in re.findall(r"crate::([a-z_]+(?:::[a-z_]+)?)", line):
                deps.add(used if used in modules else used.split("::")[0])
            for used in re.findall(r"super::([a-z_]+)", line):
                deps.add(f"{parent}::{used}" if parent else used)
        graph[name] = {d for d in deps if d in modules and d not in (name, "lib")}
    return graph


@pytest.mark.parametrize("crate", CRATES)
def test_no_rust_module_depends_back_on_its_dependents(crate: str) -> None:
    cycles = strongly_connected(rust_module_graph(ROOT / "crates" / crate / "src"))
    assert not cycles, f"crates/{crate}: modules that depend on each other: {cycles}"


@pytest.mark.parametrize("crate", CRATES)
def test_crates_depend_only_downwards(crate: str) -> None:
    manifest = tomllib.loads((ROOT / "crates" / crate / "Cargo.toml").read_text(encoding="utf-8"))
    used = {name.removeprefix("aaria-") for name in manifest.get("dependencies", {}) if name.startswith("aaria-")}
    assert crate in ALLOWED, f"crates/{crate} is not in the layering of this test (and of the README)"
    assert used <= ALLOWED[crate], f"crates/{crate} depends on {sorted(used - ALLOWED[crate])}"


@pytest.mark.parametrize("crate", CRATES)
def test_every_crate_says_what_it_owns_and_must_not_know(crate: str) -> None:
    readme = ROOT / "crates" / crate / "README.md"
    assert readme.is_file(), f"crates/{crate} has no README.md"
    text = readme.read_text(encoding="utf-8")
    assert "**Owns" in text and "**Must not" in text, f"crates/{crate}/README.md lacks its Owns / Must not know"
    layout = (ROOT / "README.md").read_text(encoding="utf-8")
    assert f"| `crates/{crate}` |" in layout, f"the README's layout table has no row for crates/{crate}"


PACKAGE = ROOT / "python" / "aaria"


def is_module(dotted: str) -> bool:
    """True when `dotted` (``aaria.envs.docs``) is a module or package of the source tree (the
    native ``aaria._core`` by its stub)."""
    base = ROOT / "python" / Path(*dotted.split("."))
    return base.with_suffix(".py").is_file() or base.with_suffix(".pyi").is_file() or (base / "__init__.py").is_file()


def python_imports() -> dict[str, tuple[set[str], set[str]]]:
    """Module -> (the package's modules it imports, the private names it imports from another
    module, as ``module.name``). A private submodule (``aaria._core``) is a module, not a name."""
    out = {}
    for path in PACKAGE.rglob("*.py"):
        parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        modules, private = set(), set()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom) and node.module and node.module.split(".")[0] == "aaria":
                modules.add(node.module)
                for alias in node.names:
                    full = f"{node.module}.{alias.name}"
                    if is_module(full):
                        modules.add(full)
                    elif alias.name.startswith("_") and not alias.name.startswith("__"):
                        private.add(full)
            elif isinstance(node, ast.Import):
                modules.update(a.name for a in node.names if a.name.split(".")[0] == "aaria")
        out[name] = (modules, private)
    return out


def test_no_python_module_imports_a_private_name_of_another() -> None:
    offenders = sorted(f"{module} imports {name}" for module, (_, private) in python_imports().items() for name in private)
    assert not offenders, offenders


def test_the_python_package_has_no_import_cycle_between_its_subpackages() -> None:
    graph: dict[str, set[str]] = {}
    for module, (imports, _) in python_imports().items():
        top = ".".join(module.split(".")[:2])
        graph.setdefault(top, set()).update(".".join(m.split(".")[:2]) for m in imports)
    for top, deps in graph.items():
        deps.discard(top)
        deps.discard("aaria")  # the package root only re-exports; importing it is importing the API
    cycles = strongly_connected(graph)
    assert not cycles, f"subpackages that import each other: {cycles}"


def test_the_native_module_never_calls_into_the_python_package() -> None:
    """The native module reads specs, robots and URDFs itself (crates/python/src/sources.rs, the
    robot's source resolved by crates/robot/src/resolve.rs): it imports no module of the `aaria`
    package (numpy's are fine; the exception classes of `aaria.errors` are bound by
    `import_exception!`, not called)."""
    calls = re.compile(r"""\.import\(\s*"aaria""")
    found = [
        f"{p.relative_to(ROOT)}:{n}"
        for p in sorted((ROOT / "crates" / "python" / "src").rglob("*.rs"))
        for n, line in enumerate(p.read_text().splitlines(), 1)
        if calls.search(line)
    ]
    assert not found, f"native calls into the Python package: {found}"


def test_a_spec_names_its_robot_in_one_place() -> None:
    """`preset` and `urdf` robot sections are resolved in crates/robot/src/resolve.rs only: no
    Python module reads a preset file or turns a preset or URDF into a nominal robot itself."""
    found = [str(p.relative_to(ROOT)) for p in sorted(PACKAGE.rglob("*.py")) if re.search(r'\[\s*"nominal"\s*\]\s*=|"preset"\s+in\s', p.read_text())]
    assert not found, f"robot sections resolved outside crates/robot/src/resolve.rs: {found}"
    assert not list(PACKAGE.glob("presets/*.json")), "the presets are crates/robot/presets/*.json, embedded in the core"


def test_every_core_error_is_mapped_by_name() -> None:
    """The binding maps each variant of each core error to its exception class by name: no
    wildcard arm in crates/python/src/errors.rs and no `#[non_exhaustive]` core error enum, so a
    new variant fails to compile until it is mapped."""
    mapping = (ROOT / "crates" / "python" / "src" / "errors.rs").read_text()
    assert not re.findall(r"^\s*(?:_|other)\s*=>", mapping, re.MULTILINE), "a wildcard arm in the error mapping"
    marked = [
        str(p.relative_to(ROOT))
        for p in sorted((ROOT / "crates").glob("*/src/**/*.rs"))
        if re.search(r"#\[non_exhaustive\]\s*pub enum \w*Error", p.read_text())
    ]
    assert not marked, f"non-exhaustive error enums: {marked}"


def test_a_task_keeps_its_state_in_its_module() -> None:
    """One environment (`Sim`, crates/env/src/sim.rs) holds the one task it has
    (`TaskState`, crates/env/src/task/mod.rs): no task's state — estimator, truth, known
    kinematics, estimate error — is a field of `Sim`."""
    source = (ROOT / "crates" / "env" / "src" / "sim.rs").read_text()
    body = source[source.index("pub struct Sim {") :]
    fields = set(re.findall(r"^\s+(?:pub(?:\(crate\))?\s+)?(\w+):", body[: body.index("\n}\n")], re.MULTILINE))
    assert "task" in fields, "Sim holds its task"
    assert not fields & {"estimator", "truth", "kinematics", "estimate_error", "prior", "nominal"}, sorted(fields)


def test_the_environments_and_the_generator_step_through_the_engine_entry() -> None:
    """The dynamics' engine (crates/dynamics/src/engine/: `advance_group` / `evaluate_group`, and
    `StructureGroup` for robots of one structure) is the one step path of the environments and
    the dataset generator: neither calls a stepper of the dynamics (`advance`, `step`,
    `advance_lanes`, `evaluate_lanes`, `euler_step_lanes`, `aba_lanes`) itself."""
    names = r"advance|step|advance_lanes|evaluate_lanes|euler_step_lanes|aba_lanes"
    stepper = re.compile(rf"\b({names})\s*\(")
    found = []
    for crate in ("env", "dataset"):
        for path in sorted((ROOT / "crates" / crate / "src").rglob("*.rs")):
            source = path.read_text()
            imported = set(
                re.findall(
                    r"\b(advance|step|advance_lanes|evaluate_lanes|euler_step_lanes)\b", " ".join(re.findall(r"use aaria_dynamics::[^;]*;", source, re.DOTALL))
                )
            )
            called = {m.group(1) for m in stepper.finditer(source) if m.group(1) in imported or f"aaria_dynamics::{m.group(1)}(" in source}
            found += [f"{path.relative_to(ROOT)}: {name}" for name in sorted(called)]
    assert not found, f"steps outside the engine entry: {found}"
