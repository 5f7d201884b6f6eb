# %% [markdown]
# # Comparing the 5x5 and 7x7 active-mooring controllers
#
# This example loads the two shipped fuzzy controllers, plots their control surfaces and their
# difference, runs a small study of the default berth with each controller in active mode, and
# tabulates and plots the motion reductions against conventional moorings.
#
# Run it as a script (`python docs/examples/compare_controllers.py [OUT_DIR]`, figures written
# to OUT_DIR, default a temporary folder) or open `compare_controllers.ipynb` in Jupyter. It
# needs `fuzzymoor` (`pip install ./python`), matplotlib, and the `aqwa-harness` program
# (`cargo build --release --workspace`).

# %%
import json
import os
import sys
import tempfile
from pathlib import Path

import matplotlib

if "ipykernel" not in sys.modules:
    matplotlib.use("Agg")  # headless when run as a script
import matplotlib.pyplot as plt
import numpy as np

import fuzzymoor

ROOT = Path(fuzzymoor._native.SOURCE_TREE)
OUT = Path(sys.argv[1]) if len(sys.argv) > 1 and not sys.argv[1].startswith("-") else Path(
    tempfile.mkdtemp(prefix="compare_controllers-")
)
OUT.mkdir(parents=True, exist_ok=True)
#: Record length per job (s); a real study uses 3 h (10800 s).
DURATION = float(os.environ.get("COMPARE_DURATION", "300"))

# %% [markdown]
# ## The two controllers

# %%
controllers = {
    name: fuzzymoor.Fis.read(ROOT / "fis" / f"active_mooring_{name}.fis") for name in ("5x5", "7x7")
}
for name, fis in controllers.items():
    print(name, fis.type, fis.inputs, "->", fis.outputs, f"{fis.num_rules} rules")

# %% [markdown]
# ## Control surfaces and their difference
#
# Both controllers map the same inputs (SD, the normalised pad deviation, and its rate) to the
# same outputs (damping and stiffness factors), so their surfaces can be subtracted on one grid.

# %%
fis5 = controllers["5x5"]
(sd_lo, sd_hi), (rate_lo, rate_hi) = fis5.input_ranges
sd, rate = np.meshgrid(np.linspace(sd_lo, sd_hi, 61), np.linspace(rate_lo, rate_hi, 61))
grid = np.column_stack([sd.ravel(), rate.ravel()])
surfaces = {name: fis.eval(grid).reshape(*sd.shape, -1) for name, fis in controllers.items()}

fig, axes = plt.subplots(len(fis5.outputs), 3, figsize=(13, 4 * len(fis5.outputs)), squeeze=False)
for j, output in enumerate(fis5.outputs):
    panels = [
        ("5x5", surfaces["5x5"][..., j], "viridis"),
        ("7x7", surfaces["7x7"][..., j], "viridis"),
        ("7x7 - 5x5", surfaces["7x7"][..., j] - surfaces["5x5"][..., j], "RdBu_r"),
    ]
    for ax, (title, z, cmap) in zip(axes[j], panels):
        m = ax.pcolormesh(sd, rate, z, cmap=cmap, shading="auto")
        fig.colorbar(m, ax=ax)
        ax.set(title=f"{output}: {title}", xlabel=fis5.inputs[0], ylabel=fis5.inputs[1])
fig.tight_layout()
fig.savefig(OUT / "surfaces.png", dpi=100)

# %% [markdown]
# ## A small study with each controller in active mode
#
# The default berth's configuration names the 5x5 controller; a copy naming the 7x7 one is
# written next to the figures. Each study runs 2 peak periods x 2 seeds, conventional and
# active modes, with the same waves for both controllers (the seeds set the waves).

# %%
berth = json.loads((ROOT / "fis" / "lng_berth.json").read_text())
configs = {}
for name in controllers:
    cfg = json.loads(json.dumps(berth))
    cfg["controller"]["fis"] = str(ROOT / "fis" / f"active_mooring_{name}.fis")
    path = OUT / f"lng_berth_{name}.json"
    path.write_text(json.dumps(cfg, indent=2))
    configs[name] = path

results = {}
for name, config in configs.items():
    study = {
        "name": f"compare_{name}",
        "duration": DURATION,
        "transient": 60,
        "modes": ["conventional", "active"],
        "plugin": {"active_config": str(config), "log_decimation": 10},
        "grid": {"h4": [1.8], "tp": [9, 11], "heading": [90], "seeds": [3, 7]},
    }
    results[name] = fuzzymoor.harness.study(study, jobs=2, out=OUT / f"study_{name}")

# %% [markdown]
# ## Reductions against conventional moorings
#
# `reduction.active_vs_conventional.<metric>.mean` is the mean over seeds of the relative
# reduction of the motion metric (positive = smaller motions with the active system).

# %%
rows = []
for name, res in results.items():
    for c in res["conditions"]:
        r = c["reduction"]["active_vs_conventional"]
        rows.append((name, c["h4"], c["tp"], r["std"]["mean"], r["std"]["ci95"], r["significant"]["mean"]))
print(f"{'controller':>10} {'H4% m':>6} {'Tp s':>5} {'std red.':>9} {'ci95':>7} {'signif. red.':>13}")
for row in rows:
    print(f"{row[0]:>10} {row[1]:>6} {row[2]:>5} {row[3]:>9.3f} {row[4]:>7.3f} {row[5]:>13.3f}")

fig, ax = plt.subplots(figsize=(7, 4))
tps = sorted({r[2] for r in rows})
width = 0.35
for k, name in enumerate(results):
    means = [next(r[3] for r in rows if r[0] == name and r[2] == tp) for tp in tps]
    errs = [next(r[4] for r in rows if r[0] == name and r[2] == tp) for tp in tps]
    ax.bar(np.arange(len(tps)) + (k - 0.5) * width, means, width, yerr=errs, capsize=4, label=name)
ax.set_xticks(np.arange(len(tps)), [f"Tp {tp:g} s" for tp in tps])
ax.set(ylabel="reduction of motion std vs conventional", title="Active mooring: 5x5 vs 7x7")
ax.axhline(0, color="black", linewidth=0.8)
ax.legend()
fig.tight_layout()
fig.savefig(OUT / "reductions.png", dpi=100)
print(f"figures in {OUT}")
