"""Features: windows of dataset runs turned into one feature table.

Modules (this package re-exports nothing):

- ``schema``: the feature table's contract (metadata columns).
- ``transformers``: scikit-learn transformers (indicators, sideband metrics, spectrum bins).
- ``envelope``: the ``env`` set, envelope-spectrum lines of local damage (housing accelerometers).
- ``synchronous``: the ``tsa`` set, shaft-synchronous averages of every shaft (issue 22).
- ``channels``: which channels are featurized, their bandwidths, the derived ``drive_torque``.
- ``_spectra``: one set of spectra per window, shared by the sets that need one.
- ``table``: windowing every run of a dataset and writing ``features.parquet``.
"""
