"""What is installed at each extension point: the registries, their classes and packages.

``powdercompact check`` (without a scene) prints :func:`installed_table`; a class registered
by a plugin's entry point is listed with the distribution that provides it.
"""

from __future__ import annotations

from powdercompact.comparators import MODELS
from powdercompact.contact import WALLS
from powdercompact.loadpaths import LOADPATHS
from powdercompact.materials import MATERIALS
from powdercompact.registry import Registry

# (heading, registry, the scene key that names a class of it)
EXTENSION_POINTS: tuple[tuple[str, Registry, str], ...] = (
    ("materials", MATERIALS, "[material] model"),
    ("load paths", LOADPATHS, "[[load.stage]] kind"),
    ("walls", WALLS, "[walls.top] shape"),
    ("comparators", MODELS, "powdercompact models"),
)


def _parameters(entry) -> str:
    shown = []
    for key, default in entry.parameters.items():
        shown.append(key if default is ... else f"{key}={default!r}")
    return ", ".join(shown)


def installed_table() -> str:
    """One block per extension point: name, package, declared parameters, summary."""
    lines = []
    for heading, registry, where in EXTENSION_POINTS:
        entries = registry.entries()
        lines.append(f"{heading} ({where}; entry-point group {registry.group}): "
                     f"{len(entries)}")
        width = max((len(e.name) for e in entries), default=0)
        for e in entries:
            params = _parameters(e) if heading != "comparators" else ""
            lines.append(f"  {e.name:<{width}}  {e.package}"
                         + (f"  [{params}]" if params else "") + f"  {e.summary}")
    return "\n".join(lines) + "\n"
