#!/usr/bin/env python3
"""Writes demo/apartment.obj + demo/apartment.mtl: the project's own six-room demo apartment.

Metres, +Y up, floor at y = 0, ceiling at y = 2.6, footprint 12 m x 9 m (x 0..12, z 0..9).
Walls are solid 0.1 m slabs (closed boxes), so rooms are separated by two faces 0.1 m apart and
light only passes through the 0.9 m x 2.1 m door openings. Floors face +Y and ceilings -Y; every
box faces outwards. Floors and ceilings are cut into ~0.5 m quads, and the floor grid also runs
along furniture edges so that no floor quad lies under a piece of furniture (a sensor there
would sit inside the box, in permanent shadow).

Names other code relies on (do not rename): materials floor, ceiling, wall, furniture; groups
floor_<room>, ceiling_<room> for room in living, kitchen, bedroom, study, bath, corridor; walls;
furniture.  Deterministic: running it twice gives identical files.

With --furnished it writes demo/apartment-furnished.obj instead: the same flat modelled as most
real models are, each room's floor one grid running under the furniture, and the furniture as
boxes without bottoms standing on it, so the floor under a sofa lies inside a closed cavity that
no installable light can reach (the case the admissible space and the reachable-sensor sampling
exist for). Same names, same MTL.

Usage: python3 demo/make_apartment.py [--furnished] [output_dir]   (default: this script's folder)
"""
import math
import os
import sys

HEIGHT = 2.6
DOOR_W, DOOR_H = 0.9, 2.1
T = 0.1  # wall thickness
CELL = 0.5  # target floor / ceiling quad size

# Interior (air) boxes of the rooms in x and z; y is 0..HEIGHT for all.
# Exterior walls occupy the outer 0.1 m of the footprint; interior walls are centred on
# x = 4.5, 7.5, 8.5 and z = 4.3, 5.5.
ROOMS = {
    "living":   (0.10, 7.45, 0.10, 4.25),
    "kitchen":  (7.55, 11.90, 0.10, 4.25),
    "corridor": (0.10, 11.90, 4.35, 5.45),
    "bedroom":  (0.10, 4.45, 5.55, 8.90),
    "study":    (4.55, 8.45, 5.55, 8.90),
    "bath":     (8.55, 11.90, 5.55, 8.90),
}

# Furniture: name -> (x0, x1, y0, y1, z0, z1). Kept 0.05 m off the walls so no face is
# coplanar with a wall face.
FURNITURE = {
    "sofa":            (0.60, 2.80, 0.0, 0.80, 0.40, 1.30),
    "table":           (4.50, 6.00, 0.0, 0.75, 1.80, 2.70),
    "kitchen_counter": (11.25, 11.85, 0.0, 0.90, 0.40, 3.60),
    "bed":             (0.60, 2.60, 0.0, 0.55, 6.60, 8.85),
    "wardrobe":        (3.60, 4.40, 0.0, 2.10, 7.30, 8.85),
    "desk":            (5.00, 6.40, 0.0, 0.75, 8.20, 8.85),
    "bathtub":         (10.20, 11.85, 0.0, 0.60, 7.10, 8.85),
}


class Obj:
    def __init__(self):
        self.vertices = []
        self.index = {}
        self.lines = []
        self.triangles = {}  # group -> triangle count

    def vertex(self, p):
        key = tuple(round(c, 6) for c in p)
        if key not in self.index:
            self.vertices.append(key)
            self.index[key] = len(self.vertices)
        return self.index[key]

    def begin(self, group, material):
        self.lines.append(f"g {group}")
        self.lines.append(f"usemtl {material}")
        self.group = group

    def quad(self, corners, normal):
        """Adds a planar quad, wound so that its right-hand normal points along `normal`."""
        a, b, c = corners[0], corners[1], corners[2]
        u = [b[i] - a[i] for i in range(3)]
        v = [c[i] - a[i] for i in range(3)]
        n = (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])
        if sum(n[i] * normal[i] for i in range(3)) < 0:
            corners = corners[::-1]
        ids = [self.vertex(p) for p in corners]
        self.lines.append("f " + " ".join(str(i) for i in ids))
        self.triangles[self.group] = self.triangles.get(self.group, 0) + 2

    def box(self, x0, x1, y0, y1, z0, z1, bottom=True):
        """An axis-aligned box, faces pointing outwards; closed unless `bottom` is False."""
        self.quad([(x0, y0, z0), (x0, y1, z0), (x0, y1, z1), (x0, y0, z1)], (-1, 0, 0))
        self.quad([(x1, y0, z0), (x1, y1, z0), (x1, y1, z1), (x1, y0, z1)], (1, 0, 0))
        if bottom:
            self.quad([(x0, y0, z0), (x1, y0, z0), (x1, y0, z1), (x0, y0, z1)], (0, -1, 0))
        self.quad([(x0, y1, z0), (x1, y1, z0), (x1, y1, z1), (x0, y1, z1)], (0, 1, 0))
        self.quad([(x0, y0, z0), (x1, y0, z0), (x1, y1, z0), (x0, y1, z0)], (0, 0, -1))
        self.quad([(x0, y0, z1), (x1, y0, z1), (x1, y1, z1), (x0, y1, z1)], (0, 0, 1))


def splits(lo, hi, extra=()):
    """Cut [lo, hi] into ~CELL pieces, also cutting at `extra` (furniture edges)."""
    n = max(1, math.ceil((hi - lo) / CELL - 1e-9))
    cuts = {round(lo + (hi - lo) * i / n, 6) for i in range(n + 1)}
    fixed = {round(e, 6) for e in extra if lo < e < hi}
    # Drop uniform cuts that would leave a sliver next to a furniture edge.
    cuts = {c for c in cuts if c in (round(lo, 6), round(hi, 6)) or all(abs(c - f) > 0.15 for f in fixed)}
    return sorted(cuts | fixed)


def horizontal_grid(obj, x0, x1, z0, z1, y, normal_y, holes=()):
    xe = [e for h in holes for e in (h[0], h[1])]
    ze = [e for h in holes for e in (h[4], h[5])]
    xs, zs = splits(x0, x1, xe), splits(z0, z1, ze)
    for i in range(len(xs) - 1):
        for k in range(len(zs) - 1):
            cx, cz = (xs[i] + xs[i + 1]) / 2, (zs[k] + zs[k + 1]) / 2
            if any(h[0] < cx < h[1] and h[4] < cz < h[5] for h in holes):
                continue
            obj.quad([(xs[i], y, zs[k]), (xs[i + 1], y, zs[k]), (xs[i + 1], y, zs[k + 1]), (xs[i], y, zs[k + 1])],
                     (0, normal_y, 0))


# Walls: (axis, centre or band, lo, hi, doors). axis "x": the wall runs along x, its thickness
# is in z (band z0..z1); axis "z": runs along z, thickness in x. Doors are (centre along the
# wall, room whose floor gets the threshold).
WALLS = [
    # exterior
    ("x", (0.0, 0.1), 0.0, 12.0, []),
    ("x", (8.9, 9.0), 0.0, 12.0, []),
    ("z", (0.0, 0.1), 0.1, 8.9, []),
    ("z", (11.9, 12.0), 0.1, 8.9, []),
    # living | kitchen
    ("z", (7.45, 7.55), 0.1, 4.25, [(2.2, "living")]),
    # living, kitchen | corridor
    ("x", (4.25, 4.35), 0.1, 11.9, [(3.4, "living"), (9.5, "kitchen")]),
    # corridor | bedroom, study, bath
    ("x", (5.45, 5.55), 0.1, 11.9, [(2.4, "bedroom"), (6.5, "study"), (10.2, "bath")]),
    # bedroom | study, study | bath
    ("z", (4.45, 4.55), 5.55, 8.9, []),
    ("z", (8.45, 8.55), 5.55, 8.9, []),
]


def wall_box(obj, axis, band, a0, a1, y0, y1):
    if axis == "x":
        obj.box(a0, a1, y0, y1, band[0], band[1])
    else:
        obj.box(band[0], band[1], y0, y1, a0, a1)


def build(furnished=False):
    obj = Obj()
    thresholds = {room: [] for room in ROOMS}
    obj.begin("walls", "wall")
    for axis, band, lo, hi, doors in WALLS:
        cursor = lo
        for centre, room in sorted(doors):
            d0, d1 = centre - DOOR_W / 2, centre + DOOR_W / 2
            wall_box(obj, axis, band, cursor, d0, 0.0, HEIGHT)
            wall_box(obj, axis, band, d0, d1, DOOR_H, HEIGHT)  # lintel
            thresholds[room].append((axis, band, d0, d1))
            cursor = d1
        wall_box(obj, axis, band, cursor, hi, 0.0, HEIGHT)

    for room, (x0, x1, z0, z1) in ROOMS.items():
        obj.begin(f"floor_{room}", "floor")
        holes = [f for f in FURNITURE.values() if x0 <= f[0] and f[1] <= x1 and z0 <= f[4] and f[5] <= z1]
        if furnished:
            holes = []  # the floor runs under the furniture
        horizontal_grid(obj, x0, x1, z0, z1, 0.0, 1, holes)
        # The floor inside the door opening belongs to one of the two rooms it joins.
        for axis, band, d0, d1 in thresholds[room]:
            if axis == "x":
                obj.quad([(d0, 0, band[0]), (d1, 0, band[0]), (d1, 0, band[1]), (d0, 0, band[1])], (0, 1, 0))
            else:
                obj.quad([(band[0], 0, d0), (band[1], 0, d0), (band[1], 0, d1), (band[0], 0, d1)], (0, 1, 0))
    for room, (x0, x1, z0, z1) in ROOMS.items():
        obj.begin(f"ceiling_{room}", "ceiling")
        horizontal_grid(obj, x0, x1, z0, z1, HEIGHT, -1)

    obj.begin("furniture", "furniture")
    for x0, x1, y0, y1, z0, z1 in FURNITURE.values():
        obj.box(x0, x1, y0, y1, z0, z1, bottom=not furnished)
    return obj


MTL = """# Materials of the libilp demo apartment (Lambertian albedo in Kd).
newmtl floor
Kd 0.60 0.45 0.30

newmtl ceiling
Kd 0.85 0.85 0.85

newmtl wall
Kd 0.75 0.75 0.72

newmtl furniture
Kd 0.50 0.35 0.25
"""


def main():
    args = sys.argv[1:]
    furnished = "--furnished" in args
    args = [a for a in args if a != "--furnished"]
    out_dir = args[0] if args else os.path.dirname(os.path.abspath(__file__))
    obj = build(furnished)
    total = sum(obj.triangles.values())
    name = "apartment-furnished.obj" if furnished else "apartment.obj"
    with open(os.path.join(out_dir, name), "w", newline="\n") as f:
        f.write("# libilp demo apartment%s, generated by demo/make_apartment.py%s (do not edit by hand).\n"
                % (" (floors under open-bottomed furniture)" if furnished else "", " --furnished" if furnished else ""))
        f.write("# Metres, +Y up, floor y = 0, ceiling y = 2.6. "
                f"{len(obj.vertices)} vertices, {total} triangles (quads in this file).\n")
        f.write("mtllib apartment.mtl\n")
        for v in obj.vertices:
            f.write("v %s %s %s\n" % tuple(("%.4f" % c).rstrip("0").rstrip(".") if c != 0 else "0" for c in v))
        for line in obj.lines:
            f.write(line + "\n")
    if not furnished:
        with open(os.path.join(out_dir, "apartment.mtl"), "w", newline="\n") as f:
            f.write(MTL)
    for group, n in obj.triangles.items():
        print(f"{group:18s} {n:5d} triangles")
    print(f"{'total':18s} {total:5d} triangles, {len(obj.vertices)} vertices")


if __name__ == "__main__":
    main()
