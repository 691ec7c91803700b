"""libilp for Blender: mark lighting goals on materials, objects or a painted colour attribute,
solve for the lights with libilp, and get them as Blender lights that Cycles renders with the
designed illuminance.

Units (the convention this add-on writes): a design's light of flux Phi [lm] (goal in lx)
becomes a point lamp of power P = max-channel Phi, *numerically* in W, colour = Phi / max channel,
radius 0. A Cycles point lamp of power P gives E = P cos / (4 pi d^2) W/m^2, the irradiance the
design predicts in lx, so a Cycles render (direct light) reads the design's lux as W/m^2. This is
not Blender's glTF importer convention (W = Phi / 683 with a 0.25 m radius). A radius > 0 makes
the lamp a sphere that sits partly in the ceiling and changes the result (warning in the panel).
"""
bl_info = {
    "name": "libilp inverse lighting",
    "author": "libilp",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "Properties > Scene / Material / Object > libilp",
    "description": "Where to put lights and how bright, from illuminance goals (libilp)",
    "category": "Lighting",
}

import json
import threading

import bpy

from . import export
from .export import COLLECTION_NAME


def _ilp():
    import ilp  # the libilp Python module (PYTHONPATH=<build>/python or an installed package)
    return ilp


# ---------------------------------------------------------------------------------------------
# Properties


class IlpGoal(bpy.types.PropertyGroup):
    enabled: bpy.props.BoolProperty(name="Goal", description="These surfaces are a goal region")
    target: bpy.props.FloatProperty(name="Illuminance", description="Wanted illuminance (lx)", default=300.0,
                                    min=0.0, soft_max=2000.0)
    color: bpy.props.FloatVectorProperty(name="Colour", subtype="COLOR", size=3, min=0.0, max=1.0,
                                         default=(1.0, 1.0, 1.0),
                                         description="Relative colour of the wanted light (max channel = illuminance)")
    weight: bpy.props.FloatProperty(name="Weight", default=1.0, min=0.0)
    keep_dark: bpy.props.BoolProperty(name="Keep dark", description="Target 0: keep light off these surfaces")
    facing: bpy.props.EnumProperty(name="Facing", default="up", items=[
        ("", "Any", "both sides, the one facing enclosed space"), ("up", "Up", "floors, tables"),
        ("down", "Down", "ceilings"), ("horizontal", "Walls", "vertical surfaces")])


class IlpMaterialMount(bpy.types.PropertyGroup):
    mount: bpy.props.BoolProperty(name="Mount lights here",
                                  description="Lights are mounted on surfaces of this material (e.g. ceilings)")


_estimator_cache = []  # Blender needs the enum items kept alive; the plugins are looked up once


def _estimator_items(self, context):
    if not _estimator_cache:
        try:
            found = [(e["name"], e["description"]) for e in _ilp().estimators() if e["usable"]]
        except Exception:  # noqa: BLE001 - the panel says that ilp is missing
            found = []
        found = found or [("direct", "Embree shadow rays")]
        _estimator_cache.extend((n, n, d or ("libilp estimator " + n)) for n, d in found)
    return _estimator_cache


class IlpSettings(bpy.types.PropertyGroup):
    estimator: bpy.props.EnumProperty(name="Estimator", items=_estimator_items,
                                      description="direct: direct light only; pathtrace: with interreflection")
    goal_mode: bpy.props.EnumProperty(name="Goal", default="REGIONS", items=[
        ("REGIONS", "Materials / objects", "regions marked in the Material and Object tabs"),
        ("PAINTED", "Painted attribute", "a colour attribute painted on meshes is the target (the paper's painted goal)")])
    paint_attribute: bpy.props.StringProperty(name="Attribute", default="Color",
                                              description="Colour attribute holding the painted goal")
    paint_scale: bpy.props.FloatProperty(name="Scale (lx)", default=500.0, min=0.0,
                                         description="Illuminance of a painted colour of 1.0")
    sensors: bpy.props.IntProperty(name="Sensors", default=500, min=1, max=1000000)
    candidates: bpy.props.IntProperty(name="Candidates", default=20000, min=10, max=10000000)
    max_lights: bpy.props.IntProperty(name="Max lights", default=0, min=0, description="0: no limit")
    mount_facing: bpy.props.EnumProperty(name="Mount facing", default="down", items=[
        ("", "Any", ""), ("down", "Down", "ceilings"), ("up", "Up", "floors"), ("horizontal", "Walls", "")])
    mount_offset: bpy.props.FloatProperty(name="Offset", default=0.05, min=0.0, unit="LENGTH")
    use_box: bpy.props.BoolProperty(name="Box", description="Lights only inside this box")
    box_min: bpy.props.FloatVectorProperty(name="Min", size=3, subtype="XYZ", unit="LENGTH")
    box_max: bpy.props.FloatVectorProperty(name="Max", size=3, subtype="XYZ", unit="LENGTH", default=(1, 1, 1))
    lamp_radius: bpy.props.FloatProperty(name="Lamp radius", default=0.0, min=0.0, unit="LENGTH",
                                         description="Radius of the Blender lamps; 0 reproduces the design")
    running: bpy.props.BoolProperty(default=False)
    status: bpy.props.StringProperty(default="")


# ---------------------------------------------------------------------------------------------
# Solving


class _Job:
    """A solve on a background thread (the ilp module releases the GIL while it runs)."""

    def __init__(self, scene_arrays, goal, options):
        self.cancel = threading.Event()
        self.stage, self.fraction = "starting", 0.0
        self.result, self.error = None, None
        self.thread = threading.Thread(target=self._run, args=(scene_arrays, goal, options), daemon=True)

    def _progress(self, stage, fraction):
        self.stage, self.fraction = stage, fraction
        return not self.cancel.is_set()

    def _run(self, arrays, goal, options):
        try:
            ilp = _ilp()
            scene = ilp.Scene.from_arrays(**arrays)
            self.result = ilp.solve(scene, goal, progress=self._progress, cancel=self.cancel, **options)
        except BaseException as e:  # noqa: BLE001 - reported in the UI
            self.error = e


def solve_options(settings, mount_materials):
    o = dict(estimator=settings.estimator or "direct", sensors=settings.sensors, candidates=settings.candidates,
             max_lights=settings.max_lights)
    if mount_materials:
        o.update(mount_material=mount_materials, mount_facing=settings.mount_facing or None,
                 mount_offset=settings.mount_offset)
    if settings.use_box:
        o["box"] = list(settings.box_min) + list(settings.box_max)
    return o


def write_lights(context, result, goal, settings):
    """The design as Blender point lamps in the collection COLLECTION_NAME (replaced)."""
    coll = bpy.data.collections.get(COLLECTION_NAME)
    if coll is None:
        coll = bpy.data.collections.new(COLLECTION_NAME)
        context.scene.collection.children.link(coll)
    for obj in list(coll.objects):
        data = obj.data
        bpy.data.objects.remove(obj, do_unlink=True)
        if data is not None and data.users == 0:
            bpy.data.lights.remove(data)
    for k, (p, flux) in enumerate(zip(result.positions, result.flux)):
        peak = float(max(flux))
        lamp = bpy.data.lights.new(f"ilp light {k + 1}", type="POINT")
        lamp.energy = peak  # P [W] numerically = flux [lm] (see the module docstring)
        lamp.color = [float(c) / peak if peak > 0 else 1.0 for c in flux]
        lamp.shadow_soft_size = settings.lamp_radius
        obj = bpy.data.objects.new(f"ilp light {k + 1}", lamp)
        obj.location = [float(x) for x in p]
        obj["ilp_flux"] = [float(c) for c in flux]
        coll.objects.link(obj)
    coll["ilp_design"] = result.design_json
    coll["ilp_goal"] = json.dumps(goal)
    coll["ilp_units"] = ("lamp power [W] = max-channel flux [lm], colour = flux / max; radius "
                         f"{settings.lamp_radius:g} m; Cycles W/m^2 = design lx")
    coll["ilp_error_percent"] = float(result.error)
    coll["ilp_sensors"] = json.dumps({
        "positions": result.sensor_positions.round(6).tolist(),
        "normals": result.sensor_normals.round(6).tolist(),
        "illuminance": result.illuminance.round(6).tolist(),
        "targets": result.sensor_targets.round(6).tolist()})
    return coll


class ILP_OT_solve(bpy.types.Operator):
    """Solve for the lights that produce the marked goal (Esc cancels)"""
    bl_idname = "ilp.solve"
    bl_label = "Solve lighting"

    wait: bpy.props.BoolProperty(name="Wait", default=False,
                                 description="Block until done (scripts, background mode)")

    _timer = None
    _job = None

    def _start(self, context):
        settings = context.scene.ilp
        arrays, goal, mounts = export.scene_and_goal(context, settings)
        self._goal = goal
        self._job = _Job(arrays, goal, solve_options(settings, mounts))
        settings.running = True
        settings.status = "solving"
        self._job.thread.start()

    def _finish(self, context):
        settings = context.scene.ilp
        settings.running = False
        job = self._job
        if context.workspace is not None:
            context.workspace.status_text_set(None)
        if job.error is not None:
            cancelled = isinstance(job.error, (_ilp().Cancelled, KeyboardInterrupt))
            settings.status = "cancelled" if cancelled else f"error: {job.error}"
            self.report({"WARNING" if cancelled else "ERROR"}, settings.status)
            return {"CANCELLED"}
        r = job.result
        write_lights(context, r, self._goal, settings)
        names = [g["name"] for g in self._goal.get("regions", [])] or ["painted surfaces"]
        means = []
        for k, name in enumerate(names):
            sel = r.sensor_regions == k
            if sel.any():
                means.append(f"{name} {r.illuminance[sel].max(axis=1).mean():.0f} lx")
        coll = bpy.data.collections[COLLECTION_NAME]
        coll["ilp_report"] = "; ".join(means)
        settings.status = (f"{len(r.positions)} lights, error {r.error:.2f} % "
                           f"(bound {r.bound_error:.2f} %), estimator {r.estimator}; " + ", ".join(means))
        self.report({"INFO"}, "libilp: " + settings.status)
        return {"FINISHED"}

    def execute(self, context):
        try:
            self._start(context)
        except Exception as e:  # noqa: BLE001
            self.report({"ERROR"}, str(e))
            context.scene.ilp.running = False
            return {"CANCELLED"}
        if self.wait or bpy.app.background:
            self._job.thread.join()
            return self._finish(context)
        wm = context.window_manager
        self._timer = wm.event_timer_add(0.2, window=context.window)
        wm.modal_handler_add(self)
        return {"RUNNING_MODAL"}

    def invoke(self, context, event):
        return self.execute(context)

    def modal(self, context, event):
        job = self._job
        if event.type == "ESC" or not context.scene.ilp.running:
            job.cancel.set()
        if event.type != "TIMER":
            return {"PASS_THROUGH"}
        if job.thread.is_alive():
            text = f"libilp: {job.stage} {100 * job.fraction:.0f} %   (Esc cancels)"
            context.workspace.status_text_set(text)
            return {"RUNNING_MODAL"}
        context.window_manager.event_timer_remove(self._timer)
        return self._finish(context)


class ILP_OT_cancel(bpy.types.Operator):
    """Cancel the running solve"""
    bl_idname = "ilp.cancel"
    bl_label = "Cancel"

    def execute(self, context):
        context.scene.ilp.running = False  # the modal operator sees it and sets the cancel event
        return {"FINISHED"}


class ILP_OT_export_design(bpy.types.Operator):
    """Write the design kept in the 'ilp design' collection as an ilp-design JSON file"""
    bl_idname = "ilp.export_design"
    bl_label = "Export design JSON"
    filepath: bpy.props.StringProperty(subtype="FILE_PATH")

    def execute(self, context):
        coll = bpy.data.collections.get(COLLECTION_NAME)
        if coll is None or "ilp_design" not in coll:
            self.report({"ERROR"}, "no design: solve first")
            return {"CANCELLED"}
        with open(bpy.path.abspath(self.filepath), "w") as f:
            f.write(coll["ilp_design"])
        return {"FINISHED"}

    def invoke(self, context, event):
        self.filepath = "design.json"
        context.window_manager.fileselect_add(self)
        return {"RUNNING_MODAL"}


# ---------------------------------------------------------------------------------------------
# Panels (Properties editor)


def _draw_goal(layout, goal):
    layout.prop(goal, "enabled")
    col = layout.column()
    col.enabled = goal.enabled
    col.prop(goal, "keep_dark")
    sub = col.column()
    sub.enabled = not goal.keep_dark
    sub.prop(goal, "target")
    sub.prop(goal, "color")
    col.prop(goal, "weight")
    col.prop(goal, "facing")


class ILP_PT_material(bpy.types.Panel):
    bl_label = "libilp goal"
    bl_space_type = "PROPERTIES"
    bl_region_type = "WINDOW"
    bl_context = "material"

    @classmethod
    def poll(cls, context):
        return context.material is not None

    def draw(self, context):
        _draw_goal(self.layout, context.material.ilp_goal)
        self.layout.prop(context.material.ilp_mount, "mount")


class ILP_PT_object(bpy.types.Panel):
    bl_label = "libilp goal"
    bl_space_type = "PROPERTIES"
    bl_region_type = "WINDOW"
    bl_context = "object"

    @classmethod
    def poll(cls, context):
        return context.object is not None and context.object.type == "MESH"

    def draw(self, context):
        _draw_goal(self.layout, context.object.ilp_goal)


class ILP_PT_scene(bpy.types.Panel):
    bl_label = "libilp lighting design"
    bl_space_type = "PROPERTIES"
    bl_region_type = "WINDOW"
    bl_context = "scene"

    def draw(self, context):
        s = context.scene.ilp
        layout = self.layout
        try:
            layout.label(text=f"libilp {_ilp().__version__}")
        except ImportError as e:
            layout.label(text=f"ilp module not found: {e}", icon="ERROR")
            return
        layout.prop(s, "goal_mode")
        if s.goal_mode == "PAINTED":
            layout.prop(s, "paint_attribute")
            layout.prop(s, "paint_scale")
        layout.prop(s, "estimator")
        layout.prop(s, "sensors")
        layout.prop(s, "candidates")
        layout.prop(s, "max_lights")
        box = layout.box()
        box.label(text="Placement: mount on materials marked 'Mount lights here'")
        box.prop(s, "mount_facing")
        box.prop(s, "mount_offset")
        box.prop(s, "use_box")
        if s.use_box:
            box.prop(s, "box_min")
            box.prop(s, "box_max")
        layout.prop(s, "lamp_radius")
        if s.lamp_radius > 0:
            layout.label(text="A radius > 0 changes the lighting: Cycles will not match the design", icon="ERROR")
        if s.running:
            layout.operator("ilp.cancel", icon="CANCEL")
        else:
            layout.operator("ilp.solve", icon="LIGHT_POINT")
        if s.status:
            layout.label(text=s.status)


classes = (IlpGoal, IlpMaterialMount, IlpSettings, ILP_OT_solve, ILP_OT_cancel, ILP_OT_export_design,
           ILP_PT_material, ILP_PT_object, ILP_PT_scene)


def register():
    for c in classes:
        bpy.utils.register_class(c)
    bpy.types.Material.ilp_goal = bpy.props.PointerProperty(type=IlpGoal)
    bpy.types.Material.ilp_mount = bpy.props.PointerProperty(type=IlpMaterialMount)
    bpy.types.Object.ilp_goal = bpy.props.PointerProperty(type=IlpGoal)
    bpy.types.Scene.ilp = bpy.props.PointerProperty(type=IlpSettings)


def unregister():
    del bpy.types.Scene.ilp
    del bpy.types.Object.ilp_goal
    del bpy.types.Material.ilp_mount
    del bpy.types.Material.ilp_goal
    for c in reversed(classes):
        bpy.utils.unregister_class(c)
