"""Type stubs of the compiled module (python/src). Use the package `rockjoint`, which turns
these plain values (JSON text, CSV bytes, float64 bytes) into dicts, DataFrames and arrays."""

from typing import Callable, Optional, Sequence

__version__: str

class RockjointError(ValueError):
    """A bad input or a failed run; the message is the CLI's."""

# (summary JSON, curve CSV, cycles CSV or None, cracks CSV, failure or None)
_Outcome = tuple[str, bytes, Optional[bytes], bytes, Optional[str]]
_Progress = Optional[Callable[[str, float, float], None]]

def table2_csv() -> str: ...
def shear(
    *,
    angle_deg: Optional[float] = ...,
    normal_stress_mpa: Optional[float] = ...,
    resolution: Optional[str] = ...,
    seed: Optional[int] = ...,
    config_file: Optional[str] = ...,
    config_json: Optional[str] = ...,
    effects: Optional[Sequence[str]] = ...,
    max_disp_mm: Optional[float] = ...,
    threads: Optional[int] = ...,
    cache_dir: Optional[str] = ...,
    progress: _Progress = ...,
) -> _Outcome: ...
def cyclic(
    *,
    amplitude: float,
    cycles: int,
    lower_bound: str = ...,
    reversal: Optional[str] = ...,
    peak_mpa: Optional[float] = ...,
    angle_deg: Optional[float] = ...,
    normal_stress_mpa: Optional[float] = ...,
    resolution: Optional[str] = ...,
    seed: Optional[int] = ...,
    config_file: Optional[str] = ...,
    config_json: Optional[str] = ...,
    effects: Optional[Sequence[str]] = ...,
    max_disp_mm: Optional[float] = ...,
    threads: Optional[int] = ...,
    cache_dir: Optional[str] = ...,
    progress: _Progress = ...,
) -> _Outcome: ...
def compare(
    table_csv: bytes,
    name: str,
    rom: Optional["Rom"] = ...,
    effects: Optional[str] = ...,
    calibrate: bool = ...,
    ledger_path: Optional[str] = ...,
) -> str: ...
def default_ledger(table_file: str) -> str: ...
def diagnose(
    table_csv: bytes, name: str, effects: Optional[str] = ..., noise_pct: Optional[float] = ...
) -> str: ...

class Rom:
    @staticmethod
    def fit(
        table_csv: bytes, name: str, effects: Optional[str] = ...
    ) -> tuple["Rom", list[tuple[str, str]]]: ...
    @staticmethod
    def from_json(text: str, name: str) -> "Rom": ...
    def to_json(self) -> str: ...
    def describe(self) -> str: ...
    @property
    def effects(self) -> list[str]: ...
    def predict(
        self, angle_deg: bytes, normal_stress_mpa: bytes, amplitude: bytes, cycles: bytes
    ) -> tuple[bytes, bytes]: ...

class Test:
    @staticmethod
    def direct(
        *,
        angle_deg: Optional[float] = ...,
        normal_stress_mpa: Optional[float] = ...,
        resolution: Optional[str] = ...,
        seed: Optional[int] = ...,
        config_file: Optional[str] = ...,
        config_json: Optional[str] = ...,
        effects: Optional[Sequence[str]] = ...,
        max_disp_mm: Optional[float] = ...,
        threads: Optional[int] = ...,
        cache_dir: Optional[str] = ...,
    ) -> "Test": ...
    @staticmethod
    def cyclic(
        *,
        amplitude: float,
        cycles: int,
        lower_bound: str = ...,
        reversal: Optional[str] = ...,
        peak_mpa: Optional[float] = ...,
        angle_deg: Optional[float] = ...,
        normal_stress_mpa: Optional[float] = ...,
        resolution: Optional[str] = ...,
        seed: Optional[int] = ...,
        config_file: Optional[str] = ...,
        config_json: Optional[str] = ...,
        effects: Optional[Sequence[str]] = ...,
        max_disp_mm: Optional[float] = ...,
        threads: Optional[int] = ...,
        cache_dir: Optional[str] = ...,
    ) -> "Test": ...
    @staticmethod
    def from_checkpoint(data: bytes, threads: Optional[int] = ...) -> "Test": ...
    @property
    def kind(self) -> str: ...
    @property
    def finished(self) -> bool: ...
    @property
    def step(self) -> int: ...
    def next_event(self) -> dict: ...
    def state_hash(self) -> str: ...
    def checkpoint(self) -> bytes: ...
    def result(self) -> _Outcome: ...
