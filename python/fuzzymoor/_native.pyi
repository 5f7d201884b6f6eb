"""Type stubs of the compiled core ``fuzzymoor._native`` (re-exported by ``fuzzymoor``)."""

import os
from typing import Any, Dict, List, Literal, Tuple, Union, overload

import numpy as np
import numpy.typing as npt

ENGINE_VERSION: str
"""Version of the fuzzymoor engine crate this module was built from."""

SOURCE_TREE: str
"""The fuzzymoor source tree this module was built from (where ``target/`` holds the
``aqwa-harness`` and ``fis`` programs of a source build)."""

class FisError(ValueError):
    """A malformed or unsupported ``.fis`` model. The message starts with ``FILE:LINE:``
    (``FILE:`` alone when no single line is at fault), then the cause."""

class FisWarning(UserWarning):
    """An evaluation MATLAB would warn about: an input outside its range (used unclipped), no
    rule fired, or an empty Mamdani output set."""

class Fis:
    """A validated MATLAB ``.fis`` fuzzy inference system (type-1 Mamdani or Sugeno),
    evaluated exactly as MATLAB's ``evalfis`` and the ``fis eval`` command line.
    Immutable, picklable, thread-safe."""

    @staticmethod
    def read(path: Union[str, "os.PathLike[str]"]) -> "Fis":
        """Reads and validates a ``.fis`` file; raises :class:`FisError`."""
    @staticmethod
    def from_string(text: str, origin: str = "<string>") -> "Fis":
        """Parses ``.fis`` text; ``origin`` names it in error messages. Raises
        :class:`FisError`."""
    @property
    def name(self) -> str:
        """The ``Name`` of the system."""
    @property
    def type(self) -> Literal["mamdani", "sugeno"]:
        """The inference type."""
    @property
    def inputs(self) -> List[str]:
        """Input names in file order (the columns of ``eval``'s ``x``)."""
    @property
    def outputs(self) -> List[str]:
        """Output names in file order (the columns of ``eval``'s result)."""
    @property
    def input_ranges(self) -> List[Tuple[float, float]]:
        """``(lo, hi)`` of every input, in its unit."""
    @property
    def output_ranges(self) -> List[Tuple[float, float]]:
        """``(lo, hi)`` of every output, in its unit."""
    @property
    def num_rules(self) -> int:
        """Number of rules (columns of the ``trace=True`` strengths)."""
    @property
    def load_notes(self) -> List[str]:
        """The reader's notes and warnings, ``FILE:LINE: level: message``."""
    @overload
    def eval(
        self, x: npt.ArrayLike, points: int = 101, trace: Literal[False] = False
    ) -> npt.NDArray[np.float64]: ...
    @overload
    def eval(
        self, x: npt.ArrayLike, points: int = 101, *, trace: Literal[True]
    ) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
    def eval(self, x: npt.ArrayLike, points: int = 101, trace: bool = False) -> Any:
        """Evaluates ``x`` of shape ``(n, n_inputs)`` (or ``(n_inputs,)``) to float64 outputs
        of shape ``(n, n_outputs)`` (or ``(n_outputs,)``), bit-identical to ``fis eval``.
        With ``trace=True`` returns ``(y, w)``, ``w`` the rule firing strengths (weights
        included) of shape ``(n, num_rules)``. Raises ``ValueError`` naming the expected shape
        for a wrong shape or a non-numeric array; emits one :class:`FisWarning` per call with
        diagnostics. Releases the GIL while evaluating."""
    def diagnostics(self, x: npt.ArrayLike, points: int = 101) -> Dict[str, int]:
        """Counts over the rows of ``x``: ``rows``, ``inputs_out_of_range``,
        ``no_rule_fired``, ``empty_outputs``."""
    def to_fis(self) -> str:
        """The model in MATLAB ``writefis`` layout; ``Fis.from_string`` round-trips it
        exactly."""
    def summary(self) -> str:
        """What ``fis check`` prints: type, methods, variables, MFs, rule count."""
    def plot(
        self,
        out_dir: Union[str, "os.PathLike[str]"],
        inputs: Union[Tuple[int, int], None] = None,
        points: Union[int, None] = None,
        stem: Union[str, None] = None,
    ) -> List[str]:
        """Writes the SVG pictures ``fis plot`` writes into ``out_dir``; returns their
        paths."""
    def __eq__(self, other: object) -> bool: ...
    def __reduce__(self) -> Tuple[Any, Tuple[str, str]]: ...
