"""fuzzymoor: the MATLAB-exact ``.fis`` fuzzy inference engine on NumPy arrays, and the
AQWA stand-in harness from Python.

* :class:`Fis` -- read, write, evaluate and plot a MATLAB ``.fis`` model
  (``Fis.read(path)``, ``Fis.from_string(text)``); ``eval`` returns exactly the numbers
  ``fis eval`` prints.
* :class:`FisError` -- a malformed or unsupported model (a ``ValueError``; the message starts
  with ``FILE:LINE:``).
* :class:`FisWarning` -- an evaluation MATLAB would warn about.
* :mod:`fuzzymoor.harness` -- ``run`` a case and ``study`` a grid of conditions and seeds with
  the ``aqwa-harness`` program, locally or on a Dask cluster; :class:`HarnessError`.

Example::

    import numpy as np, fuzzymoor
    fis = fuzzymoor.Fis.read("fis/active_mooring_5x5.fis")
    y = fis.eval(np.zeros((10, len(fis.inputs))))   # shape (10, len(fis.outputs))
"""

from ._native import ENGINE_VERSION, Fis, FisError, FisWarning
from . import harness
from .harness import HarnessError

__version__ = "0.1.0"

__all__ = [
    "ENGINE_VERSION",
    "Fis",
    "FisError",
    "FisWarning",
    "HarnessError",
    "harness",
    "__version__",
]
