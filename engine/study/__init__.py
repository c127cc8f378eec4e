"""Studies: parameter sweeps and Monte Carlo runs of one diagram (``blocksim sweep``).

The package, one job per module:

- :mod:`.design`: the :class:`Study` (grid axes, distributions, seed, metrics) and the
  enumeration of its runs;
- :mod:`.studyfile`: the YAML study file;
- :mod:`.metrics`: metric expressions over recorded signals (reductions, time windows);
- :mod:`.worker`: one run on a worker (compile from the shipped diagram, simulate, reduce);
- :mod:`.backends`: in-process, local process pool, Dask;
- :mod:`.store`: the output directory (journal, ``runs.parquet``, ``runs.csv``, resuming);
- :mod:`.runner`: :func:`run_study`, tying these together;
- :mod:`.plot`: ``blocksim plot-sweep``.

From Python::

    from blocksim.engine.study import Study, parse_values, run_study, ProcessBackend
    s = Study("diagrams/skeleton.yaml", grid=(parse_values("f", "1:5:5"),),
              metrics=(("peak", "max(abs(y))"),))
    rep = run_study(s, "runs/f-sweep", ProcessBackend(2))
    rep.table            # pandas DataFrame: run, f, peak, status, error, wall_time, ...
"""
from blocksim.engine.study.backends import DaskBackend, ProcessBackend, SerialBackend, make_backend
from blocksim.engine.study.design import Axis, Dist, Study, StudyError, parse_dist, parse_values
from blocksim.engine.study.runner import Report, run_study
from blocksim.engine.study.store import read_runs
from blocksim.engine.study.studyfile import load_study

__all__ = ["Study", "Axis", "Dist", "StudyError", "parse_values", "parse_dist", "run_study",
           "Report", "SerialBackend", "ProcessBackend", "DaskBackend", "make_backend",
           "read_runs", "load_study"]
