"""The scene's arguments and what :func:`random_scenario` returns: the kinds, sizes and
fleet sizes allowed, :class:`RandomScene` and :class:`RandomSceneError`."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

#: The kinds of scene, in the order of their index in the seed sequence.
KINDS = ("seamounts", "islands", "canyon", "real")
#: Side of the square domain when no size is given [m].
DEFAULT_SIZE = {"seamounts": 300.0, "islands": 300.0, "canyon": 300.0, "real": 25_000.0}
#: Least and largest side of the domain per kind [m]. A real window must fit in the
#: sample grid (about 219 km × 296 km) with a margin, and hold a few of its 2.4 km cells.
SIZE_LIMITS = {
    "seamounts": (100.0, 50_000.0),
    "islands": (100.0, 50_000.0),
    "canyon": (100.0, 50_000.0),
    "real": (10_000.0, 150_000.0),
}
#: Fleet sizes allowed.
MIN_AUVS, MAX_AUVS = 2, 10
#: The scenario's file name in the output folder.
SCENARIO_FILE = "scenario.toml"
# The largest seed: TOML integers are 64-bit.
_MAX_SEED = 2**63 - 1


class RandomSceneError(ValueError):
    """A bad argument of :func:`random_scenario`.

    Attributes
    ----------
    option : str
        The argument: ``"seed"``, ``"kind"``, ``"auvs"`` or ``"size"`` (the CLI's
        ``--seed``, ...).
    problem : str
        What is wrong with it.
    """

    def __init__(self, option: str, problem: str):
        self.option = option
        self.problem = problem
        super().__init__(f"{option}: {problem}")


@dataclass(frozen=True)
class RandomScene:
    """A generated scenario: its TOML text and the files it names.

    Attributes
    ----------
    seed : int
        The seed it was drawn from.
    kind : str
        One of :data:`KINDS`.
    auvs : int
        Number of AUVs.
    size : float
        Side of the square domain [m].
    text : str
        The scenario file (``scenario.toml``), UTF-8 text.
    files : Mapping[str, bytes]
        The other files, by name relative to the scenario file: ``terrain.npy`` (islands,
        canyon), ``terrain.nc`` (real); empty for seamounts.
    heights : ndarray of float64, shape (ny, nx), or None
        The seabed heights z [m] on the terrain grid that the AUVs were placed on: the
        ``terrain.npy`` grid; for ``real`` the generator's own bilinear resampling of the
        NetCDF grid, within 5 mm of what the loader reads at 25 km (0.2 m at 150 km).
        None for ``seamounts``, whose seabed auvfleet builds from the scenario's seed.
    max_current : float or None
        The cap on the current's speed (a fraction of the cruise speed) it was drawn with.
    """

    seed: int
    kind: str
    auvs: int
    size: float
    text: str
    files: Mapping[str, bytes] = field(default_factory=dict)
    heights: NDArray[np.float64] | None = None
    max_current: float | None = None

    @property
    def name(self) -> str:
        """The scenario's name, ``random-<kind>-<seed>``."""
        return f"random-{self.kind}-{self.seed}"

    @property
    def command(self) -> str:
        """The command that writes this scene."""
        command = _command(self.seed, self.kind, self.auvs, self.size)
        if self.max_current is not None:
            command += f" --max-current {_number(self.max_current)}"
        return command


# ---------------------------------------------------------------------------------------
# Arguments


def _check_arguments(
    seed: object, kind: object, auvs: object, size: object
) -> tuple[int, str, int | None, float]:
    """(seed, kind, auvs or None, size) checked and resolved; raises RandomSceneError."""
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise RandomSceneError("seed", f"must be a non-negative integer (got {seed!r})")
    if seed > _MAX_SEED:  # TOML integers are 64-bit
        raise RandomSceneError("seed", f"must be at most 2**63 - 1 (got {seed})")
    seed = int(seed)
    if kind is None:
        kind = KINDS[int(np.random.SeedSequence(seed).generate_state(1)[0]) % len(KINDS)]
    elif kind not in KINDS:
        raise RandomSceneError("kind", f"unknown kind {kind!r} (kinds: {', '.join(KINDS)})")
    if auvs is not None:
        if (
            isinstance(auvs, bool)
            or not isinstance(auvs, (int, np.integer))
            or not MIN_AUVS <= auvs <= MAX_AUVS
        ):
            raise RandomSceneError(
                "auvs", f"must be an integer from {MIN_AUVS} to {MAX_AUVS} (got {auvs!r})"
            )
        auvs = int(auvs)
    if size is None:
        size = DEFAULT_SIZE[kind]
    if isinstance(size, bool) or not isinstance(size, (int, float, np.integer, np.floating)):
        raise RandomSceneError("size", f"must be a positive number of metres (got {size!r})")
    size = float(size)
    if not math.isfinite(size) or size <= 0:
        raise RandomSceneError("size", f"must be a positive number of metres (got {size:g})")
    lo, hi = SIZE_LIMITS[kind]
    if size < lo:
        raise RandomSceneError(
            "size", f"too small for kind {kind!r}: at least {lo:g} m (got {size:g})"
        )
    if size > hi:
        raise RandomSceneError(
            "size", f"too large for kind {kind!r}: at most {hi:g} m (got {size:g})"
        )
    return seed, kind, auvs, size


def _check_max_current(value: object) -> float | None:
    """The current's cap, a fraction of the cruise speed in (0, 2], or None."""
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise RandomSceneError(
            "max-current", f"must be a fraction of the cruise speed (got {value!r})"
        )
    value = float(value)
    if not (math.isfinite(value) and 0.0 < value <= 2.0):
        raise RandomSceneError(
            "max-current", f"must be a fraction of the cruise speed in (0, 2] (got {value:g})"
        )
    return value


def _command(seed: int, kind: str, auvs: int, size: float) -> str:
    """The CLI command of these arguments (the size in full, so that it gives them back)."""
    return (
        f"auvfleet scenario random --seed {seed} --kind {kind} --auvs {auvs} --size {_number(size)}"
    )


def _number(x: float) -> str:
    """``x`` in full, without a trailing ``.0``: ``300``, ``2500.25``."""
    return repr(float(x)).removesuffix(".0")
