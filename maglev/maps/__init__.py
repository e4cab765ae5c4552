"""Design maps: a study computed over a grid of parameters, on all cores or a Dask cluster.

::

    from maglev.maps import make_spec, run_map, open_map

    spec = make_spec("lift", ["kp=700:7000:10", "kd=10:70:7"], params={"A0": 5000})
    run = run_map(spec, "kpkd.zarr")     # local cluster, one worker per core; resumable
    ds = open_map("kpkd.zarr")           # xarray.Dataset: dims kp, kd; amp1_s, ..., status

Modules: :mod:`.grid` (axis specs), :mod:`.studies` (what each study
computes per cell, the registry), :mod:`.spec` (checks, the worker task),
:mod:`.store` (Dataset and Zarr layout), :mod:`.engine` (Dask execution),
:mod:`.job` (a map in the background), :mod:`.samples` (chunks of Monte Carlo samples on the
same cluster).
"""

from .engine import SCHEDULER_ENV, MapRun, MapState, Progress, SchedulerError, WorkerLostError, connect, run_map
from .grid import DEFAULT_MAX_CELLS, Axis, Grid, parse_axis, parse_grid
from .job import MapJob, start_map
from .registry import STUDIES, get_study
from .spec import MapSpec, compute_cell, compute_chunk, make_spec, serial_map
from .store import StoreError, open_map
from .studies import MapStudy, Metric

__all__ = [
    "SCHEDULER_ENV", "MapRun", "MapState", "Progress", "SchedulerError", "WorkerLostError", "connect", "run_map",
    "DEFAULT_MAX_CELLS", "Axis", "Grid", "parse_axis", "parse_grid", "MapJob", "start_map",
    "MapSpec", "compute_cell", "compute_chunk", "make_spec", "serial_map", "open_map", "StoreError",
    "STUDIES", "MapStudy", "Metric", "get_study",
]
