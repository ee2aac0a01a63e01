// leapcast: the command-line front end. Every subcommand goes through the Renderer API.
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <exception>
#include <new>
#include <string>

#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "leapcast/volume.hpp"

namespace {

constexpr const char* kRescaleHelp =
    "Stored values to HU as SLOPE,INTERCEPT (HU = SLOPE * value + INTERCEPT), in place of the "
    "file's own rescale; e.g. 1,-1024 for a file in raw scanner units";

constexpr const char* kParamHelp =
    "Backend parameter NAME=VALUE (repeatable; `leapcast params BACKEND` lists them)";

// A library's message can span lines (OpenImageIO passes on each libtiff error on its own
// line); the error the user sees stays one line.
std::string one_line(const char* what) {
  std::string out;
  bool pending = false;
  for (const char* p = what; *p != '\0'; ++p) {
    if (*p == '\n' || *p == '\r') {
      pending = !out.empty();
      continue;
    }
    if (pending) out += "; ";
    pending = false;
    out += *p;
  }
  return out;
}

// Every command that renders or builds fields takes --threads the same way (bench takes a list).
void add_threads(CLI::App& c, int& threads) {
  c.add_option("--threads", threads, "Threads (0: all)");
}

// The other options that several commands share, each declared and worded once.
void add_scene(CLI::App& c, std::string& scene) {
  c.add_option("scene", scene, "Scene JSON")->required();
}
void add_tf(CLI::App& c, std::string& tf) {
  c.add_option("--tf", tf, "Transfer function preset (overrides the scene)");
}
void add_quiet(CLI::App& c, bool& quiet) {
  c.add_flag("--quiet", quiet, "No progress output");
}

void add_render_options(CLI::App& c, leapcast::app::RenderArgs& a) {
  c.add_option("--backend", a.backend, "Backend (software, exact, systemc, rtl)");
  c.add_option("--method", a.method, "pure, leap, paper or zbuffer (software only)");
  c.add_option("--size", a.size, "Image size WxH");
  add_threads(c, a.threads);
  c.add_option("--stats", a.stats, "Write frame stats as JSON");
  add_tf(c, a.tf);
  c.add_option("--step", a.step_mm, "Sampling step in mm (overrides the scene)");
  c.add_option("--shading", a.shading, "none, diffuse or phong (overrides the scene)");
  c.add_option("--param", a.params, kParamHelp);
}

// Every command's arguments and its subcommand, filled in by the add_* functions below.
struct Commands {
  leapcast::app::PhantomArgs phantom;
  std::string info_path, info_rescale, params_backend;
  leapcast::app::PrepArgs prep;
  leapcast::app::ConvertArgs convert;
  leapcast::app::RenderArgs render;
  leapcast::app::DemoArgs demo;
  leapcast::app::BenchArgs bench;
  leapcast::app::MeshArgs mesh;
  leapcast::app::AccuracyArgs accuracy;
  leapcast::app::FlyArgs fly;
  leapcast::app::ViewArgs view;
  leapcast::app::HwSweepArgs hws;
  CLI::App *ph = nullptr, *info = nullptr, *cv = nullptr, *pa = nullptr, *pr = nullptr,
           *re = nullptr, *de = nullptr, *be = nullptr, *me = nullptr, *ac = nullptr, *fl = nullptr,
           *vw = nullptr, *hs = nullptr, *hs_plan = nullptr, *hs_point = nullptr;
};

// The commands that make or describe inputs: phantom, info, convert, params, prep.
void add_inspection_commands(CLI::App& app, Commands& c) {
  auto& phantom = c.phantom;
  auto* ph = c.ph =
      app.add_subcommand("phantom", "Generate a phantom volume with its sidecar and scene");
  ph->add_option("kind", phantom.kind, "pipe or colon")->required();
  ph->add_option("-o,--out", phantom.out_dir, "Output folder")->required();
  ph->add_option("--size", phantom.size,
                 "Grid size XxYxZ (default: the paper's size). colon: at least 48 on every axis, "
                 "and long enough for its lumen (radius >= 6 voxels): a refused size names the "
                 "smallest that fits");
  ph->add_option("--seed", phantom.seed, "Random seed");
  add_threads(*ph, phantom.threads);
  ph->add_flag("--prep", phantom.prep, "Also build the lumen fields now");
  ph->add_option("--scanner-psf", phantom.scanner_psf,
                 "Band-limit the phantom by a Gaussian scanner PSF: 'spacing' (FWHM = each axis's "
                 "voxel spacing), one FWHM in mm or X,Y,Z (default: off, the linear ramp)");

  auto& info_path = c.info_path;
  auto& info_rescale = c.info_rescale;
  auto* info = c.info = app.add_subcommand("info", "Describe a volume file or DICOM folder");
  info->add_option("volume", info_path, "Volume file or DICOM folder")->required();
  info->add_option("--rescale", info_rescale, kRescaleHelp);

  auto& convert = c.convert;
  auto* cv = c.cv =
      app.add_subcommand("convert", "Write a volume file or DICOM folder as another format");
  cv->add_option("volume", convert.in, "Volume file or DICOM folder")->required();
  cv->add_option("out", convert.out, "Output volume (.nrrd, .nhdr, .mha, .mhd, .nii, .nii.gz)")
      ->required();
  cv->add_option("--rescale", convert.rescale, kRescaleHelp);
  cv->add_option("--compression", convert.compression, "none or gzip (NIfTI: .nii.gz)");

  auto& params_backend = c.params_backend;
  auto* pa = c.pa = app.add_subcommand("params", "List the backend parameters --param takes");
  pa->add_option("backend", params_backend, "Backend (default: every one)");

  auto& prep = c.prep;
  auto* pr = c.pr =
      app.add_subcommand("prep", "Segment the lumen, build Ds and write a starting scene");
  pr->add_option("volume", prep.volume, "Volume file or DICOM folder")->required();
  pr->add_option("-o,--out", prep.out_dir,
                 "Folder for the fields and scene (default: beside the volume)");
  pr->add_option("--threshold", prep.threshold_hu, "Air threshold in HU");
  pr->add_option("--rescale", prep.rescale, kRescaleHelp);
  pr->add_option("--seed-voxel", prep.seed_voxel, "Lumen seed voxel x,y,z (default: automatic)")
      ->delimiter(',')
      ->expected(3);
  add_threads(*pr, prep.threads);
  pr->add_flag("--force", prep.force, "Rebuild even if cached fields match");
  pr->add_flag(
      "--airway", prep.airway,
      "Chest CT: segment the airway (threshold -900 HU, the component leaving the top slice)");
}

// Render and demo.
void add_render_commands(CLI::App& app, Commands& c) {
  auto& render = c.render;
  auto* re = c.re = app.add_subcommand("render", "Render a scene to an image");
  add_scene(*re, render.scene);
  re->add_option("-o,--out", render.out, "Image (.png, .exr, ...)")->required();
  add_render_options(*re, render);
  re->add_option("--rescale", render.rescale, kRescaleHelp);
  re->add_option("--frames", render.frames,
                 "Render the frame N times (the first includes one-off setup); stats list each ms");

  auto& demo = c.demo;
  auto* de = c.de =
      app.add_subcommand("demo", "Generate phantoms and render views inside them into a folder");
  de->add_option("-o,--out", demo.out_dir, "Output folder");
  add_threads(*de, demo.threads);
  de->add_flag("--small", demo.small, "Small phantoms (quick check)");
}

// Bench and its variants (VolumePro, roofline, TF edits).
void add_bench_command(CLI::App& app, Commands& c) {
  auto& bench = c.bench;
  auto* be = c.be = app.add_subcommand(
      "bench", "The paper's Tables 1-2: Pure, Z-buffer and New (leap) inside the phantoms");
  be->add_option("--phantoms", bench.phantoms, "Phantoms")->delimiter(',');
  be->add_option("--sizes", bench.sizes, "Image sizes (square)")->delimiter(',');
  be->add_option("--threads", bench.threads, "Thread counts")->delimiter(',');
  be->add_option("--frames", bench.frames, "Frames per view and method");
  be->add_option("--backend", bench.backend, "Backend");
  be->add_option("-o,--out", bench.out_dir, "Folder for bench.csv and bench.md");
  be->add_flag("--small", bench.small, "Half-size phantoms");
  add_quiet(*be, bench.quiet);
  auto* vp = be->add_flag(
      "--volumepro", bench.volumepro,
      "VolumePro 500's conditions on the accelerator model instead (docs/architecture.md)");
  // Without --volumepro these would be silently ignored (the table's sizes are --sizes).
  be->add_option("--size", bench.vp_size, "--volumepro: image side (default 256)")->needs(vp);
  be->add_option("--volume-size", bench.vp_volume, "--volumepro: volume side (default 256)")
      ->needs(vp);
  be->add_flag("--roofline", bench.roofline,
               "This machine's gather, memory and SIMD limits beside a colon leap and pure frame "
               "(the last of --sizes and --threads; docs/performance.md)")
      ->excludes(vp);
  be->add_flag(
        "--tf-edits", bench.tf_edits,
        "20 scripted TF edits at one colon view instead: each edit's time to its first "
        "lossless leap frame and its frame time (one --sizes, default 512; --hw adds systemc)")
      ->excludes(vp);
  be->add_flag("--hw", bench.hw, "Also model the accelerator (systemc) at 4, 9, 16 pipelines");
  be->add_option("--hw-sizes", bench.hw_sizes, "Image sizes for --hw")->delimiter(',');
  be->add_flag("--mesh", bench.mesh, "Also write each phantom's Marching Cubes surface (PLY)");
  be->add_option("--zbuffer-margin", bench.zbuffer_margin, "Z-buffer start margin, mm");
  be->add_option("--zbuffer-dilate", bench.zbuffer_dilate, "Z-buffer depth dilation, pixels");
  be->add_option("--layouts", bench.layouts,
                 "Also time pure and leap in each memory layout of the padded grids (rows, or "
                 "bricksN for bricks of N cells per edge), frames alternating, against the first")
      ->delimiter(',');
  be->add_option("--param", bench.params,
                 "software parameter NAME=VALUE for every method (repeatable), e.g. packets=off");
}

// Mesh and accuracy.
void add_study_commands(CLI::App& app, Commands& c) {
  auto& mesh = c.mesh;
  auto* me = c.me =
      app.add_subcommand("mesh", "Marching Cubes surface of a scene at its TF threshold");
  add_scene(*me, mesh.scene);
  me->add_option("-o,--out", mesh.out, "Mesh (.ply)");
  me->add_option("--png", mesh.png, "Surface-shaded image at the scene's camera");
  me->add_option("--size", mesh.size, "Image size WxH (overrides the scene)");
  add_tf(*me, mesh.tf);
  add_threads(*me, mesh.threads);
  add_quiet(*me, mesh.quiet);

  auto& accuracy = c.accuracy;
  auto* ac = c.ac =
      app.add_subcommand("accuracy", "Sweep every accuracy knob against the ground truth");
  ac->add_option("--scenes", accuracy.scenes, "pipe, colon, chest")->delimiter(',');
  ac->add_option("--chest", accuracy.chest, "Chest CT (DICOM folder or volume file)");
  ac->add_option("--size", accuracy.size, "Image side");
  ac->add_option("--frames", accuracy.frames, "Timed frames per setting (median)");
  add_threads(*ac, accuracy.threads);
  ac->add_option("--truth-step", accuracy.truth_step_mm, "Ground-truth step in mm");
  ac->add_option("--cycles-size", accuracy.cycles_size, "Model cycles on systemc at this side");
  ac->add_option("-o,--out", accuracy.out_dir, "Folder for accuracy.csv, accuracy.md, plots");
  ac->add_flag("--quick", accuracy.quick, "Only the step and leap knobs");
  add_quiet(*ac, accuracy.quiet);
  ac->add_flag("--quality", accuracy.quality,
               "Reconstruction options in the demo views against the continuous truth");
  ac->add_flag("--decompose", accuracy.decompose,
               "Where the error against the continuous truth sits (pipe, colon)");
  ac->add_flag("--full-size", accuracy.full_size,
               "Decomposition: the paper-sized phantoms (the demo's default) instead of half-size");
  ac->add_option("--rows", accuracy.decompose_rows,
                 "Decomposition: only these rows, by file stem, comma-separated (default: all)")
      ->delimiter(',');
  ac->add_option("--noise", accuracy.noise_sigma_hu,
                 "Quality study: phantom noise sigma in HU (default: the phantom's)");
  ac->add_option("--truth-gradient-h", accuracy.truth_gradient_h_mm,
                 "Quality study: the continuous truth's central-difference step in mm");
  ac->add_option("--scanner-psf", accuracy.scanner_psf,
                 "Quality study: band-limited phantoms, as `phantom --scanner-psf` (default: off)");
}

// Fly and view.
void add_navigation_commands(CLI::App& app, Commands& c) {
  auto& fly = c.fly;
  auto* fl = c.fl =
      app.add_subcommand("fly", "Planned fly-through along the centerline, both ways");
  add_scene(*fl, fly.scene);
  fl->add_option("-o,--out", fly.out_dir, "Output folder")->required();
  fl->add_option("--backend", fly.backend, "Backend (software, exact, systemc, rtl)");
  fl->add_option("--size", fly.size, "Image size WxH");
  fl->add_option("--frames", fly.frames, "Frames per direction");
  fl->add_option("--direction", fly.direction, "forward, backward or both");
  add_tf(*fl, fly.tf);
  add_threads(*fl, fly.threads);
  fl->add_option("--coverage-size", fly.coverage_size, "Coverage rays per side per frame (0: off)");
  fl->add_option("--clearance", fly.clearance_mm, "Centerline clearance from the wall, mm");
  fl->add_option("--min-region", fly.min_region_mm2, "Smallest missed region listed, mm^2");
  add_quiet(*fl, fly.quiet);
  fl->add_option("--param", fly.params, kParamHelp);

  auto& view = c.view;
  auto* vw = c.vw = app.add_subcommand("view", "Interactive navigation window (SDL2)");
  add_scene(*vw, view.scene);
  vw->add_option("--backend", view.backend, "Backend to start with");
  vw->add_option("--size", view.size, "Window size WxH");
  vw->add_option("--script", view.script, "Scripted input, one command per line (see docs)");
  vw->add_option("--screenshot-at", view.screenshot_at, "Write a screenshot at this frame");
  vw->add_option("--screenshot", view.screenshot, "Screenshot path");
  vw->add_option("--max-frames", view.max_frames, "Quit after this many frames");
  vw->add_option("--layout", view.layout,
                 "reading (TF editor and slices beside the view, the default) or plain");
  add_threads(*vw, view.threads);
}

// Hwsweep plan | point | merge.
void add_hwsweep_command(CLI::App& app, Commands& c) {
  auto& hws = c.hws;
  auto* hs = c.hs =
      app.add_subcommand("hwsweep", "Accelerator design-space sweep as independent jobs");
  hs->require_subcommand(1);
  const auto add_frame_options = [&](CLI::App* c) {
    c->add_option("--phantom", hws.phantom, "pipe or colon");
    c->add_flag("--small", hws.small, "Half-size phantom");
    c->add_option("--size", hws.size, "Image side");
    c->add_option("--views", hws.views, "Views (default: all of the phantom's)")->delimiter(',');
    c->add_option("--prep-dir", hws.prep_dir, "Folder of the shared prepared phantom");
    c->add_option("--backend", hws.backend, "systemc or rtl");
    c->add_option("--synth", hws.synth, "Synthesis results (logic area, Fmax); missing: unknown");
    add_quiet(*c, hws.quiet);
  };
  auto* hs_plan = c.hs_plan = hs->add_subcommand("plan", "Write one command line per grid point");
  add_frame_options(hs_plan);
  hs_plan->add_option("--grid", hws.grid, "Axis NAME=V1,V2,... (repeatable)")->required();
  hs_plan->add_option("--results", hws.results_dir, "Folder the points write into");
  hs_plan->add_option("--program", hws.program, "leapcast executable the jobs run");
  hs_plan->add_flag("--prep", hws.prep_now, "Prepare the phantom now, not in the first job");
  hs_plan->add_flag("--missing", hws.missing, "Only points without a result file");
  hs_plan->add_option("-o,--out", hws.out, "Job list")->required();
  auto* hs_point = c.hs_point = hs->add_subcommand("point", "Run one point and write its CSV row");
  add_frame_options(hs_point);
  hs_point->add_option("--id", hws.id, "Point number")->required();
  add_threads(*hs_point, hws.threads);
  hs_point->add_option("assignments", hws.assignments, "Knobs NAME=VALUE");
  hs_point->add_option("-o,--out", hws.out, "Result CSV")->required();
  auto* hs_merge = hs->add_subcommand("merge", "Gather point CSVs into one CSV and a plot");
  hs_merge->add_option("results", hws.dir, "Folder of point-*.csv")->required();
  hs_merge->add_option("-o,--out", hws.out, "Merged CSV")->required();
  hs_merge->add_option("--plot", hws.plot, "Plot image (.png)");
  hs_merge->add_option("--util-plot", hws.util_plot, "Unit-utilisation map (.png)");
  hs_merge->add_option("--md", hws.md, "Markdown table");
  hs_merge->add_option("--pareto-area", hws.pareto_area, "Pareto plot: fps against area (.png)");
  hs_merge->add_option("--pareto-energy", hws.pareto_energy,
                       "Pareto plot: fps against energy per frame (.png)");
  hs_merge->add_option("--roofline", hws.roofline, "Roofline plot (.png)");
  hs_merge->add_option("--synth", hws.merge_synth,
                       "Price the rows' logic area and Fmax with these synthesis results");
  hs_merge->add_option("--expect", hws.expect, "Fail unless points 1..N are all there");
}

// Runs the command the parse chose.
int dispatch(Commands& c) {
  using namespace leapcast::app;
  if (*c.ph) return run_phantom(c.phantom);
  if (*c.info) return run_info(c.info_path, c.info_rescale);
  if (*c.cv) return run_convert(c.convert);
  if (*c.pa) return run_params(c.params_backend);
  if (*c.pr) return run_prep(c.prep);
  if (*c.re) return run_render(c.render);
  if (*c.me) return run_mesh(c.mesh);
  if (*c.de) return run_demo(c.demo);
  if (*c.be) {
    if (c.bench.tf_edits) return run_bench_tf_edits(c.bench);
    if (c.bench.volumepro) return run_bench_volumepro(c.bench);
    return c.bench.roofline ? run_bench_roofline(c.bench) : run_bench(c.bench);
  }
  if (*c.fl) return run_fly(c.fly);
  if (*c.vw) return run_view(c.view);
  if (*c.ac) return run_accuracy(c.accuracy);
  if (*c.hs) {
    c.hws.mode = *c.hs_plan ? "plan" : *c.hs_point ? "point" : "merge";
    return run_hwsweep(c.hws);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"leapcast: potential-field-assisted volume rendering for virtual endoscopy"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "leapcast 0.1.0");
  Commands c;
  add_inspection_commands(app, c);
  add_render_commands(app, c);
  add_bench_command(app, c);
  add_study_commands(app, c);
  add_navigation_commands(app, c);
  add_hwsweep_command(app, c);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  // A file-size limit (ulimit -f) then fails the write with EFBIG, which is reported and cleaned
  // up like a full disk, instead of killing the process with a temporary left behind.
  std::signal(SIGXFSZ, SIG_IGN);
  try {
    const int rc = dispatch(c);
    // What a command printed must have arrived too: `leapcast info x > /dev/full` is a failure.
    if (std::fflush(stdout) != 0 || std::ferror(stdout)) {
      std::fprintf(stderr, "leapcast: error: standard output: write failed: %s\n",
                   std::strerror(errno));
      return 2;
    }
    return rc;
  } catch (const leapcast::InputError& e) {
    std::fprintf(stderr, "leapcast: error: %s\n", one_line(e.what()).c_str());
    return 2;
  } catch (const std::bad_alloc&) {
    // The up-front memory checks (leapcast/io/memory_budget.hpp) should make this unreachable;
    // an estimate that was too low still ends in one line, not an "internal error".
    std::fprintf(stderr,
                 "leapcast: error: out of memory (an estimate was too low; see "
                 "LEAPCAST_MEMORY_LIMIT in docs/reliability.md)\n");
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "leapcast: internal error: %s\n", one_line(e.what()).c_str());
    return 3;
  }
}
