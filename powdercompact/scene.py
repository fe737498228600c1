"""Scenes: one TOML file that says everything a run needs, checked before any work is done.

A scene names the particle (geometry), its mesh, material and kinematics, the rigid walls,
the sequence of load stages, the step control and the outputs. Every table is a pydantic model
with ``extra="forbid"`` and strict types, so a misspelt key or a string where a number belongs
is refused rather than silently defaulted. Problems are reported one a line in TOML terms,
``[stepping] max_increment: must be > 0 (got -1.0)``, through :class:`SceneError`.

Targets that no run could reach (a closed-die stage past full density, a density target below
the density the stage starts at) are refused here too, from the kinematics of the unit cell
alone: density = (2/3) exp(-(2 Er + Ez)) (DESIGN, "The unit cell"). The key reference with
units, defaults and ranges is docs/scene.md.
"""

from __future__ import annotations

import difflib
import math
import re
import tomllib
from pathlib import Path
from typing import Annotated, Any, Literal, get_args

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    ValidationError,
    ValidationInfo,
    field_validator,
    model_validator,
)

from powdercompact.elements.pressure import MIXED_PAIRS as ELEMENT_PRESSURE

INITIAL_DENSITY = 2.0 / 3.0
VTK_FIELDS = (
    "displacement",
    "stress",
    "von_mises",
    "pressure",
    "eff_plastic_strain",
    "contact_status",
    "contact_pressure",
)
# Element/pressure pairs of the mixed (hybrid) elements; pressure "none" goes with any element.
MIXED_PAIRS = set(ELEMENT_PRESSURE.items())
DEFAULT_PRESSURE = {"Q4": "P0", "Q8": "P1", "Q9": "P1", "T6": "P0", "T3": "none"}
# Stop keys each stage kind accepts; an unload stage ends when both wall loads vanish.
STOP_KEYS = ("to_Ez", "to_Er", "to_density", "to_Sz_sy")
ALLOWED_STOPS = {
    "uniaxial": ("to_Ez", "to_density", "to_Sz_sy"),
    "closed_die": ("to_Ez", "to_density", "to_Sz_sy"),
    "isostatic": ("to_Ez", "to_density", "to_Sz_sy"),
    "proportional": ("to_Ez", "to_Er", "to_density", "to_Sz_sy"),
    "radial": ("to_Er", "to_density"),
    "unload": (),
}
_STOP_REASON = {
    ("closed_die", "to_Er"): "Er = 0 on this path",
    ("isostatic", "to_Er"): "Er = Ez on this path: use to_Ez",
    ("uniaxial", "to_Er"): "R is free on this path (Sr = 0)",
    ("radial", "to_Ez"): "H is free on this path (Sz = 0)",
    ("radial", "to_Sz_sy"): "Sz = 0 on this path",
}
# psi / pi of the paths with a fixed strain ratio: (dEr, dEz) is along (cos psi, sin psi).
FIXED_PSI_PI = {"closed_die": 1.5, "isostatic": 1.25}
# The [mesh] keys each built-in geometry uses; a mesh file brings its own nodes.
MESH_KEYS_USED = {"sphere": ("level", "grading"), "cylinder": ("level", "grading"),
                  "rectangle": ("nx", "ny"), "mesh": ()}
NEEDS_TOP = {"uniaxial", "closed_die", "isostatic", "proportional"}
NEEDS_LATERAL = {"closed_die", "isostatic", "proportional", "radial"}


class SceneError(ValueError):
    """A scene that cannot be run: ``problems`` holds one line per problem, in TOML terms."""

    def __init__(self, problems: list[str], source: str | Path | None = None):
        self.problems = list(problems)
        self.source = None if source is None else str(source)
        where = f"invalid scene {self.source}" if self.source else "invalid scene"
        n = len(self.problems)
        head = f"{where} ({n} problem{'s' if n != 1 else ''}):"
        super().__init__("\n".join([head, *("  " + p for p in self.problems)]))


class _Table(BaseModel):
    """Base of every scene table: unknown keys refused, no type coercion, finite numbers."""

    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False)


def _given(model: BaseModel, key: str) -> bool:
    return key in model.model_fields_set


class SceneInfo(_Table):
    name: str | None = Field(None, min_length=1)
    description: str | None = None


class Geometry(_Table):
    kind: Literal["sphere", "cylinder", "rectangle", "mesh"] = "sphere"
    section: Literal["axisymmetric", "plane_strain"] | None = None
    radius: float = Field(1.0, gt=0)
    width: float | None = Field(None, gt=0)
    height: float | None = Field(None, gt=0)
    file: str | None = Field(None, min_length=1)

    @model_validator(mode="after")
    def _check(self, info: ValidationInfo) -> Geometry:
        problems = self._section_problems() + self._shape_problems(info)
        if problems:
            raise ValueError("\n".join(problems))
        return self

    def _section_problems(self) -> list[str]:
        """Resolve the default section; refuse a sphere in plane strain and vice versa."""
        default = {"sphere": "axisymmetric", "cylinder": "plane_strain"}.get(self.kind)
        if self.section is None:
            if default is None:
                return [f'section: required for kind = "{self.kind}"; '
                        "allowed: axisymmetric, plane_strain"]
            self.section = default
        elif self.kind == "sphere" and self.section != default:
            return ['section: a sphere\'s section is axisymmetric; for plane strain use '
                    'kind = "cylinder"']
        elif self.kind == "cylinder" and self.section != default:
            return ["section: a circular cylinder's cross-section is plane strain; "
                    'its axisymmetric counterpart is kind = "sphere"']
        return []

    def _shape_problems(self, info: ValidationInfo) -> list[str]:
        """width/height belong to rectangles, file to meshes, and nothing else."""
        needed = {"rectangle": ("width", "height"), "mesh": ("file",)}.get(self.kind, ())
        problems = []
        for key in ("width", "height", "file"):
            if key in needed and getattr(self, key) is None:
                problems.append(f'{key}: required for kind = "{self.kind}"')
            elif key not in needed and getattr(self, key) is not None:
                owner = "rectangle" if key != "file" else "mesh"
                problems.append(f'{key}: only for kind = "{owner}" (kind is "{self.kind}")')
        if self.kind == "mesh" and self.file is not None:
            problems += self._resolve_file((info.context or {}).get("base_dir"))
        return problems

    def _resolve_file(self, base_dir: str | Path | None) -> list[str]:
        path = Path(base_dir or ".") / self.file
        try:
            found = path.is_file()
        except (OSError, ValueError):  # a name the OS cannot even look up
            found = False
        if not found:
            return [f"file: {self.file!r} not found (looked for {path.absolute()})"]
        self.file = str(path.resolve())
        return []


class MeshSpec(_Table):
    element: Literal["Q4", "Q8", "Q9", "T3", "T6"] = "Q4"
    pressure: Literal["none", "P0", "P1"] | None = None
    level: int = Field(3, ge=0, le=6)
    grading: float = Field(4.0, ge=1, le=20)
    nx: int = Field(8, ge=1)
    ny: int = Field(8, ge=1)

    @model_validator(mode="after")
    def _pair(self) -> MeshSpec:
        if self.pressure is None:
            self.pressure = DEFAULT_PRESSURE[self.element]
        if self.pressure != "none" and (self.element, self.pressure) not in MIXED_PAIRS:
            pairs = ", ".join(f"{e}/{p}" for e, p in sorted(MIXED_PAIRS))
            raise ValueError(f"pressure: {self.pressure!r} does not pair with element "
                             f"{self.element!r}; allowed: {pairs}, or 'none' with any element")
        return self


def _material_names() -> tuple[str, ...]:
    """Names in the material registry, or the built-ins while the registry is not there."""
    try:
        from powdercompact.materials import MATERIALS

        names = tuple(MATERIALS.names())
    except (ImportError, AttributeError):
        names = ()
    return names or ("elastic", "j2")


class MaterialSpec(_Table):
    model: str = "j2"
    E: float = Field(1000.0, gt=0)
    nu: float = Field(0.3, gt=-1, lt=0.5)
    sigma_y: float = Field(1.0, gt=0)
    hardening: float = Field(0.0, ge=0)

    @field_validator("model")
    @classmethod
    def _known(cls, name: str) -> str:
        names = _material_names()
        if name not in names:
            raise ValueError(f"unknown {name!r}; allowed: {', '.join(names)}")
        return name

    @model_validator(mode="after")
    def _no_idle_keys(self) -> MaterialSpec:
        if self.model == "elastic" and self.hardening > 0:
            raise ValueError('hardening: an "elastic" material does not yield')
        return self


class Kinematics(_Table):
    strain: Literal["finite", "small"] = "finite"


class Walls(_Table):
    top: bool | None = None
    lateral: bool | None = None


class Stage(_Table):
    kind: Literal["uniaxial", "closed_die", "isostatic", "proportional", "radial", "unload"]
    psi_pi: float | None = Field(None, ge=1, le=1.5)
    to_Ez: float | None = Field(None, gt=-3, lt=0)
    to_Er: float | None = Field(None, gt=-3, lt=0)
    to_density: float | None = Field(None, gt=0, lt=1)
    to_Sz_sy: float | None = Field(None, lt=0)

    @property
    def stop(self) -> tuple[str, float] | None:
        """The stop key and its target, or None for an unload stage."""
        given = [(k, getattr(self, k)) for k in STOP_KEYS if getattr(self, k) is not None]
        return given[0] if given else None

    @property
    def psi(self) -> float | None:
        """psi / pi of a fixed-strain-ratio stage (dEz = dEr tan psi), else None."""
        return self.psi_pi if self.kind == "proportional" else FIXED_PSI_PI.get(self.kind)

    @model_validator(mode="after")
    def _check(self) -> Stage:
        problems = self._psi_problems() + self._stop_problems()
        if problems:
            raise ValueError("\n".join(problems))
        return self

    def _psi_problems(self) -> list[str]:
        if self.kind == "proportional" and self.psi_pi is None:
            return ['psi_pi: required for kind = "proportional" (psi / pi in [1, 1.5])']
        if self.kind != "proportional" and self.psi_pi is not None:
            return ['psi_pi: only for kind = "proportional"']
        return []

    def _stop_problems(self) -> list[str]:
        given = [k for k in STOP_KEYS if getattr(self, k) is not None]
        allowed = ALLOWED_STOPS[self.kind]
        if self.kind == "unload":
            return [f"{k}: an unload stage takes no stop key (it ends when both wall loads "
                    "vanish)" for k in given]
        wrong = [k for k in given if k not in allowed]
        if wrong:
            return [self._wrong_stop(k, allowed) for k in wrong]
        if len(given) != 1:
            found = ", ".join(given) if given else "none given"
            return [f"stop key: give exactly one of {', '.join(allowed)} ({found})"]
        return []

    def _wrong_stop(self, key: str, allowed: tuple[str, ...]) -> str:
        reason = _STOP_REASON.get((self.kind, key))
        why = f" ({reason})" if reason else ""
        return f'{key}: not a stop key for kind = "{self.kind}"{why}; allowed: {", ".join(allowed)}'


class Load(_Table):
    stage: list[Stage] = Field(min_length=1)


class Stepping(_Table):
    initial_increment: float = Field(1e-3, gt=0, le=1)
    max_increment: float = Field(0.01, gt=0, le=1)
    min_increment: float = Field(1e-7, gt=0)
    growth: float = Field(1.5, gt=1, le=4)
    cutback: float = Field(0.5, gt=0, lt=1)
    max_cutbacks: int = Field(10, ge=0)
    max_iterations: int = Field(25, ge=2, le=200)
    tolerance: float = Field(1e-8, gt=1e-14, lt=1e-2)

    @model_validator(mode="after")
    def _ordered(self) -> Stepping:
        problems = []
        if self.max_increment < self.initial_increment:
            problems.append(f"max_increment: must be >= initial_increment "
                            f"(got {self.max_increment!r} < {self.initial_increment!r})")
        if self.min_increment >= self.initial_increment:
            problems.append(f"min_increment: must be < initial_increment "
                            f"(got {self.min_increment!r} >= {self.initial_increment!r})")
        if problems:
            raise ValueError("\n".join(problems))
        return self


class Output(_Table):
    history: bool = True
    vtk_every: int = Field(0, ge=0)
    vtk_at_Ez: list[Annotated[float, Field(gt=-3, lt=0)]] = Field(default_factory=list)
    vtk_at_density: list[Annotated[float, Field(gt=0, lt=1)]] = Field(default_factory=list)
    revolve: int = 0
    checkpoint: bool = False
    fields: list[Literal[VTK_FIELDS]] = Field(default_factory=lambda: list(VTK_FIELDS))

    @model_validator(mode="after")
    def _check(self) -> Output:
        problems = [f"vtk_at_density (item {i}): must exceed the initial density 2/3 "
                    f"(got {d!r})" for i, d in enumerate(self.vtk_at_density, 1)
                    if d <= INITIAL_DENSITY]
        if self.revolve != 0 and not 8 <= self.revolve <= 360:
            problems.append(f"revolve: must be 0 (none) or 8..360 (got {self.revolve})")
        twice = sorted({f for f in self.fields if self.fields.count(f) > 1})
        if twice:
            problems.append(f"fields: listed more than once: {', '.join(twice)}")
        if problems:
            raise ValueError("\n".join(problems))
        return self


class _Path:
    """Where a run stands between stages: Er, Ez when known, and a density it has reached."""

    def __init__(self) -> None:
        self.Er: float | None = 0.0
        self.Ez: float | None = 0.0
        self.density = INITIAL_DENSITY
        self.exact = True  # density is the density, not only a lower bound

    def check(self, n: int, stage: Stage) -> list[str]:
        """Problems with stage ``n``'s target given where it starts; then move to its end."""
        key, target = stage.stop
        where = f"[load.stage {n}] {key}"
        start = {"to_Ez": self.Ez, "to_Er": self.Er, "to_density": self.density}.get(key)
        if key == "to_density" and target <= self.density:
            bound = "" if self.exact else "at least "
            return [f"{where}: must exceed the density where the stage starts "
                    f"({bound}{self.density:.4g}) (got {target!r})"]
        if key in ("to_Ez", "to_Er") and start is not None and target >= start:
            return [f"{where}: must be below the {key[3:]} where the stage starts "
                    f"({start:.4g}) (got {target!r}); compression is negative"]
        if stage.psi is not None:
            return self._along(where, stage, key, target)
        self._free(stage.kind, key, target)
        return []

    def _along(self, where: str, stage: Stage, key: str, target: float) -> list[str]:
        """A fixed strain ratio: (Er, Ez) moves by s (cos psi, sin psi), s >= 0."""
        psi = stage.psi * math.pi
        c, s = (0.0 if abs(x) < 1e-12 else x for x in (math.cos(psi), math.sin(psi)))
        if (key == "to_Ez" and s == 0) or (key == "to_Er" and c == 0):
            held = key[3:]
            return [f"{where}: {held} is held fixed on a {stage.kind} stage with psi_pi = "
                    f"{stage.psi:g}; use another stop key"]
        if key == "to_Sz_sy" or self.Er is None or self.Ez is None:
            self._free(stage.kind, key, target)
            return []
        rate = -(2 * c + s)  # d ln(density) / d(path length), > 0 for pi <= psi <= 3pi/2
        full = math.log(1.0 / self.density) / rate
        length = {"to_Ez": lambda: (target - self.Ez) / s,
                  "to_Er": lambda: (target - self.Er) / c,
                  "to_density": lambda: math.log(target / self.density) / rate}[key]()
        if key != "to_density" and length >= full:
            limit = (self.Ez + full * s) if key == "to_Ez" else (self.Er + full * c)
            return [f"{where}: impossible target {target!r}: this {stage.kind} stage reaches full "
                    f"density (1) at {key[3:]} = {limit:.4g}; the target must be above that"]
        self.Er, self.Ez = self.Er + length * c, self.Ez + length * s
        self.density = INITIAL_DENSITY * math.exp(-(2 * self.Er + self.Ez))
        self.exact = True
        return []

    def _free(self, kind: str, key: str, target: float) -> None:
        """A stage whose end is known only through its target (or not at all)."""
        ends = {"to_Ez": "Ez", "to_Er": "Er"}
        for name in ("Er", "Ez"):
            setattr(self, name, target if ends.get(key) == name else None)
        if key == "to_density":
            self.density = target
        self.exact = key == "to_density"


class Scene(_Table):
    """A validated scene. Build it with :func:`load_scene` or :meth:`Scene.model_validate`."""

    scene: SceneInfo = Field(default_factory=SceneInfo)
    geometry: Geometry = Field(default_factory=Geometry)
    mesh: MeshSpec = Field(default_factory=MeshSpec)
    material: MaterialSpec = Field(default_factory=MaterialSpec)
    kinematics: Kinematics = Field(default_factory=Kinematics)
    walls_table: Walls = Field(default_factory=Walls, alias="walls")
    load: Load
    stepping: Stepping = Field(default_factory=Stepping)
    output: Output = Field(default_factory=Output)

    @classmethod
    def model_validate(cls, obj: Any, **kwargs: Any) -> Scene:
        """Validate a scene given as a dict; every problem is reported in one SceneError.

        ``context`` may carry ``base_dir`` (mesh files are found relative to it), ``stem``
        (the default scene name) and ``source`` (the file named in the error).
        """
        context = kwargs.get("context") or {}
        try:
            return super().model_validate(obj, **kwargs)
        except ValidationError as exc:
            raise SceneError(describe(exc), context.get("source")) from None

    @property
    def stages(self) -> list[Stage]:
        return self.load.stage

    def walls(self) -> tuple[str, ...]:
        """The walls this scene has: a subset of ("top", "lateral"), in that order."""
        return tuple(w for w in ("top", "lateral") if getattr(self.walls_table, w))

    def to_dict(self) -> dict[str, Any]:
        """The scene as run, every default filled in (for run.json); loads back unchanged."""
        data = self.model_dump(mode="json", by_alias=True, exclude_none=True)
        for key in ("level", "grading", "nx", "ny"):
            if key not in MESH_KEYS_USED[self.geometry.kind]:
                del data["mesh"][key]
        return data

    @model_validator(mode="after")
    def _across_tables(self, info: ValidationInfo) -> Scene:
        if self.scene.name is None:
            self.scene.name = (info.context or {}).get("stem") or "scene"
        problems = (self._idle_mesh_keys() + self._wall_problems() + self._stage_problems())
        if problems:
            raise ValueError("\n".join(problems))
        return self

    def _idle_mesh_keys(self) -> list[str]:
        """A [mesh] key that the geometry ignores is refused rather than silently unused."""
        uses = MESH_KEYS_USED[self.geometry.kind]
        return [f'[mesh] {k}: has no effect with geometry kind = "{self.geometry.kind}"'
                for k in ("level", "grading", "nx", "ny") if _given(self.mesh, k) and k not in uses]

    def _wall_problems(self) -> list[str]:
        """Resolve the walls from the load path; refuse an explicit setting that contradicts it."""
        kinds = [s.kind for s in self.stages]
        many = len(kinds) > 1
        problems = []
        for wall, needs, absent in (("top", NEEDS_TOP, "a radial path has no top wall (Sz = 0)"),
                                    ("lateral", NEEDS_LATERAL,
                                     "a uniaxial path has no lateral wall (Sr = 0)")):
            users = [(n, k) for n, k in enumerate(kinds, 1) if k in needs]
            given = getattr(self.walls_table, wall)
            if given is False and users:
                n, k = users[0]
                verb = "holds" if (wall, k) == ("lateral", "closed_die") else "drives"
                problems.append(f"[walls] {wall} = false: {k} {verb} the {wall} wall"
                                + (f" (load.stage {n})" if many else ""))
            elif given is True and not users:
                problems.append(f"[walls] {wall} = true: {absent}")
            setattr(self.walls_table, wall, bool(users))
        return problems

    def _stage_problems(self) -> list[str]:
        """Order of stages and reachability of their targets, before any work."""
        path, problems, loaded = _Path(), [], False
        for n, stage in enumerate(self.stages, 1):
            if stage.kind == "unload":
                if not loaded:
                    problems.append(f"[load.stage {n}] kind: unload needs a compaction stage "
                                    "before it")
                loaded = False
                continue
            loaded = True
            problems += path.check(n, stage)
        return problems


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


# --- pydantic errors in TOML terms ---------------------------------------------------------

_TABLES: dict[str, type[BaseModel]] = {
    "": Scene, "scene": SceneInfo, "geometry": Geometry, "mesh": MeshSpec,
    "material": MaterialSpec, "kinematics": Kinematics, "walls": Walls, "load": Load,
    "load.stage": Stage, "stepping": Stepping, "output": Output,
}
_KIND_OF = {
    "int_type": "an integer", "int_parsing": "an integer", "int_from_float": "an integer",
    "float_type": "a number", "float_parsing": "a number", "bool_type": "true or false",
    "bool_parsing": "true or false", "string_type": "a string", "list_type": "an array",
    "model_type": "a table", "dict_type": "a table", "model_attributes_type": "a table",
}
_COMPARE = {"greater_than": ("gt", ">"), "greater_than_equal": ("ge", ">="),
            "less_than": ("lt", "<"), "less_than_equal": ("le", "<=")}


def describe(exc: ValidationError) -> list[str]:
    """One line per problem: ``[table] key: what is wrong (got value)``."""
    lines = []
    for err in exc.errors():
        table, key = _where(err["loc"])
        for text in _message(err, table).splitlines():
            lines.append(_join(table, key, text, custom=err["type"] == "value_error"))
    return lines


def _join(table: str, key: str, text: str, custom: bool) -> str:
    # A validator's own lines start with their key (or a whole table path at the top level).
    if key:
        return f"{table} {key}: {text}"
    if custom:
        return f"{table} {text}" if table else text
    return f"{table}: {text}" if table else f"the scene {text}"


def _where(loc: tuple) -> tuple[str, str]:
    """Split a pydantic location into a TOML table header and the key inside it."""
    parts = list(loc)
    if not parts:
        return "", ""
    table = str(parts.pop(0))
    if parts[:1] == ["stage"] and len(parts) > 1 and isinstance(parts[1], int):
        table += f".stage {parts[1] + 1}"
        parts = parts[2:]
    key = ""
    for p in parts:
        key += f" (item {p + 1})" if isinstance(p, int) else ("." if key else "") + str(p)
    return f"[{table}]", key


def _model_at(loc: tuple) -> tuple[type[BaseModel] | None, str | None]:
    """The table model holding the last key of ``loc``, and that key."""
    names = [p for p in loc if isinstance(p, str)]
    for cut in range(len(names), -1, -1):
        model = _TABLES.get(".".join(names[:cut]))
        if model is not None:
            return model, (names[cut] if cut < len(names) else None)
    return None, None


def _keys(model: type[BaseModel]) -> list[str]:
    return [f.alias or name for name, f in model.model_fields.items()]


def _choices(model: type[BaseModel] | None, key: str | None) -> list[str]:
    field = model.model_fields.get(key) if model and key else None
    found: list[str] = []

    def walk(tp: Any) -> None:
        args = get_args(tp)
        if getattr(tp, "__origin__", None) is Literal:
            found.extend(str(a) for a in args)
        for a in args:
            walk(a)

    if field is not None:
        walk(field.annotation)
    return found


def _show(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, dict):
        return "a table"
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _message(err: dict, table: str) -> str:
    kind, loc, got = err["type"], err["loc"], err.get("input")
    ctx = err.get("ctx") or {}
    if kind == "value_error":
        return str(ctx.get("error", err["msg"]))
    if kind == "extra_forbidden":
        model, key = _model_at(loc[:-1])
        allowed = _keys(model) if model else []
        what = "table" if len(loc) == 1 else "key"
        near = difflib.get_close_matches(str(loc[-1]), allowed, n=1)
        hint = f" (did you mean {near[0]!r}?)" if near else ""
        return f"unknown {what}{hint}; allowed: {', '.join(allowed)}"
    if kind == "literal_error":
        allowed = re.findall(r"'([^']*)'", ctx.get("expected", ""))
        if isinstance(got, str):
            return f"unknown {got!r}; allowed: {', '.join(allowed)}"
        return f"must be one of {', '.join(allowed)} (got {_show(got)})"
    if kind in _COMPARE:
        name, sign = _COMPARE[kind]
        bound = ctx.get(name)
        bound = f"{bound:g}" if isinstance(bound, int | float) else bound
        return f"must be {sign} {bound} (got {_show(got)})"
    if kind in _KIND_OF:
        return f"must be {_KIND_OF[kind]} (got {_show(got)})"
    if kind == "finite_number":
        return f"must be a finite number (got {_show(got)})"
    if kind == "missing":
        if loc[-1:] in (("load",), ("stage",)):
            return "missing: a scene needs at least one [[load.stage]] table"
        allowed = _choices(*_model_at(loc))
        return "missing (required)" + (f"; allowed: {', '.join(allowed)}" if allowed else "")
    if kind == "string_too_short":
        return f"must not be empty (got {_show(got)})"
    if kind == "too_short":
        if loc[-1:] == ("stage",):
            return "empty: a scene needs at least one [[load.stage]] table"
        return f"needs at least {ctx.get('min_length')} item(s)"
    return f"{err['msg']} (got {_show(got)})"
