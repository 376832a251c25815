"""Files written safely: atomically, never over what this run did not create, one writer
at a time.

Every file granchain writes goes through :func:`atomic_write`: a temporary file beside the
target is filled, flushed to disk and renamed (or, where nothing may be replaced, hard
linked) onto it, so a crash at any moment leaves the old complete file or the new one.
Temporaries are named ``.NAME.granchain-PID-RANDOM.tmp``; one left by a process killed
outright is removed by a later run only once that process is gone.
"""

from __future__ import annotations

import errno
import fcntl
import os
import re
import tempfile
from pathlib import Path

_TEMPORARY = re.compile(r"granchain-(\d+)-[A-Za-z0-9_]+\.tmp$")


def set_default_permissions(path: str | os.PathLike) -> None:
    """Give a file written through mkstemp (mode 0600) the permissions an ordinary new
    file gets: 0666 less the process's umask.

    Args:
        path: the file.
    """
    mask = os.umask(0)
    os.umask(mask)
    os.chmod(path, 0o666 & ~mask)


def atomic_write(path: str | os.PathLike, write, *, replace: bool = True) -> Path:
    """Write a file atomically: ``write(tmp)`` fills a temporary file in the same
    directory, which is flushed to disk, given ordinary permissions and moved onto
    ``path``. A failed write leaves no temporary behind.

    Args:
        path: the file to write.
        write: a function of the temporary file's path that writes it.
        replace: whether an existing ``path`` may be replaced. With False it never is,
            even one that appeared while the file was written: FileExistsError, and
            nothing is left.

    Returns:
        ``path``, as a :class:`~pathlib.Path`.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.granchain-{os.getpid()}-",
                               suffix=".tmp", dir=path.parent)
    os.close(fd)
    try:
        write(tmp)
        with open(tmp, "rb+") as fh:
            os.fsync(fh.fileno())
        set_default_permissions(tmp)
        if replace:
            os.replace(tmp, path)
        else:
            os.link(tmp, path)  # fails if path exists: no check-then-write race
            os.unlink(tmp)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's process
        return True
    return True


def remove_stale_temporaries(path: str | os.PathLike) -> int:
    """Delete the temporaries that granchain processes no longer running left beside a
    file (a process killed with SIGKILL cannot clean up). Files of any other name, and
    those of live processes, are left alone.

    Args:
        path: the file whose temporaries (``.<name>.granchain-<pid>-*.tmp``) to remove.

    Returns:
        How many were removed.
    """
    path = Path(path)
    removed = 0
    if not path.parent.is_dir():
        return 0
    for tmp in path.parent.glob(f".{glob_escape(path.name)}.granchain-*.tmp"):
        match = _TEMPORARY.search(tmp.name)
        if match is None or _alive(int(match.group(1))):
            continue
        tmp.unlink(missing_ok=True)
        removed += 1
    return removed


def glob_escape(name: str) -> str:
    """A file name with glob's special characters escaped, to match itself only.

    Args:
        name: the name.
    """
    return re.sub(r"([*?\[])", r"[\1]", name)


def check_writable_directory(path: str | os.PathLike, what: str) -> str | None:
    """Why a file cannot be created beside a path: the directory is missing, not a
    directory, or refuses a new file (probed, not guessed from modes).

    Args:
        path: the file to be written.
        what: what the file is, for the message ("output", "checkpoint").

    Returns:
        A one-line reason, or None if the file can be created.
    """
    parent = Path(path).parent
    if not parent.exists():
        return f"{what} directory '{parent}' does not exist"
    if not parent.is_dir():
        return f"{what} directory '{parent}' is not a directory"
    try:
        fd, probe = tempfile.mkstemp(prefix=f".{Path(path).name}.granchain-{os.getpid()}-",
                                     suffix=".tmp", dir=parent)
    except OSError as err:
        return f"cannot create files in '{parent}': {err.strerror or err}"
    os.close(fd)
    os.unlink(probe)
    return None


def same_file(a: str | os.PathLike, b: str | os.PathLike) -> bool:
    """Whether two paths name one file (the same resolved path, or the same inode).

    Args:
        a: one path.
        b: the other.
    """
    a, b = Path(a), Path(b)
    try:
        if a.exists() and b.exists():
            return os.path.samefile(a, b)
    except OSError:
        pass
    return a.resolve() == b.resolve()


class WriterLock:
    """An exclusive lock on writing ``path``, held by one process at a time: a lock file
    ``.NAME.lock`` beside it, locked with flock (released by the kernel if the process
    dies) and removed on release. :meth:`acquire` raises :class:`Locked` when another
    process holds it."""

    class Locked(Exception):
        pass

    def __init__(self, path: str | os.PathLike):
        path = Path(path)
        self.lock_path = path.parent / f".{path.name}.lock"
        self.fd: int | None = None

    def acquire(self) -> WriterLock:
        """Take the lock, or raise WriterLock.Locked if another live process holds it (a
        lock file left by a dead process is taken over); returns self."""
        while True:
            fd = os.open(self.lock_path, os.O_RDWR | os.O_CREAT, 0o644)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError as err:
                holder = os.read(fd, 32).decode(errors="replace").strip()
                os.close(fd)
                if err.errno in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                    raise WriterLock.Locked(holder or "?") from None
                raise
            # the holder before us may have removed the file after we opened it: a lock
            # on a removed file locks nothing, so try again on the current one
            try:
                current = os.stat(self.lock_path)
            except FileNotFoundError:
                os.close(fd)
                continue
            if os.fstat(fd).st_ino != current.st_ino:
                os.close(fd)
                continue
            os.ftruncate(fd, 0)
            os.write(fd, f"{os.getpid()}\n".encode())
            self.fd = fd
            return self

    def release(self) -> None:
        """Give the lock back and remove its file (nothing if not held)."""
        if self.fd is None:
            return
        try:
            os.unlink(self.lock_path)  # still ours: nobody else can hold it
        except OSError:
            pass
        os.close(self.fd)
        self.fd = None

    def __enter__(self):
        return self.acquire()

    def __exit__(self, *exc):
        self.release()
