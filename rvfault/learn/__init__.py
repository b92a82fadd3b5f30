"""Learning: baseline classifiers and the leakage-free benchmark on a feature table.

Modules (this package re-exports nothing):

- ``classifiers``: baseline classifier specifications (``classifiers/*.toml``) and their pipelines.
- ``benchmark``: grouped splits, nested cross-validation, chance level, report.
- ``monitoring``: the monitored-unit task, change against a unit's own baseline (issue 22).
- ``timeseries``: MiniRocket and a 1D CNN on raw windows, under the same splits (issue 22).
"""
