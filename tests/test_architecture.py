"""The package layout: layers import only downwards, and no module imports itself round a cycle.

Every import counts, also those inside functions (a lazy import is still a dependency)."""

import ast
from pathlib import Path

PKG = Path(__file__).resolve().parents[1] / "fmu_src" / "drillstring"

# reading order, top layer first (the README's layout table lists the same)
LAYERS = ("cli", "calibrate", "sweeps", "studies", "cosim", "fmi", "analysis", "integrate", "model", "core", "base")
BASE = {"errors", "paper", "__init__"}


TOP = {"cli", "build"}        # the command line and the product build (FMUs + SSP)


def layer_of(module: str) -> str:
    head = module.split(".")[0]
    return "base" if head in BASE else "cli" if head in TOP else head


def package_modules() -> dict:
    """{dotted module name under drillstring: path} of the package's Python modules (the FMU slave
    scripts and the plumbing in fmi/ are FMU resources that import by top-level names: included,
    their imports of ``drillstring.*`` count like any other)."""
    out = {}
    for p in sorted(PKG.rglob("*.py")):
        rel = p.relative_to(PKG).with_suffix("")
        parts = list(rel.parts)
        if parts[-1] == "__init__" and len(parts) > 1:
            parts = parts[:-1]
        out[".".join(parts)] = p
    return out


def imports_of(module: str, path: Path, known: set) -> set:
    is_pkg = path.name == "__init__.py"
    here = module.split(".") if is_pkg else module.split(".")[:-1]
    found = set()

    def add(name):
        # the longest known module prefix of a dotted name
        parts = name.split(".")
        for n in range(len(parts), 0, -1):
            cand = ".".join(parts[:n])
            if cand in known:
                found.add(cand)
                return

    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            for a in node.names:
                if a.name.startswith("drillstring."):
                    add(a.name[len("drillstring."):])
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = here[:len(here) - (node.level - 1)] if node.level > 1 else here
                prefix = ".".join(base + ([node.module] if node.module else []))
            elif node.module and node.module.startswith("drillstring."):
                prefix = node.module[len("drillstring."):]
            elif node.module == "drillstring":
                prefix = ""
            else:
                continue
            for a in node.names:
                target = f"{prefix}.{a.name}" if prefix else a.name
                if target in known:
                    found.add(target)
                elif prefix:
                    add(prefix)
    found.discard(module)
    return found


def graph() -> dict:
    mods = package_modules()
    known = set(mods)
    return {m: imports_of(m, p, known) for m, p in mods.items()}


def find_cycle(g: dict):
    state = {}
    stack = []

    def visit(m):
        state[m] = 1
        stack.append(m)
        for n in sorted(g.get(m, ())):
            if n not in g:
                continue
            # a package's __init__ importing its own submodules is not a dependency cycle
            if m and n.startswith(m + ".") and PKG.joinpath(*m.split("."), "__init__.py").exists():
                continue
            if state.get(n) == 1:
                return stack[stack.index(n):] + [n]
            if n not in state:
                c = visit(n)
                if c:
                    return c
        stack.pop()
        state[m] = 2
        return None

    for m in sorted(g):
        if m not in state:
            c = visit(m)
            if c:
                return c
    return None


def test_the_walker_sees_lazy_and_relative_imports():
    g = graph()
    assert "model.fe" in g["model.modal"] or "model.chain" in g["model.modal"]
    assert "studies.scenario" in g["studies.study"]          # relative, module level
    assert "fmi.build" in g["cosim.master"]                  # inside a function
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b"}, "b": set()}) is None


def test_no_import_cycles():
    cycle = find_cycle(graph())
    assert cycle is None, "import cycle: " + " -> ".join(cycle)


def test_layers_import_only_downwards():
    order = {name: i for i, name in enumerate(LAYERS)}
    bad = []
    for m, deps in graph().items():
        lm = layer_of(m)
        assert lm in order, f"module {m} is in no layer of {LAYERS}"
        for d in deps:
            if order[layer_of(d)] < order[lm]:
                bad.append(f"{m} ({lm}) imports {d} ({layer_of(d)})")
    assert not bad, "\n".join(bad)


def test_readme_layout_table_lists_the_layers_in_reading_order():
    readme = (PKG.parents[1] / "README.md").read_text()
    section = readme.split("## Layout", 1)[1].split("\n## ", 1)[0]
    rows = [line.split("|")[1].strip() for line in section.splitlines() if line.startswith("| ") and "---" not in line]
    named = []
    for cell in rows[1:]:                       # skip the header row
        first = cell.split(",")[0].strip().strip("`").rstrip("/")
        named.append("cli" if first in ("cli.py", "build.py") else first)
    assert named == list(LAYERS), named
    for layer in LAYERS[1:-1]:                  # every subpackage the table names exists
        assert (PKG / layer / "__init__.py").is_file(), layer
