"""Solve the demo apartment from numpy arrays, notebook style.

Run from a build tree:   PYTHONPATH=build/python python3 examples/python/solve_demo.py
or with the package installed (PYTHONPATH=<prefix>/lib/python3.11/site-packages).
`--quick` uses 150 sensors and 3,000 candidate cells (seconds instead of tens of seconds).
"""
import json
import pathlib
import sys
import time

import numpy as np

import ilp

demo = pathlib.Path(__file__).resolve().parents[2] / "demo"
quick = "--quick" in sys.argv

# %% 1. The scene as numpy arrays. Any mesh source works (Blender, trimesh, a generator); here a
# few lines read the demo's OBJ: positions, triangles, a material and a group per triangle.
def read_obj(path):
    vertices, triangles, material_index, group_index = [], [], [], []
    materials, groups = [], []
    material, group = 0, 0
    for line in path.read_text().splitlines():
        word, *rest = line.split() or [""]
        if word == "v":
            vertices.append([float(x) for x in rest[:3]])
        elif word == "usemtl":
            if rest[0] not in materials:
                materials.append(rest[0])
            material = materials.index(rest[0])
        elif word in ("g", "o"):
            if rest[0] not in groups:
                groups.append(rest[0])
            group = groups.index(rest[0])
        elif word == "f":
            corners = [int(c.split("/")[0]) - 1 for c in rest]
            for k in range(1, len(corners) - 1):  # fan-triangulate the polygon
                triangles.append([corners[0], corners[k], corners[k + 1]])
                material_index.append(material)
                group_index.append(group)
    albedo = {}
    name = None
    for line in path.with_suffix(".mtl").read_text().splitlines():
        word, *rest = line.split() or [""]
        if word == "newmtl":
            name = rest[0]
        elif word == "Kd":
            albedo[name] = [float(x) for x in rest[:3]]
    albedos = np.array([albedo.get(m, [0.8, 0.8, 0.8]) for m in materials])
    return (np.array(vertices), np.array(triangles), np.array(material_index), albedos, materials,
            np.array(group_index), groups)

V, T, M, albedos, material_names, G, group_names = read_obj(demo / "apartment.obj")
print(f"{len(V)} vertices, {len(T)} triangles, materials {material_names}")
scene = ilp.Scene.from_arrays(V, T, material_index=M, albedos=albedos, material_names=material_names,
                              group_index=G, group_names=group_names, up="y", name="demo apartment (numpy)")

# %% 2. The goal as a dict: the demo brief (floors at 100-500 lx, lights on the ceilings).
goal = json.loads((demo / "apartment-goal.json").read_text())
if quick:
    goal["sensors"] = 150
print("goal regions:", [r["name"] for r in goal["regions"]])
print("estimators:", [e["name"] for e in ilp.estimators() if e["usable"]])

# %% 3. Solve, with a progress line; Ctrl-C stops it within a second.
def progress(stage, fraction):
    print(f"\r{stage:<24} {100 * fraction:5.1f} %", end="", flush=True)
    return True

t0 = time.time()
result = ilp.solve(scene, goal, candidates=3000 if quick else 20000, progress=progress)
print(f"\n{len(result.positions)} lights, error {result.error:.2f} % (bound {result.bound_error:.2f} %), "
      f"{time.time() - t0:.1f} s")

# %% 4. The results as numpy arrays.
for p, f in zip(result.positions, result.flux):
    print(f"  light at ({p[0]:6.2f}, {p[1]:5.2f}, {p[2]:6.2f})  flux {f.max():8.1f} {result.flux_unit}")
E, target = result.illuminance, result.sensor_targets
for r, name in enumerate(ilp.Goal.from_dict(goal).regions):
    sel = result.sensor_regions == r
    print(f"  {name:<16} target {target[sel, 1].mean():6.1f}  designed {E[sel, 1].mean():6.1f} {result.goal_unit}")
design = result.design  # the result.json of `ilp solve`, as a dict
assert len(design["lights"]) == len(result.positions)

# %% 5. Pictures (optional): python3 solve_demo.py --render out/python-demo
if "--render" in sys.argv:
    folder = sys.argv[sys.argv.index("--render") + 1]
    files = ilp.render(result, folder)["files"]
    print(f"wrote {len(files)} files into {folder}")
