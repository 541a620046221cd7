"""Safe output files: only regular files are replaced, each atomically, sets all or nothing.

Every file romkit writes goes through this module:

- `atomic_write` writes one file: a temporary file in the target's folder, then a
  rename. The target must be absent or a regular file; a symbolic link, directory,
  FIFO, socket or device is refused with `OutputPathError` and left untouched (a
  rename would replace the link or the device node itself, and writing through it
  could reach anything). With ``overwrite=False`` an existing file is kept
  (`FileExistsError`), also against a file that appears while writing.
- `FileSet` writes several files that belong together (a grasp run's result.json,
  result.bvh and pictures): every file is written in a temporary folder beside its
  target, then all are renamed into place, and files of the set that this run does not
  produce are removed. If anything fails or is interrupted (Ctrl-C) before the end,
  the previous files are put back: a reader finds the old set or the new one. Only a
  hard kill (SIGKILL, power loss) in the few system calls of the rename phase can leave
  a mix; the previous files are then in the ``.romkit-*.tmp`` folder beside them.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import signal
import stat
import tempfile
import threading
from collections.abc import Callable, Iterable, Iterator
from pathlib import Path
from typing import IO

__all__ = ["FileSet", "OutputPathError", "atomic_write", "check_output_path", "write_text"]


class OutputPathError(OSError):
    """An output path names something other than a regular file (or a new path)."""


def _kind(mode: int) -> str:
    if stat.S_ISLNK(mode):
        return "a symbolic link"
    if stat.S_ISDIR(mode):
        return "a directory"
    if stat.S_ISFIFO(mode):
        return "a FIFO (named pipe)"
    if stat.S_ISSOCK(mode):
        return "a socket"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    return "not a regular file"


def check_output_path(path: str | os.PathLike, *, overwrite: bool = True) -> bool:
    """Check that `path` may be written; returns whether it exists.

    Parameters
    ----------
    path : str or path-like
    overwrite : bool
        Whether an existing regular file may be replaced.

    Raises
    ------
    OutputPathError
        If `path` is a symbolic link, a directory, a FIFO, a socket or a device.
    FileExistsError
        If `path` is a regular file and `overwrite` is False.

    Returns
    -------
    bool
        True if `path` is an existing regular file (to be replaced), False if it
        does not exist.
    """
    try:
        st = os.lstat(path)
    except FileNotFoundError:
        return False
    if not stat.S_ISREG(st.st_mode):
        raise OutputPathError(
            f"{os.fspath(path)}: expected a regular file or a new path to write, got "
            f"{_kind(st.st_mode)}; refusing to replace it"
        )
    if not overwrite:
        raise FileExistsError(f"{os.fspath(path)}: exists; refusing to overwrite it")
    return True


@contextlib.contextmanager
def atomic_write(
    path: str | os.PathLike, mode: str = "w", *, overwrite: bool = True, **kwargs
) -> Iterator[IO]:
    """Open a temporary file that replaces `path` only when the block succeeds.

    Parameters
    ----------
    path : str or path-like
        The final file: absent or a regular file. Its folder must exist.
    mode : {"w", "wb"}
        Text or binary.
    overwrite : bool
        Whether an existing file may be replaced (default True).
    **kwargs
        Passed to `open` (for example ``encoding`` or ``newline``).

    Raises
    ------
    OutputPathError
        If `path` is a symbolic link, a directory, a FIFO, a socket or a device
        (checked before and again just before the rename).
    FileExistsError
        If `path` exists and `overwrite` is False.

    Yields
    ------
    file object
        The open temporary file, to write the new contents to.

    Notes
    -----
    If the block raises, the temporary file is removed and `path` is untouched.
    The new file keeps the permissions of the file it replaces, or gets the
    usual ``0o666`` less the umask.
    """
    if mode not in ("w", "wb"):
        raise ValueError(f"Expected mode 'w' or 'wb', got {mode!r}")
    target = Path(path)
    check_output_path(target, overwrite=overwrite)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    try:
        if "b" not in mode:
            kwargs.setdefault("encoding", "utf-8")
        with os.fdopen(fd, mode, **kwargs) as fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        exists = check_output_path(target, overwrite=overwrite)
        os.chmod(tmp, _mode_for(target) if exists else _new_file_mode())
        if overwrite:
            os.replace(tmp, target)
        else:
            _rename_no_clobber(tmp, target)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def write_text(path: str | os.PathLike, text: str, *, overwrite: bool = True) -> None:
    """Write `text` (UTF-8, ``\\n`` line ends) to `path` with `atomic_write`.

    Parameters
    ----------
    path : str or path-like
    text : str
    overwrite : bool
        Whether an existing file may be replaced (default True).

    Raises
    ------
    OutputPathError
        If `path` is a symbolic link, a directory, a FIFO, a socket or a device.
    FileExistsError
        If `path` exists and `overwrite` is False.
    """
    with atomic_write(path, "w", overwrite=overwrite, newline="\n") as fh:
        fh.write(text)


def _rename_no_clobber(tmp: str, target: Path) -> None:
    """Rename `tmp` to `target` unless `target` exists (atomically where links work)."""
    try:
        os.link(tmp, target)
    except FileExistsError:
        raise FileExistsError(f"{target}: exists; refusing to overwrite it") from None
    except OSError:  # no hard links on this file system: check, then rename
        check_output_path(target, overwrite=False)
        os.replace(tmp, target)
    else:
        os.unlink(tmp)


def _mode_for(target: Path) -> int:
    try:
        return target.stat().st_mode & 0o7777
    except FileNotFoundError:
        return _new_file_mode()


def _new_file_mode() -> int:
    umask = os.umask(0)
    os.umask(umask)
    return 0o666 & ~umask


@contextlib.contextmanager
def _sigint_deferred() -> Iterator[None]:
    """Hold Ctrl-C (SIGINT) until the block ends, then raise it (main thread only)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    caught: list = []
    old = signal.signal(signal.SIGINT, lambda *a: caught.append(a))
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old)
    if caught and callable(old):
        old(*caught[0])


class FileSet:
    """Files written together: all of them, with stale ones removed, or none.

    Parameters
    ----------
    paths : iterable of path-like
        Every file of the set. Those this run does not write (`write` is not called
        for them) are removed when the set is committed: a previous run's file there
        is stale.
    overwrite : bool
        Whether existing files may be replaced or removed (default True).

    Examples
    --------
    >>> with FileSet(["out/result.json", "out/result.bvh"]) as files:  # doctest: +SKIP
    ...     files.write("out/result.json", lambda p: p.write_text("{}"))

    Notes
    -----
    Every path is checked first (`check_output_path`): a symbolic link, directory,
    FIFO or device in the set refuses the whole set before anything is written. Each
    file is written by its writer to a fresh path in a temporary folder
    ``.romkit-*.tmp`` beside its target. When the block ends without an error, the
    previous files are moved into that folder, the new ones renamed into place (with
    Ctrl-C held back meanwhile), and the folder removed. An error or an interrupt
    inside the block, or an error while renaming, leaves the previous files as they
    were.
    """

    def __init__(self, paths: Iterable[str | os.PathLike], *, overwrite: bool = True):
        self.paths = list(dict.fromkeys(Path(p).absolute() for p in paths))
        self.overwrite = overwrite
        self._stage: dict[Path, Path] = {}  # parent folder -> its temporary folder
        self._written: dict[Path, Path] = {}  # target -> staged file

    def __enter__(self) -> FileSet:
        for p in self.paths:
            check_output_path(p, overwrite=self.overwrite)
        return self

    def _staged(self, target: Path) -> Path:
        parent = target.parent
        if parent not in self._stage:
            self._stage[parent] = Path(tempfile.mkdtemp(prefix=".romkit-", suffix=".tmp",
                                                        dir=parent))  # fmt: skip
        return self._stage[parent] / target.name

    def write(self, path: str | os.PathLike, writer: Callable[[Path], object]) -> Path:
        """Have `writer(staged_path)` write the file of the set at `path`; returns `path`.

        Parameters
        ----------
        path : str or path-like
            One of the set's paths.
        writer : callable
            ``writer(staged_path)`` writes the file at the `pathlib.Path` it is given
            (in the set's temporary folder); its return value is ignored.

        Returns
        -------
        Path
            `path`, as given (not made absolute).

        Raises
        ------
        ValueError
            If `path` is not in the set or was already written.
        OSError
            If `writer` left no file.
        """
        target = Path(path).absolute()
        if target not in self.paths:
            raise ValueError(f"Expected a path of the set {[str(p) for p in self.paths]}, "
                             f"got {str(target)!r}")  # fmt: skip
        if target in self._written:
            raise ValueError(f"{target}: written twice in one set")
        staged = self._staged(target)
        writer(staged)
        if not staged.is_file():
            raise OSError(f"{target}: the writer left no file")
        self._written[target] = staged
        return Path(path)

    def __exit__(self, exc_type, exc, tb) -> None:
        try:
            if exc_type is None:
                with _sigint_deferred():
                    self._commit()
        finally:
            for d in self._stage.values():
                shutil.rmtree(d, ignore_errors=True)

    def _commit(self) -> None:
        for p in self.paths:  # again: something may have appeared meanwhile
            check_output_path(p, overwrite=self.overwrite)
        moved: list[tuple[Path, Path]] = []  # (from, to), to undo in reverse
        try:
            for p in self.paths:
                if os.path.lexists(p):
                    aside = self._staged(p).with_name(f".old.{p.name}")
                    os.replace(p, aside)
                    moved.append((p, aside))
            for p, staged in self._written.items():
                if self.overwrite:
                    os.replace(staged, p)
                else:  # a file that appeared since the check is kept
                    _rename_no_clobber(str(staged), p)
                moved.append((staged, p))
        except BaseException:
            for src, dst in reversed(moved):
                with contextlib.suppress(OSError):
                    os.replace(dst, src)
            raise
