"""Parameter sweeps, Monte Carlo over seeds and the worst-gust search, run on Dask.

- :mod:`.spec` -- what to vary (``--vary``, ``--list``, ``--seeds``, open and closed loop) and
  its validation: every run's scenario is built and checked before any run starts;
- :mod:`.design` -- the points of a grid, a Latin hypercube or a CSV list;
- :mod:`.store` -- one file per finished run keyed by the hash of its scenario (resume), and
  the gathered dataset and table;
- :mod:`.reuse` -- the steady start and LQR design a worker keeps for the next runs;
- :mod:`.execute` -- the runs on a Dask cluster (local by default), progress, Ctrl-C;
- :mod:`.worst` -- the search for the worst 1-cos gust (coarse sweep + bounded optimiser).
"""
