"""CPU tuning applied before numba is imported.

On processors with AVX-512, LLVM's default tuning ("prefer-256-bit") keeps loops at
256-bit vectors. granchain's kernels are memory-bound streams over bead arrays that run
~15-25 % faster with 512-bit vectors (benchmarks/kernels.py; a gcc -O3 -march=native C
loop uses them too). numba reads NUMBA_CPU_FEATURES once, when it is first imported, so
the setting is made here, only if: the CPU has AVX-512, numba is not imported yet, the
user has not set NUMBA_CPU_FEATURES, and GRANCHAIN_NO_CPU_TUNING is unset. It changes the
code numba generates for every module of this process (and of its children), not only
granchain's; the results are unaffected (the same IEEE operations, vectorised wider).
"""

import os
import sys


def prefer_wide_vectors() -> bool:
    if ("numba" in sys.modules or "NUMBA_CPU_FEATURES" in os.environ
            or os.environ.get("GRANCHAIN_NO_CPU_TUNING")):
        return False
    try:
        import llvmlite.binding as llvm

        features = llvm.get_host_cpu_features().flatten()
    except Exception:  # pragma: no cover - an llvmlite without the call
        return False
    if "+avx512f" not in features.split(","):
        return False
    os.environ["NUMBA_CPU_FEATURES"] = features + ",-prefer-256-bit"
    return True
