"""The package's layers (docs/architecture.md): a module imports only from its own layer and the
layers above it. Every import is read, those inside functions included."""

import ast
from pathlib import Path

import pytest

import enginelab

PACKAGE = Path(enginelab.__file__).parent
#: the layers from the top down; a module's layer is its folder, or its name at the package's top
LAYERS = (
    ("errors", "cache"),
    ("units",),
    ("io",),
    ("params",),
    ("physics",),
    ("core",),
    ("components",),
    ("assemblies",),
    ("scenarios",),
    ("presets",),
    ("analysis",),
    ("control",),
    ("plotting",),
    ("cli", "__main__"),
)
RANK = {name: rank for rank, names in enumerate(LAYERS) for name in names}
#: what may sit at the package's top, beside the layer folders
TOP_MODULES = {"__init__", "__main__", "errors", "cache", "units", "params"}


def _modules():
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = path.relative_to(PACKAGE).with_suffix("").parts
        yield path, parts


def _imported(source: str, parts: tuple[str, ...]):
    """(line, the enginelab module an import names, below the package: ``core.simulation``) for
    each import in the ``source`` of the module at ``parts``."""
    package = list(parts[:-1])  # the package the module is in (an __init__ is in its own)
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.ImportFrom) and node.level:
            base = package[:len(package) - (node.level - 1)]
            target = base + (node.module.split(".") if node.module else [])
            names = [alias.name for alias in node.names] if not target else [None]
            for name in names:  # ``from . import x`` imports the module x
                yield node.lineno, ".".join(target + ([name] if name else []))
        elif isinstance(node, ast.ImportFrom) and (node.module or "").split(".")[0] == "enginelab":
            yield node.lineno, node.module.partition(".")[2]
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.split(".")[0] == "enginelab":
                    yield node.lineno, alias.name.partition(".")[2]


def _layer(dotted: str) -> str | None:
    """The layer of a module below the package; None for the package itself and its names
    (``from .. import __version__``)."""
    head = dotted.split(".")[0]
    return head if head in RANK else None


def test_every_module_belongs_to_a_layer():
    strays = [str(path.relative_to(PACKAGE)) for path, parts in _modules()
              if (parts[0] not in TOP_MODULES if len(parts) == 1 else parts[0] not in RANK)]
    assert not strays, f"modules outside the layers: {strays}"


@pytest.mark.parametrize("path, parts", list(_modules()), ids=lambda value: "/".join(value)
                         if isinstance(value, tuple) else "")
def test_no_module_imports_a_layer_below_its_own(path, parts):
    own = _layer(".".join(parts)) if parts[0] != "__init__" else None
    if own is None:
        return
    below = [f"line {line}: {target}" for line, target in _imported(path.read_text(), parts)
             if (layer := _layer(target)) is not None and RANK[layer] > RANK[own]]
    assert not below, f"{path.relative_to(PACKAGE)} ({own}) imports layers below it: {below}"


def test_the_check_sees_imports_from_below_inside_functions():
    source = ("import numpy\nfrom ..physics import gas\n\ndef f():\n    from ..cli import common\n"
              "    import enginelab.plotting\n")
    assert list(_imported(source, ("core", "probe"))) == [(2, "physics"), (5, "cli"), (6, "plotting")]
    assert list(_imported("from . import units\n", ("__init__",))) == [(1, "units")]
