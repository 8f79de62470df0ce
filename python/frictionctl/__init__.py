"""frictionctl: mechanical systems with friction under integral high-order sliding-mode control.

The numerical core is C++ (``frictionctl._core``); this package gives it a numpy interface.
"""

from ._core import Stribeck, __version__, sundials_version

__all__ = ["Stribeck", "__version__", "sundials_version"]
