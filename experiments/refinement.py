"""G2P refinement: a second arm of the walking study, reported beside the paper's, never mixed.

The paper's protocol babbles 2 min, trains one map per leg and tracks each condition once, with
no refinement. G2P (Marjaninejad et al. 2019) goes on: after each tracking attempt the attempt's
own samples join the training set and the map is retrained from its current weights. With
``[refinement] rounds = N`` each refined condition does that N times:

1. Round 0 is the paper's attempt: the condition tracked with the babbled maps (the trial's
   ``condition_<k>`` phase, unchanged; its metrics are the paper arm's ``c<k>.*``).
2. Round r >= 1: each leg's training set is its babbling samples followed by the samples of
   the condition's attempts of rounds 0 .. r-1 (joint angles, speeds, accelerations -> the PWM
   the tracker applied, paired as babbling samples are: :func:`experiments.protocol.training_data`).
   The maps of round r-1 are retrained on it from their weights and normalisation (a warm
   start) and the condition is tracked again with them, from the same initial state.
3. Conditions refine independently, each from the same babbled maps: "after each tracking
   attempt" is read within one condition, so one condition's curve never depends on another
   condition's attempts, and any subset of conditions (``refinement.conditions``) can be refined.

Metrics: ``refinement.round<r>.c<k>.<metric>`` for r = 0 .. N, with the metrics of
:func:`experiments.protocol.condition_metrics` (``success``, ``speed_m_s``,
``path_deviation_l`` ...; round 0 repeats the paper arm's values, so every curve starts at the
paper's attempt) and the round's maps: ``map_test_mse_<leg>`` (PWM^2), ``map_epochs_<leg>``,
``train_samples_<leg>`` (samples of the training set, test and validation included).
Seeds: the training of round r, condition k, leg i is seeded by
``SeedSequence(seed, spawn_key=(3, k, r, i))``, beside the trial's stage seeds (spawn keys 0-2),
so it depends only on the trial's seed. Checkpoints: each round's maps
(``refinement_c<k>_round<r>_maps_<leg>``) and attempt (``refinement_c<k>_round<r>``) are
phases of the trial, so an interrupted trial resumes after its last finished round.
"""

from __future__ import annotations

import re
from typing import Any

import numpy as np

from cosim.parameters import ParameterSet
from experiments.config import ExperimentConfig, build_dataclass
from experiments.protocol import (
    LEGS,
    Progress,
    condition_metrics,
    run_tracking,
    training_data,
)

PREFIX = "refinement"
"""First part of every refinement metric key: ``refinement.round<r>.c<k>.<metric>``."""
KEY = re.compile(r"^refinement\.round(\d+)\.c(\d+)\.(.+)$")
"""A refinement metric key: groups round, condition id, metric name."""
_SEED_STAGE = 1 + len(LEGS)
"""The spawn-key stage of refinement seeds: after the babbler (0) and the two maps (1, 2)."""


def round_prefix(rnd: int) -> str:
    """``refinement.round<r>.``: the prefix that turns a condition key ``c<k>.x`` into a round's."""
    return f"{PREFIX}.round{rnd}."


def round_seed(seed: int, cid: int, rnd: int, leg: str) -> int:
    """The training seed of one leg's map in round ``rnd`` of condition ``cid``."""
    seq = np.random.SeedSequence(seed, spawn_key=(_SEED_STAGE, cid, rnd, LEGS.index(leg)))
    return int(seq.generate_state(1, dtype=np.uint32)[0])


def training_set(babble: dict[str, np.ndarray], attempts: list[dict[str, np.ndarray]],
                 leg: str) -> tuple[np.ndarray, np.ndarray]:
    """One leg's (X (n, 6), Y (n, 3)): the babbling samples, then each attempt's, in order."""
    parts = [training_data(babble, leg), *(training_data(a, leg, "tracker") for a in attempts)]
    return np.concatenate([x for x, _ in parts]), np.concatenate([y for _, y in parts])


def retrain(cfg: ExperimentConfig, babble: dict[str, np.ndarray],
            attempts: list[dict[str, np.ndarray]], previous: dict[str, Any], seed: int, cid: int,
            rnd: int) -> tuple[dict[str, Any], dict[str, Any]]:
    """Round ``rnd``'s maps: each leg's ``previous`` map retrained (warm start) on the babbling
    plus ``attempts``; returns maps and training results like ``protocol.train_maps``."""
    from controllers.inverse_map_training import train_inverse_map

    options = build_dataclass("training.options", cfg.training.options, cfg.source)
    maps, results = {}, {}
    for leg in LEGS:
        x, y = training_set(babble, attempts, leg)
        result = train_inverse_map(x, y, options=options, seed=round_seed(seed, cid, rnd, leg),
                                   initial=previous[leg].map)
        maps[leg], results[leg] = result.map, result
    return maps, results


def refine_conditions(cfg: ExperimentConfig, params: ParameterSet, trajectory: Any,
                      babble: dict[str, np.ndarray], training: dict[str, Any],
                      tracks: dict[int, dict[str, np.ndarray]], seed: int, phases: Any,
                      report: Progress) -> dict[str, Any]:
    """Every refined condition's rounds, run through the trial's ``phases`` (checkpointed);
    returns the ``refinement.round<r>.c<k>.*`` metrics and their ``notes``."""
    out: dict[str, Any] = {"notes": []}
    for cid in cfg.refined_conditions():
        cond = cfg.condition(cid)
        attempts, results = [tracks[cid]], training
        _add(out, round_metrics(cfg, trajectory, cid, 0, tracks[cid], results))
        for rnd in range(1, cfg.refinement.rounds + 1):
            name = f"refinement_c{cid}_round{rnd}"

            def report_round(text: str, c: int = cid, r: int = rnd) -> None:
                report(f"c{c} refinement round {r} {text}")

            report_round("training")
            maps, results = phases.maps(f"{name}_training", f"{name}_", retrain, cfg, babble,
                                        list(attempts), results, seed, cid, rnd)
            track = phases.record(name, run_tracking, cfg, params, cond, trajectory, maps,
                                  report_round)
            attempts.append(track)
            _add(out, round_metrics(cfg, trajectory, cid, rnd, track, results))
    return out


def round_metrics(cfg: ExperimentConfig, trajectory: Any, cid: int, rnd: int,
                  track: dict[str, np.ndarray], results: dict[str, Any]) -> dict[str, Any]:
    """One round's metrics (``refinement.round<r>.c<k>.*``) and notes, from its attempt and the
    maps that made it."""
    prefix = round_prefix(rnd)
    walked = condition_metrics(cfg, trajectory, {cid: track})
    out: dict[str, Any] = {prefix + k: v for k, v in walked.items() if k != "notes"}
    for leg in LEGS:
        res = results[leg]
        out[f"{prefix}c{cid}.map_test_mse_{leg}"] = float(res.test_mse)
        out[f"{prefix}c{cid}.map_epochs_{leg}"] = int(res.epochs)
        out[f"{prefix}c{cid}.train_samples_{leg}"] = int(res.map.metadata["n_samples"])
    out["notes"] = [prefix + note for note in walked["notes"]]
    return out


def _add(out: dict[str, Any], metrics: dict[str, Any]) -> None:
    notes = metrics.pop("notes")
    out.update(metrics)
    out["notes"].extend(notes)
