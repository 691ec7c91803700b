"""Type stubs of the package ilp (see __init__.py for the documentation)."""
import os
from typing import Any, Callable, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

from ._core import Cancelled as Cancelled, Error as Error, Result as Result

__version__: str
ProgressCallback = Callable[[str, float], Optional[bool]]
PathLike = Union[str, os.PathLike[str]]
Vec = Tuple[float, float, float]

class Scene:
    @staticmethod
    def load(path: PathLike, scale: float = ..., up: str = ...) -> Scene: ...
    @staticmethod
    def from_arrays(vertices: npt.ArrayLike, triangles: npt.ArrayLike, material_index: Optional[npt.ArrayLike] = ...,
                    albedos: Optional[npt.ArrayLike] = ..., material_names: Optional[Sequence[str]] = ...,
                    group_index: Optional[npt.ArrayLike] = ..., group_names: Optional[Sequence[str]] = ...,
                    vertex_colors: Optional[npt.ArrayLike] = ..., up: str = ..., name: str = ...) -> Scene: ...
    triangle_count: int
    vertex_count: int
    materials: List[str]
    groups: List[str]
    bounds: Tuple[Vec, Vec]
    up: Vec
    vertices: npt.NDArray[np.float32]
    triangles: npt.NDArray[np.uint32]

class Goal:
    @staticmethod
    def load(path: PathLike) -> Goal: ...
    @staticmethod
    def from_dict(data: Mapping[str, Any], source: str = ...) -> Goal: ...
    @staticmethod
    def parse(text: str, source: str = ...) -> Goal: ...
    kind: str
    unit: str
    flux_unit: str
    sensor_count: int
    regions: List[str]

def estimators(plugin_path: Iterable[PathLike] = ...) -> List[Dict[str, Any]]: ...
def design_dict(result: Result) -> Dict[str, Any]: ...
def solve(scene: Union[Scene, PathLike], goal: Union[Goal, Mapping[str, Any], PathLike], *,
          estimator: str = ..., estimator_options: Union[Mapping[str, Any], Sequence[str], None] = ...,
          plugin_path: Sequence[PathLike] = ..., sensors: Optional[int] = ..., sensor_seed: Optional[int] = ...,
          cell_size: Optional[float] = ..., candidates: Optional[int] = ..., box: Optional[Sequence[Any]] = ...,
          min_distance_geometry: Optional[float] = ..., min_distance_goal: Optional[float] = ...,
          near_geometry: Optional[float] = ..., mount_material: Union[str, Sequence[str], None] = ...,
          mount_group: Union[str, Sequence[str], None] = ..., mount_facing: Optional[str] = ...,
          mount_offset: Optional[float] = ..., no_mount: bool = ..., allow_outside: bool = ...,
          keep_unreachable: bool = ..., eps_opt: Optional[float] = ..., eps_improv: Optional[float] = ...,
          max_lights: Optional[int] = ..., lights: Optional[int] = ..., iterations: Optional[int] = ...,
          patience: Optional[int] = ..., mutation_candidates: Optional[int] = ...,
          bound_ratio: Optional[float] = ..., bound_eps_improv: Optional[float] = ...,
          sweeps: Optional[int] = ..., refine: bool = ..., seed: Optional[int] = ...,
          threads: Optional[int] = ..., method: Optional[str] = ..., memory_budget: Optional[float] = ...,
          count_tolerance: Optional[float] = ...,
          render: Optional[PathLike] = ..., out: Optional[PathLike] = ...,
          progress: Optional[ProgressCallback] = ..., cancel: Any = ...) -> Result: ...
def render(result: Result, dir: PathLike, *, width: int = ..., height: int = ..., plan_width: int = ...,
           cut: float = ..., cut_height: Optional[float] = ..., camera: Optional[str] = ...,
           albedo: bool = ..., progress: Optional[ProgressCallback] = ..., cancel: Any = ...) -> Dict[str, Any]: ...


class Session:
    def __init__(self, scene: Union[Scene, PathLike], *, estimator: str = ..., plugin_path: Sequence[PathLike] = ...,
                 candidates: int = ..., seed: int = ..., threads: int = ...) -> None: ...
    def solve(self, goal: Union[Goal, Mapping[str, Any], PathLike]) -> Dict[str, Any]: ...
    @property
    def matrix_computations(self) -> int: ...
