"""Checkpoints: a torch ``state_dict`` (``<name>.pt``, loaded with ``weights_only=True``) plus a JSON
sidecar (``<name>.json``): architecture, dt, lookahead, normalisation, data description and hash,
validation metrics, training settings and the SHA-256 of the ``.pt`` file.

A missing, corrupt or mismatched pair is refused with :class:`CheckpointError` naming the file and the
problem; nothing is ever unpickled beyond tensors.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
from pathlib import Path

import torch

from planner.predictors.response_rnn import ModelConfig, ResponseRNN

FORMAT = "sumo-crowd-response-rnn"
VERSION = 1


class CheckpointError(ValueError):
    """A checkpoint that cannot be used (missing, corrupt, mismatched)."""


def paths(path: str | os.PathLike) -> tuple[Path, Path]:
    """``x``, ``x.pt`` or ``x.json`` -> (x.pt, x.json)."""
    p = Path(path)
    if p.suffix in (".pt", ".json"):
        p = p.with_suffix("")
    return p.with_name(p.name + ".pt"), p.with_name(p.name + ".json")


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def save(path: str | os.PathLike, model: ResponseRNN, meta: dict | None = None) -> tuple[Path, Path]:
    """Write the pair; ``meta`` may hold ``data``, ``validation``, ``training``, ``split`` entries."""
    pt, js = paths(path)
    pt.parent.mkdir(parents=True, exist_ok=True)
    state = {k: v.detach().cpu().clone() for k, v in model.state_dict().items()}
    torch.save(state, pt)
    cfg = model.config
    side = {
        "format": FORMAT,
        "version": VERSION,
        "architecture": cfg.to_dict(),
        "dt": cfg.dt,
        "lookahead": "none" if cfg.lookahead is None else int(cfg.lookahead),
        "normalisation": {
            "in_mean": model.in_mean.tolist(),
            "in_std": model.in_std.tolist(),
            "target_std": float(model.target_std),
        },
        **(meta or {}),
        "weights_sha256": _sha256(pt),
    }
    js.write_text(json.dumps(side, indent=2, sort_keys=False, default=_jsonable) + "\n")
    return pt, js


def _jsonable(o):
    if hasattr(o, "tolist"):
        return o.tolist()
    if isinstance(o, Path):
        return str(o)
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")


def read_sidecar(path: str | os.PathLike, fmt: str = FORMAT, version: int = VERSION, error=CheckpointError,
                 what: str = "checkpoint") -> dict:
    """The JSON sidecar of a checkpoint pair, checked to be of format ``fmt`` and ``version``
    (``error`` naming the file otherwise)."""
    _, js = paths(path)
    if not js.is_file():
        raise error(f"{what} sidecar {js} is missing")
    try:
        meta = json.loads(js.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise error(f"{what} sidecar {js} is not valid JSON: {exc}") from None
    if not isinstance(meta, dict) or meta.get("format") != fmt:
        raise error(f"{js} is not a {fmt} sidecar")
    if meta.get("version") != version:
        raise error(f"{js} has version {meta.get('version')}, this code reads version {version}")
    return meta


def read_meta(path: str | os.PathLike) -> dict:
    return read_sidecar(path)


def load_weights(module: torch.nn.Module, pt: Path, js: Path, error=CheckpointError, what: str = "checkpoint") -> None:
    """Load the state_dict in ``pt`` (tensors only: ``weights_only=True``) strictly into ``module``;
    ``error`` naming the files when it cannot be read or does not fit the architecture in ``js``."""
    try:
        state = torch.load(pt, map_location="cpu", weights_only=True)
    except Exception as exc:  # torch raises several kinds on garbage
        raise error(f"{what} weights {pt} cannot be read: {exc}") from None
    if not isinstance(state, dict):
        raise error(f"{what} weights {pt} are not a state_dict")
    try:
        module.load_state_dict(state, strict=True)
    except RuntimeError as exc:
        first = " ".join(str(exc).strip().splitlines()[0:3])
        raise error(f"{what} weights {pt} do not match the architecture in {js}: {first}") from None


def load(path: str | os.PathLike) -> tuple[ResponseRNN, dict]:
    """-> (model in eval mode, sidecar dict). Raises CheckpointError on any problem."""
    pt, js = paths(path)
    if not pt.is_file():
        raise CheckpointError(f"checkpoint weights {pt} are missing")
    meta = read_meta(path)
    want = meta.get("weights_sha256")
    if want and _sha256(pt) != want:
        raise CheckpointError(f"checkpoint weights {pt} do not match the hash in {js} (changed or corrupt)")
    try:
        cfg = ModelConfig.from_dict(meta["architecture"])
    except (KeyError, TypeError, ValueError) as exc:
        raise CheckpointError(f"{js}: bad architecture: {exc}") from None
    model = ResponseRNN(cfg)
    load_weights(model, pt, js)
    norm = meta.get("normalisation", {})
    ts = norm.get("target_std")
    if ts is None or not math.isclose(float(ts), float(model.target_std), rel_tol=1e-5):
        raise CheckpointError(f"{js}: normalisation does not match the weights in {pt}")
    return model.eval(), meta
