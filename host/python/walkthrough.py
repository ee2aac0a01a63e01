"""The walk-through of docs/python.md as one script: inside the colon phantom with two backends,
then the accelerator's cycle counters with the skip unit on and off.

    leapcast phantom colon --size 128x128x104 -o colon --prep
    PYTHONPATH=build/host/python python3 host/python/walkthrough.py colon walkthrough.png

The plot needs matplotlib (Debian python3-matplotlib); without it the figures are printed only.
"""
import json
import pathlib
import sys

import numpy as np

import leapcast


def colon_renderer(folder, backend, **params):
    """A renderer set up from the scene `leapcast phantom` wrote into `folder`."""
    scene = json.loads((folder / "scene.json").read_text())
    cam = scene["camera"]
    r = leapcast.Renderer(backend, threads=2, params=params)
    r.load_volume(str(folder / scene["volume"]["path"]))
    r.load_distance_field(str(folder / "colon.ds.nrrd"))
    r.set_camera(position=cam["position"], look_at=cam["look_at"], up=cam["up"],
                 fov_y_deg=cam["fov_deg"])
    r.set_transfer_function(scene["transfer_function"])
    r.set_lighting(**scene["lighting"])
    return r


def main(folder, plot_path=None, size=128):
    # 1. Two backends, one frame: the exact fixed-point datapath and the cycle-level model.
    exact = colon_renderer(folder, "exact")
    model = colon_renderer(folder, "systemc", pipelines="4")
    a, b = exact.render(size, size), model.render(size, size)
    print(f"exact == systemc: {np.array_equal(a, b)}; rays {model.stats['rays']}, "
          f"samples {model.stats['samples']}, leaps {model.stats['leaps']}")

    # 2. The same frame with the skip unit off: the counters say what leaping saves.
    rows = {}
    for skip in ("on", "off"):
        r = colon_renderer(folder, "systemc", pipelines="4", skip_unit=skip)
        image = r.render(size, size)
        assert np.array_equal(image, a), "the skip unit must not change the image"
        c = r.stats["counters"]
        rows[skip] = c
        print(f"skip_unit={skip}: {c['cycles']:.0f} cycles, {c['fps_modelled']:.1f} fps at "
              f"{c['clock_mhz']:.0f} MHz, {c['energy.total_uj']:.1f} uJ")
    print(f"the skip unit cuts cycles {rows['off']['cycles'] / rows['on']['cycles']:.2f}x")

    if plot_path is None:
        return
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib not found (apt-get install python3-matplotlib): no plot")
        return
    # 3. Each unit's busy and stalled cycles (summed over the pipelines), skip unit on and off.
    units = sorted(k[len("unit."):-len(".busy")] for k in rows["off"]
                   if k.startswith("unit.") and k.endswith(".busy"))
    fig, (ax0, ax1) = plt.subplots(1, 2, figsize=(11, 4.6), gridspec_kw={"width_ratios": [1, 1.7]})
    ax0.imshow(a[..., :3])
    ax0.set_title(f"exact = systemc, {size}×{size}")
    ax0.axis("off")
    y = np.arange(len(units))
    for off, skip, colour in ((-0.2, "on", "tab:blue"), (0.2, "off", "tab:orange")):
        busy = np.array([rows[skip][f"unit.{u}.busy"] for u in units]) / 1e3
        stall = np.array([rows[skip][f"unit.{u}.stall"] for u in units]) / 1e3
        ax1.barh(y + off, busy, height=0.4, color=colour, label=f"skip unit {skip}: busy")
        ax1.barh(y + off, stall, left=busy, height=0.4, color=colour, alpha=0.35,
                 label=f"skip unit {skip}: stalled")
    ax1.set_yticks(y, [u.replace("_", " ") for u in units])
    ax1.set_xlabel("thousand cycles per frame, all pipelines")
    ax1.legend(fontsize="small")
    fig.tight_layout()
    fig.savefig(plot_path, dpi=100)
    print(f"wrote {plot_path}")


if __name__ == "__main__":
    if len(sys.argv) not in (2, 3):
        sys.exit("usage: walkthrough.py PHANTOM_FOLDER [PLOT.png]")
    main(pathlib.Path(sys.argv[1]), sys.argv[2] if len(sys.argv) == 3 else None)
