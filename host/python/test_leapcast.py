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
