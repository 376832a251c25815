"""granchain: shock and nonlinear-wave propagation in one-dimensional granular chains.

>>> import granchain as gc
>>> chain = gc.Chain()            # the chain of Hascoet, Herrmann & Loreto
>>> res = gc.simulate(chain, t_end=1e-4, snapshots=[1e-4])
"""

from ._cpu import prefer_wide_vectors as _prefer_wide_vectors

_prefer_wide_vectors()  # before numba is imported: it reads its CPU settings once

from ._version import __version__ as __version__  # noqa: E402
from .config import Chain as Chain  # noqa: E402
from .config import Config as Config  # noqa: E402
from .config import Run as Run  # noqa: E402
from .config import load_config as load_config  # noqa: E402
from .errors import ConfigError as ConfigError  # noqa: E402
from .integrate import INTEGRATORS as INTEGRATORS  # noqa: E402
from .integrate import rerun as rerun  # noqa: E402
from .integrate import simulate as simulate  # noqa: E402
from .model import ChainModel as ChainModel  # noqa: E402
from .result import Result as Result  # noqa: E402
from .result import load as load  # noqa: E402
