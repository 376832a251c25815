"""Compiled kernels. Every ``@njit`` function of granchain lives in this package.

Kernels take arrays and scalars (and small NamedTuple descriptors that select a
specialisation at compile time); they do no I/O and allocate nothing in their loops.
Each kernel has a plain-numpy twin in :mod:`granchain.reference`, used as its test oracle.

numba's on-disk cache checks only the timestamp of the file that defines a function, not
of the files whose functions it inlines: after an edit of ``observe.py`` the cached
``steppers.run_segment`` still ran the old observation (and a changed signature can crash
it). The kernels are therefore cached in a directory named after a digest of all of
this package's source files, so that any change to any of them compiles afresh.
"""

import hashlib
import os
import shutil
import time
from pathlib import Path

import numba

#: a cache folder of other kernel sources is removed once unused for this long [s]
STALE_CACHE_AGE_S = 7 * 24 * 3600


def kernel_cache_dir(source: Path | None = None) -> str:
    """The numba cache directory for this exact kernel source (``source``: the folder of
    the kernel files, this package's by default), below NUMBA_CACHE_DIR if the user set
    one, else in the package's __pycache__."""
    here = Path(__file__).parent if source is None else Path(source)
    digest = hashlib.sha256()
    for path in sorted(here.glob("*.py")):
        digest.update(path.name.encode() + b"\0" + path.read_bytes() + b"\0")
    base = numba.config.CACHE_DIR or str(here / "__pycache__")
    return os.path.join(base, f"granchain-kernels-{digest.hexdigest()[:16]}")


def prune_stale_caches(current: str, max_age_s: float = STALE_CACHE_AGE_S) -> list[str]:
    """Remove the sibling ``granchain-kernels-*`` folders of ``current`` (those of earlier
    kernel sources) not modified for ``max_age_s`` seconds; return the removed paths.

    Only in the package's own __pycache__: one source tree has one current digest. A
    NUMBA_CACHE_DIR may be shared by several installations, each using its own folder,
    and is left alone."""
    here = Path(current)
    removed = []
    now = time.time()
    for folder in here.parent.glob("granchain-kernels-*"):
        if folder == here or not folder.is_dir():
            continue
        try:
            if now - folder.stat().st_mtime < max_age_s:
                continue
        except OSError:
            continue
        shutil.rmtree(folder, ignore_errors=True)
        removed.append(str(folder))
    return removed


# numba picks a function's cache directory when it is decorated; the setting is restored
# at once, so other packages' caches stay where their users expect them. Where the
# directory cannot be written, numba falls back to its usual places.
_user_cache_dir = numba.config.CACHE_DIR
_cache_dir = kernel_cache_dir()
numba.config.CACHE_DIR = _cache_dir
try:
    from . import arith, forces, fpenv, laws, observe, steppers  # noqa: F401
finally:
    numba.config.CACHE_DIR = _user_cache_dir
if _user_cache_dir is None:
    # each edit or upgrade of the kernels leaves a folder of a few MB behind
    prune_stale_caches(_cache_dir)
