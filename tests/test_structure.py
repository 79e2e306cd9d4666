"""Pair correlation g_ab(r) (periodic and finite window) and the decay length xi."""

import numpy as np
import pytest

from vertexmix.analysis import average, decay_length, fit_envelope, pair_correlation


def _hand_g(points, types, r_max, n_bins, box=None, window=None):
    """Direct double loop over ordered pairs (the estimator of the module doc)."""
    edges = np.linspace(0, r_max, n_bins + 1)
    shell = np.pi * (edges[1:] ** 2 - edges[:-1] ** 2)
    if box is not None:
        area = box[0] * box[1]
    else:
        w, h = window[2] - window[0], window[3] - window[1]
        area = w * h
    out = {}
    for key in ((0, 0), (0, 1), (1, 1)):
        a, b = key
        hist = np.zeros(n_bins)
        for i in np.flatnonzero(types == a):
            for j in np.flatnonzero(types == b):
                if i == j:
                    continue
                d = points[j] - points[i]
                if box is not None:
                    d = d - np.asarray(box) * np.round(d / np.asarray(box))
                    wt = 1.0
                else:
                    wt = area / ((w - abs(d[0])) * (h - abs(d[1])))
                r = np.hypot(*d)
                if r < r_max:
                    hist[int(r / r_max * n_bins)] += wt
        na, nb = np.sum(types == a), np.sum(types == b)
        out[key] = hist * area / (na * (nb - (a == b)) * shell)
    return out


def test_matches_hand_histogram_periodic():
    rng = np.random.default_rng(1)
    box = (6.0, 5.0)
    pts = rng.random((13, 2)) * box
    types = rng.integers(0, 2, 13)
    pc = pair_correlation(pts, types, 2.5, 5, box=box)
    hand = _hand_g(pts, types, 2.5, 5, box=box)
    for key in hand:
        assert np.allclose(pc.g[key], hand[key])
    assert np.allclose(pc.r, [0.25, 0.75, 1.25, 1.75, 2.25])
    # ordered pairs over all types: the count-weighted combination
    assert pc.counts["all"].sum() == sum(pc.counts[k].sum() for k in hand)


def test_matches_hand_histogram_window():
    rng = np.random.default_rng(2)
    window = (1.0, 2.0, 7.0, 6.0)
    pts = rng.random((15, 2)) * (6.0, 4.0) + (1.0, 2.0)
    types = rng.integers(0, 2, 15)
    outside = np.array([[0.0, 0.0], [8.0, 3.0]])  # ignored
    pc = pair_correlation(np.vstack([pts, outside]), np.r_[types, 0, 1], 3.0, 6, window=window)
    hand = _hand_g(pts, types, 3.0, 6, window=window)
    for key in hand:
        assert np.allclose(pc.g[key], hand[key])


def test_random_points_tend_to_one():
    rng = np.random.default_rng(3)
    box = (30.0, 30.0)
    frames = [pair_correlation(rng.random((900, 2)) * box, rng.integers(0, 2, 900), 15.0, 30,
                               box=box) for _ in range(20)]
    pc = average(frames)
    assert pc.n_frames == 20
    for key, g in pc.g.items():
        err = pc.g_err[key]
        large = pc.r > 3
        assert np.all(np.abs(g[large] - 1) < 5 * err[large]), key
        assert np.mean(g[large]) == pytest.approx(1.0, abs=0.01)


def test_window_edge_correction_is_unbiased_at_large_r():
    rng = np.random.default_rng(4)
    window = (0.0, 0.0, 20.0, 15.0)
    frames = [pair_correlation(rng.random((300, 2)) * (20.0, 15.0), rng.integers(0, 2, 300),
                               12.0, 24, window=window) for _ in range(40)]
    pc = average(frames)
    g = pc.g["all"]
    assert np.mean(g[pc.r > 6]) == pytest.approx(1.0, abs=0.02)
    assert np.all(np.abs(g[pc.r > 1] - 1) < 5 * pc.g_err["all"][pc.r > 1])
    # the same pairs without the correction would fall far below 1 near r_max
    assert np.mean(pc.sums["all"][-4:] / pc.counts["all"][-4:]) > 2.0


def test_decay_length_of_damped_oscillation():
    r = np.linspace(0.02, 12, 600)
    xi, sigma = 2.0, 1.07
    g = 1 + 1.5 * np.exp(-r / xi) * np.cos(2 * np.pi * (r - sigma) / sigma)
    g[r < 0.7] = 0.0
    fit = fit_envelope(r, g)
    assert fit.xi == pytest.approx(xi, rel=0.05)
    assert decay_length(r, g) == fit.xi
    assert np.all(fit.r_env >= sigma - 0.03)
    # noise below 2 sigma is left out; a flat g has no decay length
    noisy = g + np.random.default_rng(0).normal(0, 0.01, r.size)
    assert decay_length(r, noisy, sigma=0.01) == pytest.approx(xi, rel=0.1)
    # the error of xi follows the scatter of the envelope: 0 for an exact exponential,
    # and the noisy estimate lies within a few of its standard errors of the truth
    assert fit.xi_se < 0.05 * xi
    rough = fit_envelope(r, 1 + (g - 1) * np.exp(np.random.default_rng(1).normal(0, 0.3,
                                                                                 r.size)))
    assert rough.xi_se > 10 * fit.xi_se and abs(rough.xi - xi) < 4 * rough.xi_se
    assert np.isnan(decay_length(r, np.ones_like(r)))


def test_bad_input():
    pts = np.zeros((4, 2))
    with pytest.raises(ValueError, match="types"):
        pair_correlation(pts, np.zeros(3, int), 1.0, 4, box=(4, 4))
    with pytest.raises(ValueError, match="half the box"):
        pair_correlation(pts, np.zeros(4, int), 3.0, 4, box=(4, 4))
    with pytest.raises(ValueError, match="window"):
        pair_correlation(pts, np.zeros(4, int), 1.0, 4, window=(0, 0, 0, 1))
    with pytest.raises(ValueError, match="not both"):
        pair_correlation(pts, np.zeros(4, int), 1.0, 4, box=(4, 4), window=(0, 0, 4, 4))
