import pytest

from planner.predictors import precision
from planner.predictors.precision import cpu_flags, resolve


def test_cpu_flags_are_read_from_cpuinfo(tmp_path):
    info = tmp_path / "cpuinfo"
    info.write_text("processor\t: 0\nmodel name\t: X\nflags\t\t: fpu sse2 avx512f avx512_bf16 amx_tile\n\nprocessor\t: 1\n")
    assert {"avx512_bf16", "amx_tile", "fpu"} <= cpu_flags(info)
    assert cpu_flags(tmp_path / "missing") == frozenset()


def test_resolve_forces_and_auto_follows_the_hardware(monkeypatch):
    assert resolve("float32") == "float32" and resolve("bfloat16") == "bfloat16"
    with pytest.raises(ValueError, match="precision must be one of"):
        resolve("fp16")
    monkeypatch.setattr(precision, "bf16_native", lambda: False)
    assert resolve("auto") == "float32"
    monkeypatch.setattr(precision, "bf16_native", lambda: True)
    assert resolve("auto") == "bfloat16"


def test_native_needs_the_flags(monkeypatch):
    precision.bf16_native.cache_clear()
    monkeypatch.setattr(precision, "cpu_flags", lambda: frozenset({"avx2", "fma"}))
    assert precision.bf16_native() is False
    precision.bf16_native.cache_clear()
    monkeypatch.setattr(precision, "cpu_flags", lambda: frozenset({"amx_bf16"}))
    monkeypatch.setattr(precision, "_probe_bf16", lambda: True)
    import torch

    assert precision.bf16_native() is torch.backends.mkldnn.is_available()
    precision.bf16_native.cache_clear()
