"""The optional parts of granchain and the extra that installs each.

The core (numpy, numba, scipy, xarray, h5netcdf, pydantic) simulates, analyses and reads
and writes results. The command line needs ``granchain[cli]``, figures (reproduce,
validate, quick looks) ``granchain[figures]``, sweeps ``granchain[sweep]``;
``granchain[all]`` is everything. A command that needs a missing part says which extra
to install, in one line.
"""

from __future__ import annotations

import sys

#: the top-level module of each optional dependency, and the extra that brings it
EXTRA_OF = {"typer": "cli", "tqdm": "cli", "click": "cli", "matplotlib": "figures",
            "dask": "sweep", "distributed": "sweep", "zarr": "sweep"}


def missing_extra(err: ImportError) -> str | None:
    """The one-line message for an ImportError of an optional dependency.

    Args:
        err: the ImportError.

    Returns:
        The message naming the extra to install, or None if the missing module is not
        an optional dependency.
    """
    name = (getattr(err, "name", None) or "").split(".")[0]
    extra = EXTRA_OF.get(name)
    if extra is None:
        return None
    return (f"needs {name}, which is not installed: pip install 'granchain[{extra}]' "
            "(or 'granchain[all]')")


def main() -> None:
    """The ``granchain`` command: the CLI, or one line saying how to install it."""
    try:
        from .cli import main as cli_main
    except ImportError as err:
        message = missing_extra(err)
        if message is None:
            raise
        print(f"granchain: error: the command line {message}", file=sys.stderr)
        sys.exit(2)
    cli_main()
