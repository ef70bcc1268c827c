"""The code's shape, checked: layers without upward imports or cycles (function-local imports
included), no private attribute reached from tests or benchmarks, dispatch codes equal to the
kernels' #defines, and each kernel header's signatures equal to the kernels it documents."""

import ast
import re
from pathlib import Path

import pytest

from clshade import codes
from clshade.paths import kernel_dir

ROOT = Path(__file__).resolve().parent.parent
PKG = ROOT / "clshade"

#: lowest first; a module may import its own layer (without a cycle) or any below
LAYERS = [
    ("clshade.errors", "clshade.paths", "clshade.mathutil", "clshade.validate", "clshade.codes",
     "clshade.excerpts", "clshade.version"),
    ("clshade.scene", "clshade.shadows.filters", "clshade.shadows.frusta", "clshade.motion.plan"),
    ("clshade.gpu",),
    ("clshade.raster",),
    ("clshade.frame",),
    ("clshade.passes", "clshade.shadows.passes", "clshade.shadows.maps", "clshade.motion.passes",
     "clshade.motion.reference"),
    ("clshade.pipeline",),
    ("clshade.renderer", "clshade.kernels"),
    ("clshade.apps.output", "clshade.apps.docs", "clshade.apps.sequence"),
    ("clshade.apps.batch", "clshade.apps.figures"),
    ("clshade.apps.cli",),
    ("clshade.__main__",),
]


def _modules() -> dict[str, Path]:
    out = {}
    for p in PKG.rglob("*.py"):
        parts = p.relative_to(ROOT).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        out[name] = p
    return out


MODULES = _modules()


#: packages whose __init__ is a docstring alone (their modules have layers of their own)
EMPTY_PACKAGES = ("clshade.apps", "clshade.frame", "clshade.gpu", "clshade.motion",
                  "clshade.passes", "clshade.raster", "clshade.shadows")


def _layer(module: str) -> int:
    if module in EMPTY_PACKAGES:
        return 0
    best = None
    for i, group in enumerate(LAYERS):
        for prefix in group:
            if module == prefix or module.startswith(prefix + "."):
                if best is None or len(prefix) > best[1]:
                    best = (i, len(prefix))
    assert best is not None or module == "clshade", f"{module} has no layer in this test"
    return len(LAYERS) if best is None else best[0]


def _imports(module: str) -> set[str]:
    """Every clshade module ``module`` imports, anywhere in the file."""
    path = MODULES[module]
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names if a.name.startswith("clshade")}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if not target.startswith("clshade"):
                continue
            for a in node.names:  # "from . import validate" names a module
                sub = f"{target}.{a.name}"
                out.add(sub if sub in MODULES else target)
    return {m for m in out if m in MODULES} - {module}


GRAPH = {m: _imports(m) for m in MODULES}


@pytest.mark.parametrize("module", sorted(MODULES))
def test_no_upward_import(module):
    mine = _layer(module)
    up = [m for m in GRAPH[module] if _layer(m) > mine]
    assert not up, f"{module} (layer {mine}) imports from above: {up}"


def test_no_import_cycle():
    """Tarjan's strongly connected components of the import graph: each a single module.
    A package's __init__ re-exporting its own modules is the one cycle allowed."""
    index, low, stack, on, cycles = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in GRAPH[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = set()
            while True:
                w = stack.pop()
                on.discard(w)
                comp.add(w)
                if w == v:
                    break
            if len(comp) > 1:
                cycles.append(sorted(comp))

    for v in sorted(GRAPH):
        if v not in index:
            visit(v)
    assert not cycles, f"import cycles: {cycles}"


def test_empty_packages_are_empty():
    for name in EMPTY_PACKAGES:
        assert not GRAPH[name], f"{name}/__init__.py imports {GRAPH[name]}"


def test_the_checks_find_what_they_look_for():
    """The graph sees function-local imports: the renderer's CLI-free, the CLI's renderer."""
    assert "clshade.renderer" in GRAPH["clshade.apps.cli"]  # imported inside a function
    assert "clshade.apps.output" in GRAPH["clshade.apps.batch"]
    assert _layer("clshade.apps.cli") > _layer("clshade.renderer") > _layer("clshade.gpu.context")


def _private_uses(path: Path) -> list[str]:
    tree = ast.parse(path.read_text())
    bad = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute) and node.attr.startswith("_") \
                and not node.attr.startswith("__"):
            bad.append(f"{path.name}:{node.lineno} .{node.attr}")
        elif isinstance(node, ast.ImportFrom) and (node.module or "").startswith("clshade"):
            bad += [f"{path.name}:{node.lineno} import {a.name}" for a in node.names
                    if a.name.startswith("_")]
    return bad


def test_tests_and_benchmarks_use_no_private_attributes():
    files = [*(ROOT / "tests").glob("*.py"), *(ROOT / "bench").rglob("*.py"),
             *(ROOT / "examples").rglob("*.py")]
    files = [f for f in files if ".venv" not in f.parts]  # (a peer's environment)
    bad = [u for f in files for u in _private_uses(f)]
    assert not bad, bad


def _defines(name: str) -> dict[str, int]:
    text = (kernel_dir() / name).read_text()
    return {k: int(v) for k, v in re.findall(r"^#define\s+(\w+)\s+\(?(-?\d+)\)?\s*$", text, re.M)}


@pytest.mark.parametrize("file,prefix,table", codes.HEADER_CODES,
                         ids=[f"{f}:{p}" for f, p, _ in codes.HEADER_CODES])
def test_dispatch_codes_are_the_kernels_defines(file, prefix, table):
    found = _defines(file)
    for key, value in table.items():
        name = prefix + key.upper()
        assert found.get(name) == value, f"{file}: #define {name} {found.get(name)}, host {value}"


def test_codes_are_the_ones_the_host_uses():
    from clshade.gpu import structs
    from clshade.scene.model import CULL_MODES
    from clshade.shadows import filters

    assert structs.LIGHT_KIND is codes.LIGHT_KIND
    assert set(CULL_MODES) == set(codes.CULL)
    assert all(filters.ShadowFilter(k, 1).code == v for k, v in codes.SHADOW_FILTER.items())


_SIGNATURE = re.compile(r"__kernel\s+(?:__attribute__\(\(.*?\)\)\s+)?void\s+(\w+)\s*\(([^)]*)\)",
                        re.S)


def _params(text: str) -> list[str]:
    out = []
    for p in text.split(","):
        p = re.sub(r"/\*.*?\*/", " ", p, flags=re.S).strip()
        if p:
            out.append(re.findall(r"\w+", p)[-1])
    return out


KERNEL_FILES = sorted(p.name for p in kernel_dir().glob("*.cl"))


@pytest.mark.parametrize("name", KERNEL_FILES)
def test_kernel_headers_give_the_real_signatures(name):
    """Every kernel's header line ``entry(a, b, ...)`` names its parameters, in order."""
    text = (kernel_dir() / name).read_text()
    header = re.match(r"\s*/\*(.*?)\*/", text, re.S).group(1)
    header = re.sub(r"\n\s*\*", " ", header)
    for entry, params in _SIGNATURE.findall(text):
        m = re.search(rf"\b{entry}\(([^)]*)\)", header)
        assert m, f"{name}: {entry} is not in the header comment"
        assert _params(m.group(1)) == _params(params), \
            f"{name}: header {entry}({m.group(1).strip()}) vs kernel ({', '.join(_params(params))})"


@pytest.mark.parametrize("name", sorted(p.name for p in kernel_dir().iterdir()
                                        if p.suffix in (".cl", ".h")))
def test_kernel_headers_cite_files_that_exist(name):
    text = (kernel_dir() / name).read_text()
    for ref in set(re.findall(r"[\w/]+\.(?:cl|h|py|md)\b", text)):
        base = ref.split("/")[-1]
        assert (kernel_dir() / base).exists() or (ROOT / ref).exists(), f"{name} cites {ref}"
