"""SUMO simulator (libsumo in-process, or traci over a socket; ``gui=True`` runs ``sumo-gui`` via traci).

One class for both backends: only the module handle differs (the ``libsumo`` module or a ``traci``
connection; both expose ``vehicle``, ``person``, ``simulation``, ...). Starting SUMO lives in
:mod:`sumo_crowd.worlds.sumo.launch`; reading the agents and building Frames in
:mod:`sumo_crowd.worlds.sumo.frames` (libsumo: direct getters at the control step; traci:
subscriptions — each the faster there, measured).
"""

from __future__ import annotations

import shutil
import subprocess
import tempfile
import time
from functools import lru_cache
from pathlib import Path

import numpy as np
from traci.constants import VAR_ARRIVED_VEHICLES_IDS

from planner.types import Action, RobotSpec
from sumo_crowd.worlds.sumo.demand import net_file_for, net_for, write_demand
from sumo_crowd.errors import SimulationError, UserError
from sumo_crowd.worlds.sumo.robot import ROBOT_ID, RobotController
from sumo_crowd.worlds.base import Frame, Simulator
from sumo_crowd.worlds.sumo.frames import DirectReader, FrameBuilder, SubscriptionReader
from sumo_crowd.worlds.sumo.pedestrians import SumoPedestrians, SumoPersonApi
from sumo_crowd.worlds.sumo.scenario_schema import PEDESTRIAN_CHOICES
from sumo_crowd.worlds.sumo.launch import (  # noqa: F401 - re-exported: the names callers import from here
    BACKENDS,
    LibsumoBusyError,
    release_libsumo,
    start_libsumo,
    start_traci,
    sumo_command,
    sumo_log,
)

_NO_ROBOT = np.full(4, np.nan)


@lru_cache(maxsize=64)
def _validated(spec) -> None:
    """Check a scenario once per process (files, numbers, start and goal on the network)."""
    from sumo_crowd.worlds.sumo.scenarios import validate_spec

    validate_spec(spec)


class SumoSimulator(Simulator):
    """The :class:`~sumo_crowd.worlds.base.Simulator` over SUMO.

    ``backend``: "libsumo" (fast, one simulation per process) or "traci" (a SUMO subprocess; several
    at once). ``gui=True`` implies traci and ``sumo-gui``. ``keep_files`` keeps the per-run folder
    (generated routes) for inspection; ``run_dir`` is its path while running. ``direct_reads``: read
    agents by direct getters (default on libsumo) instead of subscriptions (default on traci).
    """

    name = "sumo"

    def __init__(
        self, backend: str = "libsumo", gui: bool = False, keep_files: bool = False, extra_options=(), direct_reads=None,
        pedestrians: str | None = None, crowd_model=None,
    ):
        if backend not in BACKENDS:
            raise UserError(f"unknown SUMO backend {backend!r}; valid: {', '.join(BACKENDS)}")
        if pedestrians is not None and pedestrians not in PEDESTRIAN_CHOICES:
            raise UserError(f"unknown pedestrian model {pedestrians!r}; valid: {', '.join(PEDESTRIAN_CHOICES)}")
        self.pedestrians = pedestrians
        """'striping' (SUMO's own), 'reactive' (sumo_crowd.crowd drives the walkers), or None: the
        scenario's ``pedestrians`` setting."""
        self.crowd_model = crowd_model
        """The :class:`~sumo_crowd.crowd.base.CrowdModel` of reactive walkers (None: the calibrated
        :class:`~sumo_crowd.crowd.social_force.SocialForce`)."""
        if gui:
            backend = "traci"
        self.backend = backend
        self.gui = gui
        self.keep_files = keep_files
        self.extra_options = tuple(extra_options)
        self.direct_reads = (backend == "libsumo") if direct_reads is None else bool(direct_reads)
        self.sim = None  # libsumo module or traci connection while running
        self.goal = np.full(2, np.nan)
        self.robot_spec = RobotSpec()
        self.run_dir: Path | None = None
        self.spec = None
        self.robot: RobotController | None = None
        self._proc = self._log = None
        self._reset_state()

    def _reset_state(self) -> None:
        self._step = 0
        self._t0 = 0.0
        self._time_loss: dict[str, float] = {}
        self._demand = None
        self._reader = self._follow = self._robot_arrived = None
        self._frames = FrameBuilder(self._vehicle_size)
        self._n_sub = 1
        self.crowd: SumoPedestrians | None = None

    def _vehicle_size(self, vid: str) -> tuple[float, float]:
        return self.sim.vehicle.getLength(vid), self.sim.vehicle.getWidth(vid)

    # ------------------------------------------------------------------------------------------
    def start(self, spec, seed: int, *, with_robot: bool = True, robot_mode: str = "planner") -> Frame:
        self.close()
        self._reset_state()
        _validated(spec)
        net_file = net_file_for(spec)
        net = net_for(spec)
        robot = RobotController(None, spec, net, robot_mode) if with_robot else None
        self.spec = spec
        self.goal = np.asarray(spec.goal, dtype=float)
        self.robot_spec = RobotSpec(length=spec.robot_length, width=spec.robot_width, v_max=spec.v_max, dt=spec.control_dt)
        self.run_dir = Path(tempfile.mkdtemp(prefix=f"sumo-crowd-{spec.name}-"))
        self._demand = write_demand(spec, seed, self.run_dir)
        self._launch(self.sumo_command(spec, net_file, self._demand))
        try:
            s = self.sim
            reader = self._reader = DirectReader(s) if self.direct_reads else SubscriptionReader(s)
            reader.subscribe()
            # bound once: the per-step path makes no attribute lookups it can avoid
            self._read, self._time, self._build = reader.read, reader.time, self._frames.build
            self._follow = None if isinstance(reader, DirectReader) else reader.after_substep
            self._robot_arrived = reader.robot_arrived if isinstance(reader, DirectReader) else None
            if robot is not None:
                robot.sim = s
                robot.insert()
            self.robot = robot
            if (self.pedestrians or spec.pedestrians) == "reactive":
                from sumo_crowd.crowd import SocialForce

                model = self.crowd_model if self.crowd_model is not None else SocialForce()
                self.crowd = SumoPedestrians(model, net_file, spec.control_dt, spec.steps_per_control)
                self.crowd.bind(SumoPersonApi.of(s))
            # One control step with the robot held at its start: it is inserted and SUMO's agents see it.
            self._n_sub = spec.steps_per_control  # (a computed property: read once)
            for _ in range(self._n_sub):
                self._substep()
            self._t0 = s.simulation.getTime()
            return self._frame()
        except UserError:
            self.close()
            raise
        except Exception as exc:
            self.close()
            raise SimulationError(f"SUMO failed at start of {spec.name}: {exc}") from exc

    def sumo_command(self, spec, net_file, demand) -> list[str]:
        """The SUMO command line of a run (also used by benchmarks to step the same scenario raw)."""
        return sumo_command(spec, net_file, demand, self.gui, self.extra_options)

    def _launch(self, cmd: list[str]) -> None:
        if self.backend == "libsumo":
            self.sim = start_libsumo(cmd, self)
        else:
            self.sim, self._proc, self._log = start_traci(cmd, self.run_dir, self)

    def _sumo_log(self) -> str:
        return sumo_log(self._log)

    # ------------------------------------------------------------------------------------------
    def apply(self, action: Action) -> None:
        if self.sim is None:
            raise SimulationError("apply() before start() or after close()")
        if self.robot is not None:
            self.robot.apply(action)

    def advance(self) -> Frame:
        if self.sim is None:
            raise SimulationError("advance() before start() or after close()")
        try:
            robot = self.robot
            if robot is not None and robot.mode == "planner" and not robot.pending:
                robot.apply(Action(0.0, 0.0))  # no command this step: keep heading and speed
            if self.crowd is not None:
                self.crowd.plan(robot)
            for _ in range(self._n_sub):
                self._substep()
            self._step += 1
            return self._frame()
        except SimulationError:
            raise
        except Exception as exc:
            time.sleep(0.05) if self.backend == "traci" else None  # let a dying SUMO finish its log
            detail = self._sumo_log() or str(exc) or type(exc).__name__
            msg = f"SUMO failed at step {self._step} of {self.spec.name}: {detail}"
            self.close()
            raise SimulationError(msg) from exc

    def _substep(self) -> None:
        s = self.sim
        robot = self.robot
        if robot is not None and not robot.arrived:
            robot.before_substep()
        if self.crowd is not None:
            self.crowd.place()
        s.simulationStep()
        if self._follow is not None:  # subscriptions (traci): the arrivals come with the step's reply
            res = s.simulation.getSubscriptionResults()
            self._follow(res, robot)
            arrived = robot is not None and ROBOT_ID in res.get(VAR_ARRIVED_VEHICLES_IDS, ())
        else:  # direct reads: asked only when there is a robot (a robot-absent run makes no call)
            arrived = robot is not None and self._robot_arrived()
        if arrived:
            robot.lost()  # SUMO ended the robot's route (planner mode: re-inserted; sumo mode: arrived)

    def _frame(self) -> Frame:
        robot = self.robot
        reads = self._read(robot, self._time_loss)
        state = robot.state.copy() if robot is not None else _NO_ROBOT.copy()
        frame = self._build(round(self._time() - self._t0, 6), self._step, state, *reads)
        if self.crowd is not None:
            self.crowd.patch(frame)
        return frame

    # ------------------------------------------------------------------------------------------
    def stats(self) -> dict:
        loss = float(sum(self._time_loss.values())) if self._time_loss else float("nan")
        d = self._demand
        return {
            "car_time_loss_s": loss,
            "n_pedestrians": d.n_pedestrians if d else 0,
            "n_cars": d.n_cars if d else 0,
            "sumo_seed": d.sumo_seed if d else None,
            "robot_arrived": bool(self.robot.arrived) if self.robot else False,
        }

    @property
    def handle(self):
        """The libsumo module / traci connection while running (for studies and tests)."""
        return self.sim

    def close(self) -> None:
        sim, self.sim = self.sim, None
        if sim is not None:
            try:
                sim.close()
            except Exception:  # SUMO may already be gone; closing must not raise
                pass
            release_libsumo(self)
        proc, self._proc = self._proc, None
        if proc is not None:
            try:
                proc.wait(timeout=5)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
        log, self._log = self._log, None
        if log is not None:
            log.close()
        if self.run_dir is not None and not self.keep_files:
            shutil.rmtree(self.run_dir, ignore_errors=True)
            self.run_dir = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass
