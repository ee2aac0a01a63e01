// The subcommands of the leapcast CLI. main.cpp parses options (CLI11 lives only there) and calls
// these; each returns the process exit code and throws InputError for bad input.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "leapcast/renderer.hpp"

namespace leapcast::app {

struct PhantomArgs {
  std::string kind;
  std::string out_dir;
  std::string size;  // "XxYxZ"
  uint64_t seed = 1;
  int threads = 0;
  bool prep = false;
  std::string scanner_psf;  // empty: off; see parse_scanner_psf
};
int run_phantom(const PhantomArgs& a);
// "spacing" (each axis's voxel spacing), one FWHM in mm, or "X,Y,Z" mm: the PSF a band-limited
// phantom is voxelised through (prep::PhantomOptions::scanner_psf_mm); empty: off.
std::optional<glm::dvec3> parse_scanner_psf(const std::string& text);

// rescale: "SLOPE,INTERCEPT" or empty for the file's own.
int run_info(const std::string& path, const std::string& rescale);
// The parameters of one backend, or of every one when `backend` is empty, as Markdown tables
// (docs/params.md holds this output).
int run_params(const std::string& backend);

struct PrepArgs {
  std::string volume;
  std::string out_dir;
  std::optional<int> threshold_hu;
  std::string rescale;  // "SLOPE,INTERCEPT", empty: the file's own
  std::vector<int> seed_voxel;
  int threads = 0;
  bool force = false;
  bool airway = false;
};
int run_prep(const PrepArgs& a);

// One volume file or DICOM folder to another format, chosen by the output's extension (.nrrd,
// .nhdr, .mha, .mhd, .nii, .nii.gz), as int16 HU with spacing and origin.
struct ConvertArgs {
  std::string in;
  std::string out;
  std::string rescale;               // "SLOPE,INTERCEPT", empty: the file's own
  std::string compression = "none";  // none or gzip (NIfTI: the name decides)
};
int run_convert(const ConvertArgs& a);

struct RenderArgs {
  std::string scene;
  std::string out;
  std::string backend;
  std::string method;
  std::string size;  // "WxH"
  int threads = 0;
  std::string stats;
  std::string tf;
  std::optional<double> step_mm;
  std::string shading;
  std::vector<std::string> params;
  int frames = 1;       // frames rendered back to back; the image and stats are the last one's
  std::string rescale;  // "SLOPE,INTERCEPT" for the scene's volume file, empty: the scene's
};
int run_render(const RenderArgs& a);

struct DemoArgs {
  std::string out_dir = "out";
  int threads = 0;
  bool small = false;
};
int run_demo(const DemoArgs& a);

struct BenchArgs {
  std::vector<std::string> phantoms{"pipe", "colon"};
  std::vector<std::string> sizes{"256", "512"};
  std::vector<int> threads{1, 2};
  int frames = 5;
  std::string backend;  // software; systemc with --volumepro
  std::string out_dir;
  bool small = false;
  bool quiet = false;
  bool hw = false;                             // also the systemc model at 4, 9 and 16 pipelines
  std::vector<std::string> hw_sizes{"256"};    // image sizes for --hw
  bool mesh = false;                           // also write each phantom's surface as PLY
  std::string zbuffer_margin, zbuffer_dilate;  // software params for method zbuffer (text)
  std::vector<std::string> params;             // NAME=VALUE for every software renderer
  std::vector<std::string> layouts;            // rows, bricksN: the layout comparison
  bool volumepro = false;  // VolumePro 500's conditions instead (cmd_volumepro.cpp)
  int vp_size = 256;       // --volumepro: image side
  int vp_volume = 256;     // --volumepro: volume side
  bool roofline = false;   // the machine's limits beside a colon frame's demand (cmd_roofline.cpp)
  bool tf_edits = false;   // the scripted TF edits at one view instead (cmd_tf_edits.cpp)
};
int run_bench(const BenchArgs& a);
int run_bench_tf_edits(const BenchArgs& a);
int run_bench_volumepro(const BenchArgs& a);
int run_bench_roofline(const BenchArgs& a);

struct MeshArgs {
  std::string scene;
  std::string out;  // PLY
  std::string png;  // surface-shaded picture at the scene's camera
  std::string size, tf;
  int threads = 0;
  bool quiet = false;
};
int run_mesh(const MeshArgs& a);

struct AccuracyArgs {
  std::vector<std::string> scenes{"pipe", "colon", "chest"};
  std::string chest = "../shared/data/chest_ct_dicom";
  int size = 128;
  int frames = 3;
  int threads = 0;
  double truth_step_mm = 0.03125;
  int cycles_size = 0;  // > 0: modelled cycles from systemc at this image side
  std::string out_dir;
  bool quick = false;
  bool quiet = false;
  // The image-quality study instead (docs/image-quality.md): reconstruction options in the
  // demo's views against the continuous truth.
  bool quality = false;
  double noise_sigma_hu = -1.0;       // quality study: phantom noise (< 0: the phantom's default)
  double truth_gradient_h_mm = 0.02;  // quality study: the continuous truth's difference step
  std::string scanner_psf;            // quality study: band-limited phantoms (parse_scanner_psf)
  // Where the error against the continuous truth sits (pixel classes, geometry vs shading, finer
  // grids, per-sample cubics), docs/image-quality.md.
  bool decompose = false;
  // The decomposition on the paper-sized phantoms (the demo's default) instead of the half-size
  // ones; it leaves out the resampled grids and the 4x finer grid, which would not fit in memory.
  bool full_size = false;
  // Decomposition: render only the rows with these file stems (the truth and today's
  // double-precision voxels always), for long runs such as the full-size one.
  std::vector<std::string> decompose_rows;
};
int run_accuracy(const AccuracyArgs& a);
int run_decompose(const AccuracyArgs& a);

struct FlyArgs {
  std::string scene;
  std::string out_dir;
  std::string backend;
  std::string size;  // "WxH"
  std::string tf;
  std::string direction = "both";  // forward, backward or both
  int frames = 200;
  int threads = 0;
  int coverage_size = 128;  // coverage rays per frame side; 0 turns coverage off
  double clearance_mm = 1.5;
  double min_region_mm2 = 10.0;
  bool quiet = false;
  std::vector<std::string> params;  // backend parameters NAME=VALUE
};
int run_fly(const FlyArgs& a);

struct ViewArgs {
  std::string scene;
  std::string backend;
  std::string size;
  std::string script;
  std::string screenshot;  // path for --screenshot-at and the p key (default: screenshot_N.png)
  int screenshot_at = -1;
  int max_frames = -1;
  int threads = 0;
  std::string layout = "reading";  // "reading": TF panel and slices beside the view; "plain"
};
int run_view(const ViewArgs& a);

// The synthesis results the sweep prices logic with: the installed copy
// (PREFIX/share/leapcast/synth_results.json) beside an installed program, else the source tree's
// rtl/synth/results.json, which a build from source keeps current (cmd_hwsweep.cpp).
std::string default_synth_results();

// leapcast hwsweep plan | point | merge (cmd_hwsweep.cpp, docs/design-space.md).
struct HwSweepArgs {
  std::string mode;  // plan, point or merge
  // plan and point: the frame every point renders, and where the shared prepared phantom lives
  std::string phantom = "colon";
  bool small = false;
  int size = 128;
  std::vector<std::string> views;  // empty: all the phantom's standard views
  std::string prep_dir = "hwsweep-prep";
  std::string backend = "systemc";
  int threads = 1;
  std::string synth = default_synth_results();  // logic area and Fmax
  // plan
  std::vector<std::string> grid;  // "axis=v1,v2,..."
  std::string results_dir = "results";
  std::string program;  // the leapcast the jobs call (default: this one)
  bool prep_now = false;
  bool missing = false;  // only points without a result file
  // point
  int id = 0;
  std::vector<std::string> assignments;  // "axis=value"
  // merge
  std::string dir;
  std::string plot;
  std::string util_plot;      // merge: the unit-utilisation map
  std::string pareto_area;    // merge: fps against area (Pareto front)
  std::string pareto_energy;  // merge: fps against energy per frame (Pareto front)
  std::string roofline;       // merge: samples/s against voxel bytes per sample
  std::string merge_synth;    // merge: price the rows' logic with these synthesis results
  std::string md;
  int expect = 0;
  std::string out;  // plan: job list; point: result CSV; merge: merged CSV
  bool quiet = false;
};
int run_hwsweep(const HwSweepArgs& a);

// "512x256" -> {512, 256}; "64x64x32" -> 3 values. Throws InputError naming `what`.
std::vector<int> parse_dims(const std::string& text, size_t count, const std::string& what);
// --param NAME=VALUE options as RendererOptions (InputError for a malformed one).
RendererOptions renderer_options(int threads, const std::vector<std::string>& params);

}  // namespace leapcast::app
