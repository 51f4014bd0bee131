"""A reproducible DEM state, split in one call: `floecrack split-all` on 50 floes.

The floes are the Voronoi cells of 50 random points in a 10 km square (each cell is the
square clipped by the half-planes closer to its point than to every other point), 0.5-3 m
thick. Each floe gets 2-4 contacts where it meets a neighbour, as a discrete-element model
would report them: the point on the shared edge, a force mostly pressing into the floe
(a normal push and some friction), magnitudes drawn independently, so that a floe's forces
are not in equilibrium.

    python examples/dem/dem_state.py [--seed 1] [--floes 50] [--out out/dem-state]
                                       [--floecrack PATH] [--jobs N] [-- EXTRA split-all ARGS]

writes OUT/floes.geojson and OUT/contacts.csv, runs

    floecrack split-all OUT/floes.geojson --contacts OUT/contacts.csv --out OUT/split ...

and draws OUT/dem-state.png (the floes and their contact forces before, the pieces after)
when matplotlib is installed. Only numpy is needed to make the state.
"""

import argparse
import json
import os
import shutil
import subprocess
import sys
import time

import numpy as np

SIDE = 10_000.0  # m
# Coarse cells keep the 50-floe state to seconds per floe (the floes are ~1.4 km across).
MESH = ["--set", "mesh.cell_size=150", "--set", "mesh.fine_cell_size=50"]


def clip(polygon, a, b):
    """The part of `polygon` (an (n, 2) array, counter-clockwise) where a . x <= b."""
    out = []
    n = len(polygon)
    for k in range(n):
        p, q = polygon[k], polygon[(k + 1) % n]
        fp, fq = a @ p - b, a @ q - b
        if fp <= 0:
            out.append(p)
        if fp * fq < 0:
            out.append(p + (q - p) * (fp / (fp - fq)))
    return np.array(out)


def voronoi_cells(points):
    """The Voronoi cell of each point, clipped to the square [0, SIDE]^2."""
    square = np.array([[0.0, 0.0], [SIDE, 0.0], [SIDE, SIDE], [0.0, SIDE]])
    cells = []
    for i, p in enumerate(points):
        cell = square
        for j, q in enumerate(points):
            if i != j:
                # Closer to p than to q: (q - p) . x <= (|q|^2 - |p|^2) / 2.
                cell = clip(cell, q - p, 0.5 * (q @ q - p @ p))
        cells.append(cell)
    return cells


def shared_edges(cells, tol=1e-6):
    """For each cell, its edges that lie on another cell's edge: (k, neighbour, a, b)."""
    edges = []
    for i, cell in enumerate(cells):
        for k in range(len(cell)):
            a, b = cell[k], cell[(k + 1) % len(cell)]
            mid = 0.5 * (a + b)
            for j, other in enumerate(cells):
                if j == i:
                    continue
                for m in range(len(other)):
                    c, d = other[m], other[(m + 1) % len(other)]
                    t = d - c
                    if np.linalg.norm(t) < tol:
                        continue
                    cross = abs(t[0] * (mid - c)[1] - t[1] * (mid - c)[0]) / np.linalg.norm(t)
                    s = (mid - c) @ t / (t @ t)
                    if cross < 1e-3 and 0 < s < 1:
                        edges.append((i, j, a, b))
    return edges


def make_state(seed, count):
    rng = np.random.default_rng(seed)
    points = rng.uniform(0.0, SIDE, size=(count, 2))
    cells = voronoi_cells(points)
    thickness = rng.uniform(0.5, 3.0, size=count)
    features = []
    for i, cell in enumerate(cells):
        ring = [[float(x), float(y)] for x, y in cell] + [[float(cell[0][0]), float(cell[0][1])]]
        features.append({"type": "Feature", "id": i + 1,
                         "properties": {"thickness": round(float(thickness[i]), 3)},
                         "geometry": {"type": "Polygon", "coordinates": [ring]}})
    by_floe = {}
    for i, j, a, b in shared_edges(cells):
        if np.linalg.norm(b - a) > 150.0:  # long enough for a contact away from the corners
            by_floe.setdefault(i, []).append((j, a, b))
    rows = []
    for i in range(count):
        edges = by_floe.get(i, [])
        k = min(len(edges), int(rng.integers(2, 5)))
        for e in rng.choice(len(edges), size=k, replace=False):
            j, a, b = edges[e]
            t = b - a
            length = np.linalg.norm(t)
            t /= length
            inward = np.array([-t[1], t[0]])  # the cell is counter-clockwise: left is inside
            at = a + t * length * rng.uniform(0.25, 0.75)
            # A DEM's contact force: a normal push from the overlap (~ thickness x width x
            # its elastic stiffness) and friction up to 0.3 of it; one in eight pulls.
            overlap = rng.uniform(0.5, 5.0)  # m of interpenetration
            push = rng.lognormal(np.log(4e7), 0.6) * thickness[i]
            sign = -0.3 if rng.uniform() < 0.125 else 1.0
            force = sign * push * inward + rng.uniform(-0.3, 0.3) * push * t
            r = at - cell.mean(axis=0)
            torque = float(r[0] * force[1] - r[1] * force[0])
            rows.append([i + 1, j + 1, force[0], force[1], at[0], at[1], torque,
                         overlap * length * 0.05])
    return {"type": "FeatureCollection", "features": features}, rows


def find_floecrack(given):
    if given:
        return given
    here = os.path.dirname(os.path.abspath(__file__))
    built = os.path.join(here, "..", "..", "target", "release", "floecrack")
    return shutil.which("floecrack") or os.path.normpath(built)


def draw(floes, rows, out, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Polygon as Patch

    pieces = json.load(open(os.path.join(out, "pieces.geojson")))
    outcome = {}
    with open(os.path.join(out, "floes.csv")) as f:
        next(f)
        for line in f:
            cols = line.strip().split(",")
            outcome[cols[0]] = cols[1]
    fig, (before, after) = plt.subplots(1, 2, figsize=(13, 6.5))
    hs = [f["properties"]["thickness"] for f in floes["features"]]
    cmap = plt.get_cmap("Blues")
    for f, h in zip(floes["features"], hs):
        ring = np.array(f["geometry"]["coordinates"][0])
        before.add_patch(Patch(ring, facecolor=cmap(0.2 + 0.7 * (h - 0.5) / 2.5),
                               edgecolor="k", lw=0.5))
    scale = 600.0 / max(np.hypot(r[2], r[3]) for r in rows)
    for r in rows:
        before.arrow(r[4] - r[2] * scale, r[5] - r[3] * scale, r[2] * scale, r[3] * scale,
                     width=25, color="tab:red", length_includes_head=True)
    before.set_title(f"{len(hs)} floes (shade: thickness 0.5-3 m) and their contact forces")
    colours = {"holds": "#cfe3f3", "splits": "#f4a261", "crushed": "#b5838d"}
    for f in pieces["features"]:
        g = f["geometry"]
        parent = str(f["properties"].get("parent"))
        if g["type"] == "Polygon":
            after.add_patch(Patch(np.array(g["coordinates"][0]), edgecolor="k", lw=0.4,
                                  facecolor=colours.get(outcome.get(parent), "w")))
        elif g["type"] == "LineString":
            line = np.array(g["coordinates"])
            after.plot(line[:, 0], line[:, 1], color="tab:red", lw=1.2)
    counts = {o: list(outcome.values()).count(o) for o in colours}
    after.set_title("pieces: " + ", ".join(f"{n} {o}" for o, n in counts.items()))
    for ax in (before, after):
        ax.set_xlim(0, SIDE)
        ax.set_ylim(0, SIDE)
        ax.set_aspect("equal")
        ax.set_xlabel("x (m)")
    fig.tight_layout()
    fig.savefig(path, dpi=90)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--floes", type=int, default=50)
    parser.add_argument("--out", default="out/dem-state")
    parser.add_argument("--floecrack", default=None)
    parser.add_argument("--jobs", default=None)
    parser.add_argument("extra", nargs="*", help="more split-all arguments (after --)")
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)
    floes, rows = make_state(args.seed, args.floes)
    with open(os.path.join(args.out, "floes.geojson"), "w") as f:
        json.dump(floes, f)
    with open(os.path.join(args.out, "contacts.csv"), "w") as f:
        f.write(f"# a DEM state from examples/dem/dem_state.py --seed {args.seed}\n")
        f.write("floe_id,other_id,Fx,Fy,px,py,torque,overlap\n")
        for r in rows:
            f.write(f"{r[0]},{r[1]}," + ",".join(repr(float(x)) for x in r[2:]) + "\n")
    split = os.path.join(args.out, "split")
    command = [find_floecrack(args.floecrack), "split-all",
               os.path.join(args.out, "floes.geojson"),
               "--contacts", os.path.join(args.out, "contacts.csv"),
               "--out", split] + MESH + args.extra
    if args.jobs:
        command += ["--jobs", args.jobs]
    print(" ".join(command))
    started = time.perf_counter()
    subprocess.run(command, check=True)
    print(f"split-all: {time.perf_counter() - started:.1f} s for {args.floes} floes")
    try:
        draw(floes, rows, split, os.path.join(args.out, "dem-state.png"))
        print(f"picture: {os.path.join(args.out, 'dem-state.png')}")
    except ImportError:
        print("matplotlib is not installed: no picture", file=sys.stderr)


if __name__ == "__main__":
    main()
