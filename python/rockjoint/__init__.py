"""rockjoint: rock-joint shear mechanics from Python.

A bit-reproducible, fixed-point 2D bonded-particle DEM of two-order triangular rock joints
under direct and pre-peak cyclic shear at constant normal load (after Liu, Liu, Lu & Kou),
a reduced-order model (ROM) of peak and residual strength, and model-vs-measurement
diagnosis. The same engine as the `rockjoint` command-line tool: the same inputs give the
same state hash from Python as from the CLI.

Quick start::

    import rockjoint
    r = rockjoint.shear(angle_deg=30, normal_stress_mpa=2, resolution="coarse")
    r.summary["peak_mpa"], r.state_hash      # the summary.json fields
    r.curve                                  # curve.csv as a DataFrame
    rom = rockjoint.Rom.fit(rockjoint.table2())
    rom.predict(angle_deg=[15, 30, 45], normal_stress_mpa=[1, 2, 4]).peak_mpa
    rockjoint.compare(rockjoint.table2())["rmse_mpa"]
    rockjoint.diagnose(rockjoint.table2())["verdict"]

Every error the engine finds (a bad option, a bad table cell, an unknown parameter name)
is raised as :class:`RockjointError` with the CLI's message.
"""

from __future__ import annotations

import io
import json
import os
import sys
import tempfile
from dataclasses import dataclass
from typing import Any, Callable, NamedTuple, Optional, Sequence, Union

import numpy as np
import pandas as pd

from . import _native
from ._native import RockjointError

__version__ = _native.__version__

__all__ = [
    "RockjointError",
    "SimulationError",
    "TestResult",
    "Test",
    "Prediction",
    "Rom",
    "shear",
    "cyclic",
    "compare",
    "diagnose",
    "ledger",
    "table2",
]

#: A progress callback: ``(stage, done, total)``, called about once per percent.
ProgressCallback = Callable[[str, float, float], None]

# The measurement format's required columns (docs/measurements.md).
_REQUIRED = ["test_id", "angle_deg", "normal_stress_mpa", "amplitude", "cycles", "peak_mpa"]


class SimulationError(RockjointError):
    """The simulation failed part way (e.g. a particle escaped); ``result`` holds what it
    computed up to the failure, as the CLI's partial results."""

    def __init__(self, message: str, result: "TestResult"):
        super().__init__(message)
        self.result = result


@dataclass
class TestResult:
    """What a shear test produced, in the CLI's formats.

    ``summary``: the fields of ``summary.json`` (peak and residual strength, crack counts,
    every parameter, ``state_hash``; a ``cyclic`` section for a cyclic test). ``curve``,
    ``cracks`` and (cyclic tests) ``cycles``: ``curve.csv``, ``cracks.csv`` and
    ``cycles.csv`` as DataFrames with the same column names.
    """

    __test__ = False  # not a pytest test class

    summary: dict
    curve: pd.DataFrame
    cracks: pd.DataFrame
    cycles: Optional[pd.DataFrame] = None

    @property
    def state_hash(self) -> str:
        """The hash of the final state that identifies the run (16 hex digits)."""
        return self.summary["state_hash"]

    @property
    def peak_mpa(self) -> float:
        return self.summary["peak_mpa"]

    @property
    def residual_mpa(self) -> float:
        return self.summary["residual_mpa"]


def _frame(csv_bytes: bytes) -> pd.DataFrame:
    return pd.read_csv(io.BytesIO(csv_bytes))


def _result(outcome) -> TestResult:
    summary_json, curve, cycles, cracks, failure = outcome
    result = TestResult(
        summary=json.loads(summary_json),
        curve=_frame(curve),
        cracks=_frame(cracks),
        cycles=None if cycles is None else _frame(cycles),
    )
    if failure is not None:
        raise SimulationError(f"the simulation {failure} (partial results in .result)", result)
    return result


def _text_bar(stage: str, done: float, total: float) -> None:
    width = 30
    frac = 0.0 if total <= 0 else min(max(done / total, 0.0), 1.0)
    filled = int(round(width * frac))
    sys.stderr.write(f"\r{stage:>14} [{'#' * filled}{'.' * (width - filled)}] {100 * frac:5.1f} %")
    if frac >= 1.0:
        sys.stderr.write("\n")
    sys.stderr.flush()


def _progress(progress: Union[bool, ProgressCallback, None]) -> Optional[ProgressCallback]:
    if progress is None or progress is False:
        return None
    if progress is True:
        return _text_bar
    if callable(progress):
        return progress
    raise TypeError("progress: expected True, False or a callable (stage, done, total)")


def _options(
    angle_deg, normal_stress_mpa, resolution, seed, config, effects, max_disp_mm, threads,
    cache,
) -> dict:
    """The specimen and test options as the compiled module takes them."""
    if isinstance(config, dict):
        config_file, config_json = None, json.dumps(config)
    elif config is None:
        config_file, config_json = None, None
    elif isinstance(config, (str, os.PathLike)):
        config_file, config_json = os.fspath(config), None
    else:
        raise TypeError("config: expected a TOML file's path or a dict of parameter sections")
    if isinstance(effects, str):
        effects = [e for e in effects.split(",") if e.strip()]
    if cache is True:
        cache_dir = None
    elif cache is False:
        cache_dir = ""
    else:
        cache_dir = os.fspath(cache)
    return dict(
        angle_deg=None if angle_deg is None else float(angle_deg),
        normal_stress_mpa=None if normal_stress_mpa is None else float(normal_stress_mpa),
        resolution=None if resolution is None else str(resolution),
        seed=None if seed is None else int(seed),
        config_file=config_file,
        config_json=config_json,
        effects=None if effects is None else list(effects),
        max_disp_mm=None if max_disp_mm is None else float(max_disp_mm),
        threads=None if threads is None else int(threads),
        cache_dir=cache_dir,
    )


def shear(
    *,
    angle_deg: Optional[float] = None,
    normal_stress_mpa: Optional[float] = None,
    resolution: Optional[Union[str, float]] = None,
    seed: Optional[int] = None,
    config: Union[str, os.PathLike, dict, None] = None,
    effects: Union[str, Sequence[str], None] = None,
    max_disp_mm: Optional[float] = None,
    threads: Optional[int] = None,
    cache: Union[bool, str, os.PathLike] = True,
    progress: Union[bool, ProgressCallback, None] = None,
) -> TestResult:
    """A CNL direct shear test, as ``rockjoint shear``.

    Options left as None take the configuration's value (``config``: a TOML file, or a dict
    with its sections, e.g. ``{"material": {"particle_friction": 0.5}}``), else the
    calibrated defaults: 30 deg, 2 MPa, medium resolution, 10 mm. ``resolution``:
    ``coarse``, ``graded``, ``medium``, ``paper`` or a radius factor. ``effects``: DEM
    micro-effects (``bond_fatigue``, ``joint_dilation``). ``cache``: keep generated packings (True: the
    CLI's cache, a path: there, False: none). ``progress``: True for a bar on stderr, or a
    callable ``(stage, done, total)``. The GIL is released while it runs.
    """
    options = _options(angle_deg, normal_stress_mpa, resolution, seed, config, effects,
                       max_disp_mm, threads, cache)
    return _result(_native.shear(options, _progress(progress)))


def cyclic(
    *,
    amplitude: float,
    cycles: int,
    lower_bound: str = "zero",
    reversal: Optional[str] = None,
    peak_mpa: Optional[float] = None,
    angle_deg: Optional[float] = None,
    normal_stress_mpa: Optional[float] = None,
    resolution: Optional[Union[str, float]] = None,
    seed: Optional[int] = None,
    config: Union[str, os.PathLike, dict, None] = None,
    effects: Union[str, Sequence[str], None] = None,
    max_disp_mm: Optional[float] = None,
    threads: Optional[int] = None,
    cache: Union[bool, str, os.PathLike] = True,
    progress: Union[bool, ProgressCallback, None] = None,
) -> TestResult:
    """A CNL pre-peak cyclic shear test, as ``rockjoint cyclic``: ``cycles`` cycles between
    the lower bound (``zero`` or ``reverse``) and ``amplitude`` x the direct peak, then
    monotonic shear. Without ``peak_mpa`` a direct run of the same specimen measures the
    peak first. ``reversal``: ``smooth`` (default) or ``instant`` (the paper's). The
    result's ``cycles`` is ``cycles.csv``; ``summary["cyclic"]`` the cyclic section. Other
    options as :func:`shear`.
    """
    options = _options(angle_deg, normal_stress_mpa, resolution, seed, config, effects,
                       max_disp_mm, threads, cache)
    protocol = _protocol(amplitude, cycles, lower_bound, reversal, peak_mpa)
    return _result(_native.cyclic(options, protocol, _progress(progress)))


def _protocol(amplitude, cycles, lower_bound, reversal, peak_mpa) -> dict:
    return dict(
        amplitude=float(amplitude),
        cycles=int(cycles),
        lower_bound=str(lower_bound),
        reversal=None if reversal is None else str(reversal),
        peak_mpa=None if peak_mpa is None else float(peak_mpa),
    )


class Test:
    """A direct or cyclic test driven event by event.

    ``Test.direct(...)`` and ``Test.cyclic(...)`` take the options of :func:`shear` and
    :func:`cyclic` (but ``progress``) and build the specimen; ``next_event()`` runs to the
    next event and returns it as a dict (``kind``: ``consolidated``, ``point`` (a curve
    row), ``cycle``, ``cycling_done``, ``finished``); iterating over the test gives the
    events up to and including ``finished``. ``checkpoint()`` is the whole state in the
    CLI's ``.rjck`` format (``rockjoint shear --resume FILE`` continues it to the same
    bits); ``Test.load_checkpoint`` restores one. ``result()`` runs what is left and returns
    the :class:`TestResult`.
    """

    __test__ = False  # not a pytest test class

    def __init__(self, native: "_native.Test"):
        self._native = native

    @classmethod
    def direct(cls, *, angle_deg=None, normal_stress_mpa=None, resolution=None, seed=None,
               config=None, effects=None, max_disp_mm=None, threads=None, cache=True) -> "Test":
        return cls(_native.Test.direct(_options(angle_deg, normal_stress_mpa, resolution, seed,
                                                config, effects, max_disp_mm, threads, cache)))

    @classmethod
    def cyclic(cls, *, amplitude, cycles, lower_bound="zero", reversal=None, peak_mpa=None,
               angle_deg=None, normal_stress_mpa=None, resolution=None, seed=None,
               config=None, effects=None, max_disp_mm=None, threads=None, cache=True) -> "Test":
        options = _options(angle_deg, normal_stress_mpa, resolution, seed, config, effects,
                           max_disp_mm, threads, cache)
        protocol = _protocol(amplitude, cycles, lower_bound, reversal, peak_mpa)
        return cls(_native.Test.cyclic(options, protocol))

    @classmethod
    def from_checkpoint(cls, data: bytes, threads: Optional[int] = None) -> "Test":
        return cls(_native.Test.from_checkpoint(bytes(data), threads))

    @classmethod
    def load_checkpoint(cls, path: Union[str, os.PathLike], threads: Optional[int] = None) -> "Test":
        """Restores a test saved by :meth:`save_checkpoint` or by the CLI
        (``checkpoint.rjck``, ``checkpoint-latest.rjck``)."""
        path = os.fspath(path)
        try:
            with open(path, "rb") as f:
                data = f.read()
        except OSError as e:
            raise RockjointError(f"{path}: cannot read: {e.strerror}") from None
        try:
            return cls.from_checkpoint(data, threads)
        except RockjointError as e:
            raise RockjointError(f"{path}: {e}") from None

    @property
    def kind(self) -> str:
        """``direct`` or ``cyclic``."""
        return self._native.kind

    @property
    def finished(self) -> bool:
        return self._native.finished

    @property
    def step(self) -> int:
        return self._native.step

    @property
    def state_hash(self) -> str:
        """The hash of the state now (after ``result()``: the run's ``state_hash``)."""
        return self._native.state_hash()

    def next_event(self) -> dict:
        return self._native.next_event()

    def __iter__(self):
        while True:
            event = self.next_event()
            yield event
            if event["kind"] == "finished":
                return

    def checkpoint(self) -> bytes:
        return self._native.checkpoint()

    def save_checkpoint(self, path: Union[str, os.PathLike], overwrite: bool = False) -> None:
        """Writes :meth:`checkpoint` atomically; an existing file only with ``overwrite``."""
        _write_atomic(path, self.checkpoint(), overwrite)

    def result(self) -> TestResult:
        return _result(self._native.result())


def _write_atomic(path: Union[str, os.PathLike], data: Union[bytes, str], overwrite: bool) -> None:
    path = os.fspath(path)
    if os.path.exists(path) and not overwrite:
        raise RockjointError(f"{path}: exists (pass overwrite=True to replace it)")
    directory = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(dir=directory, prefix=".rockjoint-", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data.encode() if isinstance(data, str) else data)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def table2() -> pd.DataFrame:
    """The paper's Table 2 (direct shear peaks of the three cases), as bundled with the CLI."""
    return pd.read_csv(io.StringIO(_native.table2_csv()), comment="#")


def _table_csv(table: Union[pd.DataFrame, str, os.PathLike]) -> tuple:
    """A strength table's CSV bytes and the name its errors give: a file as it is, a
    DataFrame written in the measurement format (line 1 the header, row i on line i + 2)."""
    if isinstance(table, pd.DataFrame):
        df = table.copy()
        # A NaN in a required column is the user's, to be refused as in a file: written
        # as `NaN`, not as an empty cell. (An empty residual is allowed.)
        for c in _REQUIRED:
            if c in df.columns and df[c].isna().any():
                df[c] = df[c].astype(object).where(df[c].notna(), "NaN")
        return df.to_csv(index=False).encode(), "DataFrame"
    if isinstance(table, (str, os.PathLike)):
        path = os.fspath(table)
        try:
            with open(path, "rb") as f:
                return f.read(), path
        except OSError as e:
            raise RockjointError(f"{path}: cannot read: {e.strerror}") from None
    raise TypeError("table: expected a pandas DataFrame or a CSV file's path")


class Prediction(NamedTuple):
    """Peak and residual shear strength (MPa), arrays shaped as the conditions (floats for
    scalar conditions)."""

    peak_mpa: Any
    residual_mpa: Any


class Rom:
    """A reduced-order model: Patton's law plus named physical effects, as ``rom.json``.

    ``Rom.fit(table)`` fits one (forward selection, as ``rockjoint fit``); ``Rom.load``
    reads a saved one; ``predict`` evaluates it over arrays of conditions.
    """

    def __init__(self, native: "_native.Rom", selection: Sequence[tuple] = ()):
        self._native = native
        #: The effects forward selection added, with the verdict that added each.
        self.selection = [{"effect": e, "explanation": why} for e, why in selection]

    @classmethod
    def fit(cls, table: Union[pd.DataFrame, str, os.PathLike],
            effects: Union[str, Sequence[str], None] = None) -> "Rom":
        """Fits the ROM to a strength table (a DataFrame with the measurement columns, or
        a CSV file): with ``effects``, those; without, those forward selection chooses."""
        data, name = _table_csv(table)
        if effects is not None and not isinstance(effects, str):
            effects = ",".join(effects)
        native, added = _native.Rom.fit(data, name, effects)
        return cls(native, added)

    @classmethod
    def load(cls, path: Union[str, os.PathLike]) -> "Rom":
        """Reads a ``rom.json`` written by ``rockjoint fit`` or :meth:`save`."""
        path = os.fspath(path)
        try:
            with open(path, encoding="utf-8") as f:
                text = f.read()
        except OSError as e:
            raise RockjointError(f"{path}: cannot read: {e.strerror}") from None
        return cls(_native.Rom.from_json(text, path))

    @classmethod
    def from_json(cls, text: str) -> "Rom":
        return cls(_native.Rom.from_json(text, "rom.json"))

    def to_json(self) -> str:
        """The text of ``rom.json``."""
        return self._native.to_json()

    def save(self, path: Union[str, os.PathLike], overwrite: bool = False) -> None:
        """Writes ``rom.json`` atomically; an existing file only with ``overwrite``."""
        _write_atomic(path, self.to_json(), overwrite)

    @property
    def effects(self) -> list:
        return list(self._native.effects)

    def describe(self) -> str:
        return self._native.describe()

    def __repr__(self) -> str:
        return f"Rom({self.describe()})"

    def predict(self, angle_deg, normal_stress_mpa, amplitude=0.0, cycles=0.0) -> Prediction:
        """Peak and residual strength at each condition; the arguments broadcast as numpy
        arrays do (scalars with arrays). A bad condition raises naming its index."""
        arrays = np.broadcast_arrays(
            *(np.asarray(x, dtype=np.float64) for x in (angle_deg, normal_stress_mpa, amplitude, cycles))
        )
        shape = arrays[0].shape
        raw = [np.ascontiguousarray(a.ravel(), dtype="<f8").tobytes() for a in arrays]
        peak, residual = self._native.predict(*raw)
        peak = np.frombuffer(peak, dtype="<f8").reshape(shape).copy()
        residual = np.frombuffer(residual, dtype="<f8").reshape(shape).copy()
        if shape == ():
            return Prediction(float(peak), float(residual))
        return Prediction(peak, residual)


def diagnose(table: Union[pd.DataFrame, str, os.PathLike],
             effects: Union[str, Sequence[str], None] = None,
             noise_pct: Optional[float] = None) -> dict:
    """Which physical effect is the model (the baseline plus ``effects``, calibrated to the
    table) missing? The report as ``rockjoint diagnose --json`` gives it: ``model``,
    ``candidates``, ``verdict`` (``kind``: ``missing_effect``, ``weak_evidence``,
    ``unexplained_structure`` or ``no_missing_effect``; ``effects``, every effect to add
    together, ``effect`` the first; ``rival`` when another explanation is as good, with the
    test condition that would tell them apart; ``rows_to_settle`` for weak evidence;
    ``explanation``), ``quantities`` (peak and residual strength judged apart, with their
    ``combinations``), ``decision``..."""
    data, name = _table_csv(table)
    if effects is not None and not isinstance(effects, str):
        effects = ",".join(effects)
    return json.loads(_native.diagnose(data, name, effects, noise_pct))


def compare(table: Union[pd.DataFrame, str, os.PathLike],
            rom: Union["Rom", str, os.PathLike, None] = None,
            effects: Union[str, Sequence[str], None] = None,
            calibrate: bool = False,
            ledger: Union[str, os.PathLike, bool, None] = None) -> dict:
    """Where does the model fail? The report as ``rockjoint compare --json`` gives it:
    ``rmse_mpa``, ``mape_pct``, ``worst``, ``trends`` (residual against every column, with
    a p-value), ``tests`` (measured, predicted, residual per row)...

    The model: without ``rom``, the baseline plus ``effects`` calibrated to the table; with
    ``rom`` (a :class:`Rom` or a ``rom.json`` path), that model as fitted, or with
    ``calibrate=True`` refitted to the table (``effects`` then added to it).

    Every comparison appends a line to a ledger, so the error can be watched falling from
    model to model (:func:`ledger`): ``ledger`` names the file; by default
    ``rockjoint-ledger.csv`` beside a table file (as the CLI), none for a DataFrame;
    ``False`` for none.
    """
    data, name = _table_csv(table)
    if effects is not None and not isinstance(effects, str):
        effects = ",".join(effects)
    if isinstance(rom, (str, os.PathLike)):
        rom = Rom.load(rom)
    if rom is not None and not isinstance(rom, Rom):
        raise TypeError("rom: expected a rockjoint.Rom or a rom.json path")
    if ledger is None:
        ledger_path = None if isinstance(table, pd.DataFrame) else _native.default_ledger(name)
    elif ledger is False:
        ledger_path = None
    elif ledger is True:
        if isinstance(table, pd.DataFrame):
            raise TypeError("ledger=True: a DataFrame has no file to put it beside; give a path")
        ledger_path = _native.default_ledger(name)
    else:
        ledger_path = os.fspath(ledger)
    native = None if rom is None else rom._native
    return json.loads(_native.compare(data, name, native, effects, bool(calibrate), ledger_path))


def ledger(path: Union[str, os.PathLike]) -> pd.DataFrame:
    """The ledger (one row per :func:`compare`: time, data, model, effects, parameters,
    RMSE, MAPE) as a DataFrame; an absent file is an empty ledger."""
    path = os.fspath(path)
    if not os.path.exists(path):
        return pd.DataFrame(columns=["time_utc", "data_file", "data_hash", "model", "effects",
                                     "params", "rows", "rmse_mpa", "mape_pct"])
    return pd.read_csv(path)
