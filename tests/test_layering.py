"""The physics modules never import the request schema: only the orchestration resolves a request.

``simcore.mission`` turns a request into parameter objects (clouds, trajectory, profile inputs);
the modules below it take those objects. The check reads each module's source with ``ast``, so it
sees every import, including one inside a function.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SIMCORE = ROOT / "simcore"
REQUEST = "simcore.request"

#: Modules that must not import the request schema, directly or lazily.
PHYSICS = sorted(
    [
        *(
            SIMCORE / name
            for name in (
                "atmosphere.py",
                "battery.py",
                "clearsky.py",
                "climate.py",
                "climates.py",
                "clock.py",
                "clouds.py",
                "gravity.py",
                "patterns.py",
                "profile.py",
                "profile_cache.py",
                "pv.py",
                "site.py",
                "sun.py",
                "temperature.py",
                "trajectory.py",
            )
        ),
        *(SIMCORE / "aircraft").glob("*.py"),
        *(SIMCORE / "autopilot").glob("*.py"),
    ]
)


def module_name(path: Path) -> str:
    """Dotted name of a module file under the repository root (a package's ``__init__`` is the package)."""
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def imported_modules(source: str, module: str, is_package: bool = False) -> set[str]:
    """Every module that ``source`` (the text of ``module``) imports, relative imports resolved.

    ``from a import b`` yields both ``a`` and ``a.b`` (``b`` may be a submodule).
    """
    package = module.split(".") if is_package else module.split(".")[:-1]
    found: set[str] = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base_parts = package[: len(package) - node.level + 1] if node.level else []
            base = ".".join([*base_parts, *([node.module] if node.module else [])])
            found.add(base)
            found.update(f"{base}.{alias.name}" for alias in node.names)
    return found


def imports_request(path: Path) -> bool:
    """Whether the module at ``path`` imports :mod:`simcore.request` (or something inside it)."""
    names = imported_modules(path.read_text(), module_name(path), is_package=path.name == "__init__.py")
    return any(name == REQUEST or name.startswith(REQUEST + ".") for name in names)


@pytest.mark.parametrize("path", PHYSICS, ids=lambda p: str(p.relative_to(ROOT)))
def test_physics_module_does_not_import_the_request(path: Path) -> None:
    assert path.exists()
    assert not imports_request(path), f"{path.relative_to(ROOT)} imports {REQUEST}"


@pytest.mark.parametrize(
    "source",
    [
        "from simcore.request import Clouds",
        "import simcore.request",
        "import simcore.request as schema",
        "from simcore import request",
        "from .. import request",
        "from ..request import Mission",
        "def lazy():\n    from simcore.request import Mission\n    return Mission",
    ],
)
def test_the_check_sees_every_form_of_import(source: str) -> None:
    names = imported_modules(source, "simcore.aircraft.flight")
    assert any(name == REQUEST or name.startswith(REQUEST + ".") for name in names)


def test_the_check_lets_other_imports_pass() -> None:
    names = imported_modules("from simcore import requestor\nimport simcore.requests\n", "simcore.aircraft.flight")
    assert not any(name == REQUEST or name.startswith(REQUEST + ".") for name in names)


def test_the_orchestration_resolves_the_request() -> None:
    # The conversion lives in simcore.mission; if it ever stopped importing the request, the
    # parametrised check above would be guarding modules that no longer matter.
    assert imports_request(SIMCORE / "mission.py")
