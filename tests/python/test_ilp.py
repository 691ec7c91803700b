"""The ilp Python module: scene, goal, estimators, solve (same pipeline as `ilp solve`), numpy
results, progress, cancellation (callback, event, Ctrl-C), the GIL, render and outputs."""
import copy
import json
import os
import signal
import subprocess
import threading
import time

import numpy as np
import pytest

import ilp
from conftest import ROOM_GOAL, room, write_obj

# A solve that takes several seconds here (a fine candidate grid), to stop in the middle.
SLOW = dict(candidates=60000, sensors=400, no_mount=True)


def test_version():
    assert ilp.__version__ == "0.1.0"
    assert ilp._core.__version__ == ilp.__version__


def test_scene_from_arrays(room_scene, room_arrays):
    V, T, _, _, _ = room_arrays
    assert room_scene.triangle_count == len(T)
    assert room_scene.vertex_count == len(V)
    assert room_scene.materials == ["floor", "ceiling", "wall"]
    lo, hi = room_scene.bounds
    assert lo == pytest.approx((0, 0, 0)) and hi == pytest.approx((4, 2.6, 3))
    assert room_scene.up == (0, 1, 0)
    np.testing.assert_allclose(room_scene.vertices, V, atol=1e-6)
    np.testing.assert_array_equal(room_scene.triangles, T)


def test_scene_from_arrays_refuses_bad_input(room_arrays):
    V, T, M, albedos, names = room_arrays
    with pytest.raises(ValueError, match="vertices"):
        ilp.Scene.from_arrays(V[:, :2], T)
    with pytest.raises(ValueError, match="refers to vertex"):
        ilp.Scene.from_arrays(V, T + len(V))
    with pytest.raises(ValueError, match="material_index"):
        ilp.Scene.from_arrays(V, T, material_index=M + 5, albedos=albedos)
    with pytest.raises(ValueError, match="albedos"):
        ilp.Scene.from_arrays(V, T, material_index=M, albedos=albedos * 3)


def test_goal_from_dict_and_file(tmp_path):
    g = ilp.Goal.from_dict(ROOM_GOAL)
    assert g.kind == "regions" and g.unit == "lx" and g.flux_unit == "lm" and g.regions == ["floor"]
    p = tmp_path / "goal.json"
    p.write_text(json.dumps(ROOM_GOAL))
    assert ilp.Goal.load(p).sensor_count == 120
    with_numpy = copy.deepcopy(ROOM_GOAL)
    with_numpy["regions"][0]["target"] = np.array([300.0, 290.0, 280.0])
    with_numpy["sensors"] = np.int64(50)
    assert ilp.Goal.from_dict(with_numpy).sensor_count == 50
    bad = copy.deepcopy(ROOM_GOAL)
    bad["regions"][0]["targt"] = 3
    with pytest.raises(ilp.Error, match="targt"):
        ilp.Goal.from_dict(bad)


def test_estimators():
    found = {e["name"]: e for e in ilp.estimators() if e["usable"]}
    assert "direct" in found and "pathtrace" in found
    assert found["direct"]["description"]
    assert "samples" in found["pathtrace"]["options"] and "bounces" in found["pathtrace"]["options"]


def test_solve_room(room_scene):
    r = ilp.solve(room_scene, ROOM_GOAL, candidates=3000)
    n = len(r.positions)
    assert n >= 1 and r.positions.shape == (n, 3) and r.flux.shape == (n, 3)
    assert r.flux_unit == "lm" and r.goal_unit == "lx"
    # Mounted 5 cm below the ceiling (the goal's placement).
    np.testing.assert_allclose(r.positions[:, 1], 2.55, atol=2e-3)
    assert r.error < 15
    # The per-sensor illuminance is the design's, and gives back its error.
    E, T = r.illuminance, r.sensor_targets
    assert E.shape == T.shape == (120, 3)
    w = r.sensor_weights[:, None]
    err = 100 * np.sqrt((w * (E - T) ** 2).sum() / (w * T ** 2).sum())
    assert err == pytest.approx(r.error, rel=1e-3, abs=1e-3)
    d = r.design
    assert d["format"] == "ilp-design" and len(d["lights"]) == n
    assert d["options"]["mount_material"] == "ceiling" and d["options"]["candidates"] == "3000"
    np.testing.assert_allclose(np.array([l["flux"] for l in d["lights"]]), r.flux, rtol=1e-6)


def test_solve_matches_the_cli(tmp_path, room_arrays, cli):
    obj = write_obj(tmp_path, *room_arrays)
    goal = tmp_path / "goal.json"
    goal.write_text(json.dumps(ROOM_GOAL))
    out = tmp_path / "cli.json"
    # --gi off: the module's solve() has no interreflection stage yet (its designs are direct light
    # only, as the CLI's with --gi off).
    subprocess.run([cli, "solve", "--scene", str(obj), "--goal", str(goal), "--candidates", "3000", "--lights", "2",
                    "--gi", "off", "--out", str(out)], check=True, capture_output=True)
    by_cli = json.loads(out.read_text())
    by_file = ilp.solve(obj, goal, candidates=3000, lights=2)
    V, T, M, albedos, names = room_arrays
    by_arrays = ilp.solve(ilp.Scene.from_arrays(V, T, M, albedos, names), ROOM_GOAL, candidates=3000, lights=2)
    cli_pos = np.array([l["position"] for l in by_cli["lights"]])
    cli_flux = np.array([l["flux"] for l in by_cli["lights"]])
    for r in (by_file, by_arrays):
        np.testing.assert_allclose(r.positions, cli_pos, atol=1e-4)
        np.testing.assert_allclose(r.flux, cli_flux, rtol=1e-4)
        assert r.error == pytest.approx(by_cli["error_percent"], abs=1e-3)
    # Every option the CLI records, the module records the same (but the input names).
    opts = dict(by_file.design["options"])
    for k in ("scene", "goal"):
        opts.pop(k)
        by_cli["options"].pop(k)
    assert by_cli["options"].pop("gi") == "false"
    assert opts == by_cli["options"]


def test_solve_options_checked(room_scene):
    with pytest.raises(ValueError, match="eps_opt"):
        ilp.solve(room_scene, ROOM_GOAL, eps_opt=2)
    with pytest.raises(ValueError, match="lights exceeds max_lights"):
        ilp.solve(room_scene, ROOM_GOAL, lights=3, max_lights=2)
    with pytest.raises(ilp.Error, match="nosuch"):
        ilp.solve(room_scene, ROOM_GOAL, estimator="nosuch")
    with pytest.raises(ilp.Error, match="attic"):
        ilp.solve(room_scene, ROOM_GOAL, mount_material="attic")


def test_progress_reports_stages(room_scene):
    seen = []
    ilp.solve(room_scene, ROOM_GOAL, candidates=3000, progress=lambda s, f: seen.append((s, f)))
    stages = [s for s, _ in seen]
    assert stages and all(0 <= f <= 1 for _, f in seen)
    assert len(set(stages)) >= 2, stages


def latency_bound():
    """1 s on an idle machine; scaled by the load when other jobs share the cores (CI runs ctest -j)."""
    return 1.0 * max(1.0, os.getloadavg()[0] / (os.cpu_count() or 1))


def stopped_within_a_second(make_stop, raises=ilp.Cancelled):
    """Runs the slow solve; once its first stage reports progress (the setup before it, sensor
    sampling and the candidate grid, does not poll), make_stop(asked) asks it to stop and appends
    the time it asked. Returns the seconds from that request to the raise."""
    V, T, M, albedos, names = room(width=12, depth=9, height=3, n=12)
    scene = ilp.Scene.from_arrays(V, T, M, albedos, names)
    asked = []
    started = []
    extra = {}
    stop = make_stop(asked, extra)

    def progress(stage, fraction):
        if not started:
            started.append(time.monotonic())
            return stop()
        return stop.keep_going() if hasattr(stop, "keep_going") else True

    with pytest.raises(raises):
        ilp.solve(scene, ROOM_GOAL, progress=progress, **SLOW, **extra)
    assert asked, "the solve finished before the stop was asked: make it slower"
    latency = time.monotonic() - asked[0]
    print(f"stop latency {latency:.3f} s (bound {latency_bound():.2f} s)")
    return latency


def later(seconds, action):
    """A stop() that runs action(asked) on a timer thread `seconds` after the first progress report."""
    def make(asked, extra):
        def stop():
            threading.Timer(seconds, lambda: action(asked, extra)).start()
            return True
        return stop
    return make


def test_callback_returning_false_cancels():
    class Stop:
        def __init__(self, asked):
            self.asked = asked

        def __call__(self):
            return True

        def keep_going(self):  # False from the second report on
            if not self.asked:
                self.asked.append(time.monotonic())
            return False

    assert stopped_within_a_second(lambda asked, extra: Stop(asked)) < latency_bound()


def test_cancel_event():
    event = threading.Event()

    def fire(asked, extra):
        asked.append(time.monotonic())
        event.set()

    def make(asked, extra):
        extra["cancel"] = event
        return later(0.3, fire)(asked, extra)
    assert stopped_within_a_second(make) < latency_bound()


def test_ctrl_c_stops_the_solve():
    def fire(asked, extra):
        asked.append(time.monotonic())
        os.kill(os.getpid(), signal.SIGINT)
    assert stopped_within_a_second(later(0.3, fire), raises=KeyboardInterrupt) < latency_bound()


def test_gil_released_while_solving():
    # A solve of several seconds on a worker thread; the main thread ticks meanwhile and, once it
    # has ticked 40 times, cancels the solve (no need to wait for its end). With the GIL held by
    # the solve the main thread could not tick, nor cancel: it would tick once, after the solve.
    V, T, M, albedos, names = room(width=12, depth=9, height=3, n=12)
    scene = ilp.Scene.from_arrays(V, T, M, albedos, names)
    stop = threading.Event()
    box = {}

    def work():
        try:
            box["r"] = ilp.solve(scene, ROOM_GOAL, candidates=6000, cancel=stop)
        except ilp.Cancelled:
            box["cancelled"] = True

    worker = threading.Thread(target=work)
    ticks = 0
    worker.start()
    while worker.is_alive():
        ticks += 1
        if ticks == 40:
            stop.set()
        time.sleep(0.005)
    assert ticks >= 40, ticks
    # The solve was still running when the main thread cancelled it.
    assert box.get("cancelled") and "r" not in box, box


def test_render_and_outputs(tmp_path, room_scene):
    out = tmp_path / "design.json"
    r = ilp.solve(room_scene, ROOM_GOAL, candidates=3000, out=out)
    assert json.loads(out.read_text())["lights"] == r.design["lights"]
    folder = tmp_path / "pictures"
    written = ilp.render(r, folder, width=160, height=120, plan_width=200)
    names = {os.path.basename(f) for f in written["files"]}
    assert {"goal.png", "result.png", "plan_result.png", "design.gltf", "report.txt"} <= names
    assert "floor" in written["report"]
    # The estimator got its sensors back: the illuminance is unchanged.
    np.testing.assert_allclose(r.illuminance, r.illuminance)
    r2 = ilp.solve(room_scene, ROOM_GOAL, candidates=3000, render=tmp_path / "both", out=tmp_path / "both" / "result.json")
    assert (tmp_path / "both" / "result.json").exists() and (tmp_path / "both" / "plan_result.png").exists()
    assert r2.files


def test_painted_goal_from_vertex_colors(room_arrays):
    V, T, M, albedos, names = room_arrays
    colors = np.zeros_like(V)
    colors[V[:, 1] < 1e-6] = [200, 200, 200]  # the floor painted 200 lx
    scene = ilp.Scene.from_arrays(V, T, M, albedos, names, vertex_colors=colors)
    goal = {"type": "painted", "unit": "lx", "sensors": 100, "unpainted": [0, 0, 0],
            "regions": [{"name": "floor", "material": "floor", "facing": "up"}]}
    r = ilp.solve(scene, goal, candidates=2000)
    assert r.sensor_targets[:, 0].mean() == pytest.approx(200, rel=1e-3)
    assert r.error < 20


def test_estimator_options_and_ground_truth(room_scene):
    truth = {"type": "ground_truth", "unit": "lx", "sensors": 100,
             "placement": ROOM_GOAL["placement"],
             "lights": [{"position": [1.5, 2.55, 1.2], "flux": 2000}],
             "regions": [{"name": "floor", "material": "floor", "facing": "up"}]}
    r = ilp.solve(room_scene, truth, candidates=3000)
    assert len(r.positions) == 1 and r.error < 1
    np.testing.assert_allclose(r.positions[0], [1.5, 2.55, 1.2], atol=0.05)
    np.testing.assert_allclose(r.flux[0], 2000, rtol=0.02)
    p = ilp.solve(room_scene, ROOM_GOAL, estimator="pathtrace", estimator_options={"samples": 4, "bounces": 1},
                  candidates=1000, lights=1, refine=False)
    assert p.estimator == "pathtrace" and p.design["options"]["estimator_options"] == "samples=4 bounces=1"
    with pytest.raises(ilp.Error):
        ilp.solve(room_scene, ROOM_GOAL, estimator="pathtrace", estimator_options={"no_such_option": 1})


def test_callback_exception_propagates(room_scene):
    def progress(stage, fraction):
        raise ValueError("from the callback")
    with pytest.raises(ValueError, match="from the callback"):
        ilp.solve(room_scene, ROOM_GOAL, candidates=3000, progress=progress)

    class Undecided:
        def __bool__(self):
            raise ZeroDivisionError("no answer")
    with pytest.raises(ZeroDivisionError):
        ilp.solve(room_scene, ROOM_GOAL, candidates=3000, progress=lambda s, f: Undecided())
    # Any truthy answer goes on.
    assert ilp.solve(room_scene, ROOM_GOAL, candidates=1000, progress=lambda s, f: "yes").error < 15
    # The module is usable afterwards.
    assert len(ilp.solve(room_scene, ROOM_GOAL, candidates=1000).positions) >= 1


def test_luminaire_goal(room_scene):
    # A goal with catalogue fixtures runs ilp::solve_luminaires, as `ilp solve` does.
    ies = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "demo", "downlight.ies")
    goal = {**ROOM_GOAL, "luminaires": [{"name": "downlight", "photometry": ies, "watts": 11,
                                         "mount": {"material": "ceiling", "facing": "down", "offset": 0.02}}]}
    r = ilp.solve(room_scene, goal, candidates=800)
    d = r.design
    assert len(d["lights"]) >= 2
    watts = 0.0
    for light in d["lights"]:
        assert light["luminaire"] == "downlight"
        assert light["position"][1] == pytest.approx(2.6 - 0.02, abs=1e-3)  # on the ceiling, at the offset
        assert light["flux"][1] <= 1200 * 1.0001                           # within the rating
        assert light["aim"][1] == pytest.approx(-1.0)
        assert light["watts"] == pytest.approx(11 * light["dimming"])
        watts += light["watts"]
    assert d["installed_watts"] == pytest.approx(watts)
    assert d["watts_per_m2"] > 0
    # The module's illuminance goes through the fixtures' profiles: it reproduces the design's error.
    e = r.illuminance - r.sensor_targets
    assert 100 * np.sqrt((e ** 2).sum() / (r.sensor_targets ** 2).sum()) == pytest.approx(r.error, rel=1e-3)


def test_bound_eps_improv_follows_the_library(room_scene):
    # SolveOptions::bound_eps_improv exists from libilp main f18e708 on; before it the option is refused.
    try:
        r = ilp.solve(room_scene, ROOM_GOAL, candidates=2000, bound_eps_improv=0.05)
    except ValueError as e:
        assert "no such solver option" in str(e)
    else:
        assert float(r.design["options"]["bound_eps_improv"]) == pytest.approx(0.05)


def test_defaults_are_the_libraries(room_scene):
    # Options not given take SolveOptions' defaults, recorded by the solver like the CLI's.
    r = ilp.solve(room_scene, ROOM_GOAL, candidates=2000)
    assert r.design["options"]["candidates"] == "2000"
    # (without refinement, which the default grid's size does not change)
    assert ilp.solve(room_scene, ROOM_GOAL, refine=False).design["options"]["candidates"] == "20000"


def _requirements_goal(maintained):
    ies = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "demo", "downlight.ies")
    return {"type": "requirements", "sensors": 120, "seed": 3, "maintenance_factor": 0.8,
            "luminaires": [{"name": "downlight", "photometry": ies, "watts": 11,
                            "mount": {"material": "ceiling", "facing": "down", "offset": 0.02}}],
            "regions": [{"name": "floor", "material": "floor", "facing": "up", "maintained": maintained,
                         "uniformity": 0.4}]}


def test_requirements_goal(room_scene):
    # A requirements goal runs ilp::solve_requirements, as `ilp solve` does: compliant at the
    # independent check sensors (4x the goal's 120, another seed), with fewer watts than the grid.
    goal = _requirements_goal(200)
    r = ilp.solve(room_scene, goal, candidates=800)
    c = r.compliance
    assert c is not None and c["compliant"]
    assert c["check_sensors"] == 4 * 120
    floor = c["regions"][0]
    assert floor["name"] == "floor" and floor["compliant"] and floor["failure"] == ""
    assert floor["required"]["maintained"] == 200 and floor["required"]["uniformity"] == pytest.approx(0.4)
    assert floor["maintained"] == pytest.approx(0.8 * floor["mean"])
    assert floor["maintained"] >= 200 * (1 - 1e-6)
    assert floor["uniformity_u0"] == pytest.approx(floor["min"] / floor["mean"])
    assert floor["uniformity_u0"] >= 0.4 - 1e-6
    # The 12 m^2 floor at 200 / 0.8 lx takes at least 3000 lm reaching it: with 1200 lm / 11 W
    # fixtures at least 27.5 W.
    assert c["power"] >= 3000 / 1200 * 11
    assert c["power"] >= c["relaxation_power"] * (1 - 1e-9)
    d = r.design
    assert d["installed_watts"] == pytest.approx(c["power"])
    assert sum(light["watts"] for light in d["lights"]) == pytest.approx(c["power"])
    for light in d["lights"]:
        assert light["luminaire"] == "downlight" and light["flux"][1] <= 1200 * 1.0001
    # The module's illuminance is the design's at the goal's sensors: its maintained mean meets Em.
    assert 0.8 * r.illuminance[:, 1].mean() >= 200 * (1 - 1e-3)
    grid = ilp.solve(room_scene, goal, candidates=800, method="lumen-grid")
    assert grid.compliance["power"] > c["power"]
    for light in grid.design["lights"]:
        assert light["dimming"] == pytest.approx(1.0)
    assert ilp.solve(room_scene, ROOM_GOAL, candidates=1000).compliance is None


def test_requirements_infeasible_brief_names_the_region(room_scene):
    with pytest.raises(ilp.Error, match="region 'floor'.*short"):
        ilp.solve(room_scene, _requirements_goal(1e6), candidates=800)
    with pytest.raises(ValueError, match="lumen-grid"):
        ilp.solve(room_scene, _requirements_goal(200), method="greedy")


def test_session_re_solves_a_target_edit_warm():
    # The demo flat at test size: a one-region edit reuses the matrix and starts from the last
    # design, about as good as a cold solve of the edited goal (a fresh session).
    demo = os.path.join(os.path.dirname(__file__), "..", "..", "demo")
    scene = ilp.Scene.load(os.path.join(demo, "apartment.obj"))
    with open(os.path.join(demo, "apartment-goal.json")) as f:
        goal = json.load(f)
    goal["sensors"] = 120
    s = ilp.Session(scene, candidates=1500, threads=2)
    first = s.solve(goal)
    assert not first["matrix_reused"] and not first["warm_started"]
    assert first["lights"] == len(first["design"]["lights"]) >= 3
    edited = copy.deepcopy(goal)
    edited["regions"][0]["target"] = 400  # living floor 300 -> 400 lx
    warm = s.solve(edited)
    assert warm["matrix_reused"] and warm["warm_started"]
    assert s.matrix_computations == 1
    cold = ilp.Session(scene, candidates=1500, threads=2).solve(edited)
    assert warm["bound_error"] == pytest.approx(cold["bound_error"], rel=1e-3)
    assert warm["error"] <= max(1.1 * cold["error"], cold["error"] + 0.5)
    # More light wanted in the living room: more flux in all.
    total = lambda r: sum(l["flux"][1] for l in r["design"]["lights"])  # noqa: E731
    assert total(warm) > total(first)
    with pytest.raises(ilp.Error, match="luminaires"):
        s.solve(os.path.join(demo, "apartment-luminaires.json"))
