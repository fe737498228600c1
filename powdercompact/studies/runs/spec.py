"""RunSpec: one run of a study (its name, scene, parent and whether its target is relative)."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class RunSpec:
    """One run of a study.

    ``name``: its folder, ``out_dir/runs/<name>``; ``scene``: a scene dict (validated with
    :meth:`Scene.model_validate`); ``resume_from``: the name of another spec (or of a completed
    run already under ``out_dir/runs``) whose last checkpoint this run continues from;
    ``relative``: the first stage's ``to_Ez`` / ``to_Er`` is an offset from the parent's end
    state (module docstring).
    """

    name: str
    scene: dict
    resume_from: str | None = None
    relative: bool = False

    def __post_init__(self):
        if not self.name or "/" in self.name or self.name in (".", ".."):
            raise ValueError(f"run name {self.name!r}: must be a plain, non-empty folder name")
        if self.relative and self.resume_from is None:
            raise ValueError(f"run {self.name!r}: relative targets need resume_from")

