"""The exceptions of origami_fpm: one base class, and one class per kind of failure. The Rust
core raises them (``crates/origami-fpm-py/src/errors.rs``)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Optional

if TYPE_CHECKING:
    from .runner import Result


class OrigamiError(Exception):
    """Base class of every error origami_fpm raises on purpose."""


class SceneError(OrigamiError, ValueError):
    """A scene value is unknown, of the wrong type, or out of its physical range.

    ``field`` is the dotted name of the offending key (e.g. ``"solver.damping"``).
    """

    def __init__(self, message: str, *, field: Optional[str] = None) -> None:
        super().__init__(message)
        self.field = field


class DesignError(OrigamiError, ValueError):
    """An inverse design's input is unknown, of the wrong type or out of range, or the design
    cannot be carried out with it (e.g. no forward solve of the program succeeded).

    ``field`` is the dotted name of the offending key, as a design file names it (e.g.
    ``"design.bounds_deg"``, ``"target.radius"``), or ``None`` when no single key is at fault.
    """

    def __init__(self, message: str, *, field: Optional[str] = None) -> None:
        super().__init__(message)
        self.field = field


class UnstableError(OrigamiError, RuntimeError):
    """The solver stopped a run before its numbers went non-finite or unphysical.

    The message is the core's: where, what was detected, and what to try. ``step``, ``time``
    (s), ``element`` (e.g. ``"bar 17"``) and ``suggested_dt`` (s) are the same as data;
    ``result`` holds the run up to its last good sample, when there is one.
    """

    def __init__(
        self,
        message: str,
        *,
        step: Optional[int] = None,
        time: Optional[float] = None,
        element: Optional[str] = None,
        suggested_dt: Optional[float] = None,
        result: Optional[Result] = None,
    ) -> None:
        super().__init__(message)
        self.step = step
        self.time = time
        self.element = element
        self.suggested_dt = suggested_dt
        self.result = result


class MissingExtraError(OrigamiError, ModuleNotFoundError):
    """A function needs an optional part of the package that is not installed.

    The message names the function, the extra and the command that installs it (from a clone
    of the repository): ``pip install '.[mcap]'``. ``extra`` is the extra's name in
    ``pyproject.toml``; ``name`` (as for any ``ModuleNotFoundError``) the package that is missing.
    """

    def __init__(self, message: str, *, extra: str, name: Optional[str] = None) -> None:
        super().__init__(message, name=name)
        self.extra = extra
