"""One registry mechanism for built-ins and plugins: classes found through entry points.

A broken plugin is reported with a warning and skipped, never a crash (as xarray's backends do).
"""

from __future__ import annotations

import warnings
from importlib.metadata import entry_points


class Registry:
    """Named classes of one kind, filled from an entry-point group and by ``register``."""

    def __init__(self, group: str, base: type):
        self.group = group
        self.base = base
        self._classes: dict[str, type] = {}
        self._from_entry_points: set[str] = set()
        self._loaded = False

    def register(self, cls: type, name: str | None = None) -> type:
        """Add ``cls`` under ``name`` (default ``cls.name``); usable as a class decorator."""
        if not (isinstance(cls, type) and issubclass(cls, self.base)):
            raise TypeError(f"{cls!r} is not a subclass of {self.base.__name__}")
        self._classes[name or cls.name] = cls
        return cls

    def _load_entry_points(self) -> None:
        if self._loaded:
            return
        self._loaded = True
        for ep in entry_points(group=self.group):
            try:
                cls = ep.load()
                self.register(cls, ep.name)
                self._from_entry_points.add(ep.name)
            except Exception as exc:  # a broken plugin must not break the others
                warnings.warn(
                    f"plugin {ep.name!r} ({ep.value}) in group {self.group!r} was skipped: {exc}",
                    RuntimeWarning,
                    stacklevel=2,
                )

    def reload(self) -> None:
        """Look at the installed entry points again (after installing a plugin)."""
        for name in self._from_entry_points:
            self._classes.pop(name, None)
        self._from_entry_points.clear()
        self._loaded = False
        self._load_entry_points()

    def names(self) -> list[str]:
        self._load_entry_points()
        return sorted(self._classes)

    def get(self, name: str) -> type:
        self._load_entry_points()
        try:
            return self._classes[name]
        except KeyError:
            allowed = ", ".join(self.names()) or "none installed"
            raise KeyError(f"unknown {self.group} entry {name!r}; allowed: {allowed}") from None

    def items(self) -> list[tuple[str, type]]:
        self._load_entry_points()
        return sorted(self._classes.items())
