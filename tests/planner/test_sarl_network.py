"""The SARL value network, its published weights, the joint-state encoding and the checkpoint pair."""

import json
import math
import shutil

import numpy as np
import pytest
import torch

from planner.sarl.actions import SARLActions, speeds
from planner.sarl.checkpoint import PUBLISHED, SARLCheckpointError, load, save
from planner.sarl.encoding import joint_state
from planner.sarl.network import NetworkConfig, ValueNetwork

# A few fixed joint states in the README's 13-number layout:
# robot dg, v_pref, theta, radius, vx, vy | human px, py, vx, vy, radius, da, radius_sum
STATES = [
    [[7.0, 1.0, 0.0, 0.3, 0.5, 0.0, 2.0, 0.5, -1.0, 0.0, 0.3, math.hypot(2.0, 0.5), 0.6]],
    [[3.0, 1.0, 0.0, 0.3, 0.0, 0.0, 1.0, -1.0, 0.0, 1.0, 0.3, math.sqrt(2.0), 0.6],
     [3.0, 1.0, 0.0, 0.3, 0.0, 0.0, -2.0, 4.0, 0.3, -0.2, 0.3, math.hypot(2.0, 4.0), 0.6],
     [3.0, 1.0, 0.0, 0.3, 0.0, 0.0, 0.6, 0.1, 0.0, 0.0, 0.3, math.hypot(0.6, 0.1), 0.6]],
    [[12.0, 1.0, 0.0, 0.3, 1.0, 0.0, 5.0, 5.0, 0.0, 0.0, 0.3, math.hypot(5, 5), 0.6]] * 2,
]


def numpy_value(sd: dict, state: np.ndarray) -> float:
    """The README's layout, written out in numpy from the state dict (no torch module involved)."""
    w = {k: v.numpy().astype(np.float64) for k, v in sd.items()}

    def lin(x, name):
        return x @ w[f"{name}.weight"].T + w[f"{name}.bias"]

    relu = lambda x: np.maximum(x, 0.0)  # noqa: E731
    s = np.asarray(state, dtype=np.float64)  # (N, 13)
    e = relu(lin(relu(lin(s, "mlp1.0")), "mlp1.2"))  # 13 -> 150 -> 100, ReLU after both
    f = lin(relu(lin(e, "mlp2.0")), "mlp2.2")  # 100 -> 100 -> 50
    att_in = np.concatenate([e, np.repeat(e.mean(axis=0, keepdims=True), len(e), axis=0)], axis=1)
    score = lin(relu(lin(relu(lin(att_in, "attention.0")), "attention.2")), "attention.4")[:, 0]
    a = np.exp(score - score.max())
    a /= a.sum()
    pooled = (a[:, None] * f).sum(axis=0)
    x = np.concatenate([s[0, :6], pooled])
    h = relu(lin(relu(lin(relu(lin(x, "mlp3.0")), "mlp3.2")), "mlp3.4"))
    return float(lin(h, "mlp3.6")[0])


def test_published_weights_reproduce_an_independent_forward_pass():
    net, meta = load(PUBLISHED)
    sd = torch.load(PUBLISHED.with_suffix(".pt"), weights_only=True)
    assert meta["actions"]["kinematics"] == "holonomic" and meta["gamma"] == 0.9 and meta["dt"] == 0.25
    values = []
    for st in STATES:
        want = numpy_value(sd, np.array(st))
        with torch.no_grad():
            got = float(net(torch.tensor([st], dtype=torch.float32))[0, 0])
        assert got == pytest.approx(want, abs=2e-5)
        values.append(got)
    # trained values are discounted rewards: bounded; nearer the goal is worth more, a human 0.01 m away less
    assert all(-1.0 < v < 1.5 for v in values)
    far = np.array(STATES[2][:1])
    near_goal = far.copy()
    near_goal[0, 0] = 3.0
    assert numpy_value(sd, near_goal) > numpy_value(sd, far)
    assert numpy_value(sd, np.array(STATES[1])) < numpy_value(sd, np.array(STATES[1][:2]))


def test_mask_leaves_padding_out():
    net = ValueNetwork()
    st = torch.tensor(STATES[1], dtype=torch.float32)[None]
    padded = torch.cat([st, torch.randn(1, 2, 13) * 5], dim=1)
    mask = torch.tensor([[True, True, True, False, False]])
    with torch.no_grad():
        assert torch.allclose(net(st), net(padded, mask), atol=1e-6)
        assert not torch.allclose(net(st), net(padded), atol=1e-4)


def test_holonomic_action_set():
    acts = SARLActions("holonomic", v_pref=1.0)
    t = acts.table
    assert t.shape == (81, 2) and len(acts) == 81 and np.all(t[0] == 0)
    sp = np.hypot(t[1:, 0], t[1:, 1])
    assert np.allclose(sp[:5], [(math.exp((i + 1) / 5) - 1) / (math.e - 1) for i in range(5)])
    assert sp.max() == pytest.approx(1.0) and np.allclose(sp.reshape(16, 5), speeds(1.0)[None])
    headings = np.arctan2(t[1::5, 1], t[1::5, 0]) % (2 * np.pi)
    assert np.allclose(headings, np.arange(16) * 2 * np.pi / 16)


def test_unicycle_action_set():
    t = SARLActions("unicycle", v_pref=2.0, rotation_samples=7).table
    assert t.shape == (36, 2) and np.all(t[0] == 0)
    assert t[1:, 0].max() == pytest.approx(2.0)
    assert t[1, 1] == pytest.approx(-math.pi / 4) and t[-1, 1] == pytest.approx(math.pi / 4)
    with pytest.raises(ValueError):
        SARLActions("tank")


def test_encoding_is_robot_centric_with_x_at_the_goal():
    # robot at (1, 1) heading for (1, 5): the frame's x-axis is world +y
    s = joint_state([[1.0, 1.0]], [[0.0, 0.5]], [1.0, 5.0], 0.3, 1.0, [[2.0, 1.0]], [[0.0, -1.0]], [0.3],
                    robot_theta=[math.pi / 2 + 0.1])
    assert s.shape == (1, 1, 13) and s.dtype == np.float32
    want = [4.0, 1.0, 0.1, 0.3, 0.5, 0.0, 0.0, -1.0, -1.0, 0.0, 0.3, 1.0, 0.6]
    assert np.allclose(s[0, 0], want, atol=1e-6)
    # theta is 0 for a holonomic robot; humans broadcast over B robot states
    s = joint_state([[0.0, 0.0], [3.0, 0.0]], [[1.0, 0.0]] * 2, [6.0, 0.0], 0.3, 1.0, [[4.0, 0.0]], [[0.0, 0.0]], 0.3)
    assert s.shape == (2, 1, 13) and np.allclose(s[:, 0, 2], 0) and np.allclose(s[:, 0, 6], [4.0, 1.0])


def test_checkpoint_roundtrip_and_refusals(tmp_path):
    net = ValueNetwork(NetworkConfig(mlp1_dims=(20, 10), mlp2_dims=(10, 5), attention_dims=(8, 1), mlp3_dims=(16, 1)))
    meta = json.loads(PUBLISHED.with_suffix(".json").read_text())
    meta["architecture"] = net.config.to_dict()
    meta.pop("provenance", None)
    pt, js = save(tmp_path / "m", net, meta)
    back, side = load(tmp_path / "m.json")
    assert side["weights_sha256"] and back.config == net.config
    x = torch.tensor([STATES[1]], dtype=torch.float32)
    assert torch.equal(back(x), net.eval()(x))

    bad = tmp_path / "bad"
    shutil.copy(pt, bad.with_suffix(".pt")), shutil.copy(js, bad.with_suffix(".json"))
    bad.with_suffix(".pt").write_bytes(b"garbage")
    with pytest.raises(SARLCheckpointError, match="do not match the hash"):
        load(bad)
    side["weights_sha256"] = __import__("hashlib").sha256(b"garbage").hexdigest()
    bad.with_suffix(".json").write_text(json.dumps(side))
    with pytest.raises(SARLCheckpointError, match="cannot be read"):
        load(bad)
    other = dict(meta, architecture=NetworkConfig().to_dict(), weights_sha256=side["weights_sha256"])
    shutil.copy(pt, bad.with_suffix(".pt"))
    other["weights_sha256"] = __import__("hashlib").sha256(pt.read_bytes()).hexdigest()
    bad.with_suffix(".json").write_text(json.dumps(other))
    with pytest.raises(SARLCheckpointError, match="do not match the architecture"):
        load(bad)
    bad.with_suffix(".json").write_text("{not json")
    with pytest.raises(SARLCheckpointError, match="not valid JSON"):
        load(bad)
    with pytest.raises(SARLCheckpointError, match="missing"):
        load(tmp_path / "nothing")
