"""Progress bars (tqdm) for run, sweep and design: on by default in an interactive terminal."""

from __future__ import annotations

import sys
from typing import Any, Callable, Optional, Protocol, Tuple, Union

from ._extras import needs_extra
from .errors import MissingExtraError

Progress = Callable[[float, float], object]
"""A progress callback ``f(done, total)``: simulated seconds of a run, or finished cases."""

ProgressArg = Union[None, bool, Progress]

DesignProgress = Callable[[str, float, float], object]
"""A design's progress callback ``f(stage, done, total)``: ``("solve", n, rms_relative)`` after
the n-th forward solve, ``("verify", t, t_end)`` during the verifying unfolding (simulated s)."""

DesignProgressArg = Union[None, bool, DesignProgress]


class Bar(Protocol):
    """What is used of a tqdm bar."""

    n: float

    def refresh(self) -> object: ...

    def close(self) -> object: ...


def _interactive() -> bool:
    try:
        return sys.stderr.isatty()
    except (AttributeError, ValueError):
        return False


_FORMAT = "{l_bar}{bar}| {n:.3g}/{total:.3g} {unit} [{elapsed}<{remaining}]"


def _tqdm(progress: Union[None, bool]) -> Any:
    """tqdm's bar class if bars are wanted (``None``: in an interactive terminal) and tqdm is
    installed; a missing tqdm raises only when bars were asked for."""
    wanted = _interactive() if progress is None else progress
    if not wanted:
        return None
    try:
        with needs_extra("progress", "progress=True"):
            from tqdm.auto import tqdm
    except MissingExtraError:
        if progress:
            raise
        return None
    return tqdm


def make_bar(progress: ProgressArg, total: float, unit: str) -> Tuple[Optional[Bar], Optional[Progress]]:
    """A tqdm bar (or None) and the callback ``f(done, total)`` the core calls every 20 ms."""
    if callable(progress):
        return None, progress
    tqdm = _tqdm(progress)
    if tqdm is None:
        return None, None
    bar: Bar = tqdm(total=total, unit=unit, bar_format=_FORMAT)

    def update(done: float, _total: float) -> None:
        bar.n = min(done, total)
        bar.refresh()

    return bar, update


class DesignBars:
    """The bars of a design: one counting the forward solves of an optimisation round, with
    the current RMS, then one over the simulated time of its verifying unfolding."""

    def __init__(self, tqdm: Any, t_end: float) -> None:
        self._tqdm = tqdm
        self._t_end = t_end
        self._bar: Optional[Any] = None
        self._stage: Optional[str] = None

    def __call__(self, stage: str, done: float, total: float) -> None:
        if stage != self._stage:
            self.close()
            self._stage = stage
            if stage == "solve":
                self._bar = self._tqdm(desc="design", unit="solve", bar_format="{desc}: {n:.0f} forward solves, {postfix} [{elapsed}]")
            else:
                self._bar = self._tqdm(desc="verify", total=self._t_end, unit="s", bar_format=_FORMAT)
        bar = self._bar
        assert bar is not None
        if stage == "solve":
            bar.n = done
            bar.set_postfix_str(f"RMS {100 * total:.3f}% of the pattern radius", refresh=False)
        else:
            bar.n = min(done, self._t_end)
        bar.refresh()

    def close(self) -> None:
        """Closes the open bar."""
        if self._bar is not None:
            self._bar.close()
            self._bar = None


def make_design_bars(progress: DesignProgressArg, t_end: float) -> Tuple[Optional[DesignBars], Optional[DesignProgress]]:
    """The design's bars (or None) and the callback ``f(stage, done, total)`` the core calls."""
    if callable(progress):
        return None, progress
    tqdm = _tqdm(progress)
    if tqdm is None:
        return None, None
    bars = DesignBars(tqdm, t_end)
    return bars, bars
