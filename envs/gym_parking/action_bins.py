"""The one definition of the discrete control values ("adaptive binning") shared by the expert, the dataset
recorder and the ParkFormer tokenizer.

ParkFormer (and E2E Parking before it) predicts controls as tokens. E2E Parking uses 201 uniform bins per axis
(resolution 0.01) on a signed throttle/brake axis, a steer axis and a 0/1 reverse flag. The paper describes its bins
as "adaptive binning strategies optimized for vehicle dynamics" without giving them, so this module defines them:

- ``throttle_brake`` in [-1, 1] (> 0 throttle, < 0 brake): 41 values on a signed power law ``sign(u) |u|^2`` with
  ``u`` uniform on [-1, 1]. Parking runs at <= 3 m/s, so the expert mostly uses small pedal inputs
  (|tb| < 0.4); the quadratic grid puts 25 of the 41 values there (spacing 0.0025 at zero, 0.1 near +-1).
- ``steer`` in [-1, 1] (fraction of the maximum road-wheel angle): 61 values, same quadratic law. Lateral
  precision in the slot is decided by small steering corrections (spacing 0.0011 at zero, about 0.04 deg of
  road-wheel angle), while the coarse spacing near full lock (0.066, about 2.3 deg) is harmless because full lock
  itself (+-1) is a bin and turns are corrected on the next step.
- ``reverse`` in {0, 1}.

Both continuous grids have an odd count, so 0 (no pedal, straight wheels) is exactly representable, and +-1 are
end points. ``snap`` rounds to the *nearest* value (E2E Parking truncated and was off by one bin).

The recorder writes ``ActionBins.to_dict()`` to ``<dataset root>/meta/action_bins.json``
(:data:`ACTION_BINS_RELPATH`) so a policy can rebuild its tokenizer from the dataset alone.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

ACTION_BINS_RELPATH = "meta/action_bins.json"
"""Where the recorder stores the bins, relative to a LeRobotDataset root."""

AXES: tuple[str, ...] = ("throttle_brake", "steer", "reverse")
"""Action axes in the order of the ``action`` vector."""


def power_bins(n: int, exponent: float) -> tuple[float, ...]:
    """``n`` values ``sign(u) * |u| ** exponent`` for ``u`` uniform on [-1, 1]; denser near 0 when exponent > 1.

    ``n`` must be odd so that 0 is one of the values.
    """
    if n < 3 or n % 2 == 0:
        raise ValueError(f"power_bins needs an odd n >= 3 so that 0 is a bin, got n={n}")
    if exponent <= 0:
        raise ValueError(f"power_bins needs exponent > 0, got {exponent}")
    u = np.linspace(-1.0, 1.0, n)
    v = np.sign(u) * np.abs(u) ** exponent
    # Round away float noise so that the JSON in the dataset metadata is readable and stable.
    return tuple(float(x) for x in np.round(v, 6))


def _default_throttle_brake() -> tuple[float, ...]:
    return power_bins(41, 2.0)


def _default_steer() -> tuple[float, ...]:
    return power_bins(61, 2.0)


@dataclass(frozen=True)
class ActionBins:
    """Bin centre values per action axis (each strictly increasing).

    ``action`` arrays are ``(..., 3)`` = [throttle_brake, steer, reverse] in the env's units; index arrays are
    ``(..., 3)`` integer positions into the per-axis value tuples.
    """

    throttle_brake: tuple[float, ...] = field(default_factory=_default_throttle_brake)
    steer: tuple[float, ...] = field(default_factory=_default_steer)
    reverse: tuple[float, ...] = (0.0, 1.0)

    def __post_init__(self) -> None:
        for name in AXES:
            values = tuple(float(v) for v in getattr(self, name))
            object.__setattr__(self, name, values)
            arr = np.asarray(values)
            if arr.size < 2 or not np.all(np.diff(arr) > 0):
                raise ValueError(f"ActionBins.{name} must hold >= 2 strictly increasing values, got {values}")
        for name in ("throttle_brake", "steer"):
            values = getattr(self, name)
            if values[0] < -1.0 or values[-1] > 1.0:
                raise ValueError(f"ActionBins.{name} must lie in [-1, 1], got [{values[0]}, {values[-1]}]")
        if not set(self.reverse) <= {0.0, 1.0}:
            raise ValueError(f"ActionBins.reverse must be a subset of {{0, 1}}, got {self.reverse}")

    @property
    def sizes(self) -> tuple[int, int, int]:
        """Number of bins per axis, in :data:`AXES` order."""
        return (len(self.throttle_brake), len(self.steer), len(self.reverse))

    def axis_values(self) -> tuple[tuple[float, ...], tuple[float, ...], tuple[float, ...]]:
        """The three value tuples in :data:`AXES` order."""
        return (self.throttle_brake, self.steer, self.reverse)

    def to_indices(self, action: np.ndarray) -> np.ndarray:
        """Nearest-bin indices ``(..., 3)`` int64 of actions ``(..., 3)`` (out-of-range values clamp to the ends)."""
        action = np.asarray(action, dtype=np.float64)
        if action.shape[-1] != 3:
            raise ValueError(f"action must have a last dimension of 3 {AXES}, got shape {action.shape}")
        out = np.empty(action.shape, dtype=np.int64)
        for a, values in enumerate(self.axis_values()):
            v = np.asarray(values)
            x = action[..., a]
            # searchsorted gives the right neighbour; pick whichever neighbour is closer (ties go to the lower bin).
            hi = np.clip(np.searchsorted(v, x, side="left"), 1, len(v) - 1)
            lo = hi - 1
            out[..., a] = np.where(np.abs(x - v[lo]) <= np.abs(v[hi] - x), lo, hi)
        return out

    def from_indices(self, indices: np.ndarray) -> np.ndarray:
        """Actions ``(..., 3)`` float32 of bin indices ``(..., 3)``."""
        indices = np.asarray(indices, dtype=np.int64)
        if indices.shape[-1] != 3:
            raise ValueError(f"indices must have a last dimension of 3 {AXES}, got shape {indices.shape}")
        out = np.empty(indices.shape, dtype=np.float32)
        for a, values in enumerate(self.axis_values()):
            v = np.asarray(values, dtype=np.float32)
            idx = indices[..., a]
            if np.any(idx < 0) or np.any(idx >= len(v)):
                raise ValueError(f"{AXES[a]} bin index out of range [0, {len(v)})")
            out[..., a] = v[idx]
        return out

    def snap(self, action: np.ndarray) -> np.ndarray:
        """Round every component to its nearest bin value (``(..., 3)`` -> ``(..., 3)`` float32)."""
        return self.from_indices(self.to_indices(action))

    def to_dict(self) -> dict[str, Any]:
        """JSON-able description (the format of ``meta/action_bins.json``)."""
        return {"version": 1, "axes": list(AXES), **{name: list(getattr(self, name)) for name in AXES}}

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> ActionBins:
        """Inverse of :meth:`to_dict`; unknown keys other than ``version``/``axes`` are rejected."""
        extra = set(data) - {"version", "axes", *AXES}
        if extra:
            raise ValueError(f"Unknown keys in action bins: {sorted(extra)}")
        if "axes" in data and list(data["axes"]) != list(AXES):
            raise ValueError(f"Action bins axes must be {list(AXES)}, got {data['axes']}")
        return cls(**{name: tuple(data[name]) for name in AXES if name in data})

    def save(self, path: str | Path) -> None:
        """Write :meth:`to_dict` as JSON to ``path``."""
        Path(path).write_text(json.dumps(self.to_dict(), indent=2))

    @classmethod
    def load(cls, path: str | Path) -> ActionBins:
        """Read a file written by :meth:`save`."""
        return cls.from_dict(json.loads(Path(path).read_text()))

    @classmethod
    def from_dataset_root(cls, root: str | Path) -> ActionBins | None:
        """The bins stored in a LeRobotDataset at ``root`` (``meta/action_bins.json``), or None if absent."""
        path = Path(root) / ACTION_BINS_RELPATH
        return cls.load(path) if path.is_file() else None


DEFAULT_ACTION_BINS = ActionBins()
"""The bins the expert and the recorder use unless told otherwise."""
