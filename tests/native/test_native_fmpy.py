"""fmpy's simulate_fmu runs every native FMU (FMI 2.0 and 3.0 give identical results), and instances in
parallel threads give the same results as one after the other (no global state)."""

from __future__ import annotations

import threading

import numpy as np
import pytest

from native_helpers import MODELS, STRING_DRIVE, Native, drive_inputs



@pytest.mark.parametrize("model", MODELS)
def test_native_simulate_fmu(native_fmus, model):
    from fmpy import simulate_fmu

    runs = [simulate_fmu(str(native_fmus[(model, v)]), stop_time=3.0, output_interval=0.01,
                         start_values=drive_inputs(model)) for v in (2, 3)]
    a, b = runs
    assert len(a) == 301 and a["time"][-1] == 3.0
    for name in a.dtype.names:
        if name in b.dtype.names:
            assert np.array_equal(a[name], b[name]), name
    assert np.all(np.isfinite(a[a.dtype.names[1]]))


@pytest.mark.parametrize("fmi", (2, 3))
def test_native_instances_in_parallel_threads(unzipped, fmi):
    def run(f, out, k):
        f.init(**STRING_DRIVE)
        f.set(wob=30e3 + 2e3 * k)
        for _ in range(600):
            f.slave.doStep(currentCommunicationPoint=f.t, communicationStepSize=0.01)
            f.t += 0.01
        out[k] = (f.get("bit_speed"), f.get("energy_dissipated"))

    def batch(parallel):
        fs = [Native(unzipped[("DrillString", fmi)], fmi, name=f"t{k}") for k in range(4)]
        out = {}
        threads = [threading.Thread(target=run, args=(f, out, k)) for k, f in enumerate(fs)]
        for t in threads:
            t.start()
            if not parallel:
                t.join()
        for t in threads:
            t.join()
        for f in fs:
            f.free()
        return out

    parallel, serial = batch(True), batch(False)
    assert len(parallel) == 4 and parallel == serial   # a thread that raised would leave its entry out
