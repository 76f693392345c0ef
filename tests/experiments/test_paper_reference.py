"""The paper's numbers as the report quotes them."""

from __future__ import annotations

import pytest

from experiments import paper_reference as ref


def test_mean_speeds_are_the_means_of_the_listed_speeds():
    assert sum(ref.SPEEDS_CM_S[3]["naive"]) / 4 == pytest.approx(
        ref.MEAN_SPEED_CM_S[3]["naive"], abs=0.01
    )
    assert sum(ref.SPEEDS_CM_S[3]["natural"]) / 4 == pytest.approx(
        ref.MEAN_SPEED_CM_S[3]["natural"], abs=0.01
    )
    assert sum(ref.SPEEDS_CM_S[2]["natural"]) / 3 == pytest.approx(
        ref.MEAN_SPEED_CM_S[2]["natural"], abs=0.01
    )


def test_success_rates_agree_with_the_number_of_listed_speeds():
    for cid, by_kind in ref.SPEEDS_CM_S.items():
        for kind, speeds in by_kind.items():
            rate = len(speeds) / ref.TRIALS_PER_BABBLING
            assert rate == ref.SUCCESS_RATE[cid][kind]


def test_comparison_rows_name_a_source_for_every_quantity():
    rows = ref.comparison_rows()
    assert len({r.quantity for r in rows}) == len(rows)
    assert all(r.source for r in rows)
