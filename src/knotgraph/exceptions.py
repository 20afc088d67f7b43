"""The one exception hierarchy of knotgraph.

Every error the library raises on purpose derives from :class:`KnotGraphError` and also from the
builtin it refines, so ``except ValueError`` keeps working for callers who do not know knotgraph.

Examples
--------
>>> from knotgraph import from_pass_sequences
>>> from knotgraph.exceptions import InvalidConfigurationError
>>> try:
...     from_pass_sequences({"a": [("x", 0)]})
... except InvalidConfigurationError as err:
...     print(err.rule)
crossing-has-two-passes
"""

from __future__ import annotations

__all__ = [
    "AmbiguousHalfEdgeError",
    "DesignError",
    "GeometryError",
    "IllegalMoveError",
    "InputTypeError",
    "InvalidArgumentError",
    "InvalidConfigurationError",
    "KnotGraphError",
    "MissingDependencyError",
    "NoPlanarMapError",
    "NotPlanarError",
    "ReadOnlyError",
    "UnknownReferenceError",
]


class KnotGraphError(Exception):
    """Base class of every error raised by knotgraph."""


class InvalidConfigurationError(KnotGraphError, ValueError):
    """A configuration breaks a rule of the diagram model.

    Parameters
    ----------
    message : str
        What is wrong, naming the cable / crossing / pass.
    rule : str
        A short stable identifier of the rule broken (for example ``"strict-stack"``), so that
        callers and tests can tell rules apart without parsing the message.
    """

    def __init__(self, message: str, *, rule: str) -> None:
        super().__init__(f"{message} [rule: {rule}]")
        self.rule = rule


class InputTypeError(InvalidConfigurationError, TypeError):
    """An argument of the wrong type or shape, such as a number where a list of passes belongs.

    It is an :class:`InvalidConfigurationError` (rule ``"input-type"``) and a ``TypeError``.
    """

    def __init__(self, message: str, *, rule: str = "input-type") -> None:
        super().__init__(message, rule=rule)


class GeometryError(InvalidConfigurationError):
    """Geometry that cannot be turned into a diagram (NaN, degenerate overlaps, equal heights)."""


class NotPlanarError(InvalidConfigurationError):
    """A planar map (rotation system) that is inconsistent with the passes it describes."""


class UnknownReferenceError(KnotGraphError, KeyError):
    """A cable, crossing, endpoint or pass that the configuration does not have."""

    def __str__(self) -> str:  # KeyError quotes its argument; keep the message readable.
        return str(self.args[0]) if self.args else ""


class AmbiguousHalfEdgeError(KnotGraphError, ValueError):
    """A reference that matches two half-edges, such as a self-loop's vertex without its end."""


class IllegalMoveError(KnotGraphError, ValueError):
    """A move that cannot be applied to the configuration it was given."""


class NoPlanarMapError(KnotGraphError, ValueError):
    """The closure needs the planar map (the rotation at each crossing), which is unknown."""


class ReadOnlyError(KnotGraphError, TypeError):
    """An attempt to change a value knotgraph hands out read-only, such as a configuration's
    mappings; build a new value instead."""


class DesignError(KnotGraphError, ValueError):
    """A catalogue knot's design that cannot be laid out as asked.

    A designed cable longer than the cable, an end too short to reach its crossing, a weave
    that does not cross the other cables as designed (for instance with a large `jitter`), or
    crossings that cannot be made to alternate.
    """


class InvalidArgumentError(KnotGraphError, ValueError):
    """An argument outside its documented range or set of choices, other than a configuration.

    Such as a catalogue variant that does not exist, a column count of zero, or one axes too
    few for the panels of a drawing; the message names the argument and what it may be.

    Examples
    --------
    >>> from knotgraph import disentangle, from_pass_sequences
    >>> from knotgraph.draw import draw_trace
    >>> from knotgraph.exceptions import InvalidArgumentError
    >>> try:
    ...     draw_trace(disentangle(from_pass_sequences({"a": []})), ncols=0)
    ... except InvalidArgumentError as err:
    ...     print(err)
    ncols must be at least 1, got 0
    """


class MissingDependencyError(KnotGraphError, ImportError):
    """An optional part of knotgraph was used without its extra installed."""

    def __init__(self, feature: str, extra: str, package: str) -> None:
        super().__init__(
            f"{feature} needs the optional package {package!r}; "
            f"install it with: pip install 'knotgraph[{extra}]'"
        )
        self.extra = extra


class SizeLimitError(KnotGraphError, ValueError):
    """An input larger than the documented limit of a computation that grows too fast with it.

    Raised before the work starts (or, for a search, after at most its documented budget of
    steps), never after running out of time or memory.

    Parameters
    ----------
    message : str
        What was too large, its size and the limit.
    limit : int
        The limit that was exceeded.
    size : int
        The size found (crossings, steps, ...), as counted by that limit.

    Examples
    --------
    >>> from knotgraph import jones_polynomial
    >>> from knotgraph.exceptions import SizeLimitError
    >>> try:
    ...     jones_polynomial([(1, 5, 2, 4), (3, 1, 4, 6), (5, 3, 6, 2)], max_width=2)
    ... except SizeLimitError as err:
    ...     print(err.size, err.limit)
    4 2
    """

    def __init__(self, message: str, *, limit: int, size: int) -> None:
        super().__init__(message)
        self.limit = limit
        self.size = size


__all__ += ["SizeLimitError"]


class CheckpointError(KnotGraphError, ValueError):
    """A model checkpoint that cannot be loaded safely.

    Raised for a file that is not weights-only (its pickle would import or call something: run
    code), that is corrupt or cut short, or that lacks what a knotgraph checkpoint holds.
    """


class InvalidActionError(KnotGraphError, ValueError):
    """An action, an argument of an action builder (:mod:`knotgraph.actions`) or an episode
    argument that the robot cannot run.

    A non-finite number, a jaw angle outside (-pi/2, pi/2], empty bounds, a pull with no
    direction, a target outside the arms' reach, an unknown cable or arm, or an argument out of
    its documented range; the message names which and where.
    """


class ResultsFileError(KnotGraphError, ValueError):
    """A simulator results file (``episodes.jsonl``) with a line that is not an episode record;
    the message names the file and the line."""


class SimulationError(KnotGraphError, RuntimeError):
    """The simulator could not produce what was asked (a demo episode that recorded nothing)."""


class PrivilegedAccessError(KnotGraphError, PermissionError):
    """A pixels-only policy asked for the simulator's ground truth (an observation's scene).

    In a pixels-only episode (:class:`knotgraph_sim.Episode` with ``pixels_only=True``) a
    policy sees the camera images, the robot's own state and the planner state; reading
    :attr:`knotgraph_sim.Observation.scene` raises this, and the episode ends with ``"policy"``.
    """


__all__ += [
    "CheckpointError",
    "InvalidActionError",
    "PrivilegedAccessError",
    "ResultsFileError",
    "SimulationError",
]


class InvalidCodeError(KnotGraphError, ValueError):
    """A knot code (closed PD, Gauss or DT code, a table name) that describes no diagram.

    Parameters
    ----------
    message : str
        What is wrong, naming the crossing, edge or component.
    rule : str
        A short stable identifier of the check that failed (for example ``"pd-edge-twice"``).
    """

    def __init__(self, message: str, *, rule: str) -> None:
        super().__init__(f"{message} [rule: {rule}]")
        self.rule = rule


__all__ += ["InvalidCodeError"]
