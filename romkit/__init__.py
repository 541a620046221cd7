"""romkit: learn joint range of motion from motion capture, synthesise natural arm postures."""

from romkit import _moved

__version__ = "0.1.0"

__all__ = ["__version__"]

_moved.install()  # old homes of moved modules, deprecated (docs/architecture.md)
