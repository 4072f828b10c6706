"""The import's per-channel checks (clipping, NaN counts) against plain loops over the samples."""

import math

import numpy as np
import pytest

from bench.replay.channels import CLIP_PLATEAU, CLIP_RUN, _clipping, _nan_count


def _clipping_loop(values: list[float]) -> int:
    """Independent route: walk the non-NaN samples, collect runs of each extreme."""
    v = [x for x in values if not math.isnan(x)]
    if len(v) < 2 * CLIP_RUN or set(v) <= {max(v), min(v)}:  # too short, binary or constant
        return 0
    count = 0
    for extreme in (max(v), min(v)):
        runs, run = [], 0
        for x in [*v, None]:
            if x == extreme:
                run += 1
            elif run:
                runs.append(run)
                run = 0
        if sum(r >= CLIP_RUN for r in runs) >= 2 and max(runs) <= CLIP_PLATEAU * len(v):
            count += v.count(extreme)
    return count


def _cases() -> list[np.ndarray]:
    rng = np.random.default_rng(3)
    saturated = np.clip(np.sin(np.linspace(0, 20, 400)) * 1.5, -1, 1)
    plateau = np.concatenate([np.linspace(0, 1, 50), np.ones(20), np.linspace(1, 0, 50)])
    gapped = np.array([0.0, 1, 1, np.nan, 1, 0, 1, 1, 1, 0.5, 0])  # a NaN joins the first run
    with_nan = saturated.copy()
    with_nan[::7] = np.nan
    return [
        saturated,
        plateau,
        gapped,
        with_nan,
        rng.standard_normal(1000),
        np.ones(10),
        np.array([np.nan] * 8),
    ]


@pytest.mark.parametrize("values", _cases())
def test_clipping_and_nan_counts_match_loops(values: np.ndarray) -> None:
    assert _clipping(values, None) == _clipping_loop(values.tolist())
    assert _nan_count(values) == sum(math.isnan(x) for x in values.tolist())


def test_clipping_counts_saturated_oscillation() -> None:
    saturated = _cases()[0]
    assert _clipping(saturated, None) == np.count_nonzero(np.abs(saturated) == 1) > 0
    assert _clipping(_cases()[1], None) == 0  # one plateau of a slow signal is no clipping


def test_class11_binary_channels_and_plateaus_are_not_clipping() -> None:
    """Issue 12, class 11: a 0/1 channel and a signal holding long plateaus at its extremes."""
    binary = np.tile([0.0] * 5 + [1.0] * 5, 40)
    assert _clipping(binary, None) == 0
    ramp = np.linspace(0, 1, 60)
    plateaus = np.concatenate([ramp, np.ones(100), ramp[::-1], np.zeros(100), ramp, np.ones(100)])
    assert _clipping(plateaus, None) == 0
    assert _clipping(_cases()[0], None) > 0  # the saturated oscillation still is


def test_class11_clipping_is_judged_against_a_stated_range() -> None:
    values = np.array([0.0, 2.0, 9.99, 10.0, -10.0, -10.5, 3.0])
    assert _clipping(values, None, 10.0) == 3
    assert _clipping(np.clip(np.sin(np.linspace(0, 20, 400)) * 1.5, -1, 1), None, 5.0) == 0
