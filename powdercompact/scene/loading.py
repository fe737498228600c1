"""load_scene: read a TOML scene file and validate it into a Scene."""

from __future__ import annotations

import tomllib
from pathlib import Path

from powdercompact.scene.errors import SceneError
from powdercompact.scene.model import Scene


def load_scene(path: str | Path) -> Scene:
    """Read and validate a scene file; SceneError names the file and every problem in it.

    A missing file raises FileNotFoundError; a TOML syntax error becomes a SceneError that
    carries the parser's line and column.
    """
    path = Path(path)
    with open(path, "rb") as fh:
        raw = fh.read()
    try:
        data = tomllib.loads(raw.decode("utf-8"))
    except UnicodeDecodeError as exc:
        raise SceneError([f"not UTF-8 text ({exc.reason} at byte {exc.start})"], path) from None
    except tomllib.TOMLDecodeError as exc:
        raise SceneError([f"TOML syntax error: {exc}"], path) from None
    context = {"base_dir": path.parent, "stem": path.stem, "source": path}
    return Scene.model_validate(data, context=context)

