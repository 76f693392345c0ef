"""The FMI 2 binding's logging next to other fmpy users in one process."""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from fmus.python_export import export_python_fmu

ROOT = Path(__file__).resolve().parents[3]


@pytest.mark.slow
def test_a_freed_unit_leaves_fmpys_log_proxy_pointing_at_a_live_logger(tmp_path):
    """fmpy's varargs proxy forwards every message to the logger registered last: a unit that
    registered one of its own and was freed made the next message of any FMU jump into freed
    memory (SIGILL/SIGSEGV in fmpy's logMessage)."""
    fmu = export_python_fmu("babbling-naive", 2, tmp_path / "b.fmu")
    script = textwrap.dedent(f"""
        import gc
        import fmpy
        from fmpy.fmi2 import FMU2Slave
        from cosim.fmi import load_fmu

        path = {str(fmu)!r}
        for name in ("first", "second"):
            with load_fmu(path, name) as unit:
                unit.enter_initialization_mode(0.0)
                unit.exit_initialization_mode()
            del unit
        gc.collect()
        md = fmpy.read_model_description(path)
        slave = FMU2Slave(guid="{{not-this-one}}", unzipDirectory=fmpy.extract(path),
                          modelIdentifier=md.coSimulation.modelIdentifier, instanceName="x")
        try:
            slave.instantiate()  # the FMU logs why it refuses, through the proxy
        except Exception as exc:
            print("refused:", exc)
    """)
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          cwd=ROOT, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert "refused: Failed to instantiate" in proc.stdout
    assert "the GUID does not match this FMU" in proc.stdout
