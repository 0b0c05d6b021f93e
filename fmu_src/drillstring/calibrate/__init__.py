"""Calibration against measured records (``drillstring calibrate``; docs/calibration.md).

records      reading CSV / Parquet / .mat with a column map and units, spikes, gaps, the model's grid, quality
model        the fitted parameters (schema names, ranges, log coordinates) and the core run driven by the record
features     phase-free features of a window (quantiles, the protocol's stick-slip metrics, the friction curve)
fit          multi-start least squares, Jacobian uncertainty, identifiability flags
report       the calibrated scenario file, overlay plots, report.md
calibration  one calibration end to end
synthetic    synthetic records made with the model (identifiability tests, the benchmark)
"""
