"""Progress bars (tqdm) for run and sweep: on by default in an interactive terminal."""

from __future__ import annotations

import sys
from typing import Any, Callable, Optional, Tuple, Union

ProgressArg = Union[None, bool, Callable[[float, float], Any]]


def _interactive() -> bool:
    try:
        return sys.stderr.isatty()
    except (AttributeError, ValueError):
        return False


def make_bar(progress: ProgressArg, total: float, unit: str) -> Tuple[Optional[Any], Optional[Callable[[float, float], Any]]]:
    """A tqdm bar (or None) and the callback ``f(done, total)`` the core calls every 20 ms."""
    if callable(progress) and not isinstance(progress, bool):
        return None, progress
    wanted = _interactive() if progress is None else bool(progress)
    if not wanted:
        return None, None
    try:
        from tqdm.auto import tqdm
    except ImportError:
        if progress:
            raise ImportError("progress=True needs tqdm: pip install 'origami-fpm[progress]'") from None
        return None, None
    bar = tqdm(total=total, unit=unit, bar_format="{l_bar}{bar}| {n:.3g}/{total:.3g} {unit} [{elapsed}<{remaining}]")

    def update(done: float, _total: float) -> None:
        bar.n = min(done, total)
        bar.refresh()

    return bar, update
