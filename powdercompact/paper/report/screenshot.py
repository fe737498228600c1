"""report.html rendered by a headless browser to a PNG: Chromium inside Qt WebEngine (the
PyQt6-WebEngine wheels from PyPI bundle it; ``pip install -e '.[browser]'``, ``make
install-browser``), on Qt's offscreen platform, so no display and no system browser is needed.

The browser runs in a child process (``python -m powdercompact.paper.report.screenshot HTML
PNG``): a Qt application lives once per process, and a crash of the browser must not take the
caller with it.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path


class BrowserUnavailable(RuntimeError):
    """PyQt6-WebEngine is not installed (the ``browser`` extra)."""


def available() -> bool:
    try:
        # lazy: PyQt6-WebEngine is the optional 'browser' extra
        import PyQt6.QtWebEngineWidgets  # noqa: F401
    except ImportError:
        return False
    return True


def render_png(html_path, png_path, width: int = 1200, height: int = 0,
               timeout: float = 120.0) -> Path:
    """Load ``html_path`` from disk (no server) and save the rendered page as ``png_path``:
    ``width`` pixels wide and ``height`` high (0: the whole page, up to 16000 pixels)."""
    if not available():
        raise BrowserUnavailable("rendering report.html needs PyQt6-WebEngine: pip install "
                                 "-e '.[browser]' (make install-browser)")
    png = Path(png_path)
    env = {**os.environ, "QT_QPA_PLATFORM": "offscreen", "QTWEBENGINE_DISABLE_SANDBOX": "1",
           "QTWEBENGINE_CHROMIUM_FLAGS": "--no-sandbox --disable-gpu "
           "--disable-background-networking --disable-component-update --disable-sync"}
    done = subprocess.run([sys.executable, "-m", __name__, str(Path(html_path).resolve()),
                           str(png.resolve()), str(width), str(height)], env=env,
                          capture_output=True, text=True, timeout=timeout)
    if done.returncode != 0 or not png.is_file():
        raise RuntimeError(f"the browser did not render {html_path}: {done.stdout[-400:]}"
                           f"{done.stderr[-800:]}")
    return png


def _main(html: str, png: str, width: int, height: int) -> int:
    # lazy: PyQt6-WebEngine is the optional 'browser' extra
    from PyQt6.QtCore import QTimer, QUrl
    from PyQt6.QtWebEngineWidgets import QWebEngineView
    from PyQt6.QtWidgets import QApplication

    app = QApplication([sys.argv[0]])
    view = QWebEngineView()
    view.resize(width, height or 1000)
    status = {"code": 1}

    def grab():  # after a moment, for the images to be decoded and laid out
        status["code"] = 0 if view.grab().save(png, "PNG") else 1
        app.quit()

    def sized(page_height):
        if not height:
            view.resize(width, min(int(page_height or 1000), 16000))
        QTimer.singleShot(3000, grab)

    def loaded(ok: bool):
        if not ok:
            app.quit()
            return
        view.page().runJavaScript("document.documentElement.scrollHeight", sized)

    view.loadFinished.connect(loaded)
    view.load(QUrl.fromLocalFile(html))
    view.show()
    QTimer.singleShot(90_000, app.quit)
    app.exec()
    return status["code"]


if __name__ == "__main__":
    raise SystemExit(_main(sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])))
