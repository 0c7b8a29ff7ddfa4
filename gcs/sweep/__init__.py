"""``cooplift sweep``: Monte Carlo and parameter sweeps of a mission on Dask.

- ``schema``: the sweep file (pydantic) and its loader (``SweepError``, one line);
- ``sampling``: key paths into a mission, every run's values drawn up front;
- ``run_one``: one run in the executing process (the one module importing the
  ground station's assembly code), a row that never raises;
- ``engine``: the runs on an embedded ``distributed.LocalCluster``, a running Dask
  cluster, or serially; kernels warmed once per worker;
- ``results``: ``runs.jsonl`` as rows arrive, Parquet + CSV, ``summary.json``, the
  worst runs as mission files; ``plots``: robustness maps and histograms;
- ``cli``: the subcommand (``gcs.app.cli.COMMANDS``). Guide: ``docs/sweeps.md``.
"""
