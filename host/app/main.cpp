// leapcast: the command-line front end. Every subcommand goes through the Renderer API.
#include <cstdio>
#include <exception>
#include <string>

#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "leapcast/volume.hpp"

namespace {

void add_render_options(CLI::App& c, leapcast::app::RenderArgs& a) {
  c.add_option("--backend", a.backend, "Backend (software, exact, systemc, rtl)");
  c.add_option("--method", a.method, "pure, leap or paper");
  c.add_option("--size", a.size, "Image size WxH");
  c.add_option("--threads", a.threads, "Threads (0: all)");
  c.add_option("--stats", a.stats, "Write frame stats as JSON");
  c.add_option("--tf", a.tf, "Transfer function preset (overrides the scene)");
  c.add_option("--step", a.step_mm, "Sampling step in mm (overrides the scene)");
  c.add_option("--shading", a.shading, "none, diffuse or phong (overrides the scene)");
  c.add_option("--param", a.params, "Backend parameter NAME=VALUE (repeatable)");
}

}  // namespace

int main(int argc, char** argv) {
  using namespace leapcast::app;
  CLI::App app{"leapcast: potential-field-assisted volume rendering for virtual endoscopy"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "leapcast 0.1.0");

  PhantomArgs phantom;
  auto* ph = app.add_subcommand("phantom", "Generate a phantom volume with its sidecar and scene");
  ph->add_option("kind", phantom.kind, "pipe or colon")->required();
  ph->add_option("-o,--out", phantom.out_dir, "Output folder")->required();
  ph->add_option("--size", phantom.size, "Grid size XxYxZ (default: the paper's size)");
  ph->add_option("--seed", phantom.seed, "Random seed");
  ph->add_option("--threads", phantom.threads, "Threads (0: all)");
  ph->add_flag("--prep", phantom.prep, "Also build the lumen fields now");

  std::string info_path;
  auto* info = app.add_subcommand("info", "Describe a volume file or DICOM folder");
  info->add_option("volume", info_path, "Volume file or DICOM folder")->required();

  PrepArgs prep;
  auto* pr = app.add_subcommand("prep", "Segment the lumen, build Ds and write a starting scene");
  pr->add_option("volume", prep.volume, "Volume file or DICOM folder")->required();
  pr->add_option("-o,--out", prep.out_dir,
                 "Folder for the fields and scene (default: beside the volume)");
  pr->add_option("--threshold", prep.threshold_hu, "Air threshold in HU");
  pr->add_option("--seed-voxel", prep.seed_voxel, "Lumen seed voxel x,y,z (default: automatic)")
      ->delimiter(',')
      ->expected(3);
  pr->add_option("--threads", prep.threads, "Threads (0: all)");
  pr->add_flag("--force", prep.force, "Rebuild even if cached fields match");
  pr->add_flag(
      "--airway", prep.airway,
      "Chest CT: segment the airway (threshold -900 HU, the component leaving the top slice)");

  RenderArgs render;
  auto* re = app.add_subcommand("render", "Render a scene to an image");
  re->add_option("scene", render.scene, "Scene JSON")->required();
  re->add_option("-o,--out", render.out, "Image (.png, .exr, ...)")->required();
  add_render_options(*re, render);

  DemoArgs demo;
  auto* de =
      app.add_subcommand("demo", "Generate phantoms and render views inside them into a folder");
  de->add_option("-o,--out", demo.out_dir, "Output folder");
  de->add_option("--threads", demo.threads, "Threads (0: all)");
  de->add_flag("--small", demo.small, "Small phantoms (quick check)");

  BenchArgs bench;
  auto* be = app.add_subcommand("bench", "Time pure against leap inside the phantoms (median ms)");
  be->add_option("--phantoms", bench.phantoms, "Phantoms")->delimiter(',');
  be->add_option("--sizes", bench.sizes, "Image sizes (square)")->delimiter(',');
  be->add_option("--threads", bench.threads, "Thread counts")->delimiter(',');
  be->add_option("--frames", bench.frames, "Frames per view and method");
  be->add_option("--backend", bench.backend, "Backend");
  be->add_option("-o,--out", bench.out_dir, "Folder for bench.csv and bench.md");
  be->add_flag("--small", bench.small, "Half-size phantoms");
  be->add_flag("--quiet", bench.quiet, "No progress output");

  AccuracyArgs accuracy;
  auto* ac = app.add_subcommand("accuracy", "Sweep every accuracy knob against the ground truth");
  ac->add_option("--scenes", accuracy.scenes, "pipe, colon, chest")->delimiter(',');
  ac->add_option("--chest", accuracy.chest, "Chest CT (DICOM folder or volume file)");
  ac->add_option("--size", accuracy.size, "Image side");
  ac->add_option("--frames", accuracy.frames, "Timed frames per setting (median)");
  ac->add_option("--threads", accuracy.threads, "Threads (0: all)");
  ac->add_option("--truth-step", accuracy.truth_step_mm, "Ground-truth step in mm");
  ac->add_option("--cycles-size", accuracy.cycles_size, "Model cycles on systemc at this side");
  ac->add_option("-o,--out", accuracy.out_dir, "Folder for accuracy.csv, accuracy.md, plots");
  ac->add_flag("--quick", accuracy.quick, "Only the step and leap knobs");
  ac->add_flag("--quiet", accuracy.quiet, "No progress output");

  FlyArgs fly;
  auto* fl = app.add_subcommand("fly", "Planned fly-through along the centerline, both ways");
  fl->add_option("scene", fly.scene, "Scene JSON")->required();
  fl->add_option("-o,--out", fly.out_dir, "Output folder")->required();
  fl->add_option("--backend", fly.backend, "Backend (software, exact, systemc, rtl)");
  fl->add_option("--size", fly.size, "Image size WxH");
  fl->add_option("--frames", fly.frames, "Frames per direction");
  fl->add_option("--direction", fly.direction, "forward, backward or both");
  fl->add_option("--tf", fly.tf, "Transfer function preset (overrides the scene)");
  fl->add_option("--threads", fly.threads, "Threads (0: all)");
  fl->add_option("--coverage-size", fly.coverage_size, "Coverage rays per side per frame (0: off)");
  fl->add_option("--clearance", fly.clearance_mm, "Centerline clearance from the wall, mm");
  fl->add_option("--min-region", fly.min_region_mm2, "Smallest missed region listed, mm^2");
  fl->add_flag("--quiet", fly.quiet, "No progress output");

  ViewArgs view;
  auto* vw = app.add_subcommand("view", "Interactive navigation window (SDL2)");
  vw->add_option("scene", view.scene, "Scene JSON")->required();
  vw->add_option("--backend", view.backend, "Backend to start with");
  vw->add_option("--size", view.size, "Window size WxH");
  vw->add_option("--script", view.script, "Scripted input, one command per line (see docs)");
  vw->add_option("--screenshot-at", view.screenshot_at, "Write a screenshot at this frame");
  vw->add_option("--screenshot", view.screenshot, "Screenshot path");
  vw->add_option("--max-frames", view.max_frames, "Quit after this many frames");
  vw->add_option("--threads", view.threads, "Threads (0: all)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    if (*ph) return run_phantom(phantom);
    if (*info) return run_info(info_path);
    if (*pr) return run_prep(prep);
    if (*re) return run_render(render);
    if (*de) return run_demo(demo);
    if (*be) return run_bench(bench);
    if (*fl) return run_fly(fly);
    if (*vw) return run_view(view);
    if (*ac) return run_accuracy(accuracy);
  } catch (const leapcast::InputError& e) {
    std::fprintf(stderr, "leapcast: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "leapcast: internal error: %s\n", e.what());
    return 3;
  }
  return 0;
}
