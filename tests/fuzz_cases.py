"""Fuzzed inputs of the command line (issue 15 point 3): hypothesis strategies that perturb
valid scenario files field by field, ``--param`` values and bathymetry / current files, and
the oracle every command must satisfy on them.

Shared by ``tests/test_fuzz_inputs.py`` (CI's examples) and ``benchmarks/fuzz_inputs.py``
(10,000 examples). The oracle: the command returns exit 0 (the perturbation happened to be
valid) or 2 with one line per problem, each ``<field or file>: <problem>``; nothing escapes
``auvfleet.cli.main`` and stderr never holds a traceback; a rejected input leaves no output
folder behind.
"""

from __future__ import annotations

import contextlib
import copy
import io
import json
import math
import re
import tomllib
import warnings
from dataclasses import dataclass, field
from pathlib import Path

from hypothesis import strategies as st

from auvfleet.scenario.load import builtin_data_dir, builtin_scenario_text

#: A problem line: a field path (``auvs[1].start``), ``toml``, ``scenario``, ``FILE``,
#: ``terrain.file``, ``--param w``, ... then ``: `` and the problem.
PROBLEM_LINE = re.compile(r"^(--)?[A-Za-z_][\w\[\].\-]*( [\w\-]+)?: \S")

# Values of a wrong kind or out of every sane range, put in place of a field.
BAD_VALUES = [
    "x",
    "",
    True,
    False,
    [],
    [1.0],
    {},
    {"k": 1},
    math.nan,
    math.inf,
    -math.inf,
    1e300,
    -1e300,
    1e12,
    -1e12,
    0,
    0.0,
    -1,
    -1.0,
    2**62,
    -(2**62),
    1e-300,
]


# --- TOML out -----------------------------------------------------------------------


def _toml_value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, list):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return (
            "{" + ", ".join(f"{json.dumps(k)} = {_toml_value(v)}" for k, v in value.items()) + "}"
        )
    raise TypeError(type(value))


def dump_toml(data: dict) -> str:
    """``data`` as TOML text, every top-level key on one line with inline tables (enough
    for any perturbed document, whatever the types its lists end up holding)."""
    return "".join(f"{json.dumps(k)} = {_toml_value(v)}\n" for k, v in data.items())


# --- the valid bases ------------------------------------------------------------------


def _small_text() -> str:
    from conftest import SMALL_SCENARIO

    return SMALL_SCENARIO


#: The conftest's small scene (builds in milliseconds), the base of the heavy checks.
SMALL_BASE = _small_text()


BASE_NAMES = ("small", "default", "stress", "salish-sea")


def base_document(name: str) -> dict:
    """The parsed TOML of a valid base scenario; data files named by absolute path, so that
    the document can be written anywhere."""
    text = _small_text() if name == "small" else builtin_scenario_text(name)
    data = tomllib.loads(text)
    for section in ("terrain", "current"):
        file = data.get(section, {}).get("file")
        if file is not None:
            data[section]["file"] = str(builtin_data_dir() / file)
    return data


def leaf_paths(data, prefix=()) -> list[tuple]:
    """Every path to a value in ``data`` (tables and arrays included, not the root)."""
    out = []
    items = data.items() if isinstance(data, dict) else enumerate(data)
    for key, value in items:
        path = (*prefix, key)
        out.append(path)
        if isinstance(value, (dict, list)):
            out += leaf_paths(value, path)
    return out


def path_text(path: tuple) -> str:
    out = ""
    for part in path:
        out += f"[{part}]" if isinstance(part, int) else ("." if out else "") + str(part)
    return out


def _get(data, path):
    for part in path:
        data = data[part]
    return data


# --- perturbations --------------------------------------------------------------------


@dataclass
class ScenarioCase:
    """A scenario file to feed to every command, and what was done to it."""

    base: str
    content: bytes | None
    """The file's bytes; None: the file does not exist."""
    edits: list[str] = field(default_factory=list)
    """What was perturbed, for the report of a failing example."""
    typed_field: str | None = None
    """The one field given a value of a wrong type or NaN/inf, which the message must name
    (None when several fields or the file's text were perturbed)."""


def _perturb_value(data: dict, draw, edits: list[str]) -> tuple[str, str]:
    """One field-by-field perturbation of ``data`` in place; returns (kind, field path)."""
    paths = leaf_paths(data)
    path = draw(st.sampled_from(paths))
    parent = _get(data, path[:-1])
    old = parent[path[-1]]
    kind = draw(
        st.sampled_from(
            ["bad", "scaled", "negate", "delete", "unknown", "empty", "duplicate", "swap"]
        )
    )
    where = path_text(path)
    if kind == "bad":
        new = draw(st.sampled_from(BAD_VALUES))
        parent[path[-1]] = copy.deepcopy(new)
        edits.append(f"{where} = {new!r}")
        wrong_type = (
            isinstance(old, (int, float))
            and not isinstance(old, bool)
            and (
                isinstance(new, (str, list, dict, bool))
                or new != new
                or new in (math.inf, -math.inf)
            )
        )
        return ("typed" if wrong_type else kind), where
    if kind == "scaled" and isinstance(old, (int, float)) and not isinstance(old, bool):
        factor = draw(st.sampled_from([0.0, -1.0, 1e-9, 1e-3, 0.5, 2.0, 10.0, 1e3, 1e9]))
        new = type(old)(old * factor) if isinstance(old, float) else int(old * factor)
        parent[path[-1]] = new
        edits.append(f"{where} = {new!r} (x{factor:g})")
        return kind, where
    if kind == "negate" and isinstance(old, (int, float)) and not isinstance(old, bool):
        parent[path[-1]] = -old - 1
        edits.append(f"{where} = {-old - 1!r}")
        return kind, where
    if kind == "delete":
        del parent[path[-1]]
        edits.append(f"del {where}")
        return kind, where
    if kind == "unknown" and isinstance(old, dict):
        old["no_such_key"] = 1.0
        edits.append(f"{where}.no_such_key = 1.0")
        return kind, where
    if kind == "empty" and isinstance(old, (list, dict)):
        parent[path[-1]] = type(old)()
        edits.append(f"{where} = empty")
        return kind, where
    if kind == "duplicate" and isinstance(old, list) and old:
        old.append(copy.deepcopy(old[draw(st.integers(0, len(old) - 1))]))
        edits.append(f"{where}: an element duplicated")
        return kind, where
    if kind == "swap" and isinstance(old, list) and len(old) >= 2:
        old[0], old[-1] = old[-1], old[0]
        edits.append(f"{where}: first and last swapped")
        return kind, where
    parent[path[-1]] = None if draw(st.booleans()) else "x"
    if parent[path[-1]] is None:  # TOML has no null: the key goes
        del parent[path[-1]]
    edits.append(f"{where} replaced")
    return "bad", where


def _place_auv(data: dict, draw, edits: list[str]) -> None:
    """Scene-level perturbations: AUV starts on top of one another, inside a solid, below
    the seabed, on the surface or outside the domain."""
    auvs = data.get("auvs") or []
    if not auvs:
        return
    i = draw(st.integers(0, len(auvs) - 1))
    auv = auvs[i]
    key = "start" if "start" in auv else "start_geo"
    kind = draw(st.sampled_from(["overlap", "solid", "seabed", "outside", "surface"]))
    if kind == "overlap" and len(auvs) >= 2:
        j = (i + 1) % len(auvs)
        auvs[j][key] = copy.deepcopy(auv[key])
        edits.append(f"auvs[{j}].{key} = auvs[{i}].{key}")
        return
    if key != "start":
        return
    x, y, z = auv["start"]
    dom = data["domain"]
    if kind == "solid" and data.get("cylinders"):
        c = data["cylinders"][0]
        auv["start"] = [c["center"][0], c["center"][1], c["height"] - 1.0]
    elif kind == "seabed":
        auv["start"] = [x, y, dom["z"][0]]
    elif kind == "surface":
        auv["start"] = [x, y, dom["z"][1] + 1.0]
    else:
        auv["start"] = [dom["x"][1] + 10.0, y, z]
    edits.append(f"auvs[{i}].start = {auv['start']} ({kind})")


@st.composite
def scenario_cases(draw, bases=BASE_NAMES) -> ScenarioCase:
    """A scenario file: a valid base perturbed field by field (1-3 edits), a scene-level
    edit, or its text truncated, given non-UTF-8 bytes, or missing altogether."""
    base = draw(st.sampled_from(bases))
    data = base_document(base)
    edits: list[str] = []
    mode = draw(st.sampled_from(["fields"] * 6 + ["place", "truncate", "bytes", "missing"]))
    typed = None
    if mode == "missing":
        return ScenarioCase(base, None, ["no file"])
    if mode == "fields":
        n = draw(st.integers(1, 3))
        kinds = [_perturb_value(data, draw, edits) for _ in range(n)]
        if n == 1 and kinds[0][0] == "typed":
            typed = kinds[0][1]
    elif mode == "place":
        _place_auv(data, draw, edits)
    content = dump_toml(data).encode("utf-8")
    if mode == "truncate":
        cut = draw(st.integers(0, len(content) - 1))
        content = content[:cut]
        edits.append(f"truncated at byte {cut}")
    elif mode == "bytes":
        at = draw(st.integers(0, len(content)))
        junk = draw(
            st.sampled_from([b"\xff", b"\xc3\x28", b"\x80\x80", b"\xfe\xff", b"\xed\xa0\x80"])
        )
        content = content[:at] + junk + content[at:]
        edits.append(f"bytes {junk!r} at {at}")
    return ScenarioCase(base, content, edits, typed)


# --- the oracle -----------------------------------------------------------------------


@dataclass
class Outcome:
    code: int
    stdout: str
    stderr: str
    exception: BaseException | None = None


def run_cli(*args) -> Outcome:
    """``auvfleet.cli.main(args)`` in this process with its output captured; an exception
    that escapes it is returned, not raised."""
    from auvfleet.cli import main

    out, err = io.StringIO(), io.StringIO()
    exception = None
    # Every warning is shown (as a user running the command would see it on stderr), not
    # swallowed by pytest's capture or Python's once-per-place filter.
    with (
        contextlib.redirect_stdout(out),
        contextlib.redirect_stderr(err),
        warnings.catch_warnings(record=True) as caught,
    ):
        warnings.simplefilter("always")
        try:
            code = main([str(a) for a in args])
        except SystemExit as exc:
            code = 0 if exc.code is None else exc.code
        except BaseException as exc:
            code, exception = -1, exc
    shown = "".join(
        warnings.formatwarning(w.message, w.category, w.filename, w.lineno) for w in caught
    )
    outcome = Outcome(code, out.getvalue(), err.getvalue() + shown, exception)
    if RECORDER is not None:
        RECORDER.append((str(args[0]) if args[0] != "scenario" else f"scenario {args[1]}", outcome))
    return outcome


#: When a list, every :func:`run_cli` appends ``(command, outcome)`` to it (the benchmark's
#: counts).
RECORDER: list | None = None


class OracleError(AssertionError):
    pass


def check_outcome(outcome: Outcome, what: str, allowed=(0, 2)) -> None:
    """The rules every command obeys on any input; raises :class:`OracleError`."""
    if outcome.exception is not None:
        raise OracleError(f"{what}: {type(outcome.exception).__name__}: {outcome.exception}")
    if "Warning: " in outcome.stderr:
        raise OracleError(f"{what}: a warning on stderr:\n{outcome.stderr}")
    if "Traceback" in outcome.stderr:
        raise OracleError(f"{what}: traceback on stderr:\n{outcome.stderr}")
    if outcome.code not in allowed:
        raise OracleError(f"{what}: exit {outcome.code}\n{outcome.stderr}")
    if outcome.code == 2:
        lines = outcome.stderr.splitlines()
        if lines and lines[0].startswith("usage:"):  # argparse: usage, then one error line
            if not re.match(r"^auvfleet [\w\- ]+: error: argument \S+", lines[-1]):
                raise OracleError(f"{what}: argparse error without the argument:\n{outcome.stderr}")
            return
        if not lines:
            raise OracleError(f"{what}: exit 2 with nothing on stderr")
        for line in lines:
            if not PROBLEM_LINE.match(line):
                raise OracleError(f"{what}: exit 2 with a line that names no field: {line!r}")


#: The commands that take a scenario, with arguments that keep a valid one cheap.
SCENARIO_COMMANDS = {
    "show": ["scenario", "show"],
    "env": ["env", "--no-figures"],
    "plan": ["plan", "--no-figures", "--particles", "2", "--iterations", "1"],
    "run": ["run", "--no-figures", "--particles", "2", "--iterations", "1"],
    "init-quality": ["init-quality", "--no-figures", "--particles", "2", "--seeds", "1"],
}


def check_scenario_case(case: ScenarioCase, folder: Path, heavy: bool = False) -> int:
    """Feed ``case`` to ``scenario validate`` and every command that takes a scenario.

    A rejected file must be rejected (exit 2, the same problems) by every command before
    any output folder is made. An accepted one is shown by ``scenario show``; with
    ``heavy``, ``env`` builds it and ``plan`` plans it on a tiny budget (exit 0, or 3 for
    an infeasible plan). Returns the exit status of ``validate``."""
    path = folder / "scenario.toml"
    if case.content is not None:
        path.write_bytes(case.content)
    label = f"{case.base} {case.edits}"
    validate = run_cli("scenario", "validate", path)
    check_outcome(validate, f"validate {label}")
    if validate.code == 2 and case.typed_field is not None:
        if not any(
            line.startswith(case.typed_field) or case.typed_field.startswith(line.split(":")[0])
            for line in validate.stderr.splitlines()
        ):
            raise OracleError(
                f"validate {label}: no line names {case.typed_field}:\n{validate.stderr}"
            )
    for name, command in SCENARIO_COMMANDS.items():
        if validate.code == 0 and name != "show" and not (heavy and name in ("env", "plan")):
            continue
        out = folder / f"out-{name}"
        args = [*command, path] + ([] if name == "show" else ["--out", out])
        outcome = run_cli(*args)
        check_outcome(outcome, f"{name} {label}", allowed=(0, 2, 3) if name == "plan" else (0, 2))
        if validate.code == 2:
            same = case.content is None or outcome.stderr == validate.stderr
            if outcome.code != 2 or not same:
                raise OracleError(
                    f"{name} {label}: exit {outcome.code}, not validate's 2:\n{outcome.stderr}"
                )
            if out.exists():
                raise OracleError(f"{name} {label}: made {out} for a rejected scenario")
        elif outcome.code == 2:
            raise OracleError(f"{name} {label}: exit 2 for a valid scenario:\n{outcome.stderr}")
    return validate.code


# --- --param ----------------------------------------------------------------------------

PARAM_TEXTS = [
    "",
    "abc",
    "nan",
    "NaN",
    "inf",
    "-inf",
    "1e300",
    "-1e300",
    "1e999",
    "0",
    "-1",
    "-0.5",
    "0.5",
    "1.5",
    "2",
    "3",
    "100",
    "10000000000",
    "9" * 40,
    "true",
    "false",
    "TRUE",
    "1,5",
    "0x10",
    "1_000",
    " 7 ",
    "uniform",
    "channels",
    "é",
]


@dataclass
class ParamCase:
    algorithm: str
    items: list[str]


@st.composite
def param_cases(draw) -> ParamCase:
    """``--param`` items for a registered optimizer: each key one of its own, another
    optimizer's, unknown, prefixed by the algorithm's name or malformed; each value a
    wrong type, NaN, inf, negative, zero, huge or a plain number."""
    from auvfleet.planning.optimizers import available, optimizer_parameters

    algorithm = draw(st.sampled_from(available()))
    keys = sorted(optimizer_parameters(algorithm))
    items = []
    for _ in range(draw(st.integers(1, 3))):
        key = draw(
            st.one_of(
                st.sampled_from(keys),
                st.sampled_from(keys).map(lambda k: f"{algorithm}.{k}"),
                st.sampled_from(["no_such", "W", "w ", "", "particles", "levy", "b"]),
            )
        )
        value = draw(
            st.one_of(
                st.sampled_from(PARAM_TEXTS),
                st.floats(allow_nan=True, allow_infinity=True).map(repr),
                st.integers(-(10**20), 10**20).map(str),
                st.text(max_size=6),
            )
        )
        sep = draw(st.sampled_from(["=", "=", "=", ""]))
        items.append(f"{key}{sep}{value}")
    return ParamCase(algorithm, items)


def check_param_case(case: ParamCase, scenario: Path, folder: Path) -> bool:
    """``plan`` with ``case``'s ``--param`` items and ``--out`` a regular file: every
    value is checked before any work, so the command ends with exit 2 either way — on the
    parameter (named as ``--param KEY``) or, once they pass, on ``--out``. Returns whether
    the parameters were accepted."""
    blocker = folder / "not-a-folder"
    blocker.write_text("")
    args = ["plan", scenario, "--algorithm", case.algorithm, "--out", blocker, "--no-figures"]
    for item in case.items:
        args += [f"--param={item}"]
    outcome = run_cli(*args)
    label = f"{case.algorithm} {case.items}"
    check_outcome(outcome, f"plan --param {label}", allowed=(2,))
    accepted = outcome.stderr.startswith("--out:")
    if not accepted and not re.match(
        r"^(--param|--particles|--iterations|[\w.]+:)", outcome.stderr
    ):
        raise OracleError(f"plan --param {label}: names no parameter:\n{outcome.stderr}")
    return accepted


# --- bathymetry and current files -----------------------------------------------------

BATHYMETRY_EDITS = [
    "truncate",
    "garbage",
    "empty",
    "rename",
    "all_nan",
    "transpose",
    "one_row",
    "extra_dim",
    "nan_coords",
    "reversed_lon",
    "not_covering",
    "units",
    "positive",
    "tif_garbage",
    "tif_nan",
    "tif_truncated",
]
CURRENT_EDITS = [
    "truncate",
    "garbage",
    "empty",
    "rename",
    "all_nan",
    "drop_time",
    "drop_depth",
    "two_d",
    "nan_coords",
    "duplicate_time",
    "units",
    "time_units",
    "not_covering",
    "one_depth",
    "huge_values",
]


@dataclass
class FileCase:
    """The salish-sea scenario with its bathymetry or current file replaced by a
    perturbed copy."""

    which: str
    """``terrain`` or ``current``."""
    edit: str
    fraction: float
    """Where a truncation cuts or garbage goes, as a fraction of the file."""


@st.composite
def file_cases(draw) -> FileCase:
    which = draw(st.sampled_from(["terrain", "current"]))
    edit = draw(st.sampled_from(BATHYMETRY_EDITS if which == "terrain" else CURRENT_EDITS))
    return FileCase(which, edit, draw(st.floats(0.0, 0.999)))


def _write_tif(path: Path, data, nodata=None) -> None:
    import numpy as np
    import rasterio
    from rasterio.transform import Affine

    ny, nx = data.shape
    # The salish-sea window in WGS84, 0.025° cells.
    transform = Affine(0.035, 0.0, -123.85, 0.0, -0.025, 48.62)
    with rasterio.open(
        path, "w", driver="GTiff", height=ny, width=nx, count=1, dtype="float32",
        crs="EPSG:4326", transform=transform, nodata=nodata,
    ) as dst:  # fmt: skip
        dst.write(np.asarray(data, dtype=np.float32), 1)


def write_file_case(case: FileCase, folder: Path) -> Path:
    """Write ``case``'s perturbed data file into ``folder``; returns its path."""
    import numpy as np
    import xarray as xr

    name = "salish-sea-gebco.nc" if case.which == "terrain" else "salish-sea-cmems.nc"
    original = builtin_data_dir() / name
    raw = original.read_bytes()
    out = folder / name
    edit = case.edit
    if edit.startswith("tif"):
        out = folder / "bathymetry.tif"
        if edit == "tif_garbage":
            out.write_bytes(bytes(range(256)) * 8)
        else:
            data = np.full((24, 24), np.nan) if edit == "tif_nan" else np.full((24, 24), -50.0)
            _write_tif(out, data, nodata=None)
            if edit == "tif_truncated":
                blob = out.read_bytes()
                out.write_bytes(blob[: int(case.fraction * len(blob))])
        return out
    if edit == "truncate":
        out.write_bytes(raw[: int(case.fraction * len(raw))])
        return out
    if edit == "garbage":
        at = int(case.fraction * len(raw))
        out.write_bytes(raw[:at] + b"\xde\xad\xbe\xef" * 64 + raw[at + 256 :])
        return out
    if edit == "empty":
        out.write_bytes(b"")
        return out
    with xr.open_dataset(original) as ds:
        ds = ds.load()
    var = "elevation" if case.which == "terrain" else "uo"
    lon = "lon" if case.which == "terrain" else "longitude"
    lat = "lat" if case.which == "terrain" else "latitude"
    if edit == "rename":
        ds = ds.rename({var: "foo"} if case.which == "terrain" else {"uo": "foo", "vo": "bar"})
    elif edit == "all_nan":
        ds[var] = ds[var].astype("float32") * np.nan
    elif edit == "transpose":
        ds = ds.transpose(lon, lat)
    elif edit == "one_row":
        ds = ds.isel({lat: 0})
    elif edit == "extra_dim":
        ds = ds.expand_dims(time=2)
    elif edit == "nan_coords":
        ds = ds.assign_coords({lon: ds[lon].values * np.nan})
    elif edit == "reversed_lon":
        ds = ds.assign_coords({lon: ds[lon].values[::-1]})
    elif edit == "not_covering":
        ds = ds.isel({lon: slice(0, 3)})
    elif edit == "units":
        ds[var].attrs["units"] = "furlongs"
    elif edit == "positive":
        ds[var].attrs["positive"] = "sideways"
    elif edit == "drop_time":
        ds = ds.isel(time=0, drop=True)
    elif edit == "drop_depth":
        ds = ds.isel(depth=0, drop=True)
    elif edit == "two_d":
        ds = ds.isel(time=0, depth=0, drop=True)
    elif edit == "duplicate_time":
        ds = ds.assign_coords(time=np.repeat(ds.time.values[:1], ds.time.size))
    elif edit == "time_units":
        ds = ds.assign_coords(time=np.arange(ds.time.size, dtype=np.float64))
        ds.time.attrs["units"] = "fortnights since the flood"
    elif edit == "one_depth":
        ds = ds.isel(depth=[0])
    elif edit == "huge_values":
        ds["uo"] = ds["uo"] * 1e30
    ds.to_netcdf(out)
    return out


def file_scenario_case(case: FileCase, folder: Path) -> ScenarioCase:
    """The salish-sea scenario naming ``case``'s file."""
    data = base_document("salish-sea")
    path = write_file_case(case, folder)
    data[case.which]["file"] = str(path)
    return ScenarioCase(
        "salish-sea", dump_toml(data).encode("utf-8"), [f"{case.which}.file: {case.edit}"]
    )
