"""The inverse map as data: forward pass, single-sample path, save/load."""

import numpy as np
import pytest

from controllers.errors import TrainingDataError
from controllers.inverse_map_net import InverseMap
from tests.controllers.teachers import kinematics_series, teacher_map


@pytest.fixture(scope="module")
def data():
    x = kinematics_series(500, 0.005, np.random.default_rng(0))
    return x, teacher_map(x)


def test_predict_is_scaled_tanh_of_tanh_on_min_max_normalised_inputs(data) -> None:
    x, m = data
    xn = 2 * (x - x.min(0)) / (x.max(0) - x.min(0)) - 1
    expected = 127.5 * (np.tanh(np.tanh(xn @ m.w1.T + m.b1) @ m.w2.T + m.b2) + 1)
    assert np.allclose(m.predict(x), expected, rtol=0, atol=1e-9)
    assert m.predict(x).min() >= 0.0 and m.predict(x).max() <= 255.0


def test_single_sample_evaluation_matches_the_batch_prediction(data) -> None:
    x, m = data
    single = np.array([m.evaluate(row) for row in x[:50]])
    assert np.allclose(single, m.predict(x[:50]), rtol=0, atol=1e-9)


def test_a_loaded_map_predicts_bit_identically(data, tmp_path) -> None:
    x, m = data
    m.metadata["note"] = "teacher"
    path = m.save(tmp_path / "leg_l")
    assert path.suffix == ".npz" and path.exists()
    loaded = InverseMap.load(path)
    assert np.array_equal(loaded.predict(x), m.predict(x))
    assert loaded.metadata == {"note": "teacher"}


def test_loading_a_file_that_is_not_a_map_names_the_file(tmp_path) -> None:
    bad = tmp_path / "other.npz"
    np.savez(bad, a=np.zeros(3))
    with pytest.raises(TrainingDataError, match="other.npz.*not an inverse map"):
        InverseMap.load(bad)
    with pytest.raises(TrainingDataError, match="no such"):
        InverseMap.load(tmp_path / "missing.npz")


def test_wrong_input_shape_is_refused(data) -> None:
    _, m = data
    with pytest.raises(TrainingDataError, match=r"shape \(n, 6\)"):
        m.predict(np.zeros((4, 5)))


def test_weights_of_the_wrong_shape_are_refused() -> None:
    with pytest.raises(TrainingDataError, match="w1"):
        InverseMap(np.zeros((6, 15)), np.zeros(15), np.zeros((3, 15)), np.zeros(3),
                   -np.ones(6), np.ones(6))
