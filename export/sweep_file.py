"""Sweep files (TOML) -> a validated plan: the base design, the stages and every design point.

A sweep file::

    base = "reference"              # a preset name, or a design file (relative to this file)
    stages = ["solve", "analyze"]   # and/or "check", "build" (implies all); "solve" always runs
    maps = ["exact_backlash_min_um"]  # optional: the figures sweep.html maps in colour
    batch = 4                       # optional: designs per task (default: adapts to the speed)

    [fixed]                         # optional: values every design takes, on top of the base
    "solver.profile_samples" = 600

    [grid]                          # full factorial: one axis per entry
    "gear.module" = [0.25, 0.3175]  # a design key and its values
    teeth = [                       # a label and a list of tables: keys that go together
      { "gear.flexspline_teeth" = 160, "gear.circular_spline_teeth" = 162 },
      { "gear.flexspline_teeth" = 200, "gear.circular_spline_teeth" = 202 },
    ]

    [sample]                        # optional: n random points over ranges, crossed with the grid
    n = 20
    seed = 1
    "tooth.pressure_angle_deg" = [10.0, 14.0]   # uniform in [low, high]; whole numbers for counts

    [tie]                           # optional: keys computed from others, design by design
    "gear.circular_spline_teeth" = "gear.flexspline_teeth + 2"

Design keys are the dotted keys of a design file (``section.key``; quoted, or as sub-tables:
``[grid.gear]`` with ``module = [...]``). A tie expression may use numbers, design keys (the
design's own value: from the grid or the sample, else the base), ``+ - * /``, unary minus and
parentheses; nothing else (no names, calls or comparisons). A tied key is not also on an axis;
a count key takes a tie result only when it is a whole number (else that design is refused).

The designs are the grid's full factorial crossed with the ``n`` sampled points (the same
points for every grid cell, so that cells compare); with only one of the two, that one. Every
value is checked alone by the design loader (:func:`strainwave.export.design.check_value`:
known key, type, finite, within its range or one of its choices) before anything runs, and
a value it refuses stops the sweep (exit 2); each design is then built by the loader
(:func:`~strainwave.export.design.design_from_mapping`) where it runs, and a design refused
only for a combination of values (z2 - z1 odd, a part that does not fit the gear, a tie
result out of range) is a ``refused`` row.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np

from strainwave.profiles.keys import KEYS, SECTIONS

from .design import (PRESET_NAMES, Design, DesignFileError, check_value, design_from_mapping,
                     design_to_mapping, load_design, preset_design, read_toml)
from .sweep_ties import Tie, TieError, parse_tie

__all__ = ["SweepFileError", "Axis", "SweepPlan", "STAGES", "MAX_DESIGNS",
           "load_sweep", "nested", "key_kind"]

#: The stages a sweep can run, in the order they run.
STAGES: tuple[str, ...] = ("solve", "analyze", "check", "build")
#: The most designs one sweep file may describe.
MAX_DESIGNS = 200_000
_TOP_KEYS = ("base", "stages", "maps", "batch", "fixed", "grid", "sample", "tie")


class SweepFileError(ValueError):
    """A sweep file that cannot be used; the message is one line that says what and why."""


# --- the design keys: the registry and the loader's one check of a single value ---

def key_kind(key: str) -> str | None:
    """The registry's kind of a dotted design key ("length", "angle", "ratio", "count",
    "choice"), None when there is no such key."""
    entry = KEYS.get(key)
    return entry.kind if entry else None


def nested(point: dict[str, Any]) -> dict[str, dict[str, Any]]:
    """{"gear.module": 0.3} -> {"gear": {"module": 0.3}}: the shape the loader reads."""
    data: dict[str, dict[str, Any]] = {}
    for key, value in point.items():
        section, _, name = key.partition(".")
        data.setdefault(section, {})[name] = value
    return data


def _check_values(where: str, point: dict[str, Any]) -> None:
    """Each value of ``point`` through the loader's check of a single value (known key,
    type, finite, range or choices); relations to other keys are left to the designs."""
    for key, value in point.items():
        try:
            check_value(key, value)
        except DesignFileError as err:
            raise SweepFileError(f"{where}: {err}") from None


# --- the plan ---

@dataclass(frozen=True)
class Axis:
    """One axis of the sweep: a grid entry (one key, or tied keys from a list of tables) or
    a sampled key. ``steps`` holds one tuple of values per step, in the order of ``keys``."""

    label: str
    keys: tuple[str, ...]
    steps: tuple[tuple[Any, ...], ...]
    kind: Literal["grid", "sample"]

    def step_label(self, i: int) -> str:
        return " / ".join(f"{v:g}" if isinstance(v, float) else str(v) for v in self.steps[i])


@dataclass(frozen=True)
class SweepPlan:
    """Everything a sweep runs: ``points[i]`` are the varied values of design i + 1 (axes'
    keys, then tied keys), on top of ``base`` (which holds the [fixed] values)."""

    path: Path
    name: str
    base: Design
    base_label: str
    stages: tuple[str, ...]
    axes: tuple[Axis, ...]
    ties: tuple[Tie, ...]
    maps: tuple[str, ...]
    batch: int | None
    seed: int | None
    points: tuple[dict[str, Any], ...]
    steps: tuple[tuple[int, ...], ...]

    @property
    def varied_keys(self) -> tuple[str, ...]:
        keys = [k for axis in self.axes for k in axis.keys] + [t.key for t in self.ties]
        return tuple(keys)


def _fail(path: Path, message: str) -> SweepFileError:
    return SweepFileError(f"sweep file {str(path)!r}: {message}")


def _shown(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _flatten(table: dict[str, Any]) -> dict[str, Any]:
    """Sub-tables named after design sections ([grid.gear]) -> dotted keys."""
    flat: dict[str, Any] = {}
    for key, value in table.items():
        if isinstance(value, dict) and key in SECTIONS:
            for sub, sub_value in value.items():
                flat[f"{key}.{sub}"] = sub_value
        else:
            flat[key] = value
    return flat


def _design_key(key: str, where: str, path: Path) -> str:
    if key_kind(key) is None:
        raise _fail(path, f"[{where}] {key!r}: not a design key; design keys are "
                          "SECTION.KEY with SECTION one of " + str(sorted(SECTIONS)))
    return key


def _base(data: dict[str, Any], path: Path) -> tuple[Design, str]:
    base = data.get("base", "reference")
    if not isinstance(base, str) or not base:
        raise _fail(path, f"base = {_shown(base)}: must be a preset name {list(PRESET_NAMES)}"
                          " or a design file")
    if base in PRESET_NAMES:
        return preset_design(base), base
    design_path = (path.parent / base) if not Path(base).is_absolute() else Path(base)
    if not design_path.is_file():
        raise _fail(path, f"base = {base!r}: neither a preset {list(PRESET_NAMES)} nor a design "
                          f"file ({str(design_path)!r} does not exist)")
    try:
        return load_design(design_path), base
    except DesignFileError as err:
        raise _fail(path, f"base = {base!r}: {err}") from None


def _stages(data: dict[str, Any], path: Path) -> tuple[str, ...]:
    stages = data.get("stages", ["solve"])
    if not isinstance(stages, list) or not stages \
            or not all(isinstance(s, str) and s in STAGES for s in stages):
        raise _fail(path, f"stages = {_shown(stages)}: must be a non-empty list of "
                          f"{list(STAGES)}")
    if "build" in stages:        # a build analyses and checks: its rows carry those figures
        return STAGES
    return tuple(s for s in STAGES if s in stages or s == "solve")


def _grid_axes(grid: Any, path: Path) -> list[Axis]:
    if not isinstance(grid, dict):
        raise _fail(path, f"grid = {_shown(grid)}: must be a table, [grid]")
    if not grid:
        raise _fail(path, "[grid] is empty: give at least one key and its list of values")
    axes = []
    for label, values in _flatten(grid).items():
        if not isinstance(values, list) or not values:
            raise _fail(path, f"[grid] {label} = {_shown(values)}: must be a non-empty list of "
                              "values (or of tables of keys that go together)")
        if all(isinstance(v, dict) for v in values):
            tables = [_flatten(v) for v in values]
            keys = tuple(tables[0])
            if not keys:
                raise _fail(path, f"[grid] {label}: the tables of tied keys are empty")
            if key_kind(label) is not None:
                raise _fail(path, f"[grid] {label}: a list of tables needs a label that is not "
                                  f"a design key (e.g. 'teeth'); its tables hold the keys")
            for i, table in enumerate(tables):
                if tuple(table) != keys:
                    raise _fail(path, f"[grid] {label}: table {i + 1} has the keys "
                                      f"{list(table)}, table 1 has {list(keys)}; every table "
                                      "must set the same keys in the same order")
            for key in keys:
                _design_key(key, "grid", path)
            steps = tuple(tuple(t[k] for k in keys) for t in tables)
        elif any(isinstance(v, (dict, list)) for v in values):
            raise _fail(path, f"[grid] {label} = {_shown(values)}: must be a list of values or "
                              "a list of tables, not a mix or nested lists")
        else:
            keys = (_design_key(label, "grid", path),)
            steps = tuple((v,) for v in values)
        for step in steps:
            _check_values(f"sweep file {str(path)!r}, [grid] {label}", dict(zip(keys, step)))
        if len(set(map(repr, steps))) != len(steps):
            raise _fail(path, f"[grid] {label} = {_shown(values)}: a value appears twice")
        axes.append(Axis(label=label, keys=keys, steps=steps, kind="grid"))
    return axes


def _whole(name: str, value: Any, low: int, path: Path, where: str = "") -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < low:
        raise _fail(path, f"{where}{name} = {_shown(value)}: must be a whole number >= {low}")
    return value


def _sample_axes(sample: Any, path: Path) -> tuple[list[Axis], int]:
    if not isinstance(sample, dict):
        raise _fail(path, f"sample = {_shown(sample)}: must be a table, [sample]")
    flat = _flatten(sample)
    for name in ("n", "seed"):
        if name not in flat:
            raise _fail(path, f"[sample] needs {name!r} (the number of points and the seed of "
                              "the random draws, whole numbers)")
    n = _whole("n", flat.pop("n"), 1, path, "[sample] ")
    seed = _whole("seed", flat.pop("seed"), 0, path, "[sample] ")
    if not flat:
        raise _fail(path, "[sample] has no ranges: give at least one \"section.key\" = "
                          "[low, high]")
    rng = np.random.default_rng(seed)
    axes = []
    for key, bounds in flat.items():
        kind = key_kind(_design_key(key, "sample", path))
        numbers = isinstance(bounds, list) and len(bounds) == 2 and all(
            isinstance(b, (int, float)) and not isinstance(b, bool) and math.isfinite(b)
            for b in bounds)
        if kind not in ("length", "angle", "ratio", "count") or not numbers \
                or not bounds[0] < bounds[1]:
            allowed = ("two whole numbers [low, high], low < high" if kind == "count" else
                       "two numbers [low, high], low < high" if kind != "choice" else
                       "nothing: a choice is not a range; put its options in [grid]")
            raise _fail(path, f"[sample] {key} = {_shown(bounds)}: must be {allowed}")
        if kind == "count":
            if not all(isinstance(b, int) for b in bounds):
                raise _fail(path, f"[sample] {key} = {_shown(bounds)}: must be two whole "
                                  "numbers [low, high] (a count)")
            drawn = [int(v) for v in rng.integers(bounds[0], bounds[1], n, endpoint=True)]
        else:
            drawn = [float(v) for v in rng.uniform(bounds[0], bounds[1], n)]
        for bound in bounds:
            _check_values(f"sweep file {str(path)!r}, [sample] {key}", {key: bound})
        axes.append(Axis(label=key, keys=(key,), steps=tuple((v,) for v in drawn),
                         kind="sample"))
    return axes, seed


def _ties(table: Any, path: Path, taken: set[str]) -> list[Tie]:
    if not isinstance(table, dict):
        raise _fail(path, f"tie = {_shown(table)}: must be a table, [tie]")
    ties: list[Tie] = []
    for key, text in _flatten(table).items():
        _design_key(key, "tie", path)
        if key in taken:
            raise _fail(path, f"[tie] {key}: is also on an axis ([grid] or [sample]); a key is "
                              "either varied or tied")
        if not isinstance(text, str):
            raise _fail(path, f"[tie] {key} = {_shown(text)}: must be an expression in quotes, "
                              "e.g. \"gear.flexspline_teeth + 2\"")
        try:
            tie = parse_tie(key, text)
        except TieError as err:
            raise _fail(path, f"[tie] {key} = {text!r}: {err}") from None
        for ref in tie.references:
            if ref in {t.key for t in ties} or ref == key:
                raise _fail(path, f"[tie] {key} = {text!r}: uses the tied key {ref}; tie "
                                  "expressions may use varied and base keys only")
        ties.append(tie)
    return ties


def _base_values(base: Design) -> dict[str, Any]:
    mapping = design_to_mapping(base)
    return {f"{s}.{k}": v for s, keys in mapping.items() if isinstance(keys, dict)
            for k, v in keys.items()}


def _choice(data: dict[str, Any], name: str, path: Path) -> Any:
    value = data.get(name)
    if name == "batch" and value is not None:
        return _whole("batch", value, 1, path)
    if name == "maps" and value is not None:
        if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
            raise _fail(path, f"maps = {_shown(value)}: must be a list of figure names")
        return tuple(value)
    return value


def load_sweep(path: str | Path) -> SweepPlan:
    """Read and validate a sweep file; raises :class:`SweepFileError` with one line.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> _ = (folder / "s.toml").write_text('[grid]\\n"gear.module" = [0.3, 0.3175]\\n')
    >>> plan = load_sweep(folder / "s.toml")
    >>> plan.stages, plan.varied_keys, plan.points
    (('solve',), ('gear.module',), ({'gear.module': 0.3}, {'gear.module': 0.3175}))
    """
    path = Path(path)
    try:
        data = read_toml(path, "sweep file")
    except DesignFileError as err:
        raise SweepFileError(str(err)) from None
    unknown = [k for k in data if k not in _TOP_KEYS]
    if unknown:
        raise _fail(path, f"{unknown[0]} = {_shown(data[unknown[0]])}: unknown key; allowed "
                          f"are {list(_TOP_KEYS)}")
    base, base_label = _base(data, path)
    fixed = data.get("fixed", {})
    if not isinstance(fixed, dict):
        raise _fail(path, f"fixed = {_shown(fixed)}: must be a table, [fixed]")
    fixed = _flatten(fixed)
    for key in fixed:
        _design_key(key, "fixed", path)
    try:
        base = design_from_mapping(nested(fixed) | {"name": base.name}, base)
    except DesignFileError as err:
        raise _fail(path, f"[fixed]: {err}") from None
    stages = _stages(data, path)
    if "grid" not in data and "sample" not in data:
        raise _fail(path, "nothing to sweep: give a [grid] table, a [sample] table or both")
    axes = _grid_axes(data["grid"], path) if "grid" in data else []
    seed = None
    if "sample" in data:
        sampled, seed = _sample_axes(data["sample"], path)
        axes += sampled
    keys = [k for axis in axes for k in axis.keys]
    repeated = sorted({k for k in keys if keys.count(k) > 1} | (set(keys) & set(fixed)))
    if repeated:
        raise _fail(path, f"{repeated[0]}: set in more than one place ([fixed], [grid], "
                          "[sample]); give each key once")
    ties = _ties(data.get("tie", {}), path, set(keys) | set(fixed))
    grid = [a for a in axes if a.kind == "grid"]
    sample = [a for a in axes if a.kind == "sample"]
    count = math.prod(len(a.steps) for a in grid) * (len(sample[0].steps) if sample else 1)
    if count > MAX_DESIGNS:
        raise _fail(path, f"{count:,} designs: more than {MAX_DESIGNS:,}; split the sweep")
    base_values = _base_values(base)
    for tie in ties:
        for ref in tie.references:
            if ref not in keys and base_values.get(ref) is None:
                raise _fail(path, f"[tie] {tie.key} = {tie.expression!r}: {ref} has no value "
                                  "in the base design and is not varied")
    grid_steps = itertools.product(*(range(len(a.steps)) for a in grid))
    sample_steps = range(len(sample[0].steps)) if sample else [None]
    points, steps = [], []
    for cell, k in itertools.product(list(grid_steps), sample_steps):
        point: dict[str, Any] = {}
        for axis, i in zip(grid, cell):
            point.update(zip(axis.keys, axis.steps[i]))
        for axis in sample:
            point.update(zip(axis.keys, axis.steps[k]))
        values = base_values | point
        for tie in ties:
            point[tie.key] = tie.value(values)
        points.append(point)
        steps.append(tuple(cell) + ((k,) * len(sample)))
    return SweepPlan(path=path, name=path.stem, base=base, base_label=base_label,
                     stages=stages, axes=tuple(axes), ties=tuple(ties),
                     maps=_choice(data, "maps", path) or (), batch=_choice(data, "batch", path),
                     seed=seed, points=tuple(points), steps=tuple(steps))
