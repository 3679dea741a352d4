"""Headless Chromium for the HTML view (python/tests/test_view.py, tools/view_check.py).

Drives the Debian `chromium` through its `chromedriver` (both from tools/install-chromium.sh)
with Selenium, offline: the driver path is given, so Selenium downloads nothing. WebGL is drawn
in software (SwiftShader through ANGLE). A page of origami_fpm.view sets
`window.origamiView.ready` after its first draw, `origamiView.frame` and `.time` after each and
`origamiView.mode` once a colouring is drawn.
"""

from __future__ import annotations

import io
import json
import os
import shutil
import time
from typing import Any, Dict, List, Optional

CHROMIUM_FLAGS = [
    "--headless=new",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--no-sandbox",  # CI runs as root, where Chromium's sandbox refuses to start
    "--disable-dev-shm-usage",
    "--window-size=1280,900",
    "--hide-scrollbars",
]
# What the view's page shows in the 3D view's place when the browser gives it no WebGL context.
WEBGL_FALLBACK = "WebGL is not available"


def chromium_paths() -> Optional[Dict[str, str]]:
    """``{"chromium": ..., "chromedriver": ...}`` when both are installed, else None
    (``CHROMIUM`` and ``CHROMEDRIVER`` override the search of PATH)."""
    browser = os.environ.get("CHROMIUM") or shutil.which("chromium") or shutil.which("chromium-browser")
    driver = os.environ.get("CHROMEDRIVER") or shutil.which("chromedriver")
    if browser is None or driver is None:
        return None
    return {"chromium": browser, "chromedriver": driver}


# Console text that flags a WebGL problem at any level: Chromium logs a GL error of the page's
# draw calls ("[.WebGL-...]GL_INVALID_OPERATION: ...") or a lost context as a warning, not as
# SEVERE, and the picture may still look right.
GL_TROUBLE = ("webgl", "gl_invalid")


class Browser:
    """One headless Chromium; :meth:`open` loads a page, :meth:`errors` returns what its
    console logged at level SEVERE (uncaught exceptions, console.error) and any message about
    WebGL or a GL_INVALID call."""

    def __init__(self) -> None:
        from selenium import webdriver
        from selenium.webdriver.chrome.service import Service

        paths = chromium_paths()
        if paths is None:
            raise RuntimeError("chromium and chromedriver are not installed: run tools/install-chromium.sh")
        options = webdriver.ChromeOptions()
        options.binary_location = paths["chromium"]
        for flag in CHROMIUM_FLAGS:
            options.add_argument(flag)
        options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
        self.driver: Any = webdriver.Chrome(options=options, service=Service(paths["chromedriver"]))
        self.driver.set_script_timeout(60)
        # The first page of a new browser pays for starting its renderer and GPU process (the
        # first WebGL context); an empty page that makes one keeps that out of a page's own
        # open time, as in a browser that is already running.
        self.driver.get("about:blank")
        self.driver.execute_script("document.createElement('canvas').getContext('webgl')")

    def open(self, path: "os.PathLike[str] | str", timeout: float = 60.0) -> float:
        """Loads the view at ``path`` and waits for its first draw; returns the page's open
        time, s: from the start of navigation to the end of the first draw (the page's own
        clock, ``origamiView.readyMs``)."""
        self.driver.get_log("browser")  # drop what earlier pages logged
        self.driver.get("file://" + os.path.abspath(os.fspath(path)))
        self.wait("return !!(window.origamiView && window.origamiView.ready)", timeout)
        return float(self.driver.execute_script("return window.origamiView.readyMs")) / 1e3

    def wait(self, script: str, timeout: float = 60.0) -> None:
        """Polls ``script`` (JavaScript returning a boolean) until it is true; raises
        TimeoutError, with the console's errors, if it is not within ``timeout`` s."""
        end = time.monotonic() + timeout
        while not self.driver.execute_script(script):
            if time.monotonic() > end:
                raise TimeoutError(f"the page did not get to `{script}` within {timeout} s; console: {self.errors()}")
            time.sleep(0.05)

    def show(self, frame: int, timeout: float = 60.0) -> None:
        """Shows ``frame`` (as the scrub bar does) and waits until it is drawn."""
        self.driver.execute_script("window.origamiView.show(arguments[0])", frame)
        self.wait(f"return window.origamiView.frame === {int(frame)}", timeout)
        self._composited()

    def colour_by(self, mode: str, timeout: float = 60.0) -> None:
        """Picks the colouring ``mode`` (one of the page's menu, as a user does) and waits until
        it is drawn."""
        self.driver.execute_script(
            "const s = document.getElementById('colour'); s.value = arguments[0]; s.dispatchEvent(new Event('change'))", mode
        )
        self.wait(f"return window.origamiView.mode === {json.dumps(mode)}", timeout)
        self._composited()

    def _composited(self) -> None:
        # Two animation frames: the page's WebGL draw is composited before a screenshot.
        self.driver.execute_async_script("requestAnimationFrame(() => requestAnimationFrame(arguments[0]))")

    def screenshot(self, element_id: str) -> Any:
        """The element ``element_id`` as an RGB image (PIL)."""
        from PIL import Image

        png = self.driver.find_element("id", element_id).screenshot_as_png
        return Image.open(io.BytesIO(png)).convert("RGB")

    def page_screenshot(self, path: "os.PathLike[str] | str") -> None:
        """The whole window as a PNG at ``path``."""
        self.driver.save_screenshot(os.fspath(path))

    def script(self, code: str, *args: Any) -> Any:
        """The value of JavaScript ``code`` (a function body) in the page."""
        return self.driver.execute_script(code, *args)

    def errors(self) -> List[str]:
        """The console messages since the page was opened (or last asked) of level SEVERE or,
        at any level, whose text mentions WebGL or GL_INVALID (case aside), each as
        ``"LEVEL: message"``."""
        return [
            f"{e.get('level')}: {e['message']}"
            for e in self.driver.get_log("browser")
            if e.get("level") == "SEVERE" or any(word in e["message"].lower() for word in GL_TROUBLE)
        ]

    def close(self) -> None:
        """Ends the browser and its driver."""
        self.driver.quit()


def coloured_fraction(image: Any, min_chroma: int = 40) -> float:
    """The fraction of pixels whose largest and smallest RGB channels differ by at least
    ``min_chroma``: the panels' colours, not the white, grey and black of the axes."""
    import numpy as np

    a = np.asarray(image, dtype=np.int16)
    chroma = a.max(axis=2) - a.min(axis=2)
    return float((chroma >= min_chroma).mean())


def changed_fraction(a: Any, b: Any, threshold: int = 24) -> float:
    """The fraction of pixels that differ by more than ``threshold`` in some channel."""
    import numpy as np

    x, y = np.asarray(a, dtype=np.int16), np.asarray(b, dtype=np.int16)
    if x.shape != y.shape:
        return 1.0
    return float((np.abs(x - y).max(axis=2) > threshold).mean())
