"""anisofit: fit anisotropic reflection models to gonioreflectometer samples.

The C++ library of the ``anisofit`` command line, called from Python: the same model
evaluation (with its analytic parameter derivatives), sample files, fits, model comparison
and report, and renders. docs/python.md walks through it.

    >>> import anisofit
    >>> data = anisofit.synth("takagi", {"a": 0.1, "b": 0.3}, "random", count=2000, seed=1)
    >>> result = anisofit.fit(data, "takagi")
    >>> result.invariants["a/c"]
"""

# `eval` is anisofit.eval, the model at many geometries; it is left out of __all__ so that
# `from anisofit import *` shadows no builtin (tests/python/test_api.py checks every name).
from ._anisofit import (
    Candidate,
    Comparison,
    Dataset,
    FitResult,
    FitWarning,
    __version__,
    compare,
    eval,
    export,
    fit,
    jacobian_columns,
    load,
    param_defaults,
    param_names,
    render,
    synth,
    tabulate,
)

__all__ = [
    "Candidate",
    "Comparison",
    "Dataset",
    "FitResult",
    "FitWarning",
    "__version__",
    "compare",
    "export",
    "fit",
    "jacobian_columns",
    "load",
    "param_defaults",
    "param_names",
    "render",
    "synth",
    "tabulate",
]
