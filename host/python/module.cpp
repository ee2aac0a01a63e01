// The Python module `leapcast`: the Renderer API for numpy users (host/python/README.md).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <string>

#include "leapcast/edt.hpp"
#include "leapcast/io/volume_io.hpp"
#include "leapcast/renderer.hpp"

namespace py = pybind11;
using namespace leapcast;

namespace {

glm::dvec3 vec3_of(const py::sequence& s, const char* what) {
  if (py::len(s) != 3) throw InputError(std::string(what) + ": expected 3 numbers");
  return {s[0].cast<double>(), s[1].cast<double>(), s[2].cast<double>()};
}

py::tuple tuple_of(const glm::dvec3& v) {
  return py::make_tuple(v.x, v.y, v.z);
}

// A (z, y, x) array of exactly `dtype`, C-contiguous: the voxel order of Volume and
// DistanceField (x fastest). Anything else is refused rather than converted, so a float volume
// cannot silently lose its fraction.
template <typename T>
py::array_t<T, py::array::c_style> grid_of(const py::array& a, const char* what,
                                           const char* dtype_name) {
  if (a.ndim() != 3) {
    throw InputError(std::string(what) + ": expected a 3-D array indexed [z, y, x], got " +
                     std::to_string(a.ndim()) + "-D");
  }
  if (!a.dtype().is(py::dtype::of<T>())) {
    throw InputError(std::string(what) + ": expected dtype " + dtype_name + ", got " +
                     py::str(a.dtype()).cast<std::string>());
  }
  if (a.shape(0) == 0 || a.shape(1) == 0 || a.shape(2) == 0) {
    throw InputError(std::string(what) + ": the array is empty");
  }
  return py::array_t<T, py::array::c_style>::ensure(a);
}

glm::ivec3 dims_of(const py::array& a) {
  return {static_cast<int>(a.shape(2)), static_cast<int>(a.shape(1)), static_cast<int>(a.shape(0))};
}

py::dict stats_dict(const FrameStats& s) {
  py::dict d;
  d["backend"] = s.backend;
  d["method"] = s.method;
  d["leap_status"] = s.leap_status;
  d["leap_note"] = s.leap_note;
  d["leap_check_ms"] = s.leap_check_ms;
  d["rays"] = s.rays;
  d["iterations"] = s.iterations;
  d["samples"] = s.samples;
  d["shaded"] = s.shaded;
  d["leaps"] = s.leaps;
  d["terminated_early"] = s.terminated_early;
  d["rays_hit"] = s.rays_hit;
  d["empty_vox_sum"] = s.empty_vox_sum;
  d["ms"] = s.ms;
  d["counters"] = s.counters;
  return d;
}

// One backend and the scene state the host keeps for it: the volume (for shape checks and
// spacing) and the camera, which the C++ API takes per render() call.
class PyRenderer {
 public:
  PyRenderer(const std::string& name, int threads, const std::map<std::string, std::string>& params)
      : renderer_(make_renderer(name, RendererOptions{threads, params})) {}

  std::string name() const { return renderer_->name(); }

  void set_volume(const py::array& hu, const py::sequence& spacing, const py::sequence& origin) {
    auto grid = grid_of<int16_t>(hu, "volume", "int16");
    auto v = std::make_shared<Volume>();
    v->dims = dims_of(grid);
    v->spacing_mm = vec3_of(spacing, "volume spacing");
    v->origin_mm = vec3_of(origin, "volume origin");
    v->hu.resize(v->voxel_count());
    std::memcpy(v->hu.data(), grid.data(), v->hu.size() * sizeof(int16_t));
    v->validate("volume");
    install_volume(std::move(v));
  }

  void load_volume(const std::string& path) {
    install_volume(std::make_shared<Volume>(io::read_volume(path)));
  }

  void set_distance_field(const py::array& ds, int lumen_max_hu, int lumen_threshold_hu) {
    const Volume& v = volume();
    auto grid = grid_of<float>(ds, "distance field", "float32");
    if (dims_of(grid) != v.dims) {
      throw InputError("distance field: its shape must be the volume's [z, y, x]");
    }
    auto f = std::make_shared<DistanceField>();
    f->dims = v.dims;
    f->spacing_mm = v.spacing_mm;
    f->ds_mm.assign(grid.data(), grid.data() + grid.size());
    f->lumen_max_hu = lumen_max_hu;
    f->lumen_threshold_hu = lumen_threshold_hu;
    renderer_->set_distance_field(std::move(f));
  }

  void load_distance_field(const std::string& path) {
    auto f = std::make_shared<DistanceField>(io::read_distance_field(path));
    if (f->dims != volume().dims) {
      throw InputError(path + ": the distance field's dims are not the volume's");
    }
    renderer_->set_distance_field(std::move(f));
  }

  void set_camera(const py::sequence& position, const py::sequence& look_at, const py::sequence& up,
                  double fov_y_deg, const std::string& projection, double ortho_height_mm) {
    Camera c;
    c.position = vec3_of(position, "camera position");
    c.look_at = vec3_of(look_at, "camera look_at");
    c.up = vec3_of(up, "camera up");
    c.fov_y_deg = fov_y_deg;
    if (projection == "perspective") {
      c.projection = Projection::kPerspective;
    } else if (projection == "orthographic") {
      c.projection = Projection::kOrthographic;
    } else {
      throw InputError("unknown projection '" + projection +
                       "' (valid: perspective, orthographic)");
    }
    c.ortho_height_mm = ortho_height_mm;
    c.validate();
    camera_ = c;
  }

  py::dict camera() const {
    py::dict d;
    d["position"] = tuple_of(camera_.position);
    d["look_at"] = tuple_of(camera_.look_at);
    d["up"] = tuple_of(camera_.up);
    d["fov_y_deg"] = camera_.fov_y_deg;
    d["projection"] = std::string(to_string(camera_.projection));
    d["ortho_height_mm"] = camera_.ortho_height_mm;
    return d;
  }

  // A preset name, or a list of (hu, r, g, b, alpha) control points.
  void set_transfer_function(const py::object& tf) {
    if (py::isinstance<py::str>(tf)) {
      renderer_->set_transfer_function(transfer_function_preset(tf.cast<std::string>()));
      return;
    }
    std::vector<TfPoint> points;
    for (const auto& p : tf.cast<py::sequence>()) {
      const auto q = p.cast<py::sequence>();
      if (py::len(q) != 5) throw InputError("transfer function: points are (hu, r, g, b, alpha)");
      points.push_back({q[0].cast<double>(), q[1].cast<double>(), q[2].cast<double>(),
                        q[3].cast<double>(), q[4].cast<double>()});
    }
    TransferFunction f(std::move(points));
    f.validate();
    renderer_->set_transfer_function(f);
  }

  void set_lighting(double ambient, double diffuse, double specular, double shininess) {
    renderer_->set_lighting(Lighting{ambient, diffuse, specular, shininess});
  }

  void set_effects(const std::string& shading, const std::string& gradient, const std::string& leap,
                   double step_mm, double early_termination, const std::string& invalid_leap,
                   bool biopsy_reuse) {
    Effects e;
    e.shading = parse_shading(shading);
    e.gradient = parse_gradient(gradient);
    e.leap = parse_leap_mode(leap);
    e.step_mm = step_mm;
    e.early_termination = early_termination;
    if (invalid_leap == "fallback") {
      e.invalid_leap = InvalidLeapPolicy::kFallback;
    } else if (invalid_leap == "rebuild") {
      e.invalid_leap = InvalidLeapPolicy::kRebuild;
    } else {
      throw InputError("unknown invalid_leap '" + invalid_leap + "' (valid: fallback, rebuild)");
    }
    e.biopsy_reuse = biopsy_reuse;
    e.validate();
    renderer_->set_effects(e);
  }

  // The frame as a (height, width, 4) uint8 RGBA array; its stats go to last_stats.
  py::array_t<uint8_t> render(int width, int height) {
    if (!volume_) throw InputError("render: no volume set (set_volume or load_volume first)");
    Frame frame;
    {
      py::gil_scoped_release release;
      frame = renderer_->render(camera_, width, height);
    }
    stats_ = frame.stats;
    py::array_t<uint8_t> out({height, width, 4});
    std::memcpy(out.mutable_data(), frame.image.rgba.data(), frame.image.rgba.size());
    return out;
  }

  py::dict last_stats() const { return stats_dict(stats_); }

 private:
  const Volume& volume() const {
    if (!volume_) throw InputError("no volume set (set_volume or load_volume first)");
    return *volume_;
  }
  void install_volume(std::shared_ptr<Volume> v) {
    renderer_->set_volume(v);
    volume_ = std::move(v);
  }

  std::unique_ptr<Renderer> renderer_;
  std::shared_ptr<const Volume> volume_;
  Camera camera_;
  FrameStats stats_;
};

// Ds of a lumen mask: the distance in mm from each lumen voxel to the nearest non-lumen voxel.
py::array_t<float> euclidean_distance(const py::array& mask, const py::sequence& spacing) {
  auto grid = grid_of<uint8_t>(mask, "mask", "uint8");
  std::vector<uint8_t> inside(grid.data(), grid.data() + grid.size());
  const auto ds = euclidean_distance_mm(inside, dims_of(grid), vec3_of(spacing, "mask spacing"));
  py::array_t<float> out({grid.shape(0), grid.shape(1), grid.shape(2)});
  std::memcpy(out.mutable_data(), ds.data(), ds.size() * sizeof(float));
  return out;
}

}  // namespace

PYBIND11_MODULE(leapcast, m) {
  m.doc() = "leapcast: potential-field-assisted volume rendering (the Renderer API)";
  // Every input problem the library names is an InputError; in Python it is a ValueError.
  py::register_exception<InputError>(m, "InputError", PyExc_ValueError);

  m.def("backends", &renderer_names, "The backend names make_renderer() accepts.");
  m.def("transfer_function_presets", &transfer_function_preset_names);
  m.def("euclidean_distance", &euclidean_distance, py::arg("mask"), py::arg("spacing"),
        "Ds (float32 mm) of a uint8 [z, y, x] lumen mask.");

  py::class_<PyRenderer>(m, "Renderer")
      .def(py::init<const std::string&, int, const std::map<std::string, std::string>&>(),
           py::arg("backend"), py::arg("threads") = 0,
           py::arg("params") = std::map<std::string, std::string>{},
           "A backend by name; params are its settings as text ({'pipelines': '4'}).")
      .def_property_readonly("name", &PyRenderer::name)
      .def("set_volume", &PyRenderer::set_volume, py::arg("hu"),
           py::arg("spacing") = py::make_tuple(1.0, 1.0, 1.0),
           py::arg("origin") = py::make_tuple(0.0, 0.0, 0.0),
           "An int16 [z, y, x] array of HU with spacing and origin in mm, (x, y, z) order.")
      .def("load_volume", &PyRenderer::load_volume, py::arg("path"),
           "DICOM folder, NIfTI-1, NRRD or MetaImage.")
      .def("set_distance_field", &PyRenderer::set_distance_field, py::arg("ds"),
           py::arg("lumen_max_hu"), py::arg("lumen_threshold_hu") = -700,
           "float32 [z, y, x] Ds in mm on the volume's grid.")
      .def("load_distance_field", &PyRenderer::load_distance_field, py::arg("path"))
      .def("set_camera", &PyRenderer::set_camera, py::arg("position"), py::arg("look_at"),
           py::arg("up") = py::make_tuple(0.0, 1.0, 0.0), py::arg("fov_y_deg") = 90.0,
           py::arg("projection") = "perspective", py::arg("ortho_height_mm") = 100.0)
      .def_property_readonly("camera", &PyRenderer::camera)
      .def("set_transfer_function", &PyRenderer::set_transfer_function, py::arg("tf"))
      .def("set_lighting", &PyRenderer::set_lighting, py::arg("ambient") = Lighting{}.ambient,
           py::arg("diffuse") = Lighting{}.diffuse, py::arg("specular") = Lighting{}.specular,
           py::arg("shininess") = Lighting{}.shininess)
      .def("set_effects", &PyRenderer::set_effects, py::arg("shading") = "phong",
           py::arg("gradient") = "central", py::arg("leap") = "leap",
           py::arg("step_mm") = Effects{}.step_mm,
           py::arg("early_termination") = Effects{}.early_termination,
           py::arg("invalid_leap") = "fallback", py::arg("biopsy_reuse") = false)
      .def("render", &PyRenderer::render, py::arg("width"), py::arg("height"),
           "The frame as a (height, width, 4) uint8 RGBA array.")
      .def_property_readonly("stats", &PyRenderer::last_stats,
                             "The last frame's stats; 'counters' holds the backend's counters.");
}
