"""Training of the G2P inverse map from babbling data (paper, "General G2P overview").

Split: a seeded random permutation gives the test set (test/train size ratio 0.25, so 20 % of
the samples) and, from the rest, a validation set for early stopping; inputs are normalised on
the training samples. Initialisation: Nguyen-Widrow. Loss: MSE of the outputs in [-1, 1].
Trainers: Adam on mini-batches (default) or Levenberg-Marquardt (the paper names both); one
epoch is one pass over the training samples (Adam) or one accepted LM step. Training stops after
``max_epochs`` (100) or ``patience`` (5) epochs without a lower validation loss and keeps the
weights of the best validation epoch. Reported losses are MSE in PWM^2.

Warm start (G2P refinement): ``initial=`` a trained map starts from its weights and keeps its
input normalisation, so the weights mean what they meant; samples outside the range it was
normalised on give inputs beyond [-1, 1], which the tanh layer takes as they are.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from dataclasses import dataclass, field

import numpy as np
import torch

from controllers.errors import TrainingDataError
from controllers.inverse_map_net import INPUTS, N_HIDDEN, N_IN, N_OUT, PWM_MAX, InverseMap
from controllers.levenberg_marquardt import LevenbergMarquardt, LMOptions, forward
from controllers.nguyen_widrow import nguyen_widrow

TRAINERS: tuple[str, ...] = ("adam", "lm")
OUTPUTS: tuple[str, ...] = ("pwm_1", "pwm_2", "pwm_3")
HALF = 0.5 * PWM_MAX


@dataclass(frozen=True)
class TrainingOptions:
    """Figures of inverse-map training (paper defaults where it states them)."""

    trainer: str = "adam"
    max_epochs: int = 100  # paper: "maximum number of epochs to 100"
    patience: int = 5  # paper: "stops after there is no improvement after 5 epochs"
    test_to_train_ratio: float = 0.25  # paper: "testing/training data set size ratio is 0.25"
    validation_fraction: float = 0.15  # of the non-test samples; not stated in the paper
    learning_rate: float = 0.02  # Adam; not stated in the paper (benchmarks/inverse_map.py)
    batch_size: int = 256  # Adam; not stated in the paper
    min_samples: int = 40
    lm: LMOptions = field(default_factory=LMOptions)

    def __post_init__(self) -> None:
        if self.trainer not in TRAINERS:
            raise ValueError(f"TrainingOptions.trainer must be one of {TRAINERS}, got "
                             f"'{self.trainer}'")
        if self.max_epochs < 1 or self.patience < 1 or self.batch_size < 1:
            raise ValueError("TrainingOptions: max_epochs, patience and batch_size must be >= 1")
        if not (self.test_to_train_ratio > 0.0 and 0.0 < self.validation_fraction < 1.0):
            raise ValueError("TrainingOptions: test_to_train_ratio must be > 0 and "
                             "validation_fraction in (0, 1)")


@dataclass(frozen=True)
class TrainingResult:
    """A trained map with its loss curves (PWM^2 per epoch) and its test error (PWM^2)."""

    map: InverseMap
    train_loss: np.ndarray
    val_loss: np.ndarray
    test_mse: float
    epochs: int
    best_epoch: int
    stopped_early: bool
    initial_map: InverseMap
    split: dict[str, np.ndarray]


def train_inverse_map(
    x: np.ndarray,
    y: np.ndarray,
    options: TrainingOptions | None = None,
    seed: int = 0,
    initial: InverseMap | None = None,
) -> TrainingResult:
    """Train one leg's map on kinematics ``x`` (n, 6) and PWM ``y`` (n, 3); seeded. With
    ``initial``, training starts from that map's weights and normalisation (a warm start)."""
    options = options or TrainingOptions()
    x, y = check_training_data(x, y, options.min_samples)
    split = _split(len(x), options, np.random.default_rng(seed))
    x_tr = x[split["train"]]
    _check_constant_columns(x_tr, "training split of X")
    if initial is None:
        x_min, x_max = x_tr.min(axis=0), x_tr.max(axis=0)
    else:
        x_min, x_max = initial.x_min.copy(), initial.x_max.copy()
    xn = 2.0 * (x - x_min) / (x_max - x_min) - 1.0
    tn = y / HALF - 1.0
    with _single_threaded():
        generator = torch.Generator().manual_seed(seed)
        if initial is None:
            w1, b1 = nguyen_widrow(N_IN, N_HIDDEN, generator)
            w2, b2 = nguyen_widrow(N_HIDDEN, N_OUT, generator)
            init = tuple(a.numpy().copy() for a in (w1, b1, w2, b2))
        else:
            init = tuple(np.array(getattr(initial, f), dtype=float)
                         for f in ("w1", "b1", "w2", "b2"))
        trainer = _make_trainer(options, init, xn[split["train"]], tn[split["train"]], generator)
        curves = _fit(trainer, options, xn, tn, split)
    best, train_loss, val_loss, best_epoch, stopped = curves
    meta = {"trainer": options.trainer, "seed": seed, "epochs": len(train_loss),
            "best_epoch": best_epoch, "inputs": list(INPUTS), "outputs": list(OUTPUTS),
            "n_samples": len(x)}
    if initial is not None:
        meta["warm_start"] = True
    trained = InverseMap(*best, x_min=x_min, x_max=x_max, metadata=meta)
    test_mse = float(np.mean((trained.predict(x[split["test"]]) - y[split["test"]]) ** 2))
    trained.metadata["test_mse"] = test_mse
    return TrainingResult(
        map=trained, train_loss=train_loss, val_loss=val_loss, test_mse=test_mse,
        epochs=len(train_loss), best_epoch=best_epoch, stopped_early=stopped,
        initial_map=InverseMap(*init, x_min=x_min, x_max=x_max), split=split,
    )


def check_training_data(x: np.ndarray, y: np.ndarray, min_samples: int) -> tuple[np.ndarray, ...]:
    """``x`` (n, 6) and ``y`` (n, 3) as float arrays, or a TrainingDataError naming the problem."""
    x, y = _as_array(x, "X"), _as_array(y, "Y")
    if x.ndim != 2 or x.shape[1] != N_IN:
        raise TrainingDataError(f"X must have shape (n, {N_IN}) with columns {INPUTS}, "
                                f"got {x.shape}")
    if y.ndim != 2 or y.shape[1] != N_OUT:
        raise TrainingDataError(f"Y must have shape (n, {N_OUT}) (PWM of M1, M2, M3), "
                                f"got {y.shape}")
    if len(x) != len(y):
        raise TrainingDataError(f"X has {len(x)} samples but Y has {len(y)}")
    if len(x) < min_samples:
        raise TrainingDataError(f"too few samples: {len(x)}, need at least {min_samples}")
    for name, arr, cols in (("X", x, INPUTS), ("Y", y, OUTPUTS)):
        bad = np.argwhere(~np.isfinite(arr))
        if len(bad):
            row, col = bad[0]
            raise TrainingDataError(f"{name} has {len(bad)} non-finite value(s), first at "
                                    f"row {row}, column '{cols[col]}' ({arr[row, col]})")
    outside = np.argwhere((y < 0.0) | (y > PWM_MAX))
    if len(outside):
        row, col = outside[0]
        raise TrainingDataError(f"Y is outside PWM 0..255 at row {row}, column "
                                f"'{OUTPUTS[col]}' ({y[row, col]})")
    _check_constant_columns(x, "X")
    return x, y


def _as_array(value: np.ndarray, name: str) -> np.ndarray:
    try:
        return np.array(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise TrainingDataError(f"{name} is not a numeric array: {exc}") from None


def _check_constant_columns(x: np.ndarray, what: str) -> None:
    constant = [INPUTS[i] for i in np.flatnonzero(np.ptp(x, axis=0) == 0.0)]
    if constant:
        raise TrainingDataError(f"{what} has constant column(s) {constant}: they cannot be "
                                f"normalised and carry no information")


def _split(n: int, options: TrainingOptions, rng: np.random.Generator) -> dict[str, np.ndarray]:
    r = options.test_to_train_ratio
    order = rng.permutation(n)
    n_test = max(1, round(n * r / (1.0 + r)))
    n_val = max(1, round((n - n_test) * options.validation_fraction))
    return {"test": np.sort(order[:n_test]), "val": np.sort(order[n_test:n_test + n_val]),
            "train": np.sort(order[n_test + n_val:])}


def _mse_pwm2(params: tuple[np.ndarray, ...], xn: np.ndarray, tn: np.ndarray) -> float:
    _, out = forward(params, xn)
    return float(np.mean((out - tn) ** 2)) * HALF**2


def _fit(trainer, options: TrainingOptions, xn, tn, split):
    """Epoch loop with early stopping; returns best params, curves, best epoch, early stop."""
    x_tr, t_tr, x_val, t_val = xn[split["train"]], tn[split["train"]], xn[split["val"]], tn[
        split["val"]]
    best_params, best_val, best_epoch = trainer.params(), np.inf, 0
    train_loss, val_loss = [], []
    stopped = False
    for epoch in range(1, options.max_epochs + 1):
        trainer.epoch()
        params = trainer.params()
        train_loss.append(_mse_pwm2(params, x_tr, t_tr))
        val_loss.append(_mse_pwm2(params, x_val, t_val))
        if val_loss[-1] < best_val:
            best_params, best_val, best_epoch = params, val_loss[-1], epoch
        elif epoch - best_epoch >= options.patience:
            stopped = True
            break
    return best_params, np.array(train_loss), np.array(val_loss), best_epoch, stopped


class _Adam:
    """Mini-batch Adam on the 6-15-3 tanh net in torch (float64, seeded shuffles).

    Gradients are written out by hand into one flat buffer (checked against autograd in the
    tests): autograd's per-step overhead would be most of the cost of such a small net.
    """

    def __init__(self, params, x, t, options: TrainingOptions, generator: torch.Generator):
        self.flat = torch.from_numpy(np.concatenate([p.ravel() for p in params]))
        self.grad = torch.zeros_like(self.flat)
        self.w = _views(self.flat, params)
        self.g = _views(self.grad, params)
        self.m, self.v = torch.zeros_like(self.flat), torch.zeros_like(self.flat)
        self.x, self.t = torch.from_numpy(x), torch.from_numpy(t)
        self.lr, self.batch_size = options.learning_rate, options.batch_size
        self.generator = generator
        self.steps = 0

    def gradient(self, x: torch.Tensor, t: torch.Tensor) -> torch.Tensor:
        """Fill and return the flat gradient of mean((net(x) - t)^2) at the current weights."""
        w1, b1, w2, b2 = self.w
        g1, gb1, g2, gb2 = self.g
        hidden = torch.tanh(torch.addmm(b1, x, w1.T))
        out = torch.tanh(torch.addmm(b2, hidden, w2.T))
        d_out = (out - t).mul_(1.0 - out * out).mul_(2.0 / out.numel())
        torch.mm(d_out.T, hidden, out=g2)
        torch.sum(d_out, 0, out=gb2)
        d_hidden = (d_out @ w2).mul_(1.0 - hidden * hidden)
        torch.mm(d_hidden.T, x, out=g1)
        torch.sum(d_hidden, 0, out=gb1)
        return self.grad

    def epoch(self, beta1: float = 0.9, beta2: float = 0.999, eps: float = 1e-8) -> None:
        order = torch.randperm(len(self.x), generator=self.generator)
        x, t = self.x[order], self.t[order]  # one gather per epoch; batches are then views
        for start in range(0, len(order), self.batch_size):
            stop = start + self.batch_size
            grad = self.gradient(x[start:stop], t[start:stop])
            self.steps += 1
            self.m.mul_(beta1).add_(grad, alpha=1.0 - beta1)
            self.v.mul_(beta2).addcmul_(grad, grad, value=1.0 - beta2)
            denom = self.v.div(1.0 - beta2**self.steps).sqrt_().add_(eps)
            self.flat.addcdiv_(self.m, denom, value=-self.lr / (1.0 - beta1**self.steps))

    def params(self) -> tuple[np.ndarray, ...]:
        return tuple(w.numpy().copy() for w in self.w)


def _views(flat: torch.Tensor, shapes_of) -> tuple[torch.Tensor, ...]:
    """Views of ``flat`` shaped like the arrays ``shapes_of`` (in order)."""
    out, start = [], 0
    for p in shapes_of:
        out.append(flat[start:start + p.size].view(*p.shape))
        start += p.size
    return tuple(out)


def _make_trainer(options: TrainingOptions, init, x, t, generator: torch.Generator):
    if options.trainer == "lm":
        return LevenbergMarquardt(init, x, t, options.lm)
    return _Adam(init, x, t, options, generator)


@contextlib.contextmanager
def _single_threaded() -> Iterator[None]:
    """One thread (torch and numpy's BLAS) and deterministic kernels while training; the caller's
    settings restored. BLAS threads on a shared machine cost more than they give for 6-15-3."""
    threads, deterministic = torch.get_num_threads(), torch.are_deterministic_algorithms_enabled()
    torch.set_num_threads(1)
    torch.use_deterministic_algorithms(True)
    try:
        with _blas_limit():
            yield
    finally:
        torch.set_num_threads(threads)
        torch.use_deterministic_algorithms(deterministic)


def _blas_limit() -> contextlib.AbstractContextManager:
    """numpy's BLAS limited to one thread if threadpoolctl is installed (else left alone)."""
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:
        return contextlib.nullcontext()
    return threadpool_limits(limits=1, user_api="blas")
