"""A floe from shapely with a line of thin ice across it, pulled until it breaks.

    pip install ./python shapely matplotlib
    python examples/python/thin_line.py [OUT_DIR]

The floe is an irregular 500 m hexagon; its west edge is named `left` and its east edge
`right`, so the paper's conditions apply: the right edge clamped, the left edge pulled by a
traction raised in steps of 5 kN/m. A 0.2 m line of thin ice crosses it from south to north
(in 1 m ice). What you should see: it breaks along the thin line at far less than the uniform
floe's load, into two pieces whose areas add up to the floe's; with matplotlib, OUT_DIR/
thin_line.png shows the phase field s on the mesh (the crack dark) and the pieces outlined.
The command line's files (summary.json, phase.png, ...) are written to OUT_DIR too.
"""

import sys
import tempfile

from shapely.geometry import Polygon, shape

import floecrack

out = sys.argv[1] if len(sys.argv) > 1 else tempfile.mkdtemp(prefix="floecrack-")

# Edge k joins vertex k and k + 1: edge 5 is the west side, edge 2 the east side.
outline = Polygon([(0, 0), (260, -30), (480, 20), (500, 330), (240, 380), (-20, 300)])
floe = floecrack.Floe.from_polygon(
    outline,
    cell_size=30.0,
    fine_cell_size=5.0,
    patches={"left": [5], "right": [2]},
    thickness=[((250.0, -60.0), (230.0, 420.0), 0.2)],
)
result = floe.ramp(start=5e3, step=5e3)
assert result.critical_load is not None, "the floe held up to the ramp's last load"

pieces = [shape(p) for p in result.pieces]
print(f"floecrack {floecrack.__version__}: {result.summary['mesh']['nodes']} nodes")
print(f"critical load {result.critical_load / 1e3:.0f} kN/m, {len(pieces)} pieces")
for p, piece in zip(result.pieces, pieces):
    print(f"  piece of {p.area:.0f} m², {p.mass / 1e6:.1f} kt, centroid "
          f"({p.centroid[0]:.0f}, {p.centroid[1]:.0f}) m")
for c in result.cracks:
    print(f"  crack of {c.length:.0f} m{' (across the floe)' if c.spans else ''}")
assert result.fractured and len(pieces) >= 2
assert abs(sum(p.area for p in pieces) - outline.area) < 1e-6 * outline.area

result.write(out)
try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print(f"results in {out} (install matplotlib for thin_line.png)")
else:
    fig, ax = plt.subplots(figsize=(6, 5))
    result.plot(ax)  # s on the mesh (tripcolor), the pieces outlined
    fig.savefig(f"{out}/thin_line.png", dpi=120)
    print(f"results and thin_line.png in {out}")
