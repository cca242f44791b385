# Type stubs of the anisofit package (the extension module anisofit._anisofit). The names,
# parameters and defaults are checked against the module by tests/python/test_api.py. `eval`
# is public but not in __all__ (it would shadow the builtin under `from anisofit import *`).
import os
from typing import Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

Number = Union[float, int]
ParamValue = Union[Number, Sequence[Number]]
Params = Optional[Mapping[str, ParamValue]]
Angles = npt.ArrayLike
PathLike = Union[str, os.PathLike[str]]

class Dataset:
    def __init__(
        self,
        theta_i: npt.ArrayLike,
        phi_i: npt.ArrayLike,
        theta_o: npt.ArrayLike,
        phi_o: npt.ArrayLike,
        brdf: npt.ArrayLike,
        sigma: Optional[npt.ArrayLike] = None,
        *,
        source: str = "arrays",
    ) -> None: ...
    @property
    def theta_i(self) -> npt.NDArray[np.float64]: ...
    @property
    def phi_i(self) -> npt.NDArray[np.float64]: ...
    @property
    def theta_o(self) -> npt.NDArray[np.float64]: ...
    @property
    def phi_o(self) -> npt.NDArray[np.float64]: ...
    @property
    def cos_theta_i(self) -> npt.NDArray[np.float64]: ...
    @property
    def brdf(self) -> npt.NDArray[np.float64]: ...
    @property
    def sigma(self) -> Optional[npt.NDArray[np.float64]]: ...
    @property
    def channels(self) -> int: ...
    @property
    def source(self) -> str: ...
    @property
    def warnings(self) -> list[str]: ...
    def __len__(self) -> int: ...
    def subset(self, indices: Sequence[int]) -> Dataset: ...
    def to_csv(self, path: str, comments: Sequence[str] = ...) -> None: ...

class FitWarning:
    @property
    def code(self) -> str: ...
    @property
    def message(self) -> str: ...
    @property
    def values(self) -> dict[str, object]: ...

class FitResult:
    @property
    def model(self) -> str: ...
    @property
    def lobe(self) -> str: ...
    @property
    def params(self) -> dict[str, Union[float, Tuple[float, float, float]]]: ...
    @property
    def stderr(self) -> dict[str, Union[float, Tuple[float, float, float]]]: ...
    @property
    def free(self) -> list[str]: ...
    @property
    def covariance(self) -> npt.NDArray[np.float64]: ...
    @property
    def correlation(self) -> npt.NDArray[np.float64]: ...
    @property
    def covariance_kind(self) -> str: ...
    @property
    def invariants(self) -> dict[str, Union[float, Tuple[float, float, float]]]: ...
    @property
    def invariants_stderr(self) -> dict[str, Union[float, Tuple[float, float, float]]]: ...
    @property
    def rmse(self) -> float: ...
    @property
    def rmse_by_region(self) -> dict[str, Optional[float]]: ...
    @property
    def relative_error_by_region(self) -> dict[str, Optional[float]]: ...
    @property
    def n_by_region(self) -> dict[str, int]: ...
    @property
    def aic(self) -> float: ...
    @property
    def bic(self) -> float: ...
    @property
    def cost(self) -> float: ...
    @property
    def n_samples(self) -> int: ...
    @property
    def n_free(self) -> int: ...
    @property
    def converged(self) -> bool: ...
    @property
    def termination(self) -> str: ...
    @property
    def iterations(self) -> int: ...
    @property
    def seconds(self) -> float: ...
    @property
    def gauge(self) -> str: ...
    @property
    def rank_deficient(self) -> bool: ...
    @property
    def active_bounds(self) -> list[str]: ...
    @property
    def at_bound(self) -> dict[str, str]: ...
    @property
    def first_order_ok(self) -> bool: ...
    @property
    def warnings(self) -> list[FitWarning]: ...
    def to_json(self) -> str: ...
    def summary(self) -> str: ...
    def eval(
        self,
        theta_i: Angles,
        phi_i: Angles,
        theta_o: Angles,
        phi_o: Angles,
        *,
        degrees: bool = True,
        jacobian: bool = False,
    ) -> Tuple[npt.NDArray[np.float64], ...]: ...

class Candidate:
    @property
    def label(self) -> str: ...
    @property
    def fit(self) -> FitResult: ...
    @property
    def heldout_rmse(self) -> float: ...
    @property
    def heldout_stderr(self) -> float: ...
    @property
    def delta_bic(self) -> float: ...

class Comparison:
    @property
    def model(self) -> Optional[str]: ...
    @property
    def selected(self) -> int: ...
    @property
    def reason(self) -> str: ...
    @property
    def candidates(self) -> list[Candidate]: ...
    @property
    def notes(self) -> list[str]: ...
    @property
    def table(self) -> list[dict[str, object]]: ...
    @property
    def noise_model(self) -> str: ...
    @property
    def noise_floor(self) -> float: ...
    @property
    def noise_relative(self) -> float: ...
    @property
    def seconds(self) -> float: ...
    @property
    def summary(self) -> list[str]: ...
    @property
    def report_dir(self) -> Optional[str]: ...
    @property
    def report_html(self) -> Optional[str]: ...
    @property
    def report_files(self) -> list[str]: ...

def eval(
    model: str,
    params: Params,
    theta_i: Angles,
    phi_i: Angles,
    theta_o: Angles,
    phi_o: Angles,
    *,
    degrees: bool = True,
    jacobian: bool = False,
) -> Tuple[npt.NDArray[np.float64], ...]: ...
def jacobian_columns(model: str, channels: int = 1) -> list[str]: ...
def param_names(model: str) -> list[str]: ...
def param_defaults(model: str) -> dict[str, float]: ...
def load(path: Union[str, os.PathLike[str]], format: Optional[str] = None, **options: object) -> Dataset: ...
def synth(
    model: str,
    params: Params = None,
    design: str = "random",
    *,
    seed: int = 0,
    **options: object,
) -> Dataset: ...
def fit(
    dataset: Dataset,
    model: str = "takagi",
    *,
    free: Union[None, str, Sequence[str]] = None,
    gauge: Optional[str] = None,
    residual: str = "linear",
    loss: Optional[str] = None,
    ceiling: Union[str, float] = "auto",
    init: Optional[Mapping[str, ParamValue]] = None,
    threads: int = 0,
    starts: int = 4,
    outside_paper_domain: bool = False,
) -> FitResult: ...
def compare(
    dataset: Dataset,
    out: Union[None, str, os.PathLike[str]] = None,
    *,
    folds: int = 5,
    seed: int = 1,
    residual: str = "linear",
    loss: Optional[str] = None,
    threads: int = 0,
    psi_free: bool = True,
    models: Optional[Sequence[str]] = None,
    render_size: int = 256,
    render_samples: int = 2,
) -> Comparison: ...
def render(
    model: str,
    params: Params = None,
    *,
    scene: str = "cylinder",
    light: Tuple[float, float] = (60.0, 0.0),
    view: Tuple[float, float] = (50.0, 90.0),
    size: Tuple[int, int] = (256, 256),
    samples: int = 1,
    height: float = 1.0,
    background: Union[float, Tuple[float, float, float]] = 0.0,
    force: bool = False,
) -> npt.NDArray[np.float32]: ...
FitLike = Union[FitResult, Candidate, Comparison, str, os.PathLike[str]]
def export(
    fit: Optional[FitLike] = None,
    *,
    to: str,
    out: PathLike,
    model: Optional[str] = None,
    params: Params = None,
    name: Optional[str] = None,
    tangent: Optional[str] = None,
    objective: Optional[str] = None,
    scene: Optional[str] = None,
    light: Optional[Tuple[float, float]] = None,
    view: Optional[Tuple[float, float]] = None,
    size: Optional[Tuple[int, int]] = None,
    height: Optional[float] = None,
) -> dict[str, object]: ...
def tabulate(
    fit: Optional[FitLike] = None,
    *,
    model: Optional[str] = None,
    params: Params = None,
    utia: Union[None, PathLike, Sequence[PathLike]] = None,
    merl: Optional[PathLike] = None,
    rgl: Optional[PathLike] = None,
) -> dict[str, object]: ...
