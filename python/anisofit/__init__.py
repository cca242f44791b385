"""anisofit: fit anisotropic reflection models to gonioreflectometer samples.

The C++ library of the ``anisofit`` command line, called from Python: the same model
evaluation (with its analytic parameter derivatives), sample files, fits, model comparison
and report, and renders. docs/python.md walks through it.

    >>> import anisofit
    >>> data = anisofit.synth("takagi", {"a": 0.1, "b": 0.3}, "random", count=2000, seed=1)
    >>> result = anisofit.fit(data, "takagi")
    >>> result.invariants["a/c"]
"""

from ._anisofit import (
    Candidate,
    Comparison,
    Dataset,
    FitResult,
    FitWarning,
    __version__,
    compare,
    eval,
    fit,
    jacobian_columns,
    load,
    param_defaults,
    param_names,
    render,
    synth,
)

__all__ = [
    "Candidate",
    "Comparison",
    "Dataset",
    "FitResult",
    "FitWarning",
    "__version__",
    "compare",
    "eval",
    "fit",
    "jacobian_columns",
    "load",
    "param_defaults",
    "param_names",
    "render",
    "synth",
]
