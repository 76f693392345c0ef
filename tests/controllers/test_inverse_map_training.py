"""Training the inverse map: teacher recovery, early stopping, initialisation, determinism, data."""

import dataclasses

import numpy as np
import pytest
import torch

from controllers.errors import TrainingDataError
from controllers.inverse_map_training import (
    TrainingOptions,
    _Adam,
    check_training_data,
    train_inverse_map,
)
from controllers.nguyen_widrow import nguyen_widrow, nguyen_widrow_scale
from tests.controllers.teachers import kinematics_series, teacher_map

N = 8000


@pytest.fixture(scope="module")
def teacher_data():
    x = kinematics_series(N, 0.005, np.random.default_rng(0))
    return x, teacher_map(x).predict(x)


@pytest.fixture(scope="module")
def adam_result(teacher_data):
    return train_inverse_map(*teacher_data, seed=0)


@pytest.mark.slow
def test_adam_recovers_a_teacher_network_to_a_low_test_error(teacher_data, adam_result) -> None:
    _, y = teacher_data
    assert adam_result.test_mse < 0.01 * y.var(axis=0).mean()
    assert adam_result.train_loss[-1] < 0.05 * adam_result.train_loss[0]


def test_levenberg_marquardt_recovers_a_teacher_network(teacher_data) -> None:
    x, y = teacher_data
    options = TrainingOptions(trainer="lm", max_epochs=40)
    result = train_inverse_map(x[:1000], y[:1000], options, seed=0)
    assert result.test_mse < 0.01 * y.var(axis=0).mean()


def test_training_reports_per_epoch_curves_and_the_test_error(adam_result) -> None:
    r = adam_result
    assert len(r.train_loss) == len(r.val_loss) == r.epochs <= 100
    assert 1 <= r.best_epoch <= r.epochs
    assert r.map.metadata["test_mse"] == r.test_mse
    assert r.val_loss[r.best_epoch - 1] == r.val_loss.min()


def test_split_holds_test_to_train_ratio_0_25_without_overlap(adam_result) -> None:
    s = adam_result.split
    n_test, n_rest = len(s["test"]), len(s["train"]) + len(s["val"])
    assert n_test / n_rest == pytest.approx(0.25, abs=1e-3)
    together = np.concatenate([s["test"], s["val"], s["train"]])
    assert len(np.unique(together)) == N


def test_early_stopping_stops_five_epochs_after_the_best_validation_loss(teacher_data) -> None:
    x, _ = teacher_data
    noise = np.random.default_rng(3).uniform(0, 255, size=(N, 3))  # nothing to learn
    result = train_inverse_map(x, noise, TrainingOptions(learning_rate=0.05), seed=1)
    assert result.stopped_early
    assert result.epochs == result.best_epoch + 5 < 100


def test_training_starts_from_nguyen_widrow_weights(adam_result) -> None:
    init = adam_result.initial_map
    assert np.allclose(np.linalg.norm(init.w1, axis=1), nguyen_widrow_scale(6, 15))
    assert np.allclose(np.linalg.norm(init.w2, axis=1), nguyen_widrow_scale(15, 3))
    assert np.all(np.abs(init.b1) <= nguyen_widrow_scale(6, 15))


def test_same_seed_gives_identical_maps_and_another_seed_differs(teacher_data) -> None:
    x, y = teacher_data
    options = TrainingOptions(max_epochs=3)
    a = train_inverse_map(x, y, options, seed=4)
    b = train_inverse_map(x, y, options, seed=4)
    c = train_inverse_map(x, y, options, seed=5)
    assert np.array_equal(a.map.w1, b.map.w1) and np.array_equal(a.train_loss, b.train_loss)
    assert not np.array_equal(a.map.w1, c.map.w1)


def test_training_leaves_the_callers_torch_settings_alone(teacher_data) -> None:
    x, y = teacher_data
    threads = torch.get_num_threads()
    train_inverse_map(x, y, TrainingOptions(max_epochs=1), seed=0)
    assert torch.get_num_threads() == threads
    assert not torch.are_deterministic_algorithms_enabled()


def test_hand_written_gradient_equals_autograd() -> None:
    g = torch.Generator().manual_seed(0)
    params = [p.numpy() for p in (*nguyen_widrow(6, 15, g), *nguyen_widrow(15, 3, g))]
    rng = np.random.default_rng(0)
    x, t = rng.uniform(-1, 1, (64, 6)), rng.uniform(-1, 1, (64, 3))
    adam = _Adam(params, x, t, TrainingOptions(), g)
    grad = adam.gradient(adam.x, adam.t).clone()
    w = [torch.tensor(p, requires_grad=True) for p in params]
    out = torch.tanh(torch.tanh(adam.x @ w[0].T + w[1]) @ w[2].T + w[3])
    torch.mean((out - adam.t) ** 2).backward()
    assert torch.allclose(grad, torch.cat([p.grad.ravel() for p in w]), atol=1e-14)


@pytest.mark.parametrize(
    "change, message",
    [
        (lambda x, y: (x[:, :5], y), r"X must have shape \(n, 6\)"),
        (lambda x, y: (x, y[:, :2]), r"Y must have shape \(n, 3\)"),
        (lambda x, y: (x, y[:-1]), f"X has {N} samples but Y has {N - 1}"),
        (lambda x, y: (x[:10], y[:10]), "too few samples: 10"),
        (lambda x, y: (_put(x, 7, 2, np.nan), y), "row 7, column 'dq_hip'"),
        (lambda x, y: (x, _put(y, 3, 1, np.inf)), "Y has 1 non-finite.*'pwm_2'"),
        (lambda x, y: (x, _put(y, 5, 0, 300.0)), "outside PWM 0..255 at row 5"),
        (lambda x, y: (_const(x, 4), y), r"constant column\(s\) \['ddq_hip'\]"),
        (lambda x, y: (np.full((N, 6), "a"), y), "X is not a numeric array"),
    ],
)
def test_bad_training_data_gets_an_error_naming_the_problem(teacher_data, change, message):
    x, y = change(*teacher_data)
    with pytest.raises(TrainingDataError, match=message):
        train_inverse_map(x, y)


def _put(a, row, col, value):
    a = a.copy()
    a[row, col] = value
    return a


def _const(a, col):
    a = a.copy()
    a[:, col] = 1.5
    return a


def test_check_training_data_returns_float_arrays(teacher_data) -> None:
    x, y = check_training_data(teacher_data[0].tolist(), teacher_data[1], 40)
    assert x.dtype == np.float64 and x.shape == (N, 6)


def test_options_refuse_an_unknown_trainer() -> None:
    with pytest.raises(ValueError, match="trainer"):
        dataclasses.replace(TrainingOptions(), trainer="sgd")


def test_training_restores_the_blas_thread_limit(teacher_data) -> None:
    from threadpoolctl import threadpool_info

    before = [pool["num_threads"] for pool in threadpool_info()]
    train_inverse_map(*teacher_data, TrainingOptions(max_epochs=1), seed=0)
    assert [pool["num_threads"] for pool in threadpool_info()] == before


@pytest.mark.parametrize("trainer", ["adam", "lm"])
def test_a_warm_start_begins_at_the_given_maps_weights_and_keeps_its_normalisation(
        teacher_data, trainer) -> None:
    x, y = teacher_data
    options = TrainingOptions(trainer=trainer, max_epochs=5)
    first = train_inverse_map(x[:600], y[:600], options, seed=1)
    wider = np.concatenate([x[:600], 1.5 * x[600:1200]])  # beyond the first map's range
    warm = train_inverse_map(wider, np.concatenate([y[:600], y[600:1200]]), options, seed=2,
                             initial=first.map)
    for name in ("w1", "b1", "w2", "b2", "x_min", "x_max"):
        assert np.array_equal(getattr(warm.initial_map, name), getattr(first.map, name)), name
    assert np.array_equal(warm.map.x_min, first.map.x_min)
    assert warm.map.metadata["warm_start"] is True and "warm_start" not in first.map.metadata
    assert warm.val_loss[0] < train_inverse_map(wider, np.concatenate([y[:600], y[600:1200]]),
                                                options, seed=2).val_loss[0]
