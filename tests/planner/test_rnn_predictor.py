import numpy as np
import pytest
import torch

from planner.predictors.defaults import available, load_default
from planner.predictors.features import encoder_features
from planner.predictors.response_rnn import ModelConfig, ResponseRNN
from planner.predictors.rnn_predictor import RNNPredictor
from planner.types import Gaussians, Observation, Predictor, StatePool


def _predictor(lookahead=1, seed=0, residual=False, precision="float32"):
    torch.manual_seed(seed)
    m = ResponseRNN(ModelConfig(lookahead=lookahead, hidden=16, embed=16, residual_cv=residual))
    m.set_normalisation([0.1, -0.05, 2.0, 1.0], [0.2, 0.3, 5.0, 4.0], 0.7) if lookahead is not None else \
        m.set_normalisation([0.1, -0.05], [0.2, 0.3], 0.7)
    return RNNPredictor(m, precision=precision)


def _obs(n=3, h=20, seed=0):
    rng = np.random.default_rng(seed)
    hist = np.cumsum(rng.normal(0.1, 0.05, (n, h, 2)), axis=1) + rng.uniform(-5, 5, (n, 1, 2))
    if n:
        hist[0, :12] = np.nan
    rob = np.stack([np.linspace(-6, 0, h), np.zeros(h)], 1)
    return Observation(t=0.0, robot=np.array([0.0, 0.0, 0.0, 1.5]), goal=np.array([10.0, 0.0]), robot_history=rob,
                       agent_ids=tuple(f"a{i}" for i in range(n)), agent_kind=np.zeros(n, np.int8),
                       agent_pos=hist[:, -1], agent_vel=np.zeros((n, 2)), agent_heading=np.zeros(n),
                       agent_size=np.full((n, 2), 0.6), agent_history=hist)


@pytest.mark.parametrize("lookahead,residual", [(None, False), (0, False), (1, False), (3, False), (1, True), (None, True)])
def test_step_matches_training_forward(lookahead, residual):
    """The fused hot path computes the same Gaussians as the model used in training."""
    p = _predictor(lookahead, residual=residual)
    obs = _obs()
    v = obs.robot_history[-1] - obs.robot_history[-2]  # keep driving straight at the same speed
    path = obs.robot_history[-1] + v * np.arange(9)[:, None]
    gs = p.rollout(obs, path)
    # reference: model.forward on the same inputs
    x = torch.from_numpy(obs.agent_history.astype(np.float32))
    r_enc = None
    rf = None
    if lookahead is not None:
        ext = np.concatenate([obs.robot_history, path[1:], path[-1] + v * np.arange(1, 6)[:, None]], 0)
        r_enc = torch.from_numpy(np.broadcast_to(ext[lookahead : lookahead + 20], (3, 20, 2)).astype(np.float32))
        if lookahead <= 1:
            fut = np.stack([ext[19 + j + lookahead] for j in range(8)])
            rf = torch.from_numpy(np.broadcast_to(fut, (3, 8, 2)).astype(np.float32)).clone()
    if lookahead is not None and lookahead > 1:
        # inside the tree the robot beyond robot_next is extrapolated at the step's velocity; the path
        # here is straight at constant speed, so the extrapolation is exact and the check below holds
        fut = np.stack([ext[19 + j + lookahead] for j in range(8)])
        rf = torch.from_numpy(np.broadcast_to(fut, (3, 8, 2)).astype(np.float32)).clone()
    feats, valid, first, p0 = encoder_features(x, r_enc)
    with torch.no_grad():
        raw = p.model(feats, valid, first, None if rf is None else rf - p0.unsqueeze(1))
    mu_ref = (raw[..., :2] * p.model.target_std + p0.unsqueeze(1)).numpy()
    sig_ref = (torch.exp(raw[..., 2:4]) * p.model.target_std).numpy()
    for j, g in enumerate(gs):
        assert np.allclose(g.mu[0], mu_ref[:, j], atol=1e-4)
        assert np.allclose(g.sigma[0], sig_ref[:, j], rtol=1e-4)


@pytest.mark.parametrize("residual", [False, True])
def test_pool_batches_nodes_without_loops(residual):
    p = _predictor(1, residual=residual)
    assert isinstance(p, Predictor)
    root = p.root(_obs())
    pool = p.make_pool(50, root)
    assert isinstance(pool, StatePool)
    k = 5
    now = np.zeros((k, 2))
    nxt = np.array([[0.3 * i, 0.0] for i in range(k)])
    states, g = p.step(pool.read(np.zeros(k, dtype=int)), now, nxt)
    assert isinstance(g, Gaussians) and g.mu.shape == (k, 3, 2) and g.sigma.shape == (k, 3, 2) and g.rho.shape == (k, 3)
    assert (g.sigma > 0).all() and (np.abs(g.rho) < 1).all()
    pool.write(np.arange(1, k + 1), states)
    # each node stepped alone gives the same as the batch
    for i in range(k):
        s1, g1 = p.step(pool.read(np.array([0])), now[i : i + 1], nxt[i : i + 1])
        assert np.allclose(g1.mu[0], g.mu[i], atol=1e-5)
    # second level from the stored children, batched again
    s2, g2 = p.step(pool.read(np.array([3, 1])), nxt[[2, 0]], nxt[[2, 0]] + 0.3)
    s3, g3 = p.step(pool.read(np.array([3])), nxt[[2]], nxt[[2]] + 0.3)
    assert np.allclose(g2.mu[0], g3.mu[0], atol=1e-5)
    # different robot motion changes the prediction (the model sees the robot)
    assert not np.allclose(g.mu[0], g.mu[-1])
    with pytest.raises(IndexError):
        pool.read(np.array([50]))
    with pytest.raises(ValueError):
        pool.write(np.array([1]), states)


@pytest.mark.parametrize("residual", [False, True])
def test_pool_reset_for_a_new_root_equals_a_fresh_pool(residual):
    p = _predictor(1, residual=residual)
    first, second = _obs(), _obs()
    second = type(second)(**{**second.__dict__, "agent_history": second.agent_history + 1.5, "agent_pos": second.agent_pos + 1.5})
    pool = p.make_pool(20, p.root(first))
    now, nxt = np.zeros((2, 2)), np.array([[0.2, 0.0], [0.0, 0.2]])
    states, _ = p.step(pool.read(np.zeros(2, dtype=int)), now, nxt)
    pool.write(np.array([1, 2]), states)  # leave stale children behind
    root2 = p.root(second)
    pool.reset(root2)
    fresh = p.make_pool(20, root2)
    _, g_reused = p.step(pool.read(np.zeros(2, dtype=int)), now, nxt)
    _, g_fresh = p.step(fresh.read(np.zeros(2, dtype=int)), now, nxt)
    assert np.allclose(g_reused.mu, g_fresh.mu) and np.allclose(g_reused.sigma, g_fresh.sigma)
    with pytest.raises(ValueError):
        pool.reset(p.root(type(first)(**{**first.__dict__, **_drop_agent(first)})))


def _drop_agent(obs):
    keep = slice(0, obs.n_agents - 1)
    return {
        "agent_ids": obs.agent_ids[keep],
        "agent_kind": obs.agent_kind[keep],
        "agent_pos": obs.agent_pos[keep],
        "agent_vel": obs.agent_vel[keep],
        "agent_heading": obs.agent_heading[keep],
        "agent_size": obs.agent_size[keep],
        "agent_history": obs.agent_history[keep],
    }


def test_no_agents_and_no_robot_model():
    p = _predictor(1)
    pool = p.make_pool(4, p.root(_obs(n=0)))
    _, g = p.step(pool.read(np.array([0, 0])), np.zeros((2, 2)), np.ones((2, 2)))
    assert g.mu.shape == (2, 0, 2) and g.rho.shape == (2, 0)
    q = _predictor(None)
    pool = q.make_pool(4, q.root(_obs()))
    _, a = q.step(pool.read(np.array([0])), np.zeros((1, 2)), np.ones((1, 2)))
    _, b = q.step(pool.read(np.array([0])), np.zeros((1, 2)), np.full((1, 2), 9.0))
    assert np.allclose(a.mu, b.mu)  # no robot input: robot motion is ignored


@pytest.mark.parametrize("lookahead", [1, None])
def test_shipped_default_predicts_walkers_forward(lookahead):
    assert lookahead in available(), "shipped checkpoint missing from planner/predictors/models"
    p = load_default(lookahead)
    h = 20
    hist = np.stack([np.linspace(0, 0.25 * (h - 1), h), np.full(h, 5.0)], 1)[None]  # 1.25 m/s along +x
    far_robot = np.stack([np.full(h, -30.0), np.full(h, -30.0)], 1)
    states = p.encode(hist, far_robot)
    _, g = p.step(states, far_robot[-1:], far_robot[-1:])
    assert 0.1 < g.mu[0, 0, 0] - hist[0, -1, 0] < 0.45 and abs(g.mu[0, 0, 1] - 5.0) < 0.15
    assert (g.sigma < 0.5).all()


def test_agent_kind_input_matches_training_forward():
    torch.manual_seed(4)
    m = ResponseRNN(ModelConfig(lookahead=1, hidden=16, embed=16, use_kind=True, residual_cv=True))
    m.set_normalisation([0.1, -0.05, 2.0, 1.0, 0.0], [0.2, 0.3, 5.0, 4.0, 1.0], 0.7)
    p = RNNPredictor(m, precision="float32")
    obs = _obs()
    obs = Observation(**{**obs.__dict__, "agent_kind": np.array([0, 1, 0], np.int8)})
    path = np.cumsum(np.full((4, 2), 0.3), axis=0)
    path[0] = obs.robot_history[-1]
    pool = p.make_pool(3, p.root(obs))
    states = pool.read(np.array([0]))
    mus = []
    for t in range(3):
        states, g = p.step(states, path[t : t + 1], path[t + 1 : t + 2])
        mus.append(g.mu[0])
    x = torch.from_numpy(obs.agent_history.astype(np.float32))
    ext = np.concatenate([obs.robot_history, path[1:]], 0)
    r_enc = torch.from_numpy(np.broadcast_to(ext[1:21], (3, 20, 2)).astype(np.float32))
    kind = torch.tensor([[0.0], [1.0], [0.0]])
    feats, valid, first, p0 = encoder_features(x, r_enc, kind)
    rf = torch.from_numpy(np.broadcast_to(np.concatenate([ext[20:23], np.zeros((5, 2))]), (3, 8, 2)).astype(np.float32))
    with torch.no_grad():
        raw = m(feats, valid, first, rf - p0.unsqueeze(1), kind)
    ref = (raw[..., :2] * m.target_std + p0.unsqueeze(1)).numpy()
    for j in range(3):
        assert np.allclose(mus[j], ref[:, j], atol=1e-4)
    q = RNNPredictor(m, precision="float32")
    _, g_ped = q.step(q.encode(obs.agent_history, obs.robot_history), path[:1], path[1:2])
    assert not np.allclose(g_ped.mu[0, 1], mus[0][1])  # the vehicle flag changes the prediction
