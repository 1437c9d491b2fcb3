"""The CTO planners on hand-computed cases, and the kernels against a plain re-evaluation."""

from __future__ import annotations

import numpy as np
import pytest

from hitab.prior._compiled import compiled
from hitab.prior.planners import better, hill_climb, kmeans, quality

R = 4.0
FIELD = 100.0


def _hill(obs, tgt, init, members, draws, *, on_candidate=True, compile_=True):  # type: ignore[no-untyped-def]
    out = obs.copy()
    fn = compiled(hill_climb) if compile_ else hill_climb
    fn(obs, tgt, init, members, draws, R, FIELD, 0.5, 0.99, 0.1, on_candidate, out)
    return out


def _one_move(x: float, y: float, centre: tuple[float, float]) -> np.ndarray:
    """The draws that move the only member to (x, y) in the first iteration (box of side 50)."""
    lo_x, hi_x = max(0.0, centre[0] - 25), min(FIELD, centre[0] + 25)
    lo_y, hi_y = max(0.0, centre[1] - 25), min(FIELD, centre[1] + 25)
    return np.array([[[[0.0, (x - lo_x) / (hi_x - lo_x), (y - lo_y) / (hi_y - lo_y)]]]])


# Observer 0 at (10, 10) sees t0 at distance 1 (< R/2: f = 0) and t1 at distance 3 (f = 3);
# observer 1 at (50, 10) sees nothing: the nearest target, t2 at (80, 10), is 30 away (f = R).
OBS = np.array([[[10.0, 10.0], [50.0, 10.0]]])
TGT = np.array([[[11.0, 10.0], [13.0, 10.0], [80.0, 10.0]]])


def test_quality_by_hand() -> None:
    observed, h, g = quality(OBS[0], TGT[0], R)
    assert observed == 2
    assert h == pytest.approx(0.0 + R)  # observer 0: t0 within R/2; observer 1: nothing in R
    assert g == pytest.approx(30.0)  # observer 1 to the only unobserved target


def test_lexicographic_acceptance() -> None:
    parent = quality(OBS[0], TGT[0], R)
    seeing = quality(np.array([[10.0, 10.0], [77.0, 10.0]]), TGT[0], R)
    assert seeing[0] == 3
    assert better(seeing, parent)
    nearer = quality(np.array([[10.0, 10.0], [70.0, 10.0]]), TGT[0], R)
    assert nearer[:2] == parent[:2]
    assert nearer[2] == pytest.approx(10.0)
    assert better(nearer, parent)  # 3: same count and H, smaller G
    away = quality(np.array([[10.0, 10.0], [30.0, 10.0]]), TGT[0], R)
    assert away[:2] == parent[:2]
    assert not better(away, parent)
    assert not better(parent, parent)  # equal on all three: rejected
    # 2: the same count, a smaller H (the target comes within R/2).
    h_only = quality(np.array([[10.0, 10.0]]), np.array([[13.0, 10.0]]), R)
    h_better = quality(np.array([[12.0, 10.0]]), np.array([[13.0, 10.0]]), R)
    assert h_only == (1, pytest.approx(3.0), 0.0)
    assert h_better[1] == 0.0
    assert better(h_better, h_only)


@pytest.mark.parametrize(
    ("to", "accepted"),
    [((77.0, 10.0), True), ((70.0, 10.0), True), ((30.0, 10.0), False), ((50.0, 30.0), False)],
)
def test_the_kernel_accepts_as_the_order_says(to: tuple[float, float], accepted: bool) -> None:
    members = np.array([[1]], dtype=np.int64)  # only observer 1 moves
    draws = _one_move(*to, centre=(50.0, 10.0))
    out = _hill(OBS, TGT, OBS, members, draws)
    expected = to if accepted else (50.0, 10.0)
    assert out[0, 1] == pytest.approx(expected)
    assert out[0, 0] == pytest.approx((10.0, 10.0))  # not in the subset: untouched


def test_the_mutation_box_is_clipped_to_the_field() -> None:
    # Centred at (10, 10), the box of side 50 spans [0, 35] on each axis: u = 1 lands on 35.
    members = np.array([[0]], dtype=np.int64)
    draws = np.array([[[[0.0, 1.0, 0.0]]]])
    far = np.array([[[34.0, 0.5]]])  # a target only the clipped corner (35, 0) can see
    out = _hill(np.array([[[10.0, 10.0]]]), far, np.array([[[10.0, 10.0]]]), members, draws)
    assert out[0, 0] == pytest.approx((35.0, 0.0))


def test_greedy_assignment_takes_the_closest_pair_first() -> None:
    # Two observers, and the search (no iterations) starts from given candidates: greedy
    # assignment sends observer 1 to (4, 0) (the closest pair, 1 apart), so observer 0 gets
    # (-10, 0), though (4, 0) is nearer to observer 0 too.
    obs = np.array([[[0.0, 0.0], [5.0, 0.0]]])
    init = np.array([[[4.0, 0.0], [-10.0, 0.0]]])
    tgt = np.array([[[90.0, 90.0]]])
    members = np.array([[0, 1]], dtype=np.int64)
    out = _hill(obs, tgt, init, members, np.zeros((1, 1, 0, 3)))
    assert out[0, 1] == pytest.approx((4.0, 0.0))
    assert out[0, 0] == pytest.approx((-10.0, 0.0))


def test_kmeans_assigns_targets_to_the_nearest_centre_and_moves_only_its_subset() -> None:
    # The text's K-means (lines 408-418) has no range limit: every target goes to its nearest
    # centre, frozen ones (observers outside the subset) included. Observer 0 (in the subset)
    # at (0, 0); observer 1 (frozen) at (8, 0). Targets (3, 0) and (1, 3) are nearest to 0,
    # (7, 0) to the frozen centre. Step 1 moves centre 0 by alpha = 0.25 towards the mean of
    # its two targets, (2, 1.5): to (0.5, 0.375).
    obs = np.array([[[0.0, 0.0], [8.0, 0.0]]])
    tgt = np.array([[[3.0, 0.0], [7.0, 0.0], [1.0, 3.0]]])
    members = np.array([[0]], dtype=np.int64)
    out = obs.copy()
    compiled(kmeans)(obs, tgt, members, 0.25, 1e-9, 1, out)
    assert out[0, 0] == pytest.approx((0.5, 0.375))
    assert out[0, 1] == pytest.approx((8.0, 0.0))
    # Iterated to convergence it settles on its cluster's mean; (7, 0) stays with the frozen
    # centre, nearer to it all along.
    compiled(kmeans)(obs, tgt, members, 0.25, 1e-9, 1000, out)
    assert out[0, 0] == pytest.approx((2.0, 1.5))
    assert out[0, 1] == pytest.approx((8.0, 0.0))


def test_a_centre_without_targets_stays() -> None:
    obs = np.array([[[0.0, 0.0], [90.0, 90.0]]])
    tgt = np.array([[[1.0, 1.0]]])
    out = obs.copy()
    compiled(kmeans)(obs, tgt, np.array([[0, 1]], dtype=np.int64), 0.25, 1e-9, 100, out)
    assert out[0, 1] == pytest.approx((90.0, 90.0))


def _reference(obs, tgt, members, draws):  # type: ignore[no-untyped-def]
    """Hill-climbing by the text, evaluating every candidate team afresh."""
    out = obs.copy()
    for r in range(obs.shape[0]):
        for s, mem in enumerate(members):
            cand = obs[r].copy()
            width = 0.5 * FIELD
            for i in range(draws.shape[2]):
                w = max(width, 0.1 * FIELD)
                width *= 0.99
                k = mem[min(int(draws[r, s, i, 0] * len(mem)), len(mem) - 1)]
                lo, hi = np.maximum(cand[k] - w / 2, 0), np.minimum(cand[k] + w / 2, FIELD)
                child = cand.copy()
                child[k] = lo + draws[r, s, i, 1:] * (hi - lo)
                if better(quality(child, tgt[r], R), quality(cand, tgt[r], R)):
                    cand = child
            # greedy assignment
            left_o, left_d = list(mem), list(mem)
            while left_o:
                pairs = [
                    (((obs[r, o] - cand[d]) ** 2).sum(), i, j)
                    for i, o in enumerate(left_o)
                    for j, d in enumerate(left_d)
                ]
                _, i, j = min(pairs)
                out[r, left_o.pop(i)] = cand[left_d.pop(j)]
    return out


@pytest.mark.parametrize("seed", range(4))
def test_the_incremental_kernel_decides_as_a_fresh_evaluation(seed: int) -> None:
    rng = np.random.default_rng(seed)
    obs = rng.random((2, 6, 2)) * 30  # a crowded corner: every branch of the order is met
    tgt = rng.random((2, 9, 2)) * 30
    members = np.array([[0, 1, 2], [3, 4, 5]], dtype=np.int64)
    draws = rng.random((2, 2, 150, 3))
    got = _hill(obs, tgt, obs, members, draws)
    assert np.allclose(got, _reference(obs, tgt, members, draws))


def test_compiled_and_interpreted_kernels_agree() -> None:
    rng = np.random.default_rng(7)
    obs = rng.random((2, 4, 2)) * 40
    tgt = rng.random((2, 7, 2)) * 40
    members = np.array([[0, 1], [2, 3]], dtype=np.int64)
    draws = rng.random((2, 2, 60, 3))
    a = _hill(obs, tgt, obs, members, draws, compile_=True)
    b = _hill(obs, tgt, obs, members, draws, compile_=False)
    assert np.array_equal(a, b)
    ka, kb = obs.copy(), obs.copy()
    compiled(kmeans)(obs, tgt, members, 0.25, 1e-3, 100, ka)
    kmeans(obs, tgt, members, 0.25, 1e-3, 100, kb)
    assert np.array_equal(ka, kb)
