"""Plotters and PNG files: off-screen where there is no display, written atomically."""

from __future__ import annotations

import functools
import io
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

from romkit.io.atomic import atomic_write

__all__ = [
    "DEFAULT_WINDOW",
    "has_display",
    "new_plotter",
    "opengl_available",
    "png_bytes",
    "save_png",
    "use_offscreen_window",
]

#: Default window size (width, height) in pixels.
DEFAULT_WINDOW = (800, 600)

_PROBE = (
    "import pyvista as pv\n"
    "p = pv.Plotter(off_screen=True, window_size=(32, 24))\n"
    "p.add_mesh(pv.Sphere(), color='red')\n"
    "img = p.screenshot(None, return_img=True)\n"
    "p.close()\n"
    "assert img.shape[:2] == (24, 32) and img.std() > 0\n"
)


def has_display() -> bool:
    """Whether an interactive window can open (a display on Linux; always on macOS/Windows)."""
    if sys.platform.startswith(("win", "darwin")):
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


#: The VTK render window class without a display: EGL (headless OpenGL). VTK would
#: otherwise try X first and print "bad X server connection" before falling back.
OFFSCREEN_WINDOW = "vtkEGLRenderWindow"


def use_offscreen_window() -> None:
    """Without a display, make VTK render through EGL instead of trying X first.

    Sets ``VTK_DEFAULT_OPENGL_WINDOW`` (read when a render window is made) unless the
    user set it; does nothing where a display is present.
    """
    if not has_display():
        os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", OFFSCREEN_WINDOW)


@functools.lru_cache(maxsize=1)
def opengl_available() -> tuple[bool, str]:
    """Whether a tiny off-screen pyvista render works, probed in a subprocess.

    Returns
    -------
    ok : bool
    detail : str
        The probe's error output when it failed (why), else ``""``.
    """
    use_offscreen_window()
    try:
        res = subprocess.run(
            [sys.executable, "-c", _PROBE], capture_output=True, text=True, timeout=120, check=False
        )
    except (OSError, subprocess.TimeoutExpired) as exc:
        return False, f"off-screen render probe failed to run: {exc}"
    if res.returncode != 0:
        tail = (res.stderr or res.stdout).strip().splitlines()[-3:]
        return False, "off-screen render failed: " + " | ".join(tail)
    return True, ""


def new_plotter(plotter=None, window_size=DEFAULT_WINDOW, off_screen: bool | None = None):
    """`plotter` itself, or a new `pyvista.Plotter`.

    Parameters
    ----------
    plotter : pyvista.Plotter, optional
        Returned unchanged when given (to compose pictures).
    window_size : (int, int)
        Width and height in pixels of a new plotter.
    off_screen : bool, optional
        Default: off-screen unless a display is present (`has_display`).
    """
    if plotter is not None:
        return plotter
    import pyvista as pv

    if off_screen is None:
        off_screen = not has_display()
    if not has_display():
        use_offscreen_window()
    p = pv.Plotter(off_screen=off_screen, window_size=list(window_size))
    p.background_color = pv.Color("white")
    return p


def png_bytes(image: np.ndarray) -> bytes:
    """PNG encoding of an RGB(A) image array (uint8, shape (h, w, 3 or 4))."""
    img = np.ascontiguousarray(image)
    buf = io.BytesIO()
    try:
        from PIL import Image
    except ImportError:  # pragma: no cover - PIL ships with matplotlib
        import matplotlib.image as mpimg

        mpimg.imsave(buf, img, format="png")
    else:
        Image.fromarray(img).save(buf, format="png")
    return buf.getvalue()


def save_png(plotter, path, window_size=None, *, overwrite: bool = True) -> Path:
    """Render `plotter` and write it to `path` as a PNG, atomically.

    Parameters
    ----------
    plotter : pyvista.Plotter
        Stays usable (not closed).
    path : str or path-like
        The PNG file; its folder must exist.
    window_size : (int, int), optional
        Width and height in pixels; default the plotter's.
    overwrite : bool, default True
        Whether an existing file may be replaced (`FileExistsError` if not).

    Returns
    -------
    Path
        `path`.
    """
    if window_size is not None:
        plotter.window_size = list(window_size)
    img = plotter.screenshot(None, return_img=True)
    data = png_bytes(img)
    path = Path(path)
    with atomic_write(path, "wb", overwrite=overwrite) as fh:
        fh.write(data)
    return path
