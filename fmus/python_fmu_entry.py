"""The Python side of the project's Python-FMU runtime: what its C wrapper calls.

The wrapper (``fmus/templates/python_fmi{2,3}.c``) imports this module once per process and,
per FMU instance, builds the slave object with :func:`instantiate`: the pythonfmu-style slave
class (an ``Fmi2Slave`` / ``Fmi3Slave`` subclass) of the module named in the FMU's
``resources/slavemodule.txt``. Getters, setters, state and lifecycle calls go straight to the
slave's methods; :func:`step` reads the slave's step result; :func:`drain_log` hands the queued
log messages to the FMI logger. Nothing here keeps per-instance state.
"""

from __future__ import annotations

import importlib
import inspect
import sys
from pathlib import Path
from typing import Any

SLAVE_MODULE_FILE = "slavemodule.txt"


def instantiate(resources: str, instance_name: str, visible: bool, fmi: int) -> Any:
    """A new slave object of the FMU whose resources folder is ``resources``."""
    folder = Path(resources)
    module_name = (folder / SLAVE_MODULE_FILE).read_text().strip()
    if str(folder) not in sys.path:
        sys.path.insert(0, str(folder))
    module = importlib.import_module(module_name)
    cls = slave_class(module, fmi)
    return cls(instance_name=instance_name, resources=str(folder), visible=bool(visible))


def slave_class(module: Any, fmi: int) -> type:
    """The one slave class defined in ``module``: an FMI ``fmi`` slave no other class there
    derives from (pythonfmu's convention: the script defines the FMU's class)."""
    if fmi == 2:
        from pythonfmu import Fmi2Slave as base
    else:
        from pythonfmu3 import Fmi3Slave as base
    defined = [c for _, c in inspect.getmembers(module, inspect.isclass)
               if c.__module__ == module.__name__ and issubclass(c, base)]
    leaves = [c for c in defined if not any(o is not c and issubclass(o, c) for o in defined)]
    if len(leaves) != 1:
        raise TypeError(f"module {module.__name__} must define exactly one {base.__name__} "
                        f"subclass, found {[c.__name__ for c in leaves]}")
    return leaves[0]


def step(slave: Any, current_time: float, step_size: float) -> tuple[int, bool]:
    """Run one step: (FMI status, terminate requested). ``do_step`` returns a bool (pythonfmu:
    False means the step was not completed, Discard) or a result with ``status`` (pythonfmu3)."""
    result = slave.do_step(current_time, step_size)
    status = getattr(result, "status", None)
    if status is None:
        return (0 if result else 2), False
    return int(status), bool(getattr(result, "terminateSimulation", False))


def drain_log(slave: Any) -> list[tuple[int, str, str]]:
    """The slave's queued log messages as (status, category, message); the queue is emptied."""
    queue = slave.log_queue
    out = [(int(m.status), m.category or "logAll", str(m.msg)) for m in queue]
    del queue[:]
    return out


def describe_error(exc: BaseException) -> str:
    """One line for the FMI logger: the exception's type and message."""
    text = str(exc).strip()
    return f"{type(exc).__name__}: {text}" if text else type(exc).__name__
