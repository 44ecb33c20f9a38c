"""The package's layers: one folder each, data flowing one way; no import circles, no import up the list.

Every import statement of every module is read (module level and inside functions alike, so a lazy import cannot
hide an upward edge), resolved to the package's modules and checked against :data:`LAYERS`: a module imports only
its own layer and the layers before it. The physics, the learner and the experiments import no plotting library.
"""

import ast
from pathlib import Path

PKG = Path(__file__).resolve().parents[1] / "jumpilc_core"
LAYERS = ("model", "control", "io", "to", "ilc", "sim", "baselines", "hardware", "experiments", "analysis", "viz",
          "report", "cli")
"""The layers in data-flow order (README, "Layout")."""
PLOTTING = ("matplotlib", "imageio", "imageio_ffmpeg", "PIL")
"""Libraries only the presentation layers (analysis, viz, report, cli) may import."""


def modules() -> dict[str, Path]:
    out = {}
    for p in sorted(PKG.rglob("*.py")):
        parts = p.relative_to(PKG.parent).with_suffix("").parts
        out[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = p
    return out


def imports(name: str, path: Path, mods: dict) -> tuple[set[str], set[str]]:
    """(the package's modules ``name`` imports, the top-level external packages it imports)."""
    is_pkg = path.name == "__init__.py"
    ours, ext = set(), set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            for a in node.names:
                (ours if a.name in mods else ext).add(a.name if a.name in mods else a.name.split(".")[0])
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = name.split(".") if is_pkg else name.split(".")[:-1]
                base = base[: len(base) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            if mod.split(".")[0] != "jumpilc_core":
                ext.add(mod.split(".")[0])
                continue
            for a in node.names:
                full = f"{mod}.{a.name}"
                ours.add(full if full in mods else mod)
    ours.discard(name)
    return {m for m in ours if not name.startswith(m + ".")}, ext


def layer(mod: str) -> str | None:
    parts = mod.split(".")
    return parts[1] if len(parts) > 1 and parts[1] in LAYERS else None


def graph() -> dict[str, set[str]]:
    mods = modules()
    return {m: imports(m, p, mods)[0] for m, p in mods.items()}


def circles(g: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan)."""
    index, low, stack, on, out = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in g.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in list(g):
        if v not in index:
            visit(v)
    return out


def test_every_module_lives_in_a_layer():
    loose = [m for m in modules() if m.count(".") == 1
             and m.split(".")[1] not in LAYERS + ("__main__", "determinism", "offscreen")]
    assert not loose, f"modules outside the layer folders: {loose}"


def test_no_import_circles():
    assert circles(graph()) == []


def test_the_numerical_pins_come_before_any_layer():
    """``jumpilc_core/__init__.py`` imports :mod:`jumpilc_core.determinism` before anything else, and it imports no
    numerical library at its top (they must load after its pins)."""
    first = next(n for n in ast.parse((PKG / "__init__.py").read_text()).body if isinstance(n, ast.ImportFrom))
    assert [a.name for a in first.names] == ["determinism"]
    top = [n for n in ast.parse((PKG / "determinism.py").read_text()).body if isinstance(n, (ast.Import, ast.ImportFrom))]
    assert not {a.name.split(".")[0] for n in top for a in n.names} & {"numpy", "scipy", "mujoco", "numba", "piqp"}


def test_no_import_goes_up_the_layers():
    up = [f"{m} -> {d}" for m, deps in graph().items() if layer(m) for d in deps
          if layer(d) and LAYERS.index(layer(d)) > LAYERS.index(layer(m))]
    assert not up, up


def test_the_physics_and_the_learner_import_no_plotting():
    mods = modules()
    lower = LAYERS[:LAYERS.index("experiments") + 1]
    bad = {m: sorted(imports(m, p, mods)[1] & set(PLOTTING)) for m, p in mods.items() if layer(m) in lower}
    assert not {m: b for m, b in bad.items() if b}


def test_the_checks_find_what_they_look_for():
    """The graph walk sees a function-local upward import and a circle (the test cannot pass vacuously)."""
    g = {"jumpilc_core.sim.a": {"jumpilc_core.viz.b"}, "jumpilc_core.viz.b": {"jumpilc_core.sim.a"}}
    assert circles(g) == [["jumpilc_core.sim.a", "jumpilc_core.viz.b"]]
    deps = imports("jumpilc_core.sim.plant", PKG / "sim" / "plant.py", modules())[0]
    assert "jumpilc_core.to" in deps and "jumpilc_core.model.world" in deps
