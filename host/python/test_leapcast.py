"""pytest for the Python module (run by CTest as python_test, PYTHONPATH = the module's folder)."""
import math
import os

import numpy as np
import pytest

import leapcast

HAS_HW = os.environ.get("LEAPCAST_HAS_HW", "ON").upper() in ("ON", "1", "TRUE", "YES")
SPACING = (1.0, 1.0, 1.5)  # x, y, z mm
ORIGIN = (-20.0, -20.0, 0.0)


def tube():
    """An air tube (radius 11 mm, winding in y) in soft tissue, with its lumen mask."""
    z, y, x = np.meshgrid(np.arange(32), np.arange(40), np.arange(40), indexing="ij")
    r = np.hypot(x - 19.5, y - 19.5 + 3.0 * np.sin(z / 6.0))
    lumen = (r < 11.0).astype(np.uint8)
    hu = np.where(lumen == 1, -1000, 60).astype(np.int16)
    return hu, lumen


def scene(backend, **params):
    hu, lumen = tube()
    r = leapcast.Renderer(backend, threads=2, params=params)
    r.set_volume(hu, spacing=SPACING, origin=ORIGIN)
    r.set_distance_field(leapcast.euclidean_distance(lumen, SPACING), lumen_max_hu=-1000)
    r.set_transfer_function("wall")
    r.set_lighting(ambient=0.2, diffuse=0.7, specular=0.3, shininess=16.0)
    r.set_effects(shading="phong", leap="leap", step_mm=0.5)
    r.set_camera(position=(0.0, 0.0, 6.0), look_at=(0.0, 2.0, 30.0), fov_y_deg=75.0)
    return r


def test_backends_listed():
    names = leapcast.backends()
    assert {"software", "exact", "reference"} <= set(names)
    assert ({"systemc", "rtl"} <= set(names)) == HAS_HW


def test_render_is_rgba_and_stats_count_the_frame():
    r = scene("software")
    img = r.render(48, 32)
    assert img.shape == (32, 48, 4) and img.dtype == np.uint8
    s = r.stats
    assert s["backend"] == "software" and s["method"] == "leap"
    assert s["rays"] == 48 * 32 and s["leaps"] > 0
    # Most rays meet the tube's wall (some leave through its far end).
    assert s["rays_hit"] > s["rays"] // 2 and img[..., 3].max() > 200
    assert r.camera["fov_y_deg"] == 75.0


def test_leap_is_lossless_against_pure():
    r = scene("software")
    leap = r.render(40, 40)
    r.set_effects(leap="pure", step_mm=0.5)
    pure = r.render(40, 40)
    assert r.stats["leaps"] == 0
    assert np.array_equal(leap, pure)


@pytest.mark.skipif(not HAS_HW, reason="built without the hardware backends")
def test_exact_systemc_and_rtl_agree_and_count_cycles():
    images = {}
    for backend in ("exact", "systemc", "rtl"):
        r = scene(backend, pipelines="2") if backend != "exact" else scene(backend)
        images[backend] = r.render(32, 24)
        if backend != "exact":
            counters = r.stats["counters"]
            assert counters["pipelines"] == 2.0
            assert counters["cycles"] > 0
    assert images["exact"][..., 3].max() > 0
    assert np.array_equal(images["exact"], images["systemc"])
    assert np.array_equal(images["exact"], images["rtl"])


def test_camera_moves_change_the_frame():
    r = scene("exact")
    a = r.render(24, 24)
    r.set_camera(position=(0.0, 0.0, 20.0), look_at=(0.0, 0.0, 40.0))
    b = r.render(24, 24)
    assert not np.array_equal(a, b)


def test_load_volume_from_file_matches_array(tmp_path):
    hu, _ = tube()
    path = tmp_path / "tube.nhdr"
    (tmp_path / "tube.raw").write_bytes(hu.astype("<i2").tobytes())
    path.write_text(
        "NRRD0004\ntype: int16\ndimension: 3\nspace: left-posterior-superior\n"
        f"sizes: {hu.shape[2]} {hu.shape[1]} {hu.shape[0]}\n"
        f"space directions: ({SPACING[0]},0,0) (0,{SPACING[1]},0) (0,0,{SPACING[2]})\n"
        f"space origin: ({ORIGIN[0]},{ORIGIN[1]},{ORIGIN[2]})\n"
        "endian: little\nencoding: raw\ndata file: tube.raw\n"
    )
    from_array = scene("exact")
    from_file = scene("exact")
    from_file.load_volume(str(path))
    _, lumen = tube()
    from_file.set_distance_field(leapcast.euclidean_distance(lumen, SPACING), lumen_max_hu=-1000)
    assert np.array_equal(from_array.render(32, 32), from_file.render(32, 32))


def test_custom_transfer_function_points():
    r = scene("software")
    r.set_transfer_function([(-600, 0, 0, 0, 0), (-300, 1.0, 0.5, 0.4, 1.0)])
    assert r.render(16, 16)[..., 3].max() > 0


def test_unknown_backend_lists_the_valid_names():
    with pytest.raises(ValueError, match="exact"):
        leapcast.Renderer("no-such-backend")


def test_unknown_param_raises():
    with pytest.raises(ValueError):
        leapcast.Renderer("software", params={"no_such_knob": "1"})


@pytest.mark.parametrize(
    "array, message",
    [
        (np.zeros((4, 4), np.int16), "3-D"),
        (np.zeros((4, 4, 4), np.float64), "int16"),
        (np.zeros((4, 4, 4), np.int32), "int16"),
        (np.zeros((0, 4, 4), np.int16), "empty"),
    ],
)
def test_bad_volume_arrays_raise(array, message):
    r = leapcast.Renderer("software")
    with pytest.raises(leapcast.InputError, match=message):
        r.set_volume(array)


def test_bad_spacing_and_field_shape_raise():
    hu, lumen = tube()
    r = leapcast.Renderer("software")
    with pytest.raises(ValueError):
        r.set_volume(hu, spacing=(1.0, -1.0, 1.0))
    r.set_volume(hu)
    with pytest.raises(ValueError, match="shape"):
        r.set_distance_field(np.zeros((2, 2, 2), np.float32), lumen_max_hu=-1000)
    with pytest.raises(ValueError, match="float32"):
        r.set_distance_field(lumen.astype(np.float64), lumen_max_hu=-1000)


def test_nan_camera_raises():
    r = scene("software")
    with pytest.raises(ValueError):
        r.set_camera(position=(math.nan, 0.0, 0.0), look_at=(0.0, 0.0, 1.0))
    with pytest.raises(ValueError):
        r.set_camera(position=(0.0, 0.0, 0.0), look_at=(0.0, 0.0, 1.0), projection="fisheye")


def test_render_without_volume_and_bad_size_raise():
    with pytest.raises(ValueError, match="volume"):
        leapcast.Renderer("exact").render(8, 8)
    with pytest.raises(ValueError):
        scene("software").render(0, 8)


def read_png_rgba(path):
    """Decodes an 8-bit RGBA PNG (what `leapcast render -o x.png` writes) with the stdlib only."""
    import struct
    import zlib

    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos, idat, width, height = 8, b"", 0, 0
    while pos < len(data):
        (length,) = struct.unpack(">I", data[pos : pos + 4])
        kind, body = data[pos + 4 : pos + 8], data[pos + 8 : pos + 8 + length]
        if kind == b"IHDR":
            width, height, depth, colour = struct.unpack(">IIBB", body[:10])
            assert (depth, colour) == (8, 6), "not 8-bit RGBA"
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    raw = zlib.decompress(idat)
    stride = width * 4
    out = np.zeros((height, stride), np.int32)
    for y in range(height):
        kind = raw[y * (stride + 1)]
        line = np.frombuffer(raw, np.uint8, stride, y * (stride + 1) + 1).astype(np.int32)
        up = out[y - 1] if y else np.zeros(stride, np.int32)
        if kind in (0, 2):
            out[y] = (line + (up if kind == 2 else 0)) & 255
            continue
        row = np.zeros(stride, np.int32)  # Sub, Average and Paeth depend on the pixel to the left
        for x in range(stride):
            a = row[x - 4] if x >= 4 else 0
            b, c = up[x], (up[x - 4] if x >= 4 else 0)
            if kind == 1:
                pred = a
            elif kind == 3:
                pred = (a + b) // 2
            else:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                pred = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
            row[x] = (line[x] + pred) & 255
        out[y] = row
    return out.astype(np.uint8).reshape(height, width, 4)


def premultiplied(straight):
    """PNG stores straight alpha, so the image writer divides a frame's premultiplied colour by
    alpha (rounding to nearest). Multiplying back and rounding restores the frame's bytes exactly:
    the stored u is within 0.5 of c*255/a, so u*a/255 is within 0.5*a/255 < 0.5 of c, and never
    exactly half-way (2*u*a = 255*odd has no integer solution)."""
    rgb = straight[..., :3].astype(np.int64)
    a = straight[..., 3:].astype(np.int64)
    out = straight.copy()
    out[..., :3] = (2 * rgb * a + 255) // 510  # round(rgb * a / 255)
    return out


@pytest.mark.skipif(not os.environ.get("LEAPCAST_CLI"), reason="LEAPCAST_CLI not set")
@pytest.mark.parametrize("backend", ["software", "exact"] + (["systemc"] if HAS_HW else []))
def test_python_renders_the_cli_scene_byte_for_byte(tmp_path, backend):
    """The same scene through the CLI (scene file) and through the module's setters."""
    import json
    import subprocess

    cli = os.environ["LEAPCAST_CLI"]
    run = dict(check=True, capture_output=True, timeout=120)
    subprocess.run([cli, "phantom", "pipe", "--size", "48x48x40", "-o", str(tmp_path), "--prep"], **run)
    png = tmp_path / f"{backend}.png"
    subprocess.run([cli, "render", str(tmp_path / "scene.json"), "-o", str(png), "--backend", backend,
                    "--size", "40x32", "--threads", "2"], **run)
    cli_image = premultiplied(read_png_rgba(png))

    s = json.loads((tmp_path / "scene.json").read_text())
    r = leapcast.Renderer(backend, threads=2)
    r.load_volume(str(tmp_path / s["volume"]["path"]))
    r.load_distance_field(str(tmp_path / "pipe.ds.nrrd"))
    cam = s["camera"]
    r.set_camera(position=cam["position"], look_at=cam["look_at"], up=cam["up"],
                 fov_y_deg=cam["fov_deg"])
    r.set_transfer_function(s["transfer_function"])
    r.set_lighting(**s["lighting"])
    fx = s["effects"]
    r.set_effects(shading=fx["shading"], gradient=fx["gradient"], leap=s["method"],
                  step_mm=s["step_mm"], early_termination=fx["early_termination"],
                  invalid_leap=fx["invalid_leap"], biopsy_reuse=fx["biopsy_reuse"])
    image = r.render(40, 32)
    assert cli_image[..., 3].max() > 0, "the CLI frame is empty: the comparison would prove nothing"
    assert np.array_equal(image, cli_image)
