"""Batches of episodes: scenarios x planners x seeds, run by local worker processes or Dask.

Episode ``e`` of every scenario uses seed ``episode_seeds(seed, n)[e]`` for every planner, so the
planners face the same crowds; each (scenario, seed) also gets one run with the robot absent, shared by
all planners, for the "disturbance with the robot absent" columns.

Results directory::

    manifest.json                                   exact configuration, versions, model checksums
    rows/<scenario>/<planner>/seed-<n>.json         one finished episode (written atomically, last)
    rows/<scenario>/_absent/seed-<n>.json           the robot-absent run of that seed
    trajectories/<scenario>/<planner>/seed-<n>.parquet   (and .../_absent/...)
    errors/<scenario>/<planner>/seed-<n>.txt        traceback of an erred episode
    episodes.parquet, baselines.parquet             rebuilt from rows/ at the end of each run
    batch_summary.json                              outcome counts and error reasons

Modules: :mod:`~sumo_crowd.batch.config` (configuration, seeds, tasks), :mod:`~sumo_crowd.batch.layout`
(the files and per-episode rows), :mod:`~sumo_crowd.batch.runner` (running and resuming),
:mod:`~sumo_crowd.batch.tables` (episodes.parquet from the rows). Everything is importable from here.

A row file exists only once its episode is complete (trajectory written first), so an interrupted
batch continues with ``resume=True`` without redoing or duplicating finished episodes.
"""


from sumo_crowd.batch.config import ABSENT, RUNTIME_FIELDS, BatchConfig, Task, episode_seeds, plan_tasks
from sumo_crowd.batch.layout import ABSENT_COLUMNS, ROW_COLUMNS, ResultsDir, error_row, load_config, make_row
from sumo_crowd.batch.runner import MODELS_DIRS, build_manifest, check_out_dir, run_batch
from sumo_crowd.batch.tables import INT_FIELDS, BatchResult, finalize, format_summary
from sumo_crowd.fileio import atomic_write_bytes  # noqa: F401 - historical import path

__all__ = ["ABSENT", "ABSENT_COLUMNS", "INT_FIELDS", "MODELS_DIRS", "ROW_COLUMNS", "RUNTIME_FIELDS", "BatchConfig",
           "BatchResult", "ResultsDir", "Task", "build_manifest", "check_out_dir", "episode_seeds", "error_row",
           "finalize", "format_summary", "load_config", "make_row", "plan_tasks", "run_batch"]
