"""One registry mechanism for built-ins and plugins: classes found through entry points.

Every extension point (materials, load paths, walls, comparators) is a :class:`Registry` of
subclasses of one base. A registered class declares the scene keys it takes as a pydantic model
``Parameters`` (a subclass of :class:`Parameters`), which the scene validates its table against
with the same field-named errors as its own tables (scene/plugins.py, docs/extending.md).

A broken plugin is reported with a warning and skipped, never a crash (as xarray's backends do);
two classes under one name are refused with an error naming both packages.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from importlib.metadata import EntryPoint, distributions
from typing import Any, ClassVar

from pydantic import BaseModel, ConfigDict

from powdercompact.errors import PowderCompactError

BUILTIN = "powdercompact"  # the package named for the classes registered by powdercompact itself


class Parameters(BaseModel):
    """Base of every declared parameter set: unknown keys refused, no type coercion, finite
    numbers (the same rules as every scene table)."""

    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False)


class NoParameters(Parameters):
    """The parameter set of a class that takes none."""


class DuplicateNameError(PowderCompactError, ValueError):
    """Two packages register different classes under one name."""


@dataclass(frozen=True)
class Entry:
    """One registered class: its name, the class, the package that provides it."""

    name: str
    cls: type
    package: str

    @property
    def summary(self) -> str:
        """The first line of the class docstring."""
        doc = (self.cls.__doc__ or "").strip()
        return doc.splitlines()[0] if doc else ""

    @property
    def parameters(self) -> dict[str, Any]:
        """Declared parameter -> default (``...`` when required), in declaration order."""
        model = getattr(self.cls, "Parameters", None)
        if model is None:
            return {}
        return {name: (... if f.is_required() else f.default)
                for name, f in model.model_fields.items()}


class Registry:
    """Named classes of one kind, filled from an entry-point group and by ``register``."""

    def __init__(self, group: str, base: type, kind: str | None = None):
        self.group = group
        self.base = base
        self.kind = kind or group.rsplit(".", 1)[-1]  # "materials", "loadpaths", ...
        self._entries: dict[str, Entry] = {}
        self._from_entry_points: set[str] = set()
        self._loaded = False

    def register(self, cls: type, name: str | None = None, package: str | None = None) -> type:
        """Add ``cls`` under ``name`` (default ``cls.name``); usable as a class decorator.

        ``package`` names the distribution providing it (default: the class's top-level
        module). Another class under a name already taken is a :class:`DuplicateNameError`.
        """
        if not (isinstance(cls, type) and issubclass(cls, self.base)):
            raise TypeError(f"{cls!r} is not a subclass of {self.base.__name__}")
        name = name or cls.name
        package = package or cls.__module__.split(".")[0]
        old = self._entries.get(name)
        if old is not None and _qualname(old.cls) != _qualname(cls):
            raise DuplicateNameError(
                f"{self.kind} {name!r} is registered twice: by {old.package} "
                f"({_qualname(old.cls)}) and by {package} ({_qualname(cls)}); uninstall one")
        if old is None:
            self._entries[name] = Entry(name, cls, package)
        return cls

    def _load_entry_points(self) -> None:
        if self._loaded:
            return
        self._loaded = True
        for package, ep in _entry_points(self.group):
            try:
                cls = ep.load()
            except Exception as exc:  # a broken plugin must not break the others
                warnings.warn(
                    f"plugin {ep.name!r} ({ep.value}) in group {self.group!r} was skipped: {exc}",
                    RuntimeWarning,
                    stacklevel=3,
                )
                continue
            known = ep.name in self._entries
            try:
                self.register(cls, ep.name, package)
            except DuplicateNameError:  # refused on every look-up until one is uninstalled
                self.reload_later()
                raise
            if not known:
                self._from_entry_points.add(ep.name)

    def reload(self) -> None:
        """Look at the installed entry points again (after installing a plugin)."""
        self.reload_later()
        self._load_entry_points()

    def reload_later(self) -> None:
        """Forget the entry points: the next look-up reads them again."""
        for name in self._from_entry_points:
            self._entries.pop(name, None)
        self._from_entry_points.clear()
        self._loaded = False

    def names(self) -> list[str]:
        self._load_entry_points()
        return sorted(self._entries)

    def get(self, name: str) -> type:
        self._load_entry_points()
        try:
            return self._entries[name].cls
        except KeyError:
            allowed = ", ".join(self.names()) or "none installed"
            raise KeyError(f"unknown {self.group} entry {name!r}; allowed: {allowed}") from None

    def items(self) -> list[tuple[str, type]]:
        self._load_entry_points()
        return sorted((n, e.cls) for n, e in self._entries.items())

    def entries(self) -> list[Entry]:
        """Every registered class with its package, sorted by name."""
        self._load_entry_points()
        return [self._entries[n] for n in sorted(self._entries)]


def _entry_points(group: str) -> list[tuple[str, EntryPoint]]:
    """(distribution name, entry point) of every installed entry point in ``group``.

    Read distribution by distribution: ``importlib.metadata.entry_points`` keeps one entry point
    per name and drops the others unseen, which would hide a clash between two packages. A
    distribution found twice on sys.path counts once (the first, as imports see it).
    """
    seen, found = set(), []
    for dist in distributions():
        name = dist.metadata["Name"] or "?"
        key = name.lower().replace("_", "-")
        if key in seen:
            continue
        seen.add(key)
        found += [(name, ep) for ep in dist.entry_points if ep.group == group]
    return found


def _qualname(cls: type) -> str:
    return f"{cls.__module__}.{cls.__qualname__}"


class Declares:
    """Mixin of a registered class: ``Parameters`` and how to build it from them."""

    Parameters: ClassVar[type[Parameters]] = NoParameters

    @classmethod
    def from_parameters(cls, params: Parameters):
        """An instance from validated parameters (default: the parameters as keywords)."""
        return cls(**params.model_dump())
