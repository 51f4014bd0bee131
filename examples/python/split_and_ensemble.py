"""The discrete-element model's question from Python, and a small ensemble.

    pip install ./python
    python examples/python/split_and_ensemble.py [OUT_DIR]

First `floecrack.split`: the floe of examples/data/split-floe.geojson (1.2 m thick, id
"floe-17") under the three contact forces of examples/data/contacts.csv, given as a numpy
array, on a coarse mesh (60 m cells, 20 m at the contacts) so that it runs in seconds. What
you should see: it holds at the given forces, one piece whose parent is "floe-17" (as
`floecrack split` without --ramp reports; README, "floecrack split").

Then `floecrack.ensemble`: eight random floes of the paper (1 km, ten thin-ice lines each) on
a coarse 20 × 20 mesh, two at a time: their critical loads as a numpy array, the same for any
number of jobs. The folder OUT_DIR/ensemble resumes if the script is run again.
"""

import json
import pathlib
import sys
import tempfile

import numpy as np

import floecrack

out = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else tempfile.mkdtemp(prefix="floecrack-"))
data = pathlib.Path(__file__).resolve().parents[1] / "data"

floe = json.loads((data / "split-floe.geojson").read_text())
contacts = np.loadtxt(data / "contacts.csv", delimiter=",", comments="#", skiprows=4)
result = floecrack.split(floe, contacts, width=40.0,
                         config={"mesh": {"cell_size": 60.0, "fine_cell_size": 20.0}})
print(f"split: {len(result.pieces)} piece(s) after {len(result.summary['steps'])} load steps")
for piece in result.pieces:
    print(f"  parent {piece.parent}: {piece.area:.0f} m², {piece.mean_thickness:.2f} m thick")
assert len(result.pieces) == 1 and result.pieces[0].parent == "floe-17"
result.write(out / "split")

study = floecrack.ensemble({"mesh": {"nx": 20, "ny": 20}}, samples=8, seed=1, jobs=2,
                           directory=out / "ensemble", progress=False)
loads = study.critical_loads
print(f"ensemble: {study.fractured} of {study.members} floes broke; critical loads "
      f"{np.nanmin(loads) / 1e3:.0f} to {np.nanmax(loads) / 1e3:.0f} kN/m, "
      f"mean {np.nanmean(loads) / 1e3:.1f} kN/m")
assert study.members == 8
print(f"results in {out}")
