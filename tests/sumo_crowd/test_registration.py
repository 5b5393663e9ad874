"""``import sumo_crowd`` registers the gymnasium envs, cheaply (sumo_crowd/registration.py)."""

import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

CHEAP = r"""
import json, sys
import sumo_crowd
import gymnasium as gym
from sumo_crowd.registration import ENVS
heavy = [m for m in ("libsumo", "traci", "torch", "highway_env", "sumolib") if m in sys.modules]
print("RESULT " + json.dumps({"heavy": heavy, "registered": [e.id for e in ENVS if e.id in gym.registry],
                              "ids": [e.id for e in ENVS]}))
"""

MAKE = r"""
import json, sys
import gymnasium as gym
out = {}
if sys.argv[1] == "module-prefix":  # gymnasium 1.x: "module:id" imports the module first
    env = gym.make("sumo_crowd:sumo_crowd/Crosswalk-v0")
else:
    import sumo_crowd  # noqa: F401
    env = gym.make("sumo_crowd/Crosswalk-v0")
out["scenario"] = env.unwrapped.scenario
out["actions"] = int(env.action_space.n)
out["libsumo_loaded"] = "libsumo" in sys.modules
env.close()
print("RESULT " + json.dumps(out))
"""


def _run(code: str, *args: str) -> dict:
    proc = subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True, timeout=120, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return json.loads([ln for ln in proc.stdout.splitlines() if ln.startswith("RESULT ")][-1][7:])


def test_import_registers_every_env_and_imports_nothing_heavy():
    out = _run(CHEAP)
    assert out["heavy"] == []
    assert out["registered"] == out["ids"] and "sumo_crowd/Crosswalk-v0" in out["ids"] and len(out["ids"]) >= 5
    assert "sumo_crowd/OrcaCircle-v0" in out["registered"]  # the ORCA world's envs too


def test_make_works_after_import_and_with_the_module_prefix():
    for form in ("plain", "module-prefix"):
        out = _run(MAKE, form)
        assert out == {"scenario": "crosswalk", "actions": 25, "libsumo_loaded": False}, (form, out)
