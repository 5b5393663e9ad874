"""The fused decoder step (planner/predictors/fused_decoder.py) against the training model's
``ResponseRNN.decode_step`` + ``gaussian_params`` (the reference), for many model configs and both
precisions, and the pool / workspace semantics of the fast path."""

import numpy as np
import pytest
import torch

from planner.predictors.defaults import load_default
from planner.predictors.features import encoder_features
from planner.predictors.response_rnn import ModelConfig, ResponseRNN, gaussian_params
from planner.predictors.rnn_predictor import RNNPredictor, StaleStatesError

# bfloat16 keeps 8 significant bits (relative rounding 2^-9 = 0.2%) of the matrix products' inputs and
# weights; over a few steps of a small model that moves the mean by well under a centimetre (the
# shipped models: <= 5 mm over 8 steps, sigma <= 0.5%, rho <= 0.002, see docs/speed.md). The bounds
# below are ~4x that, and still 10x below a pedestrian's step per control step (~0.25 m).
BF16_MU_M, BF16_SIGMA_REL, BF16_RHO = 0.02, 0.02, 0.01
CONFIGS = [
    dict(lookahead=1),
    dict(lookahead=None),
    dict(lookahead=0, residual_cv=True),
    dict(lookahead=3, use_kind=True),
    dict(lookahead=1, use_kind=True, residual_cv=True, layers=1),
    dict(lookahead=1, use_kind=True, residual_cv=True, layers=3, hidden=24, embed=40),
]


def _model(seed=0, **arch):
    torch.manual_seed(seed)
    arch = {"hidden": 16, "embed": 12, **arch}
    cfg = ModelConfig(**arch)
    m = ResponseRNN(cfg)
    mean = [0.1, -0.05] + [2.0, 1.0] * cfg.uses_robot + [0.0] * cfg.use_kind
    std = [0.2, 0.3] + [5.0, 4.0] * cfg.uses_robot + [1.0] * cfg.use_kind
    m.set_normalisation(mean, std, 0.7)
    with torch.no_grad():  # larger weights than the default init: gates away from 0.5, tanh not linear
        for p in m.decoder.parameters():
            p.mul_(3.0)
    return m.eval()


def _inputs(n=4, seed=1):
    rng = np.random.default_rng(seed)
    hist = np.cumsum(rng.normal(0.1, 0.1, (n, 20, 2)), axis=1) + rng.uniform(-4, 4, (n, 1, 2))
    hist[0, :9] = np.nan
    rob = np.stack([np.linspace(-5, 0, 20), np.linspace(1, 0, 20)], 1)
    kind = (np.arange(n) % 2).astype(float)
    return hist, rob, kind


def _reference(model, hist, rob, kind, robot_inputs):
    """Means, sigmas, rhos and (h, c) of the training model's decode_step over the robot inputs (T, K, 2)."""
    cfg = model.config
    n = len(hist)
    x = torch.from_numpy(hist.astype(np.float32))
    r_enc = None
    if cfg.uses_robot:
        from planner.predictors.features import robot_positions_with_lookahead

        r_enc = torch.from_numpy(np.broadcast_to(robot_positions_with_lookahead(rob, cfg.lookahead), (n, 20, 2)).astype(np.float32))
    kt = torch.from_numpy(kind.astype(np.float32)).view(n, 1) if cfg.use_kind else None
    feats, valid, first, p0 = encoder_features(x, r_enc, kt)
    k = robot_inputs.shape[1]
    with torch.no_grad():
        h, c = model.encode(feats, valid)
        h, c = h.repeat(1, k, 1), c.repeat(1, k, 1)  # rows node-major: node * n + agent
        agent_in = model.normalise_agent(first).repeat(k, 1)
        kind_b = None if kt is None else kt.repeat(k, 1)
        mu_prev = p0.repeat(k, 1)
        out = []
        for t, r in enumerate(robot_inputs):
            rel = None
            if cfg.uses_robot:
                rel = torch.from_numpy(np.repeat(r, n, 0).astype(np.float32)) - mu_prev
            raw, h, c = model.decode_step(agent_in if t == 0 else torch.zeros_like(agent_in), rel, h, c, kind_b)
            mu, sigma, rho = gaussian_params(raw, model.target_std)
            mu = mu + p0.repeat(k, 1)
            if cfg.residual_cv:
                mu = mu + (t + 1) * first.repeat(k, 1)
            mu_prev = mu
            out.append((mu.view(k, n, 2).numpy(), sigma.view(k, n, 2).numpy(), rho.view(k, n).numpy(), h.clone(), c.clone()))
    return out


def _fast(pred, hist, rob, kind, robot_inputs, through_pool=True):
    k = robot_inputs.shape[1]
    root = pred.encode(hist, rob, kind)
    if through_pool:
        states = pred.make_pool(3, root).read(np.zeros(k, dtype=np.int64))
    else:  # standalone states, K rows of the root
        states = root if k == 1 else pred.make_pool(2, root).read(np.zeros(k, dtype=np.int64)).clone()
    out = []
    for r in robot_inputs:  # lookahead handling aside: robot_now == robot_next == the robot input
        states, g = pred.step(states, r, r)
        out.append((g, states.h, states.c))
    return out


@pytest.mark.parametrize("arch", CONFIGS, ids=lambda a: "-".join(f"{k}={v}" for k, v in a.items()))
@pytest.mark.parametrize("precision", ["float32", "bfloat16"])
def test_fast_step_equals_decode_step(arch, precision):
    model = _model(**arch)
    hist, rob, kind = _inputs()
    rng = np.random.default_rng(2)
    robot_inputs = rng.normal(0.0, 2.0, (3, 5, 2))  # 3 steps, K = 5 nodes with different robots
    ref = _reference(model, hist, rob, kind, robot_inputs)
    got = _fast(RNNPredictor(model, precision=precision), hist, rob, kind, robot_inputs)
    for (mu, sigma, rho, h, c), (g, gh, gc) in zip(ref, got):
        assert g.mu.dtype == np.float64 and g.mu.flags.c_contiguous and g.sigma.flags.c_contiguous
        if precision == "float32":
            np.testing.assert_allclose(g.mu, mu, atol=2e-5)
            np.testing.assert_allclose(g.sigma, sigma, rtol=2e-5)
            np.testing.assert_allclose(g.rho, rho, atol=2e-5)
            np.testing.assert_allclose(gh.numpy(), h.numpy(), atol=2e-5)
            np.testing.assert_allclose(gc.numpy(), c.numpy(), atol=2e-5)
        else:
            np.testing.assert_allclose(g.mu, mu, atol=BF16_MU_M)
            np.testing.assert_allclose(g.sigma, sigma, rtol=BF16_SIGMA_REL)
            np.testing.assert_allclose(g.rho, rho, atol=BF16_RHO)
            assert float((gh - h).abs().max()) < 0.05  # h in (-1, 1)


@pytest.mark.parametrize("precision", ["float32", "bfloat16"])
def test_standalone_and_pooled_states_agree(precision):
    model = _model(lookahead=1, use_kind=True, residual_cv=True)
    hist, rob, kind = _inputs()
    robot_inputs = np.random.default_rng(3).normal(0.0, 1.0, (3, 4, 2))
    pred = RNNPredictor(model, precision=precision)
    a = _fast(pred, hist, rob, kind, robot_inputs, through_pool=True)
    b = _fast(pred, hist, rob, kind, robot_inputs, through_pool=False)
    for (ga, ha, ca), (gb, hb, cb) in zip(a, b):
        assert np.array_equal(ga.mu, gb.mu) and np.array_equal(ga.sigma, gb.sigma) and np.array_equal(ga.rho, gb.rho)
        assert torch.equal(ha, hb) and torch.equal(ca, cb)


def test_pool_round_trip_and_stale_states():
    pred = RNNPredictor(_model(lookahead=1, residual_cv=True), precision="float32")
    hist, rob, _ = _inputs(n=3)
    pool = pred.make_pool(30, pred.encode(hist, rob))
    now, nxt = np.zeros((4, 2)), np.array([[0.2 * i, 0.1] for i in range(4)])
    states, g = pred.step(pool.read(np.zeros(4, dtype=np.int64)), now, nxt)
    kept = states.clone()
    pool.write(np.arange(1, 5), states)  # consecutive ids: slice copy
    pool.write(np.array([9, 7, 12, 20]), states)  # scattered ids: row scatter
    for ids in (np.arange(1, 5), np.array([9, 7, 12, 20])):
        back = pool.read(ids)
        assert torch.equal(back.hx, kept.hx) and torch.equal(back.cx, kept.cx)
    # the workspace moved on: the old states are refused, the clone still steps (and equals a re-read)
    with pytest.raises(StaleStatesError):
        pred.step(states, nxt, nxt + 0.2)
    with pytest.raises(StaleStatesError):
        pool.write(np.arange(5, 9), states)
    _, g_kept = pred.step(kept, nxt, nxt + 0.2)
    _, g_read = pred.step(pool.read(np.array([9, 7, 12, 20])), nxt, nxt + 0.2)
    assert np.array_equal(g_kept.mu, g_read.mu) and np.array_equal(g_kept.sigma, g_read.sigma)
    # a pool read grows its workspace for a larger batch and still gathers the right rows
    big = pool.read(np.tile(np.array([1, 9]), 40))
    assert torch.equal(big.hx[: 2 * 3].reshape(2, 3, -1)[0], kept.hx[:3])


def test_gaussians_are_fresh_arrays():
    """A rollout's per-step Gaussians must not alias the workspace (the tree and rollout keep them)."""
    pred = RNNPredictor(_model(lookahead=1), precision="float32")
    hist, rob, _ = _inputs(n=2)
    states = pred.encode(hist, rob)
    gs = []
    for t in range(3):
        states, g = pred.step(states, np.full((1, 2), t * 0.3), np.full((1, 2), t * 0.3 + 0.3))
        gs.append(g)
    assert not np.array_equal(gs[0].mu, gs[2].mu)
    first = gs[0].mu.copy()
    pred.step(states, np.zeros((1, 2)), np.zeros((1, 2)))
    assert np.array_equal(gs[0].mu, first)


def test_precision_switch_on_the_shipped_model():
    p32 = load_default(1).with_precision("float32")
    p16 = p32.with_precision("bfloat16")
    assert p32.precision == "float32" and p16.precision == "bfloat16" and p16.model is p32.model
    assert p32.with_precision("float32") is p32
    with pytest.raises(ValueError):
        p32.with_precision("float16")
    hist, rob, _ = _inputs(n=6)
    path = np.cumsum(np.full((9, 2), 0.25), axis=0)
    s32, s16 = p32.encode(hist, rob), p16.encode(hist, rob)
    for t in range(8):
        s32, g32 = p32.step(s32, path[t : t + 1], path[t + 1 : t + 2])
        s16, g16 = p16.step(s16, path[t : t + 1], path[t + 1 : t + 2])
        np.testing.assert_allclose(g16.mu, g32.mu, atol=BF16_MU_M)
        np.testing.assert_allclose(g16.sigma, g32.sigma, rtol=BF16_SIGMA_REL)
    assert not np.array_equal(g16.mu, g32.mu)  # really computed in another precision
