"""Headless Blender test of the add-on: build a small room, mark the floor as a 300 lx goal and the
ceiling as the mount, solve through the add-on's operator, then check with Cycles that the lamps
it wrote give the illuminance the design predicts at the sensors.

  blender -b --factory-startup --python-exit-code 1 --python tests/blender/test_addon_cycles.py

Measurement: a 0.1 mm quad at each sensor point, facing the sensor's normal, baked with Cycles'
diffuse pass (direct + indirect, colour off; 0 bounces, so direct light only like the `direct`
estimator; light_sampling_threshold 0): irradiance E = pi x baked value. The ilp module must be
importable (PYTHONPATH=<build>/python). With $BLENDER_USER_SCRIPTS set (CTest sets it inside the
build tree) the add-on is installed from a zip and enabled as a user would; otherwise it is
imported from <repo>/blender.
"""
import json
import math
import os
import sys

import bpy
import numpy as np

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
user_scripts = os.environ.get("BLENDER_USER_SCRIPTS")
if user_scripts:
    # As a user installs it: a zip of blender/ilp_blender through Preferences > Add-ons > Install
    # (into $BLENDER_USER_SCRIPTS/addons, which CTest points into the build tree), then enabled.
    import addon_utils
    import shutil
    import tempfile
    zip_base = os.path.join(tempfile.mkdtemp(), "ilp_blender")
    archive = shutil.make_archive(zip_base, "zip", os.path.join(REPO, "blender"), "ilp_blender")
    assert bpy.ops.preferences.addon_install(filepath=archive, overwrite=True) == {"FINISHED"}
    shutil.rmtree(os.path.dirname(zip_base))
    addon_utils.enable("ilp_blender", default_set=True, handle_error=None)
    ilp_blender = sys.modules["ilp_blender"]
    assert os.path.realpath(ilp_blender.__file__).startswith(os.path.realpath(user_scripts)), ilp_blender.__file__
    print("add-on installed from", archive, "->", ilp_blender.__file__)
else:
    sys.path.insert(0, os.path.join(REPO, "blender"))
    import ilp_blender  # noqa: E402
    ilp_blender.register()

# --- the room: 4 x 3 m, 2.6 m high, Z up; every face a 4 x 4 grid -----------------------------
for o in list(bpy.data.objects):  # the factory startup's cube, lamp and camera
    bpy.data.objects.remove(o, do_unlink=True)
scene = bpy.context.scene
W, D, H, N = 4.0, 3.0, 2.6, 4
verts, faces, mats = [], [], []


def grid(origin, u, v, material):
    base = len(verts)
    for i in range(N + 1):
        for j in range(N + 1):
            verts.append(tuple(np.add(origin, np.multiply(u, i / N) + np.multiply(v, j / N))))
    for i in range(N):
        for j in range(N):
            a, b = base + i * (N + 1) + j, base + (i + 1) * (N + 1) + j
            faces.append((a, b, b + 1, a + 1))
            mats.append(material)


grid((0, 0, 0), (W, 0, 0), (0, D, 0), 0)      # floor z = 0
grid((0, 0, H), (0, D, 0), (W, 0, 0), 1)      # ceiling
grid((0, 0, 0), (0, 0, H), (W, 0, 0), 2)      # y = 0
grid((0, D, 0), (W, 0, 0), (0, 0, H), 2)      # y = D
grid((0, 0, 0), (0, D, 0), (0, 0, H), 2)      # x = 0
grid((W, 0, 0), (0, 0, H), (0, D, 0), 2)      # x = W
mesh = bpy.data.meshes.new("room")
mesh.from_pydata(verts, [], faces)
for name, colour in (("floor", (0.6, 0.45, 0.3, 1)), ("ceiling", (0.85, 0.85, 0.85, 1)), ("wall", (0.75, 0.75, 0.72, 1))):
    m = bpy.data.materials.new(name)
    m.diffuse_color = colour
    mesh.materials.append(m)
mesh.polygons.foreach_set("material_index", mats)
mesh.update()
room = bpy.data.objects.new("room", mesh)
scene.collection.objects.link(room)

# --- mark the goal and the mount, solve through the operator -----------------------------------
floor = bpy.data.materials["floor"]
floor.ilp_goal.enabled = True
floor.ilp_goal.target = 300.0
floor.ilp_goal.facing = "up"
bpy.data.materials["ceiling"].ilp_mount.mount = True
s = scene.ilp
s.estimator = "direct"
s.sensors = 60
s.candidates = 3000
s.mount_facing = "down"
s.mount_offset = 0.05
assert bpy.ops.ilp.solve(wait=True) == {"FINISHED"}, s.status
print("libilp:", s.status)
coll = bpy.data.collections[ilp_blender.COLLECTION_NAME]
design = json.loads(coll["ilp_design"])
lamps = [o for o in coll.objects if o.type == "LIGHT"]
assert len(lamps) == len(design["lights"]) >= 1
for o in lamps:
    assert o.data.type == "POINT" and o.data.shadow_soft_size == 0.0
    assert abs(o.location.z - (H - 0.05)) < 2e-3, o.location  # mounted 5 cm below the ceiling
sensors = json.loads(coll["ilp_sensors"])
P, Nrm, E_design = (np.array(sensors[k]) for k in ("positions", "normals", "illuminance"))

# --- Cycles: bake the diffuse pass at a tiny quad on each sensor -------------------------------
n = len(P)
side = math.ceil(math.sqrt(n))
h = 0.5e-4
qv, qf, quv = [], [], []
for i, (p, nn) in enumerate(zip(P, Nrm)):
    t1 = np.cross(nn, [0, 0, 1] if abs(nn[2]) < 0.9 else [1, 0, 0])
    t1 /= np.linalg.norm(t1)
    t2 = np.cross(nn, t1)  # t1 x t2 = nn
    b = len(qv)
    for su, sv in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
        qv.append(tuple(p + h * su * t1 + h * sv * t2))
    qf.append((b, b + 1, b + 2, b + 3))
    x, y = i % side, i // side
    quv += [(x / side, y / side), ((x + 1) / side, y / side), ((x + 1) / side, (y + 1) / side), (x / side, (y + 1) / side)]
pm = bpy.data.meshes.new("probes")
pm.from_pydata(qv, [], qf)
uv = pm.uv_layers.new(name="UV")
for k, loop in enumerate(uv.data):
    loop.uv = quv[pm.loops[k].vertex_index]
probe_mat = bpy.data.materials.new("probe")
probe_mat.use_nodes = True
nodes = probe_mat.node_tree.nodes
nodes.clear()
bsdf = nodes.new("ShaderNodeBsdfDiffuse")
bsdf.inputs["Color"].default_value = (1, 1, 1, 1)
out = nodes.new("ShaderNodeOutputMaterial")
probe_mat.node_tree.links.new(bsdf.outputs["BSDF"], out.inputs["Surface"])
image = bpy.data.images.new("probe bake", side, side, float_buffer=True)
tex = nodes.new("ShaderNodeTexImage")
tex.image = image
nodes.active = tex
pm.materials.append(probe_mat)
probes = bpy.data.objects.new("probes", pm)
scene.collection.objects.link(probes)

world = bpy.data.worlds.new("black")
world.color = (0, 0, 0)
scene.world = world
scene.render.engine = "CYCLES"
scene.cycles.device = "CPU"
scene.cycles.samples = 2048
scene.cycles.use_denoising = False
scene.cycles.max_bounces = 0
scene.cycles.diffuse_bounces = 0
scene.cycles.light_sampling_threshold = 0.0
scene.render.bake.margin = 0
scene.render.bake.use_pass_direct = True
scene.render.bake.use_pass_indirect = True
scene.render.bake.use_pass_color = False
for o in scene.objects:
    o.select_set(False)
probes.select_set(True)
bpy.context.view_layer.objects.active = probes
lit = E_design > 0.01 * E_design.max()


def bake(label):
    """Cycles / design ratios (mean, min, max) at the lit sensor channels."""
    bpy.ops.object.bake(type="DIFFUSE", pass_filter={"DIRECT", "INDIRECT"}, margin=0, use_clear=True)
    px = np.array(image.pixels[:]).reshape(side * side, 4)[:n, :3]
    E_cycles = math.pi * px
    ratio = E_cycles[lit] / E_design[lit]
    mean = E_cycles[lit].sum() / E_design[lit].sum()
    print(f"{label}: Cycles / design at {n} sensors ({lit.sum()} channel values): mean {mean:.6f}, "
          f"min {ratio.min():.6f}, max {ratio.max():.6f}")
    return mean, ratio


mean_ratio, ratio = bake("add-on lamps (radius 0, direct)")
print(f"{len(lamps)} lamps, design error {design['error_percent']:.2f} %")
assert abs(mean_ratio - 1) < 0.02, mean_ratio
assert np.all(np.abs(ratio - 1) < 0.02), (ratio.min(), ratio.max())

# The check is sensitive: Blender's glTF-import radius (0.25 m) and its default bounces move it.
for o in lamps:
    o.data.shadow_soft_size = 0.25
radius_mean, _ = bake("radius 0.25 m (the glTF importer's), direct")
assert abs(radius_mean - 1) > 0.02, radius_mean
for o in lamps:
    o.data.shadow_soft_size = 0.0
scene.cycles.max_bounces = 4
scene.cycles.diffuse_bounces = 4
bake("radius 0, 4 diffuse bounces (interreflection the direct design does not count)")

# --- the painted goal: a colour attribute on the room (floor 0.6 x 500 lx = 300 lx, rest unpainted)
for o in list(coll.objects):
    bpy.data.objects.remove(o, do_unlink=True)
bpy.data.objects.remove(probes, do_unlink=True)
attr = mesh.color_attributes.new("goal", "FLOAT_COLOR", "POINT")
for v, a in zip(mesh.vertices, attr.data):
    a.color = (0.6, 0.6, 0.6, 1.0) if v.co.z < 1e-6 else (0.0, 0.0, 0.0, 1.0)
floor.ilp_goal.enabled = False
s.goal_mode = "PAINTED"
s.paint_attribute = "goal"
s.paint_scale = 500.0
assert bpy.ops.ilp.solve(wait=True) == {"FINISHED"}, s.status
painted = json.loads(coll["ilp_sensors"])
targets = np.array(painted["targets"])
assert json.loads(coll["ilp_goal"])["type"] == "painted"
assert np.allclose(targets, 300.0, rtol=1e-4), (targets.min(), targets.max())
assert np.all(np.array(painted["positions"])[:, 2] < 0.01)  # sensors on the painted floor only
print("painted goal:", s.status)

# --- the background job the Solve button starts: a set cancel event stops it with ilp.Cancelled
arrays, goal, mounts = ilp_blender.export.scene_and_goal(bpy.context, s)
job = ilp_blender._Job(arrays, goal, ilp_blender.solve_options(s, mounts))
job.cancel.set()
job.thread.start()
job.thread.join(timeout=30)
assert not job.thread.is_alive() and job.result is None
assert isinstance(job.error, ilp_blender._ilp().Cancelled), repr(job.error)
print("cancelled job:", repr(job.error))
print("test_addon_cycles: ok")
