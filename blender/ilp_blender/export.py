"""The Blender scene as libilp arrays (world coordinates, Z up, metres) and the goal as a dict."""
import bpy
import numpy as np

COLLECTION_NAME = "ilp design"  # the collection the add-on writes the design into


def _albedo(mat):
    if mat is None:
        return [0.8, 0.8, 0.8]
    if mat.use_nodes and mat.node_tree is not None:
        for node in mat.node_tree.nodes:
            if node.type == "BSDF_PRINCIPLED":
                return [min(max(float(c), 0.0), 1.0) for c in node.inputs["Base Color"].default_value[:3]]
            if node.type == "BSDF_DIFFUSE":
                return [min(max(float(c), 0.0), 1.0) for c in node.inputs["Color"].default_value[:3]]
    return [min(max(float(c), 0.0), 1.0) for c in mat.diffuse_color[:3]]


def _design_objects():
    coll = bpy.data.collections.get(COLLECTION_NAME)
    return set(coll.all_objects) if coll is not None else set()


def _target(goal):
    if goal.keep_dark:
        return 0
    peak = max(goal.color)
    if peak <= 0:
        return 0
    return [goal.target * c / peak for c in goal.color]


def scene_and_goal(context, settings):
    """Returns (arrays for ilp.Scene.from_arrays, goal dict, mount material names)."""
    depsgraph = context.evaluated_depsgraph_get()
    skip = _design_objects()
    materials, material_of = [], {}
    albedos = []
    groups = []
    V, M, G, C = [], [], [], []
    painted = settings.goal_mode == "PAINTED"
    for obj in context.scene.objects:
        if obj.type != "MESH" or obj in skip or not obj.visible_get():
            continue
        ev = obj.evaluated_get(depsgraph)
        mesh = ev.to_mesh()
        try:
            mesh.calc_loop_triangles()
            nt = len(mesh.loop_triangles)
            if nt == 0:
                continue
            co = np.empty(len(mesh.vertices) * 3)
            mesh.vertices.foreach_get("co", co)
            co = co.reshape(-1, 3)
            mw = np.array(obj.matrix_world)
            world = co @ mw[:3, :3].T + mw[:3, 3]
            tv = np.empty(nt * 3, dtype=np.int64)
            mesh.loop_triangles.foreach_get("vertices", tv)
            mi = np.empty(nt, dtype=np.int64)
            mesh.loop_triangles.foreach_get("material_index", mi)
            slot_index = []
            for slot in obj.material_slots or [None]:
                mat = slot.material if slot is not None else None
                name = mat.name if mat is not None else "default"
                if name not in material_of:
                    material_of[name] = len(materials)
                    materials.append(name)
                    albedos.append(_albedo(mat))
                slot_index.append(material_of[name])
            slot_index = np.array(slot_index)
            V.append(world[tv])  # 3 vertices per triangle (colours may be per corner)
            M.append(slot_index[np.clip(mi, 0, len(slot_index) - 1)])
            G.append(np.full(nt, len(groups)))
            groups.append(obj.name)
            if painted:
                col = np.zeros((nt * 3, 3))
                attr = mesh.color_attributes.get(settings.paint_attribute)
                if attr is not None:
                    rgba = np.empty(len(attr.data) * 4)
                    attr.data.foreach_get("color", rgba)
                    rgba = rgba.reshape(-1, 4)[:, :3]
                    if attr.domain == "POINT":
                        col = rgba[tv]
                    elif attr.domain == "CORNER":
                        tl = np.empty(nt * 3, dtype=np.int64)
                        mesh.loop_triangles.foreach_get("loops", tl)
                        col = rgba[tl]
                C.append(col)
        finally:
            ev.to_mesh_clear()
    if not V:
        raise RuntimeError("no visible mesh in the scene")
    V = np.concatenate(V)
    arrays = dict(vertices=V, triangles=np.arange(len(V)).reshape(-1, 3), material_index=np.concatenate(M),
                  albedos=np.array(albedos), material_names=materials, group_index=np.concatenate(G),
                  group_names=groups, up="z", name=f"Blender scene {context.scene.name}")
    goal = {"unit": "lx", "sensors": settings.sensors}
    if painted:
        arrays["vertex_colors"] = np.concatenate(C)
        goal.update(type="painted", paint_scale=settings.paint_scale, unpainted=[0, 0, 0])
    else:
        regions = []
        for mat in bpy.data.materials:
            if mat.ilp_goal.enabled and mat.name in material_of:
                g = mat.ilp_goal
                r = {"name": "material " + mat.name, "material": mat.name, "target": _target(g), "weight": g.weight}
                if g.facing:
                    r["facing"] = g.facing
                regions.append(r)
        for obj in context.scene.objects:
            if obj.type == "MESH" and obj.ilp_goal.enabled and obj.name in groups:
                g = obj.ilp_goal
                r = {"name": "object " + obj.name, "group": obj.name, "target": _target(g), "weight": g.weight}
                if g.facing:
                    r["facing"] = g.facing
                regions.append(r)
        if not regions:
            raise RuntimeError("no goal: mark a material or object as a goal (Properties > Material / Object > libilp goal)")
        goal["regions"] = regions
    mounts = [m.name for m in bpy.data.materials if m.ilp_mount.mount and m.name in material_of]
    return arrays, goal, mounts
