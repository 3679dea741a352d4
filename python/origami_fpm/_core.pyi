"""Type stubs of the Rust extension module (see crates/origami-fpm-py/src/lib.rs)."""

from typing import Any, Callable, Dict, List, Optional

__version__: str

def default_scene() -> str: ...
def normalize_scene(json: str) -> str: ...
def load_scene(path: str) -> str: ...
def check(json: str) -> str: ...
def run(
    json: str,
    frame_interval: Optional[float] = None,
    progress: Optional[Callable[[float, float], Any]] = None,
) -> Dict[str, Any]: ...
def sweep(
    jsons: List[str],
    threads: int = 0,
    progress: Optional[Callable[[int, int], Any]] = None,
) -> List[str]: ...
