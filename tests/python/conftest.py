"""Shared fixtures of the Python tests: a small room as numpy arrays and as OBJ+MTL files."""
import os
import pathlib

import numpy as np
import pytest

try:
    import ilp  # noqa: F401
except ImportError as e:  # the CTest entry sets PYTHONPATH to <build>/python
    pytest.exit(f"cannot import ilp ({e}): set PYTHONPATH to <build>/python", returncode=1)


def room(width=4.0, depth=3.0, height=2.6, n=4):
    """A closed box room, +Y up: floor (y=0), ceiling (y=height), 4 walls; every face an n x n grid.
    Returns vertices, triangles, material_index, albedos, material_names."""
    names = ["floor", "ceiling", "wall"]
    albedos = np.array([[0.6, 0.45, 0.3], [0.85, 0.85, 0.85], [0.75, 0.75, 0.72]])
    V, T, M = [], [], []

    def quad_grid(origin, u, v, material):
        base = len(V)
        for i in range(n + 1):
            for j in range(n + 1):
                V.append(np.asarray(origin) + u * (i / n) + v * (j / n))
        for i in range(n):
            for j in range(n):
                a, b = base + i * (n + 1) + j, base + (i + 1) * (n + 1) + j
                T.extend([[a, b, b + 1], [a, b + 1, a + 1]])
                M.extend([material, material])

    X, Y, Z = np.array([width, 0, 0]), np.array([0, height, 0]), np.array([0, 0, depth])
    quad_grid([0, 0, 0], Z, X, 0)             # floor, normal +y
    quad_grid([0, height, 0], X, Z, 1)        # ceiling, normal -y
    quad_grid([0, 0, 0], X, Y, 2)             # z = 0
    quad_grid([0, 0, depth], Y, X, 2)         # z = depth
    quad_grid([0, 0, 0], Y, Z, 2)             # x = 0
    quad_grid([width, 0, 0], Z, Y, 2)         # x = width
    return np.array(V, dtype=float), np.array(T), np.array(M), albedos, names


def write_obj(folder, V, T, M, albedos, names):
    folder = pathlib.Path(folder)
    with open(folder / "room.mtl", "w") as f:
        for name, a in zip(names, albedos):
            f.write(f"newmtl {name}\nKd {a[0]:.17g} {a[1]:.17g} {a[2]:.17g}\n\n")
    with open(folder / "room.obj", "w") as f:
        f.write("mtllib room.mtl\ng default\n")
        for v in V:
            f.write(f"v {v[0]:.17g} {v[1]:.17g} {v[2]:.17g}\n")
        current = None
        for t, m in zip(T, M):
            if m != current:
                f.write(f"usemtl {names[m]}\n")
                current = m
            f.write(f"f {t[0] + 1} {t[1] + 1} {t[2] + 1}\n")
    return folder / "room.obj"


ROOM_GOAL = {
    "unit": "lx",
    "sensors": 120,
    "seed": 3,
    "placement": {"mount": {"material": "ceiling", "facing": "down", "offset": 0.05}},
    "regions": [{"name": "floor", "material": "floor", "facing": "up", "target": 300}],
}


@pytest.fixture
def room_arrays():
    return room()


@pytest.fixture
def room_scene(room_arrays):
    V, T, M, albedos, names = room_arrays
    return ilp.Scene.from_arrays(V, T, material_index=M, albedos=albedos, material_names=names)


@pytest.fixture
def cli():
    path = os.environ.get("ILP_CLI")
    if not path or not os.path.exists(path):
        pytest.skip("ILP_CLI (the ilp program) not given")
    return path
