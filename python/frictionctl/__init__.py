"""frictionctl: mechanical systems with friction under integral high-order sliding-mode control.

The numerical core is C++ (``frictionctl._core``); this package gives it a numpy interface.
"""

from . import _core
from ._core import __version__, sundials_version

# Every public name of the compiled module (friction models, plants, controllers, ...).
__all__ = ["__version__", "sundials_version"]
for _name in dir(_core):
    if not _name.startswith("_") and _name not in __all__:
        globals()[_name] = getattr(_core, _name)
        __all__.append(_name)
del _name

from .scenarios import SolverError, describe, run, scenarios, simulate  # noqa: E402
from .trace import Trace, read_trace  # noqa: E402
from .loop import Chirp, Constant, Loop, Ramp, Schedule, Signal, SignalSum, Sines, Step, Table, parts  # noqa: E402
from .sweep import sweep, sweep_rows  # noqa: E402

from .integrate import IntegrationResult, integrate  # noqa: E402  (wraps _core.integrate)
from .plot import plot_friction, plot_sweep, plot_trace  # noqa: E402

plot = plot_trace

__all__ += [n for n in ("SolverError", "Trace", "describe", "read_trace", "run", "scenarios", "simulate", "plot",
                        "plot_trace", "plot_friction", "plot_sweep", "integrate", "IntegrationResult", "Loop", "Schedule", "Signal",
                        "SignalSum", "Sines", "Constant", "Step", "Ramp", "Chirp", "Table", "parts", "sweep", "sweep_rows")
            if n not in __all__]

from . import experiments  # noqa: E402
from .identify import FrictionFit, IdentificationError, UnidentifiableError, identify  # noqa: E402

__all__ += [n for n in ("identify", "FrictionFit", "IdentificationError", "UnidentifiableError", "experiments")
            if n not in __all__]
