"""The G2P inverse map as data: a 6-15-3 tanh network with its input normalisation.

Kinematics ``x = (q_hip, q_knee, dq_hip, dq_knee, ddq_hip, ddq_knee)`` (rad, rad/s, rad/s^2)
are scaled to [-1, 1] with the training data's per-column range, passed through
``tanh(W1 x + b1)`` and ``tanh(W2 h + b2)`` and the output mapped from [-1, 1] to PWM 0..255.
Evaluation is numpy for batches and a compiled loop for one sample (no torch), cheap enough
for one call per co-simulation step.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from controllers.errors import TrainingDataError
from controllers.mlp_kernel import tanh_mlp_forward

INPUTS: tuple[str, ...] = ("q_hip", "q_knee", "dq_hip", "dq_knee", "ddq_hip", "ddq_knee")
N_IN, N_HIDDEN, N_OUT = 6, 15, 3
PWM_MAX = 255.0
FORMAT = "tendon-cosim inverse map v1"


class InverseMap:
    """A trained (or given) inverse map; ``predict(X (n, 6)) -> (n, 3)`` PWM."""

    def __init__(
        self,
        w1: np.ndarray,
        b1: np.ndarray,
        w2: np.ndarray,
        b2: np.ndarray,
        x_min: np.ndarray,
        x_max: np.ndarray,
        metadata: dict[str, Any] | None = None,
    ) -> None:
        self.w1, self.b1 = _array(w1, (N_HIDDEN, N_IN), "w1"), _array(b1, (N_HIDDEN,), "b1")
        self.w2, self.b2 = _array(w2, (N_OUT, N_HIDDEN), "w2"), _array(b2, (N_OUT,), "b2")
        self.x_min, self.x_max = _array(x_min, (N_IN,), "x_min"), _array(x_max, (N_IN,), "x_max")
        span = self.x_max - self.x_min
        if np.any(span <= 0.0):
            bad = [INPUTS[i] for i in np.flatnonzero(span <= 0.0)]
            raise TrainingDataError(f"inverse map: input range is empty for {bad}")
        self.metadata = dict(metadata or {})
        # Normalisation folded into the first layer, for the per-step path.
        scale = 2.0 / span
        self._a1 = np.ascontiguousarray(self.w1 * scale)
        self._c1 = self.b1 - self.w1 @ (self.x_min * scale + 1.0)
        self._x = np.empty(N_IN)

    def normalise(self, x: np.ndarray) -> np.ndarray:
        """Inputs scaled to [-1, 1] on the training range (same shape as ``x``)."""
        return 2.0 * (x - self.x_min) / (self.x_max - self.x_min) - 1.0

    def predict(self, x: np.ndarray) -> np.ndarray:
        """PWM (n, 3) for kinematics ``x`` (n, 6), columns in :data:`INPUTS` order."""
        x = np.asarray(x, dtype=float)
        if x.ndim != 2 or x.shape[1] != N_IN:
            raise TrainingDataError(
                f"inverse map input must have shape (n, {N_IN}) with columns {INPUTS}, "
                f"got {x.shape}"
            )
        hidden = np.tanh(x @ self._a1.T + self._c1)
        return 0.5 * PWM_MAX * (np.tanh(hidden @ self.w2.T + self.b2) + 1.0)

    def evaluate(self, x: Sequence[float]) -> np.ndarray:
        """PWM (3,) for one kinematics sample (6 floats); the cheap path used inside a step."""
        out = np.empty(N_OUT)
        self._x[:] = x
        tanh_mlp_forward(self._a1, self._c1, self.w2, self.b2, self._x, 0.5 * PWM_MAX, out)
        return out

    def save(self, path: str | Path) -> Path:
        """Write weights, normalisation and metadata to one ``.npz`` file (no pickle)."""
        path = Path(path)
        if path.suffix != ".npz":
            path = path.with_name(path.name + ".npz")
        tmp = path.with_name(path.name + ".tmp.npz")
        np.savez(tmp, w1=self.w1, b1=self.b1, w2=self.w2, b2=self.b2, x_min=self.x_min,
                 x_max=self.x_max, format=np.array(FORMAT),
                 metadata=np.array(json.dumps(self.metadata, sort_keys=True)))
        tmp.replace(path)
        return path

    @classmethod
    def load(cls, path: str | Path) -> InverseMap:
        """Read a map written by :meth:`save`; predictions are bit-identical to the saved map."""
        path = Path(path)
        try:
            with np.load(path, allow_pickle=False) as data:
                if "format" not in data or str(data["format"]) != FORMAT:
                    raise TrainingDataError(f"{path}: not an inverse map file ({FORMAT})")
                arrays = {k: data[k] for k in ("w1", "b1", "w2", "b2", "x_min", "x_max")}
                metadata = json.loads(str(data["metadata"]))
        except FileNotFoundError:
            raise TrainingDataError(f"{path}: no such inverse map file") from None
        except (OSError, ValueError, KeyError) as exc:
            raise TrainingDataError(f"{path}: unreadable inverse map file: {exc}") from None
        return cls(**arrays, metadata=metadata)


def _array(value: Any, shape: tuple[int, ...], name: str) -> np.ndarray:
    out = np.array(value, dtype=float)
    if out.shape != shape:
        raise TrainingDataError(f"inverse map: '{name}' must have shape {shape}, got {out.shape}")
    if not np.all(np.isfinite(out)):
        raise TrainingDataError(f"inverse map: '{name}' has non-finite entries")
    return out
