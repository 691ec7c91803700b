"""libilp for Python: inverse lighting design.

Mark the illumination you want on the surfaces of a scene; :func:`solve` answers how many point
lights, where, and with what RGB flux. The pipeline and its defaults are those of ``ilp solve``
(README "The ilp command"): the goal's placement, reachable sensors, the candidate grid, the
contribution matrix through an estimator plugin, the coverage solver.

Example::

    import numpy as np, ilp
    scene = ilp.Scene.from_arrays(vertices, triangles, material_index, albedos, material_names)
    goal = ilp.Goal.from_dict({"unit": "lx", "sensors": 300,
                               "regions": [{"name": "floor", "material": "floor", "target": 300}]})
    result = ilp.solve(scene, goal, progress=lambda stage, f: print(stage, f))
    result.positions, result.flux, result.illuminance, result.design

Long calls release the GIL and run on a worker thread; Ctrl-C, a progress callback returning
False, or a set ``cancel`` event (``threading.Event``) stops them within about a second and raises
:class:`Cancelled` (KeyboardInterrupt for Ctrl-C).
"""
from __future__ import annotations

import json as _json
import os as _os
from typing import Any, Callable, Dict, Iterable, List, Mapping, Optional, Sequence, Union

from . import _core

__version__: str = _core.__version__
Error = _core.Error
Cancelled = _core.Cancelled
Result = _core.Result

ProgressCallback = Callable[[str, float], Optional[bool]]
PathLike = Union[str, "_os.PathLike[str]"]

__all__ = ["__version__", "Error", "Cancelled", "Scene", "Goal", "Result", "estimators", "solve", "render",
           "design_dict"]


class Scene:
    """A triangle scene: positions, triangles, per-triangle material and group, optional vertex colours."""

    def __init__(self, core: _core.Scene):
        self._core = core

    @staticmethod
    def load(path: PathLike, scale: float = 1.0, up: str = "y") -> "Scene":
        """Loads OBJ (+MTL), PLY, OFF or STL. ``scale`` multiplies coordinates (0.01 for cm);
        ``up`` is the file's up axis: x, y, z, -x, -y, -z."""
        return Scene(_core.Scene.load(_os.fspath(path), float(scale), up))

    @staticmethod
    def from_arrays(vertices: Any, triangles: Any, material_index: Any = None, albedos: Any = None,
                    material_names: Optional[Sequence[str]] = None, group_index: Any = None,
                    group_names: Optional[Sequence[str]] = None, vertex_colors: Any = None,
                    up: str = "y", name: str = "<numpy>") -> "Scene":
        """Builds a scene from numpy arrays.

        vertices: (n, 3) floats; triangles: (m, 3) vertex indices; material_index: (m,) index into
        the materials (default 0); albedos: (k, 3) linear reflectance in [0, 1] per material
        (default 0.8); material_names: k names (goals and mounts select by them); group_index /
        group_names: the same for groups; vertex_colors: (n, 3) (the carrier of a painted goal);
        up: the up axis of the coordinates.
        """
        return Scene(_core.Scene.from_arrays(vertices, triangles, material_index, albedos,
                                             None if material_names is None else list(material_names),
                                             group_index, None if group_names is None else list(group_names),
                                             vertex_colors, up, name))

    triangle_count = property(lambda self: self._core.triangle_count, doc="number of triangles")
    vertex_count = property(lambda self: self._core.vertex_count, doc="number of vertices")
    materials = property(lambda self: self._core.materials, doc="material names, by index")
    groups = property(lambda self: self._core.groups, doc="group names, by index")
    bounds = property(lambda self: self._core.bounds, doc="((minx, miny, minz), (maxx, maxy, maxz))")
    up = property(lambda self: self._core.up, doc="unit up vector in scene coordinates")
    vertices = property(lambda self: self._core.vertices, doc="(n, 3) float32 positions (scaled)")
    triangles = property(lambda self: self._core.triangles, doc="(m, 3) uint32 vertex indices")

    def __repr__(self) -> str:
        return repr(self._core)


def _json_default(value: Any) -> Any:
    """numpy scalars and arrays in a goal dict (e.g. a target computed with numpy)."""
    if hasattr(value, "tolist"):
        return value.tolist()
    raise TypeError(f"{type(value).__name__} in a goal is not JSON")


class Goal:
    """What illumination is wanted where (README "Goal files"; unknown keys are refused)."""

    def __init__(self, core: _core.Goal, data: Optional[Dict[str, Any]] = None):
        self._core = core
        self._data = data

    @staticmethod
    def load(path: PathLike) -> "Goal":
        """Parses a goal JSON file."""
        return Goal(_core.Goal.load(_os.fspath(path)))

    @staticmethod
    def from_dict(data: Mapping[str, Any], source: str = "<dict>") -> "Goal":
        """A goal from a dict with the keys of a goal file, e.g.
        ``{"unit": "lx", "regions": [{"name": "floor", "material": "floor", "target": 300}]}``."""
        return Goal(_core.Goal.parse(_json.dumps(data, default=_json_default), source), dict(data))

    @staticmethod
    def parse(text: str, source: str = "<text>") -> "Goal":
        """A goal from JSON text."""
        return Goal(_core.Goal.parse(text, source))

    kind = property(lambda self: self._core.kind, doc="regions, painted or ground_truth")
    unit = property(lambda self: self._core.unit, doc="unit of the targets, e.g. lx")
    flux_unit = property(lambda self: self._core.flux_unit, doc="unit of the lights' flux, e.g. lm")
    sensor_count = property(lambda self: self._core.sensor_count)
    regions = property(lambda self: self._core.regions, doc="region names")

    def __repr__(self) -> str:
        return repr(self._core)


def _as_goal(goal: Union[Goal, Mapping[str, Any], PathLike]) -> Goal:
    if isinstance(goal, Goal):
        return goal
    if isinstance(goal, Mapping):
        return Goal.from_dict(goal)
    return Goal.load(goal)


def _as_scene(scene: Union[Scene, PathLike]) -> Scene:
    return scene if isinstance(scene, Scene) else Scene.load(scene)


def estimators(plugin_path: Iterable[PathLike] = ()) -> List[Dict[str, Any]]:
    """Every estimator plugin found (``plugin_path``, then $ILP_PLUGIN_PATH, then the folder
    beside libilp): dicts with name, version, description, details, abi_version, path, usable and
    reason (why a file was refused), and ``options``: the options the plugin lists in its details
    ("bounces=0..8 (2), samples=1..65536 (64), ..." for pathtrace; "" when it lists none). They are
    given to :func:`solve` as ``estimator_options={"samples": 64}``."""
    found = _core.estimators([_os.fspath(p) for p in plugin_path])
    for e in found:
        listed = ""
        for line in e["details"].splitlines():
            if "options:" in line:
                listed = line.split("options:", 1)[1].strip()
                break
        e["options"] = listed
    return found


def design_dict(result: Result) -> Dict[str, Any]:
    """The design of a result as a dict (schema "ilp-design" v1, the result.json of ``ilp solve``)."""
    return _json.loads(result.design_json)


def solve(scene: Union[Scene, PathLike], goal: Union[Goal, Mapping[str, Any], PathLike], *,
          estimator: str = "direct", estimator_options: Union[Mapping[str, Any], Sequence[str], None] = None,
          plugin_path: Sequence[PathLike] = (), sensors: Optional[int] = None, sensor_seed: Optional[int] = None,
          cell_size: Optional[float] = None, candidates: Optional[int] = None, box: Optional[Sequence[Any]] = None,
          min_distance_geometry: Optional[float] = None, min_distance_goal: Optional[float] = None,
          near_geometry: Optional[float] = None, mount_material: Union[str, Sequence[str], None] = None,
          mount_group: Union[str, Sequence[str], None] = None, mount_facing: Optional[str] = None,
          mount_offset: Optional[float] = None, no_mount: bool = False, allow_outside: bool = False,
          keep_unreachable: bool = False, eps_opt: Optional[float] = None, eps_improv: Optional[float] = None,
          max_lights: Optional[int] = None, lights: Optional[int] = None, iterations: Optional[int] = None,
          patience: Optional[int] = None, mutation_candidates: Optional[int] = None,
          bound_ratio: Optional[float] = None, bound_eps_improv: Optional[float] = None,
          sweeps: Optional[int] = None, refine: bool = True, seed: Optional[int] = None,
          threads: Optional[int] = None, method: Optional[str] = None, memory_budget: Optional[float] = None,
          count_tolerance: Optional[float] = None,
          render: Optional[PathLike] = None, out: Optional[PathLike] = None,
          progress: Optional[ProgressCallback] = None, cancel: Any = None) -> Result:
    """Finds the lights (number, position, RGB flux) that best produce the goal: ``ilp solve``.

    Every option of ``ilp solve`` (``ilp solve --help``), spelled with underscores; None means
    "not given": ``ilp solve``'s default (candidates 20000, eps_opt 0.25, eps_improv 0.1, the
    library's SolveOptions), and the goal file's ``placement`` for min_distance_*, near_geometry,
    mount and box (``no_mount`` drops the goal's mount); sensors / sensor_seed: as the goal says. ``refine=False`` is ``--no-refine``;
    ``memory_budget`` is in GiB; ``box`` is 6 numbers or (min, max). ``render``: a folder for the
    pictures, plots, glTF and report (``--render``); ``out``: the design JSON (``--out``).

    progress(stage, fraction) is called on the calling thread (returning False cancels);
    ``cancel`` is an object with ``is_set()`` (``threading.Event``) polled every 50 ms. The GIL is
    released while the solver runs. Raises :class:`Error` for bad input, :class:`Cancelled`.

    Returns a :class:`Result`: ``positions`` (n, 3), ``flux`` (n, 3) in ``flux_unit``,
    ``illuminance`` (sensors, 3) predicted at ``sensor_positions`` (in the goal's unit; compare
    ``sensor_targets``), ``error`` (relative L2, %), ``bound_error``, ``design_json``, ``render()``;
    :func:`design_dict` gives the design as a dict.

    A ``requirements`` goal (docs/requirements.md) is solved as ``ilp solve`` solves it
    (``solve_requirements``: the least installed power meeting every region, checked at
    independent sensors), on the estimator's light (the module has no GI re-solve);
    ``method="lumen-grid"`` is the lumen-method baseline, ``count_tolerance`` is
    ``--count-tolerance``. ``Result.compliance`` then holds the compliance table at the check
    sensors: ``compliant``, ``power``, ``relaxation_power``, ``regions`` (per region
    ``required``, ``mean``, ``min``, ``max``, ``maintained``, ``uniformity_u0``, ``compliant``,
    ``failure``); None for other goals.
    """
    sc = _as_scene(scene)
    g = _as_goal(goal)
    if isinstance(estimator_options, Mapping):
        eopts: Any = {str(k): v for k, v in estimator_options.items()}
    elif estimator_options is None:
        eopts = None
    else:
        eopts = [str(x) for x in estimator_options]
    options = dict(
        estimator=estimator, estimator_options=eopts, plugin_path=[_os.fspath(p) for p in plugin_path],
        sensors=sensors, sensor_seed=sensor_seed, cell_size=cell_size, candidates=candidates,
        box=None if box is None else list(box), min_distance_geometry=min_distance_geometry,
        min_distance_goal=min_distance_goal, near_geometry=near_geometry,
        mount_material=mount_material if mount_material is None or isinstance(mount_material, str) else list(mount_material),
        mount_group=mount_group if mount_group is None or isinstance(mount_group, str) else list(mount_group),
        mount_facing=mount_facing, mount_offset=mount_offset, no_mount=no_mount, allow_outside=allow_outside,
        keep_unreachable=keep_unreachable, eps_opt=eps_opt, eps_improv=eps_improv, max_lights=max_lights,
        lights=lights, iterations=iterations, patience=patience, mutation_candidates=mutation_candidates,
        bound_ratio=bound_ratio, bound_eps_improv=bound_eps_improv, sweeps=sweeps, refine=refine, seed=seed, threads=threads, method=method,
        memory_budget=memory_budget, count_tolerance=count_tolerance, render=None if render is None else _os.fspath(render),
        out=None if out is None else _os.fspath(out))
    return _core.solve(sc._core, g._core, options, progress, cancel)


def render(result: Result, dir: PathLike, *, width: int = 640, height: int = 480, plan_width: int = 800,
           cut: float = 0.9, cut_height: Optional[float] = None, camera: Optional[str] = None,
           albedo: bool = False, progress: Optional[ProgressCallback] = None, cancel: Any = None) -> Dict[str, Any]:
    """The pictures of ``ilp render`` for a solved design, written into ``dir`` (replaced as a whole:
    new, empty, or an earlier ilp output folder): goal/result/error.png, plan_*.png, plots,
    design.gltf, report.txt/json, sensor clouds. ``camera``: "px,py,pz,lx,ly,lz,fov".
    Returns {"files": [...], "report": text, "seconds": s}."""
    return result.render(_os.fspath(dir), width, height, plan_width, cut, cut_height, camera or "", albedo,
                         progress, cancel)


Result.design = property(design_dict, doc="the design as a dict (schema ilp-design v1)")  # type: ignore[attr-defined]


class Session:
    """Interactive edits (``ilp::Session``, ``ilp solve --cache``): keeps the scene, the estimator,
    the sensors, the candidates, their contribution matrix and the last design. ``solve(goal)``
    after an edit of region targets or weights (a region brighter, dimmer, or switched off with
    target 0) reuses the matrix and starts from the last design; a goal whose sensors move samples
    and computes again. The placement is the first goal's (its ``placement``), ``candidates`` the
    grid size. Direct light (or the estimator named): no GI stage."""

    def __init__(self, scene: Union[Scene, PathLike], *, estimator: str = "direct",
                 plugin_path: Sequence[PathLike] = (), candidates: int = 20000, seed: int = 1, threads: int = 0):
        self._core = _core.Session(_as_scene(scene)._core, estimator, [_os.fspath(p) for p in plugin_path],
                                   int(candidates), int(seed), int(threads))

    def solve(self, goal: Union[Goal, Mapping[str, Any], PathLike]) -> Dict[str, Any]:
        """Solves ``goal``. Returns a dict: ``design`` (schema ilp-design v1), ``design_json``,
        ``error`` and ``bound_error`` (%), ``lights``, ``matrix_reused``, ``warm_started`` and
        ``warm_kept`` (the warm design was kept, not replaced by the cold search), ``warm_error``,
        ``cold_error`` (-1 when not run), ``reason`` and ``seconds``."""
        r = dict(self._core.solve(_as_goal(goal)._core))
        r["design"] = _json.loads(r["design_json"])
        return r

    @property
    def matrix_computations(self) -> int:
        """How often this session computed the contribution matrix."""
        return int(self._core.matrix_computations)
