"""Studies of many host_sim runs (``locomata sweep``, docs/studies.md).

A study is a TOML file (:mod:`.spec`): host_sim options fixed for every run, options varied
as a grid, as explicit cells and as N random samples drawn with the study's seed, the summary
keys to keep and the plots to draw.  :mod:`.expand` turns it into runs (each a canonical
host_sim argv, the files it needs and a hash of both), :mod:`.execute` runs them on Dask
distributed (each task runs host_sim as a subprocess, :mod:`.task`), :mod:`.results` writes
the rows (JSON lines as they complete, Parquet and CSV at the end) and :mod:`.plots` draws
heatmaps and success maps of the table.
"""

from __future__ import annotations

#: Summary keys whose values depend on the machine's load, not on the run's arguments (wall
#: and CPU times and what is computed from them).  Every other key of host_sim's --json
#: summary is the same for the same arguments, wherever the run ran (docs/studies.md).
TIMING_KEYS: frozenset[str] = frozenset(
    {
        "wall_time_s",
        "realtime_factor",
        "cpu_time_s",
        "cpu_realtime_factor",
        "time_share",
        "step_us",
        "step_median_us",
        "solver_by_contacts",
        "timing",
        "phase_s",
        "phase_cpu_s",
        "bench",
    }
)

#: Columns of a result row that say where and how long a run ran, not what it gave.
PLACEMENT_COLUMNS: frozenset[str] = frozenset({"worker", "elapsed_s"})


class SweepError(Exception):
    """A study that cannot be read or run: the message names the file, the key and the
    value (``locomata sweep`` prints it and exits 2)."""
