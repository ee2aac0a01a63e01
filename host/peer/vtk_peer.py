#!/usr/bin/python3
"""Side-by-side peer benchmark: leapcast's software renderer against VTK's
vtkFixedPointVolumeRayCastMapper on the same volume, view, TF, image size, step and thread
count, both images measured against leapcast's ground-truth renderer (--backend reference).

A benchmark, not part of the product: VTK is only this script's peer. Run it through run.sh,
which installs the Debian packages it needs and starts an X server for VTK's render window.
See docs/peer.md.
"""

import argparse
import csv
import datetime
import hashlib
import json
import os
import platform
import statistics
import subprocess
import sys
import time

import numpy as np
import vtk
from vtk.util import numpy_support

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))

# The "wall" preset of driver/src/transfer_function.cpp, written out so both renderers get the
# very same points: leapcast receives them as an explicit TF in its scene, VTK as its colour and
# opacity functions. check_tf_matches_preset() fails the run if the preset has drifted.
WALL_TF = [
    # hu, r, g, b, opacity per mm
    (-600.0, 0.85, 0.45, 0.38, 0.0),
    (-350.0, 0.92, 0.62, 0.52, 0.9),
    (200.0, 0.95, 0.75, 0.65, 1.0),
    (3071.0, 1.0, 1.0, 1.0, 1.0),
]

# VTK's fixed-point compositing stops a ray once its remaining transparency drops below
# 0xff / 0x8000 (VTKKWRCHelper_CompositeColorAndCheckEarlyTermination), i.e. at opacity ~0.992.
VTK_ERT = 1.0 - 255.0 / 32768.0

# The half-angle of the central cone where the extra PSNR is measured.
CENTRE_DEG = 10.0


def log(msg):
    print(msg, flush=True)


def fail(msg):
    print("vtk_peer: error: " + msg, file=sys.stderr)
    sys.exit(1)


# ---------------------------------------------------------------------------------------------
# Files


def read_nrrd(path):
    """The raw little-endian int16 NRRD that `leapcast phantom` writes, as vtkImageData.

    Debian's VTK replaces vtkNrrdReader with an MPI reader that fails without MPI, so the header
    is parsed here; anything but the layout leapcast writes is refused rather than guessed."""
    with open(path, "rb") as f:
        data = f.read()
    end = data.find(b"\n\n")
    if not data.startswith(b"NRRD") or end < 0:
        fail(path + ": not an attached-header NRRD")
    fields = {}
    for line in data[:end].decode("ascii").splitlines()[1:]:
        if line.startswith("#") or ":" not in line:
            continue
        key, value = line.split(":", 1)
        fields[key.strip()] = value.strip().strip("=").strip()
    want = {"type": "short", "dimension": "3", "encoding": "raw", "endian": "little"}
    for k, v in want.items():
        if fields.get(k) != v:
            fail("%s: %s is '%s', this script reads only %s" % (path, k, fields.get(k), v))
    for k in ("sizes", "space directions"):
        if k not in fields:
            fail("%s: no '%s' field" % (path, k))
    dims = [int(x) for x in fields["sizes"].split()]
    vecs = [[float(c) for c in v.strip("()").split(",")]
            for v in fields["space directions"].replace(") (", ")|(").split("|")]
    for a in range(3):
        for b in range(3):
            if a != b and vecs[a][b] != 0.0:
                fail(path + ": space directions are not axis-aligned")
    spacing = [vecs[a][a] for a in range(3)]
    origin = [float(c) for c in fields.get("space origin", "(0,0,0)").strip("()").split(",")]
    voxels = np.frombuffer(data, dtype="<i2", offset=end + 2)
    if voxels.size != dims[0] * dims[1] * dims[2]:
        fail("%s: %d voxels for sizes %s" % (path, voxels.size, dims))
    image = vtk.vtkImageData()
    image.SetDimensions(*dims)
    image.SetSpacing(*spacing)
    image.SetOrigin(*origin)
    # x varies fastest in both NRRD and vtkImageData.
    arr = numpy_support.numpy_to_vtk(voxels.astype(np.int16), deep=True,
                                     array_type=vtk.VTK_SHORT)
    arr.SetName("hu")
    image.GetPointData().SetScalars(arr)
    return image, dims, spacing, origin


def read_png(path):
    """An image file as an H x W x C uint8 array, row 0 at the top."""
    r = vtk.vtkPNGReader()
    r.SetFileName(path)
    r.Update()
    im = r.GetOutput()
    w, h, _ = im.GetDimensions()
    if w == 0:
        fail(path + ": cannot read")
    a = numpy_support.vtk_to_numpy(im.GetPointData().GetScalars())
    return a.reshape(h, w, -1)[::-1].copy()  # VTK images start at the bottom row


def write_png(path, rgb):
    h, w, c = rgb.shape
    im = vtk.vtkImageData()
    im.SetDimensions(w, h, 1)
    arr = numpy_support.numpy_to_vtk(np.ascontiguousarray(rgb[::-1]).reshape(-1, c), deep=True,
                                     array_type=vtk.VTK_UNSIGNED_CHAR)
    im.GetPointData().SetScalars(arr)
    wr = vtk.vtkPNGWriter()
    wr.SetFileName(path + ".tmp.png")
    wr.SetInputData(im)
    wr.Write()
    os.replace(path + ".tmp.png", path)


def write_text(path, text):
    with open(path + ".tmp", "w") as f:
        f.write(text)
    os.replace(path + ".tmp", path)


def centre_mask(size, fov_deg, max_deg):
    """Pixels whose ray is within max_deg of the view axis (square image, vertical fov)."""
    t = np.tan(np.radians(fov_deg) / 2.0)
    c = (2.0 * (np.arange(size) + 0.5) / size - 1.0) * t
    x, y = np.meshgrid(c, c)
    return np.sqrt(x * x + y * y) <= np.tan(np.radians(max_deg))


def psnr_rgb(truth, test, mask=None):
    """PSNR over the RGB channels, peak 255: the metric of host/accuracy (premultiplied colour,
    which is what a renderer composites over a black background)."""
    d = truth[..., :3].astype(np.float64) - test[..., :3].astype(np.float64)
    if mask is not None:
        d = d[mask]
    mse = float(np.mean(d * d))
    return float("inf") if mse == 0 else 10.0 * np.log10(255.0 * 255.0 / mse)


# ---------------------------------------------------------------------------------------------
# leapcast


def run(cmd, **kw):
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, **kw)
    if p.returncode != 0:
        fail("command failed (%d): %s\n%s" % (p.returncode, " ".join(cmd), p.stdout[-2000:]))
    return p.stdout


def write_scene(base, path, size, shading, ert, backend="software"):
    s = json.loads(json.dumps(base))
    s["transfer_function"] = {"name": "wall", "points": [list(p) for p in WALL_TF]}
    s["effects"]["shading"] = shading
    s["effects"]["early_termination"] = ert
    s["image"] = {"width": size, "height": size}
    s["backend"] = backend
    s["method"] = "leap"
    write_text(path, json.dumps(s, indent=2) + "\n")
    return s


def render_ours(leapcast, scene, out_png, stats, threads, frames, extra=()):
    run([leapcast, "render", scene, "-o", out_png, "--stats", stats, "--threads", str(threads),
         "--frames", str(frames)] + list(extra))
    with open(stats) as f:
        st = json.load(f)
    return st, st.get("frame_ms", [st["ms"]])


def check_tf_matches_preset(leapcast, base, work, threads):
    """The explicit WALL_TF must render exactly like the built-in preset."""
    a = os.path.join(work, "tfcheck_points.json")
    write_scene(base, a, 64, "phong", 0.95)
    render_ours(leapcast, a, os.path.join(work, "tfcheck_points.png"),
                os.path.join(work, "tfcheck_points.stats.json"), threads, 1)
    render_ours(leapcast, a, os.path.join(work, "tfcheck_preset.png"),
                os.path.join(work, "tfcheck_preset.stats.json"), threads, 1, ["--tf", "wall"])
    if not np.array_equal(read_png(os.path.join(work, "tfcheck_points.png")),
                          read_png(os.path.join(work, "tfcheck_preset.png"))):
        fail("WALL_TF in vtk_peer.py no longer matches the 'wall' preset; update it")


# ---------------------------------------------------------------------------------------------
# VTK


class VtkPeer:
    def __init__(self, image, threads, step_mm, lighting, camera):
        vtk.vtkMultiThreader.SetGlobalMaximumNumberOfThreads(threads)
        vtk.vtkMultiThreader.SetGlobalDefaultNumberOfThreads(threads)

        ctf = vtk.vtkColorTransferFunction()
        otf = vtk.vtkPiecewiseFunction()
        for hu, r, g, b, a in WALL_TF:
            ctf.AddRGBPoint(hu, r, g, b)
            otf.AddPoint(hu, a)
        ctf.ClampingOn()  # leapcast's TF is constant beyond its end points
        otf.ClampingOn()

        prop = vtk.vtkVolumeProperty()
        prop.SetColor(ctf)
        prop.SetScalarOpacity(otf)
        # Opacity is per mm in leapcast; VTK corrects it for SampleDistance / unit distance.
        prop.SetScalarOpacityUnitDistance(1.0)
        prop.SetInterpolationTypeToLinear()
        prop.DisableGradientOpacityOn()
        prop.SetAmbient(lighting["ambient"])
        prop.SetDiffuse(lighting["diffuse"])
        prop.SetSpecular(lighting["specular"])
        prop.SetSpecularPower(lighting["shininess"])
        self.prop = prop

        m = vtk.vtkFixedPointVolumeRayCastMapper()
        m.SetInputData(image)
        m.SetBlendModeToComposite()
        m.SetNumberOfThreads(threads)
        m.SetAutoAdjustSampleDistances(0)
        m.SetLockSampleDistanceToInputSpacing(0)
        m.SetSampleDistance(step_mm)
        m.SetInteractiveSampleDistance(step_mm)
        m.SetImageSampleDistance(1.0)
        m.SetMinimumImageSampleDistance(1.0)
        m.SetMaximumImageSampleDistance(1.0)
        # Off, VTK 9.1 shows an empty image from some eyes inside the volume (the colon
        # phantom's view); on, it reads the empty depth buffer (far plane, clips nothing) and
        # shows the image. On the pipe (256², unshaded) both gave the same image, bit for bit.
        m.SetIntermixIntersectingGeometry(1)
        self.mapper = m

        vol = vtk.vtkVolume()
        vol.SetMapper(m)
        vol.SetProperty(prop)

        ren = vtk.vtkRenderer()
        ren.SetBackground(0, 0, 0)
        ren.AddVolume(vol)
        # leapcast lights with one white headlight whose ambient term is ka; VTK's volume shader
        # scales ka by the light's ambient colour, which is black by default (so the automatic
        # light would give no ambient at all). It also treats every light as directional, along
        # the view axis, where leapcast lights each ray along itself: that difference remains.
        light = vtk.vtkLight()
        light.SetLightTypeToHeadlight()
        light.SetAmbientColor(1.0, 1.0, 1.0)
        light.SetDiffuseColor(1.0, 1.0, 1.0)
        light.SetSpecularColor(1.0, 1.0, 1.0)
        light.SetIntensity(1.0)
        ren.AutomaticLightCreationOff()
        ren.AddLight(light)
        ren.TwoSidedLightingOn()  # leapcast lights |N.L|, whichever way the gradient points
        self.ren = ren

        win = vtk.vtkRenderWindow()
        win.SetOffScreenRendering(1)
        win.SetMultiSamples(0)
        win.AddRenderer(ren)
        win.SetDesiredUpdateRate(0.0001)  # a still render, never an interactive one
        self.win = win

        cam = ren.GetActiveCamera()
        cam.SetPosition(*camera["position"])
        cam.SetFocalPoint(*camera["look_at"])
        cam.SetViewUp(*camera["up"])
        # Both are the vertical angle: leapcast's fov_deg and VTK's ViewAngle (UseHorizontalViewAngle
        # is off by default).
        cam.UseHorizontalViewAngleOff()
        cam.SetViewAngle(camera["fov_deg"])
        cam.OrthogonalizeViewUp()
        # leapcast's rays start at the eye; VTK's start at the near plane, so it is put close.
        cam.SetClippingRange(0.01, 2000.0)
        self.cam = cam
        self.grab = None

    def configure(self, size, shading):
        self.win.SetSize(size, size)
        if shading == "none":
            self.prop.ShadeOff()
        elif shading == "phong":
            self.prop.ShadeOn()
        else:
            fail("VTK peer: shading '%s' not compared" % shading)
        self.grab = vtk.vtkWindowToImageFilter()
        self.grab.SetInput(self.win)
        self.grab.SetInputBufferTypeToRGB()
        self.grab.ReadFrontBufferOff()

    def frame(self):
        """One still frame: (wall ms of Render(), the mapper's own TimeToDraw ms, CPU ms of this
        process, which shows whether both threads worked)."""
        self.cam.Modified()  # a new frame even though nothing moved
        c0 = time.process_time()
        t0 = time.perf_counter()
        self.win.Render()
        wall = (time.perf_counter() - t0) * 1000.0
        return wall, self.mapper.GetTimeToDraw() * 1000.0, (time.process_time() - c0) * 1000.0

    def image(self):
        self.grab.Modified()
        self.grab.Update()
        im = self.grab.GetOutput()
        w, h, _ = im.GetDimensions()
        a = numpy_support.vtk_to_numpy(im.GetPointData().GetScalars()).reshape(h, w, -1)
        return a[::-1].copy()  # the framebuffer's row 0 is the bottom


# ---------------------------------------------------------------------------------------------


def load_average():
    try:
        with open("/proc/loadavg") as f:
            return " ".join(f.read().split()[:3])
    except OSError:
        return "?"


def git_commit():
    try:
        head = subprocess.run(["git", "-C", REPO, "rev-parse", "--short=12", "HEAD"],
                              stdout=subprocess.PIPE, text=True, check=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", REPO, "status", "--porcelain", "--untracked-files=no",
                                "--", "driver", "host", "model"], stdout=subprocess.PIPE,
                               text=True, check=True).stdout.strip()
        return head + (" (with uncommitted changes in driver/host/model)" if dirty else "")
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def truth_sources_digest():
    """A digest of the sources the ground truth depends on, so a changed reference renderer is
    never measured against a stale cached truth image."""
    h = hashlib.sha1()
    for sub in ("driver/reference", "driver/include", "driver/src"):
        for root, _, files in sorted(os.walk(os.path.join(REPO, sub))):
            for name in sorted(files):
                with open(os.path.join(root, name), "rb") as f:
                    h.update(name.encode() + f.read())
    return h.hexdigest()


def side_by_side(truth, ours, peer):
    """Row 1: truth | ours | VTK. Row 2: black | 8 x |ours - truth| | 8 x |VTK - truth|."""
    h, w = truth.shape[:2]
    gap = 4
    canvas = np.full((2 * h + gap, 3 * w + 2 * gap, 3), 255, np.uint8)
    t = truth[..., :3].astype(np.int32)

    def err(x):
        return np.clip(8 * np.abs(x[..., :3].astype(np.int32) - t), 0, 255).astype(np.uint8)

    tiles = [[truth[..., :3], ours[..., :3], peer[..., :3]],
             [np.zeros_like(truth[..., :3]), err(ours), err(peer)]]
    for r in range(2):
        for c in range(3):
            y, x = r * (h + gap), c * (w + gap)
            canvas[y:y + h, x:x + w] = tiles[r][c]
    return canvas


def prepare_chest(leapcast, dicom_dir, pdir):
    """A real scan in place of a phantom: prep's airway fields and scene, and the series as the
    int16 NRRD that read_nrrd takes, which both renderers then read."""
    log("chest %s -> %s" % (dicom_dir, pdir))
    run([leapcast, "prep", dicom_dir, "-o", pdir, "--airway"])
    run([leapcast, "convert", dicom_dir, os.path.join(pdir, "chest.nrrd")])
    stem = os.path.basename(os.path.normpath(dicom_dir))
    with open(os.path.join(pdir, stem + ".scene.json")) as f:
        scene = json.load(f)
    scene["volume"]["path"] = "chest.nrrd"
    write_text(os.path.join(pdir, "scene.json"), json.dumps(scene, indent=2) + "\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--leapcast", default=os.path.join(REPO, "build-lead", "host", "app",
                                                       "leapcast"))
    ap.add_argument("--phantom", default="pipe", choices=["pipe", "colon"])
    ap.add_argument("--chest", metavar="DICOM_DIR",
                    help="instead of a phantom: this chest CT's airway (leapcast prep --airway) "
                         "from its suggested trachea view")
    ap.add_argument("--work", default=os.path.join(REPO, "build-lead", "peer"),
                    help="phantom, scenes and cached ground truth")
    ap.add_argument("--out", default=os.path.join(REPO, "build-lead", "peer", "out"),
                    help="peer.csv, peer.md and the side-by-side PNGs")
    ap.add_argument("--sizes", type=int, nargs="+", default=[256, 512])
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--shadings", nargs="+", default=["phong", "none"], choices=["phong", "none"])
    ap.add_argument("--rounds", type=int, default=5, help="alternations of the renderers")
    ap.add_argument("--frames", type=int, default=3, help="timed frames per renderer per round")
    ap.add_argument("--erts", type=float, nargs="*", default=[],
                    help="more early-termination thresholds to time leapcast at (in (0, 1]), "
                         "for the time that each step of image quality costs")
    args = ap.parse_args()
    if not os.access(args.leapcast, os.X_OK):
        fail(args.leapcast + ": no leapcast binary (build it: cmake --build build-lead --target "
             "leapcast)")
    if args.rounds < 1 or args.frames < 1 or args.threads < 1:
        fail("--rounds, --frames and --threads must be >= 1")
    os.makedirs(args.work, exist_ok=True)
    os.makedirs(args.out, exist_ok=True)

    load_before = load_average()
    started = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    # The tree's commit; the binary's build time beside it, since run.sh can skip the build.
    commit = "%s, binary built %s" % (git_commit(), datetime.datetime.fromtimestamp(
        os.path.getmtime(args.leapcast), datetime.timezone.utc).strftime("%H:%M UTC"))

    if args.chest:
        args.phantom = "chest"
    pdir = os.path.join(args.work, args.phantom)
    if not os.path.exists(os.path.join(pdir, "scene.json")):
        if args.chest:
            prepare_chest(args.leapcast, args.chest, pdir)
        else:
            log("phantom %s -> %s" % (args.phantom, pdir))
            run([args.leapcast, "phantom", args.phantom, "-o", pdir, "--prep"])
    with open(os.path.join(pdir, "scene.json")) as f:
        base = json.load(f)
    vol_path = base["volume"]["path"]
    if not os.path.isabs(vol_path):
        vol_path = os.path.join(pdir, vol_path)
    base["volume"]["path"] = vol_path
    # The scenes written below live in --work, so the fields' paths must not stay relative.
    if "distance_field" in base and not os.path.isabs(base["distance_field"]):
        base["distance_field"] = os.path.join(pdir, base["distance_field"])
    step = float(base.get("step_mm", 0.25))
    lighting = base["lighting"]
    camera = base["camera"]

    check_tf_matches_preset(args.leapcast, base, args.work, args.threads)

    image, dims, spacing, origin = read_nrrd(vol_path)
    log("volume %s: %s voxels, spacing %s mm, origin %s, HU %s" %
        (vol_path, dims, spacing, origin, image.GetScalarRange()))
    peer = VtkPeer(image, args.threads, step, lighting, camera)

    # Our two settings: the scene's own early termination, and VTK's threshold for a like-for-like
    # image comparison.
    ours_variants = [("leapcast", float(base["effects"]["early_termination"])),
                     ("leapcast ERT=VTK", round(VTK_ERT, 4))]
    for ert in args.erts:
        if not (0.0 < ert <= 1.0):
            sys.exit("vtk_peer.py: --erts: %g is not in (0, 1]" % ert)
        if all(abs(ert - e) > 1e-9 for _, e in ours_variants):
            ours_variants.append(("leapcast ERT=%g" % ert, ert))

    sources = truth_sources_digest()
    rows = []
    for shading in args.shadings:
        for size in args.sizes:
            tag = "%s_%s_%d" % (args.phantom, shading, size)
            log("== %s: %dx%d, %d threads, step %.3g mm, shading %s" %
                (args.phantom, size, size, args.threads, step, shading))

            # Ground truth, cached by the scene it renders.
            tscene = os.path.join(args.work, tag + "_truth.json")
            s = write_scene(base, tscene, size, shading, 1.0, backend="reference")
            key = hashlib.sha1((json.dumps(s, sort_keys=True) + sources).encode()).hexdigest()[:12]
            tpng = os.path.join(args.work, "truth_%s_%s.png" % (tag, key))
            if not os.path.exists(tpng):
                log("  ground truth (reference backend, slow) ...")
                t0 = time.time()
                render_ours(args.leapcast, tscene, tpng + ".tmp.png", tpng + ".stats.json",
                            args.threads, 1)
                os.replace(tpng + ".tmp.png", tpng)
                log("  ground truth in %.0f s" % (time.time() - t0))
            truth = read_png(tpng)

            scenes = []
            for name, ert in ours_variants:
                p = os.path.join(args.work, "%s_ert%s.json" % (tag, ert))
                write_scene(base, p, size, shading, ert)
                scenes.append((name, ert, p))

            peer.configure(size, shading)
            setup_wall, _, _ = peer.frame()  # gradients, shading tables, window: not timed
            log("  VTK first frame (setup, not timed) %.0f ms; clipping range %s" %
                (setup_wall, peer.cam.GetClippingRange()))

            vtk_wall, vtk_draw, vtk_cpu = [], [], []
            ours_ms = {name: [] for name, _, _ in scenes}
            ours_stats = {}
            for r in range(args.rounds):
                for _ in range(args.frames):
                    w, d, c = peer.frame()
                    vtk_wall.append(w)
                    vtk_draw.append(d)
                    vtk_cpu.append(c)
                for name, ert, p in scenes:
                    png = os.path.join(args.work, "%s_ert%s.png" % (tag, ert))
                    st, ms = render_ours(args.leapcast, p, png, png + ".stats.json",
                                         args.threads, args.frames + 1)
                    ours_ms[name] += ms[1:]  # the process's first frame bakes tables and pads Ds
                    ours_stats[name] = (st, png)
                log("  round %d: VTK %.1f ms (mapper %.1f), %s" %
                    (r + 1, statistics.median(vtk_wall[-args.frames:]),
                     statistics.median(vtk_draw[-args.frames:]),
                     ", ".join("%s %.1f ms" % (n, statistics.median(ours_ms[n][-args.frames:]))
                               for n, _, _ in scenes)))

            log("  VTK CPU / wall time per frame: %.2f (threads busy on average)" %
                (sum(vtk_cpu) / sum(vtk_wall)))
            vtk_img = peer.image()
            ours_imgs = {name: read_png(ours_stats[name][1]) for name, _, _ in scenes}
            # The comparisons that matter for the target: VTK's own pipeline time (the mapper's
            # TimeToDraw, the smaller and so the fairer-to-VTK figure) against ours.
            vtk_med = statistics.median(vtk_draw)
            vtk_wall_med = statistics.median(vtk_wall)
            vtk_psnr = psnr_rgb(truth, vtk_img)
            # Near the view axis VTK's directional headlight and leapcast's per-ray headlight
            # nearly agree, so the shaded images can be compared there as well.
            centre = centre_mask(size, camera["fov_deg"], CENTRE_DEG)
            rows.append(dict(phantom=args.phantom, size=size, threads=args.threads, step_mm=step,
                             shading=shading, renderer="VTK fixed-point", early_termination=VTK_ERT,
                             median_ms=vtk_med, wall_ms=vtk_wall_med, frames=len(vtk_draw),
                             psnr_db=vtk_psnr, psnr_centre_db=psnr_rgb(truth, vtk_img, centre),
                             vtk_over_ours=1.0))
            for name, ert, _ in scenes:
                med = statistics.median(ours_ms[name])
                rows.append(dict(phantom=args.phantom, size=size, threads=args.threads,
                                 step_mm=step, shading=shading, renderer=name,
                                 early_termination=ert, median_ms=med, wall_ms=float("nan"),
                                 frames=len(ours_ms[name]),
                                 psnr_db=psnr_rgb(truth, ours_imgs[name]),
                                 psnr_centre_db=psnr_rgb(truth, ours_imgs[name], centre),
                                 vtk_over_ours=vtk_med / med))
            write_png(os.path.join(args.out, "peer_%s.png" % tag),
                      side_by_side(truth, ours_imgs["leapcast"], vtk_img))
            write_png(os.path.join(args.out, "vtk_%s.png" % tag), vtk_img)
            for r_ in rows[-3:]:
                log("  %-18s %8.1f ms  PSNR %6.2f dB  VTK/this %.2fx" %
                    (r_["renderer"], r_["median_ms"], r_["psnr_db"], r_["vtk_over_ours"]))

    load_after = load_average()
    fields = ["phantom", "size", "threads", "step_mm", "shading", "renderer", "early_termination",
              "median_ms", "wall_ms", "frames", "psnr_db", "psnr_centre_db",
              "vtk_over_ours"]
    with open(os.path.join(args.out, "peer.csv.tmp"), "w", newline="") as f:
        wr = csv.DictWriter(f, fieldnames=fields)
        wr.writeheader()
        for r_ in rows:
            wr.writerow({k: (("%.4f" % v) if isinstance(v, float) else v) for k, v in r_.items()})
    os.replace(os.path.join(args.out, "peer.csv.tmp"), os.path.join(args.out, "peer.csv"))

    md = ["Measured %s at leapcast %s; VTK %s; %s, %d CPUs; load average %s before, %s after." %
          (started, commit, vtk.vtkVersion.GetVTKVersion(), platform.processor() or
           platform.machine(), os.cpu_count(), load_before, load_after),
          "%d rounds x %d frames per renderer, alternating; medians. VTK ms is the mapper's "
          "TimeToDraw (Render() wall time beside it)." % (args.rounds, args.frames), "",
          "| image | shading | renderer | ERT | median ms | VTK Render() ms | PSNR vs truth dB | "
          "PSNR, rays within %g° of the axis | VTK / this |" % CENTRE_DEG,
          "|---|---|---|---|---|---|---|---|---|"]
    for r_ in rows:
        md.append("| %d² | %s | %s | %.3f | %.1f | %s | %.2f | %.2f | %.2fx |" %
                  (r_["size"], r_["shading"], r_["renderer"], r_["early_termination"],
                   r_["median_ms"], "" if r_["wall_ms"] != r_["wall_ms"] else
                   "%.1f" % r_["wall_ms"], r_["psnr_db"], r_["psnr_centre_db"],
                   r_["vtk_over_ours"]))
    write_text(os.path.join(args.out, "peer.md"), "\n".join(md) + "\n")
    log("\n" + "\n".join(md))
    log("\nwrote %s/peer.csv, peer.md and peer_*.png" % args.out)


if __name__ == "__main__":
    main()
