"""Load a scenario from TOML text, a file or a built-in name, reporting every problem.

Problems are collected, not raised one at a time: a :class:`ScenarioError` carries one
line per problem, each naming the field path and what is wrong, for example
``auvs[1].speed: must be > 0 (got 0.0)``. Loading checks what the scenario's data model
shows; where the AUVs start and end in the resolved scene (on land, below the seabed,
inside a solid) is checked when its environment is built
(:mod:`auvfleet.environment.scene_checks`).
"""

from __future__ import annotations

import math
import re
import tomllib
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np
from pydantic import ValidationError

from auvfleet.scenario.checks import scenario_problems
from auvfleet.scenario.model import Scenario
from auvfleet.scenario.terrain_grid import terrain_axes

#: Names of the scenarios shipped with the package (``data/<name>.toml``).
BUILTIN_SCENARIOS = ("default", "stress", "salish-sea")


class ScenarioError(ValueError):
    """A scenario that cannot be used; ``problems`` holds one line per problem."""

    def __init__(self, problems: list[str]):
        self.problems = list(problems)
        super().__init__("\n".join(self.problems))


@dataclass(frozen=True)
class LoadedScenario:
    """A validated scenario with where it came from and the data files it names."""

    scenario: Scenario
    source: str
    """The file path, or ``builtin:<name>``."""
    text: str
    terrain_heights: np.ndarray | None = None
    """The height grid of a file-based terrain, shape (ny, nx) [m]."""
    current_snapshots: dict[str, np.ndarray] | None = None
    """The current of ``mode = "file"`` on a local grid: the keyword arguments of
    :class:`~auvfleet.environment.currents.LayeredCurrent` (``x``, ``y``, ``layers_z``,
    ``t``, ``u``, ``v``)."""

    @property
    def frame(self):
        """The :class:`~auvfleet.scenario.geo.GeoFrame` of a geo scenario, else None."""
        return geo_frame(self.scenario)


def geo_frame(scenario: Scenario):
    """The :class:`~auvfleet.scenario.geo.GeoFrame` of ``scenario``, None without ``[geo]``."""
    # Imported here: pymap3d is needed only by geo scenarios.
    from auvfleet.scenario.geo import scenario_frame

    return scenario_frame(scenario)


def builtin_scenario_text(name: str) -> str:
    """The TOML text of the built-in scenario ``name``."""
    if name not in BUILTIN_SCENARIOS:
        raise ScenarioError(
            [f"scenario: no built-in scenario {name!r} (built-ins: {', '.join(BUILTIN_SCENARIOS)})"]
        )
    return resources.files("auvfleet.scenario").joinpath(f"data/{name}.toml").read_text("utf-8")


def builtin_data_dir() -> Path:
    """The folder of the built-in scenarios and the data files they name."""
    return Path(str(resources.files("auvfleet.scenario").joinpath("data")))


def load_scenario(spec: str | Path | None = None, *, check: bool = True) -> LoadedScenario:
    """Load and validate a scenario from a file path or a built-in name.

    Parameters
    ----------
    spec : str or Path, optional
        A path to a TOML file, or the name of a built-in scenario; ``default`` if omitted.
        An existing file wins over a built-in of the same name.
    check : bool
        Also run the checks across fields (:func:`~auvfleet.scenario.checks.scenario_problems`:
        unique names, existing vortex layers, the optimizers' parameters, starts at least
        ``safety.d_safe`` apart, moving obstacles inside the domain). On by default.

    Raises
    ------
    ScenarioError
        With every problem found, one per line.

    Notes
    -----
    The AUVs' starts and goals are checked against the resolved scene (outside the
    domain, on land, below the seabed, inside a solid) when the environment is built
    (:func:`~auvfleet.environment.build.build_environment`,
    :func:`~auvfleet.environment.build.build_loaded`,
    :func:`~auvfleet.environment.build.check_loaded`), which raise a
    :class:`ScenarioError` too; the loader does not build the scene.
    """
    spec = "default" if spec is None else spec
    path = Path(spec)
    if path.is_file():
        try:
            text = path.read_text("utf-8")
        except (OSError, UnicodeDecodeError) as exc:
            raise ScenarioError([f"scenario: cannot read {str(path)!r}: {exc}"]) from None
        return parse_scenario(text, source=str(path), base_dir=path.parent, check=check)
    if str(spec) in BUILTIN_SCENARIOS:
        return parse_scenario(
            builtin_scenario_text(str(spec)),
            source=f"builtin:{spec}",
            base_dir=builtin_data_dir(),
            check=check,
        )
    raise ScenarioError(
        [
            f"scenario: no file {str(spec)!r} and no built-in scenario of that name "
            f"(built-ins: {', '.join(BUILTIN_SCENARIOS)})"
        ]
    )


def parse_scenario(
    text: str, *, source: str = "<string>", base_dir: Path | None = None, check: bool = True
) -> LoadedScenario:
    """Parse and validate scenario TOML ``text``, reading the data files it names from
    ``base_dir`` (the working directory if None); checks as :func:`load_scenario` does."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError([_toml_syntax_problem(exc, text)]) from None
    try:
        scenario = Scenario.model_validate(data)
    except ValidationError as exc:
        raise ScenarioError(_validation_problems(exc)) from None
    heights = None
    currents = None
    problems: list[str] = []
    base_dir = base_dir or Path.cwd()
    if scenario.terrain.file is not None:
        heights, problems = _read_terrain_file(scenario, base_dir)
    if scenario.current.mode == "file":
        currents, more = _read_current_file(scenario, base_dir)
        problems += more
    if check and not problems:
        problems = scenario_problems(scenario)
    if problems:
        raise ScenarioError(problems)
    return LoadedScenario(scenario, source, text, heights, currents)


def _toml_syntax_problem(exc: tomllib.TOMLDecodeError, text: str) -> str:
    msg = str(exc)
    m = re.search(r"\(at line (\d+), column (\d+)\)", msg)
    if m:
        reason = msg[: m.start()].strip()
        return f"toml: syntax error at line {m.group(1)}, column {m.group(2)}: {reason}"
    m = re.search(r"\(at end of document\)", msg)
    if m:
        last = len(text.rstrip("\n").splitlines()) or 1
        return f"toml: syntax error at line {last} (end of file): {msg[: m.start()].strip()}"
    return f"toml: syntax error: {msg}"


def field_path(loc: tuple) -> str:
    """``('auvs', 1, 'start', 0)`` → ``auvs[1].start[0]``."""
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += ("." if out else "") + str(part)
    return out or "scenario"


def _describe(value) -> str:
    if isinstance(value, float) and not math.isfinite(value):
        return str(value)
    if isinstance(value, (dict, list)):
        return type(value).__name__
    return repr(value)


def _validation_problems(exc: ValidationError) -> list[str]:
    problems = []
    short_vectors: dict[tuple, int] = {}
    union: dict[str, int] = {}
    for err in exc.errors(include_url=False):
        # Unions add the branch's type name to the location; it means nothing to a user.
        loc = tuple(
            p
            for p in err["loc"]
            if p not in ("float", "int", "bool", "str")
            and not str(p).startswith(("literal[", "constrained-"))
        )
        kind = err["type"]
        got = err.get("input")
        if kind == "missing" and loc and isinstance(loc[-1], int):
            # A fixed-length vector given too few values: one line for the vector, not one
            # per missing position.
            short_vectors[loc[:-1]] = max(short_vectors.get(loc[:-1], 0), loc[-1] + 1)
            continue
        if kind == "missing":
            msg = "missing required field"
        elif kind == "extra_forbidden":
            msg = "unknown key"
        elif kind == "finite_number":
            msg = f"must be a finite number (got {_describe(got)})"
        elif kind == "value_error":
            msg = str(err["ctx"]["error"]) if "ctx" in err else err["msg"]
            if re.match(r"^[\w\[\].]+: ", msg):
                # A check of a whole section that names each field (path) itself.
                prefix = field_path(loc) + "." if loc else ""
                problems += [prefix + line for line in msg.splitlines()]
                continue
        elif kind in ("greater_than", "greater_than_equal", "less_than", "less_than_equal"):
            sign = {"greater_than": ">", "greater_than_equal": ">=", "less_than": "<"}.get(
                kind, "<="
            )
            limit = next(iter(err["ctx"].values()))
            msg = f"must be {sign} {limit:g} (got {_describe(got)})"
        elif kind == "too_long":
            ctx = err["ctx"]
            msg = f"must have at most {ctx['max_length']} values (got {ctx['actual_length']})"
        elif kind.endswith("_type") or kind.endswith("_parsing"):
            msg = f"{err['msg'].replace('Input should be', 'must be')} (got {_describe(got)})"
        else:
            msg = err["msg"].replace("Input should be", "must be")
        where = field_path(loc)
        if where in union:  # one branch of a union (a number or "auto"): one line for all
            problems[union[where]] += f", or {msg}"
            continue
        union[where] = len(problems)
        problems.append(f"{where}: {msg}")
    for loc, length in short_vectors.items():
        problems.append(f"{field_path(loc)}: must have {length} values")
    return problems


def _data_path(name: str, base_dir: Path) -> Path:
    path = Path(name)
    return path if path.is_absolute() else base_dir / path


def _read_current_file(scenario: Scenario, base_dir: Path) -> tuple[dict | None, list]:
    from auvfleet.scenario.current_file import CurrentFileError, read_current_file

    c = scenario.current
    path = _data_path(c.file, base_dir)
    if not path.is_file():
        return None, [f"current.file: no such file {str(path)!r}"]
    try:
        field = read_current_file(
            path,
            geo_frame(scenario),
            scenario.domain.x,
            scenario.domain.y,
            u=c.u,
            v=c.v,
            start_time=c.start_time,
        )
    except CurrentFileError as exc:
        return None, [f"current.file: {exc}"]
    return field, []


def _read_terrain_file(scenario: Scenario, base_dir: Path) -> tuple[np.ndarray | None, list]:
    name = scenario.terrain.file
    path = _data_path(name, base_dir)
    if not path.is_file():
        return None, [f"terrain.file: no such file {str(path)!r}"]
    suffix = path.suffix.lower()
    if suffix in (".nc", ".nc4", ".netcdf", ".cdf", ".tif", ".tiff"):
        from auvfleet.scenario.bathymetry import BathymetryError, read_bathymetry

        x, y = terrain_axes(scenario)
        try:
            heights = read_bathymetry(
                path,
                geo_frame(scenario),
                x,
                y,
                z_min=scenario.domain.z[0],
                variable=scenario.terrain.variable,
                positive=scenario.terrain.positive,
            )
        except BathymetryError as exc:
            return None, [f"terrain.file: {exc}"]
        return heights, []
    if scenario.terrain.variable is not None or scenario.terrain.positive is not None:
        return None, ["terrain.file: variable and positive apply to NetCDF and GeoTIFF files only"]
    try:
        if suffix == ".npy":
            heights = np.load(path, allow_pickle=False)
        elif suffix == ".csv":
            heights = np.loadtxt(path, delimiter=",", ndmin=2)
        else:
            return None, [
                f"terrain.file: unsupported format {path.suffix!r} "
                "(use .npy, .csv, NetCDF .nc or GeoTIFF .tif)"
            ]
    except (OSError, ValueError) as exc:
        return None, [f"terrain.file: cannot read {str(path)!r}: {exc}"]
    x, y = terrain_axes(scenario)
    expected = (y.size, x.size)
    if heights.shape != expected:
        return None, [
            f"terrain.file: grid has shape {heights.shape}, expected (ny, nx) = {expected} "
            f"for the domain at resolution {scenario.terrain.resolution} m"
        ]
    if not np.issubdtype(heights.dtype, np.number) or not np.all(np.isfinite(heights)):
        return None, ["terrain.file: heights must be finite numbers"]
    return heights.astype(np.float64), []
