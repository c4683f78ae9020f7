# %% [markdown]
# # kiri from Python: simulate the paper's disc, design for the hemisphere
#
# A notebook as a script: each `# %%` is a cell (VS Code, Jupyter with jupytext, Spyder run
# them one by one). Run it whole from the repository root with
#
#     python docs/python_example.py
#
# which writes the three pictures committed in docs/img/ (python_paper_disc.png,
# python_hemisphere_design.png, python_cut_pattern.png); with `KIRI_EXAMPLE_OUT=DIR` they go
# to DIR instead (the test `crates/kiri-py/tests/test_example.py` runs it so in CI).
# It takes about half a minute. Install the package first: `pip install ./crates/kiri-py
# matplotlib`.

# %%
import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only; drop this line in a notebook
import matplotlib.pyplot as plt
import numpy as np
from mpl_toolkits.mplot3d.art3d import Poly3DCollection

import kiri

ROOT = Path(__file__).resolve().parents[1]
OUT = Path(os.environ.get("KIRI_EXAMPLE_OUT", ROOT / "docs" / "img"))
OUT.mkdir(parents=True, exist_ok=True)


def draw_sheet(ax, vertices, faces, colours, title):
    """A triangulated surface in 3D with one colour per face, at equal axis scales."""
    ax.add_collection3d(
        Poly3DCollection(vertices[faces], facecolors=colours, edgecolor="k", linewidth=0.1)
    )
    lo, hi = vertices.min(axis=0), vertices.max(axis=0)
    centre, half = (lo + hi) / 2, (hi - lo).max() / 2
    for set_lim, c in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), centre):
        set_lim(c - half, c + half)
    ax.set_box_aspect((1, 1, 1))
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_zlabel("z (mm)")
    ax.set_title(title)


# %% [markdown]
# ## 1. The paper's kirigami disc
# Ten wedge gaps (dθ = 0.1 rad from r̄ = 0.4 to the rim) in the unstretched top layer of a
# 20 mm disc, released from λ = 1.15, on a 1.5 mm mesh: `kiri.simulate` takes the design
# file and the command line's overrides (`lambda_` for `--lambda`).

# %%
paper = kiri.simulate(ROOT / "targets/designs/paper-kirigami.json", lambda_=1.15, edge_mm=1.5)
s = paper.summary
print(paper)
print(f"H = {s['height_mm']:.4f} mm, mode k = {s['mode_k']}, energy {paper.energy:.6e} kPa·mm³")
print("vertices", paper.vertices.shape, paper.vertices.dtype, "faces", paper.faces.shape)

# %%
fig = plt.figure(figsize=(6.4, 5.2))
ax = fig.add_subplot(projection="3d")
# Faces with the top layer in blue, the gaps (bottom layer only) in orange.
colours = np.where(paper.coverage[:, None] > 0.5, [0.35, 0.55, 0.85], [0.95, 0.6, 0.25])
draw_sheet(
    ax,
    paper.vertices,
    paper.faces,
    colours,
    f"paper disc, λ = 1.15: H = {s['height_mm']:.2f} mm, stable = {paper.stable}",
)
ax.view_init(elev=25, azim=-60)
fig.tight_layout()
fig.savefig(OUT / "python_paper_disc.png", dpi=110)
plt.close(fig)

# %% [markdown]
# ## 2. A design for the hemisphere, on a coarse mesh
# One cut count (n_c = 8) and three SQP steps on a 3 mm design mesh, verified on a 2 mm
# mesh: seconds instead of the minutes of the full search (`kiri-design --target
# targets/hemisphere.obj`), and the same numbers as the command line with the same
# options. It does not reach the 5% tolerance (`result.message` says why); the full search
# gets closer (results/hemisphere/report.md).

# %%
result = kiri.design(
    ROOT / "targets/hemisphere.obj",
    n_c=8,
    polish=1,
    first_round=2,
    finalists=1,
    max_iterations=3,
    edge_mm=3.0,
    verify_edge_mm=2.0,
)
r = result.result
print(result)
print(result.message)
design = {k: v for k, v in result.design.items() if k != "result"}
print("pattern", design["pattern"], "λ =", design["lambda"], "R =", design["radius_mm"])
print(f"verified: {r['verified']['distances']['rms_mm']:.3f} mm RMS, stable = {r['verified']['stable']}")

# %%
shape, faces = result.shape
fig = plt.figure(figsize=(6.4, 5.2))
ax = fig.add_subplot(projection="3d")
per_face = result.distances[faces].mean(axis=1)
colours = plt.cm.viridis(per_face / per_face.max())
draw_sheet(
    ax,
    shape,
    faces,
    colours,
    f"design n_c = {r['n_c']}, λ = {r['lambda']:.3f}: RMS "
    f"{r['verified']['distances']['rms_mm']:.2f} mm to the hemisphere",
)
ax.view_init(elev=20, azim=-60)
m = plt.cm.ScalarMappable(cmap="viridis", norm=plt.Normalize(0, per_face.max()))
fig.colorbar(m, ax=ax, shrink=0.6, label="distance to the target (mm)")
fig.tight_layout()
fig.savefig(OUT / "python_hemisphere_design.png", dpi=110)
plt.close(fig)

# %% [markdown]
# ## 3. Its cut pattern
# The design dict is a design file: simulated flat-side-up it gives the disc's conforming
# mesh, whose per-face coverage is the cut pattern (what `cuts.svg` draws for the cutter;
# `result.save(DIR)` writes it, with `cuts.dxf` and the rest of the command's files).

# %%
flat = kiri.simulate(design, edge_mm=1.0, lambda_=1.0)
xy, tri = flat.reference_vertices, flat.faces
fig, ax = plt.subplots(figsize=(5.6, 5.6))
ax.tripcolor(xy[:, 0], xy[:, 1], tri, facecolors=flat.coverage, cmap="Blues", vmin=-0.3, vmax=1.0)
p = design["pattern"]
ax.set_title(
    f"top layer: {p['n_c']} gaps of {p['gap_rad']:.3f} rad from r̄ = {p['inner_ratio']:.3f}, "
    f"R = {design['radius_mm']:.2f} mm",
    fontsize=9,
)
ax.set_aspect("equal")
ax.set_xlabel("x (mm)")
ax.set_ylabel("y (mm)")
fig.tight_layout()
fig.savefig(OUT / "python_cut_pattern.png", dpi=110)
plt.close(fig)
print("pictures in", OUT)
