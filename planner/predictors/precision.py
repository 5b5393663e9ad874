"""Which number format the response RNN's hot path computes in: ``"float32"`` or ``"bfloat16"``.

``"auto"`` picks bfloat16 only where the CPU multiplies bfloat16 natively (AMX-BF16 or AVX512-BF16,
read from the CPU flags once per process) and a one-off probe shows that torch's bfloat16 matrix
product runs and agrees with float32 there; float32 everywhere else (bfloat16 without hardware
support is emulated and slower than float32). Nothing is read from the environment: the choice is
an argument (``RNNPredictor(..., precision=...)``, the ``precision`` planner option). Importing this
module does not import torch (the CLI reads :data:`PRECISIONS` from it).
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

PRECISIONS = ("auto", "float32", "bfloat16")
BF16_FLAGS = ("amx_bf16", "avx512_bf16")
"""/proc/cpuinfo flags of native bfloat16 dot products (Intel Sapphire Rapids and later, AMD Zen 4+)."""


def cpu_flags(cpuinfo: str | Path = "/proc/cpuinfo") -> frozenset[str]:
    """The CPU's feature flags (Linux); empty where there is no readable cpuinfo."""
    try:
        text = Path(cpuinfo).read_text(errors="replace")
    except OSError:
        return frozenset()
    for line in text.splitlines():
        key, _, value = line.partition(":")
        if key.strip() in ("flags", "Features"):
            return frozenset(value.split())
    return frozenset()


def _probe_bf16() -> bool:
    """A bfloat16 matrix product runs here and matches float32 to bfloat16 accuracy."""
    import torch

    try:
        g = torch.Generator().manual_seed(0)
        a = torch.randn(16, 128, generator=g)
        b = torch.randn(128, 64, generator=g)
        got = torch.mm(a.bfloat16(), b.bfloat16()).float()
    except (RuntimeError, TypeError):
        return False
    ref = a.bfloat16().float() @ b.bfloat16().float()
    return bool(torch.isfinite(got).all()) and float((got - ref).abs().max()) <= 0.05 * float(ref.abs().max())


@lru_cache(maxsize=1)
def bf16_native() -> bool:
    """Whether this machine should run the hot path in bfloat16 (flags + probe, cached per process)."""
    import torch

    return bool(cpu_flags() & set(BF16_FLAGS)) and torch.backends.mkldnn.is_available() and _probe_bf16()


def resolve(precision: str) -> str:
    """``"auto"`` | ``"float32"`` | ``"bfloat16"`` -> the concrete ``"float32"`` or ``"bfloat16"``."""
    if precision not in PRECISIONS:
        raise ValueError(f"precision must be one of {', '.join(PRECISIONS)}, got {precision!r}")
    if precision == "auto":
        return "bfloat16" if bf16_native() else "float32"
    return precision


def dtype_of(precision: str):
    """The torch dtype of ``precision`` (resolved)."""
    import torch

    return torch.bfloat16 if resolve(precision) == "bfloat16" else torch.float32
