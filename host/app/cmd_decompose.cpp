// leapcast accuracy --decompose: where the error against the continuous truth sits
// (docs/image-quality.md, "Where the error is"). A study: it prints and writes figures.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <sstream>
#include <vector>

#include <glm/geometric.hpp>

#include "commands.hpp"
#include "leapcast/accuracy/continuous.hpp"
#include "leapcast/accuracy/fields.hpp"
#include "leapcast/accuracy/metrics.hpp"
#include "leapcast/imageio/image_file.hpp"
#include "leapcast/io/output_file.hpp"
#include "leapcast/prep/phantom.hpp"
#include "leapcast/prep/prep.hpp"
#include "leapcast/prep/resample.hpp"
#include "progress.hpp"
#include "views.hpp"

namespace leapcast::app {

namespace fs = std::filesystem;

namespace {

// One rendering of the decomposition: its value field (geometry), its gradient (normals), step.
struct Rendering {
  std::string name;
  std::string stem;  // file names
  accuracy::HuField value;
  accuracy::GradientField gradient;
  double step_mm = 0.25;
  accuracy::Classification classification = accuracy::Classification::kPost;
};

struct Rendered {
  Image image;
  std::vector<accuracy::RayHit> hits;
  double ms = 0.0;
};

enum PixelClass : uint8_t { kMiss = 0, kSurface = 1, kSilhouette = 2 };

// Silhouettes: a hit next to a miss, or a depth jump of more than 10 % (+0.5 mm) between
// 4-neighbours, in either image, dilated by one pixel (the error a misplaced edge makes spans
// about two pixels).
std::vector<uint8_t> classify(const std::vector<accuracy::RayHit>& a,
                              const std::vector<accuracy::RayHit>& b, int n) {
  std::vector<uint8_t> edge(size_t(n) * n, 0), cls(size_t(n) * n, kMiss);
  const auto jump = [](const accuracy::RayHit& p, const accuracy::RayHit& q) {
    if (p.hit != q.hit) return true;
    if (!p.hit) return false;
    return std::abs(p.depth_mm - q.depth_mm) > 0.1 * std::min(p.depth_mm, q.depth_mm) + 0.5;
  };
  for (const auto* h : {&a, &b})
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        const size_t i = size_t(y) * n + x;
        if ((x + 1 < n && jump((*h)[i], (*h)[i + 1])) ||
            (y + 1 < n && jump((*h)[i], (*h)[i + size_t(n)]))) {
          edge[i] = 1;
          edge[x + 1 < n ? i + 1 : i] = 1;
          edge[y + 1 < n ? i + size_t(n) : i] = 1;
        }
      }
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const size_t i = size_t(y) * n + x;
      bool e = false;
      for (int dy = -1; dy <= 1 && !e; ++dy)
        for (int dx = -1; dx <= 1 && !e; ++dx) {
          const int xx = x + dx, yy = y + dy;
          e = xx >= 0 && yy >= 0 && xx < n && yy < n && edge[size_t(yy) * n + xx];
        }
      cls[i] = e ? kSilhouette : (a[i].hit || b[i].hit) ? kSurface : kMiss;
    }
  return cls;
}

double sq_error(const Image& a, const Image& b, size_t i) {
  double s = 0.0;
  for (int c = 0; c < 3; ++c) {
    const double d = double(a.rgba[i * 4 + c]) - double(b.rgba[i * 4 + c]);
    s += d * d;
  }
  return s;
}

double db(double sse, double samples) {
  if (sse <= 0.0) return std::numeric_limits<double>::infinity();
  return 10.0 * std::log10(255.0 * 255.0 * samples / sse);
}

Image class_image(const std::vector<uint8_t>& cls, int n) {
  Image im(n, n);
  for (size_t i = 0; i < cls.size(); ++i) {
    const uint8_t v = cls[i] == kSilhouette ? 255 : cls[i] == kSurface ? 96 : 0;
    uint8_t* p = im.pixel(int(i % size_t(n)), int(i / size_t(n)));
    p[0] = v, p[1] = v, p[2] = cls[i] == kSilhouette ? 0 : v, p[3] = 255;
  }
  return im;
}

// Signed depth error (test - truth) on surface pixels as a map: blue nearer, red farther, full
// at `full_mm`.
Image depth_map(const std::vector<accuracy::RayHit>& truth,
                const std::vector<accuracy::RayHit>& test, int n, double full_mm) {
  Image im(n, n);
  for (size_t i = 0; i < truth.size(); ++i) {
    uint8_t* p = im.pixel(int(i % size_t(n)), int(i / size_t(n)));
    p[0] = p[1] = p[2] = 0, p[3] = 255;
    if (!truth[i].hit || !test[i].hit) continue;
    const double e = std::clamp((test[i].depth_mm - truth[i].depth_mm) / full_mm, -1.0, 1.0);
    p[e > 0 ? 0 : 2] = uint8_t(std::lround(255.0 * std::abs(e)));
  }
  return im;
}

}  // namespace

int run_decompose(const AccuracyArgs& a) {
  Progress progress(a.quiet);
  const int n = a.size;
  std::ostringstream md;
  md << "| view | rendering | PSNR dB | silhouette dB | surface dB | miss dB | error share "
        "sil / surf / miss % | depth error mm (median, mean abs) | normal error deg (mean) | "
        "ms |\n|---|---|---|---|---|---|---|---|---|---|\n";
  io::OutputSet outputs;
  if (!a.out_dir.empty()) outputs.folder(a.out_dir);
  const auto out_path = [&](const std::string& s) { return (fs::path(a.out_dir) / s).string(); };
  for (const std::string& name : a.scenes) {
    if (name != "pipe" && name != "colon") {
      throw InputError("accuracy --decompose: scene '" + name +
                       "' has no continuous object "
                       "(valid: pipe, colon)");
    }
    progress.update("scene " + name, 0.0);
    StudyPhantom sp = study_phantom(name, a.full_size, a.threads, a.noise_sigma_hu, a.scanner_psf);
    const NamedView& nv = sp.view;
    const std::string view = nv.name;
    const auto vol = std::make_shared<const Volume>(std::move(sp.phantom.volume));
    const accuracy::HuField truth_field = sp.phantom.hu_at;
    progress.finish("scene " + name);

    const Effects base;
    const double h = a.truth_gradient_h_mm;
    const accuracy::GradientField truth_gradient = [truth_field, h](const glm::dvec3& w) {
      glm::dvec3 g;
      for (int ax = 0; ax < 3; ++ax) {
        glm::dvec3 e(0.0);
        e[ax] = h;
        const auto v = [&](const glm::dvec3& p) {
          return std::clamp(truth_field(p), double(Volume::kMinHu), double(Volume::kMaxHu));
        };
        g[ax] = (v(w + e) - v(w - e)) / (2.0 * h);
      }
      return g;
    };
    const accuracy::HuField tri = accuracy::voxel_field(vol, accuracy::Interpolant::kTrilinear);
    const accuracy::GradientField tri_g = accuracy::central_gradient(tri, vol->spacing_mm);
    const accuracy::HuField cr = accuracy::voxel_field(vol, accuracy::Interpolant::kCatmullRom);
    const accuracy::HuField bs = accuracy::voxel_field(vol, accuracy::Interpolant::kBSpline);
    const double st = base.step_mm;
    // "derivative": differences at 1/20 voxel, i.e. the interpolant's own gradient.
    const glm::dvec3 fine_h = vol->spacing_mm / 20.0;
    const auto bs_d = accuracy::central_gradient(bs, fine_h);
    const auto cr_d = accuracy::central_gradient(cr, fine_h);
    const auto bs_c = accuracy::central_gradient(bs, vol->spacing_mm);
    std::vector<Rendering> rs = {
        {"continuous truth", "", truth_field, truth_gradient, a.truth_step_mm},
        {"voxels: trilinear + central (today, double)", "voxels", tri, tri_g, st},
        {"truth at today's step", "truth_step", truth_field, truth_gradient, st},
        {"voxel geometry, true normals", "voxel_geometry", tri, truth_gradient, st},
        {"true geometry, voxel normals", "voxel_normals", truth_field, tri_g, st},
        {"trilinear + its derivative (cell)", "tri_cell", tri,
         accuracy::central_gradient(tri, fine_h), st},
        {"catmull-rom + central", "catmull_rom", cr,
         accuracy::central_gradient(cr, vol->spacing_mm), st},
        {"catmull-rom + its derivative", "catmull_rom_d", cr, cr_d, st},
        {"b-spline (prefiltered) + central", "bspline", bs, bs_c, st},
        {"b-spline (prefiltered) + its derivative", "bspline_d", bs, bs_d, st},
        {"trilinear, b-spline derivative normals", "tri_bspline_d", tri, bs_d, st},
        {"trilinear, catmull-rom derivative normals", "tri_catmull_rom_d", tri, cr_d, st},
    };
    rs.push_back({"truth at half the truth step (check)", "truth_half", truth_field, truth_gradient,
                  a.truth_step_mm / 2});
    rs.push_back({"voxels at step " + std::to_string(st / 2).substr(0, 5), "voxels_half_step", tri,
                  tri_g, st / 2});
    std::vector<std::shared_ptr<const Volume>> resampled;
    for (double r : a.full_size ? std::vector<double>{} : std::vector<double>{0.5, 0.35}) {
      resampled.push_back(
          std::make_shared<const Volume>(prep::resample_volume(*vol, r, a.threads)));
      const auto f = accuracy::voxel_field(resampled.back(), accuracy::Interpolant::kTrilinear);
      char label[96];
      std::snprintf(label, sizeof label, "resample %.2g (catmull-rom at prep) + central", r);
      rs.push_back({label, "resample_" + std::to_string(int(r * 100)), f,
                    accuracy::central_gradient(f, resampled.back()->spacing_mm), st});
    }
    std::vector<accuracy::FineGrid> fine;
    for (int f : a.full_size ? std::vector<int>{1, 2} : std::vector<int>{1, 2, 4}) {
      fine.push_back(accuracy::fine_grid_field(truth_field, *vol, f));
      const auto& fg = fine.back();
      rs.push_back({"object voxelised 1/" + std::to_string(f) + " spacing, no noise",
                    "fine" + std::to_string(f), fg.value,
                    accuracy::central_gradient(fg.value, fg.spacing_mm), st});
    }
    // Pre-integrated classification (docs/image-quality.md, "Pre-integrated classification"):
    // the segment between two samples integrated through the TF, against the step's rings.
    constexpr auto kPre = accuracy::Classification::kPreintegratedBack;
    constexpr auto kPreMid = accuracy::Classification::kPreintegratedMid;
    constexpr auto kPreHalf = accuracy::Classification::kPreintegratedHalf;
    constexpr auto kPreLit = accuracy::Classification::kPreintegratedLit;
    size_t pi_row = 0;
    for (Rendering r : std::vector<Rendering>{
             {"truth at today's step, pre-integrated", "truth_step_pi", truth_field, truth_gradient,
              st, kPre},
             {"voxels: trilinear + central, pre-integrated", "voxels_pi", tri, tri_g, st, kPre},
             {"voxel geometry, true normals, pre-integrated", "voxel_geometry_pi", tri,
              truth_gradient, st, kPre},
             {"b-spline (prefiltered) + central, pre-integrated", "bspline_pi", bs, bs_c, st, kPre},
             {"b-spline (prefiltered) + its derivative, pre-integrated", "bspline_d_pi", bs, bs_d,
              st, kPre},
             {"catmull-rom + its derivative, pre-integrated", "catmull_rom_d_pi", cr, cr_d, st,
              kPre},
             {"trilinear, b-spline derivative normals, pre-integrated", "tri_bspline_d_pi", tri,
              bs_d, st, kPre},
             {"trilinear, catmull-rom derivative normals, pre-integrated", "tri_catmull_rom_d_pi",
              tri, cr_d, st, kPre},
             {"object voxelised 1/2 spacing, no noise, pre-integrated", "fine2_pi", fine[1].value,
              accuracy::central_gradient(fine[1].value, fine[1].spacing_mm), st, kPre},
         }) {
      // Each also shaded at the segment's midpoint instead of its back sample.
      Rendering m = r;
      m.name += ", mid gradient";
      m.stem += "_mid";
      m.classification = kPreMid;
      // The first five also where the segment's opacity reaches half its total.
      Rendering hf = r;
      hf.name += ", half-opacity gradient";
      hf.stem += "_half";
      hf.classification = kPreHalf;
      // The first three also lit along the segment.
      Rendering lt = r;
      lt.name += ", lit along the segment";
      lt.stem += "_lit";
      lt.classification = kPreLit;
      rs.push_back(std::move(r));
      rs.push_back(std::move(m));
      if (pi_row < 5) rs.push_back(std::move(hf));
      if (pi_row++ < 3) rs.push_back(std::move(lt));
    }
    // Past the step's ceiling: the object and the 2x grid at half today's step.
    rs.push_back(
        {"truth at half today's step", "truth_half_step", truth_field, truth_gradient, st / 2});
    rs.push_back({"object voxelised 1/2 spacing, no noise, half step", "fine2_half_step",
                  fine[1].value, accuracy::central_gradient(fine[1].value, fine[1].spacing_mm),
                  st / 2});

    if (!a.decompose_rows.empty()) {
      const std::vector<std::string>& keep = a.decompose_rows;
      for (const std::string& k : keep) {
        if (std::none_of(rs.begin(), rs.end(), [&](const Rendering& r) { return r.stem == k; })) {
          throw InputError("accuracy --rows: no row '" + k + "'");
        }
      }
      std::erase_if(rs, [&](const Rendering& r) {
        return !r.stem.empty() && r.stem != "voxels" &&
               std::find(keep.begin(), keep.end(), r.stem) == keep.end();
      });
    }
    std::vector<Rendered> out(rs.size());
    for (size_t i = 0; i < rs.size(); ++i) {
      progress.update(view + ": " + rs[i].name, double(i) / double(rs.size()));
      accuracy::ContinuousOptions co;
      co.step_mm = rs[i].step_mm;
      co.gradient = rs[i].gradient;
      co.classification = rs[i].classification;
      co.early_termination = base.early_termination;
      co.threads = a.threads;
      co.hits = &out[i].hits;
      const auto t0 = std::chrono::steady_clock::now();
      out[i].image =
          accuracy::render_continuous(rs[i].value, *vol, nv.camera,
                                      transfer_function_preset("wall"), Lighting{}, base, n, n, co);
      out[i].ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    }
    progress.finish(view + ": renderings");

    // Today's software renderer, to tie the double-precision voxel rendering to it, and the
    // existing knobs the figures point to, timed within this run (one untimed frame each, then
    // a.frames frames alternating between them, median).
    struct SoftwareOption {
      std::string name;
      double step_mm;
      std::shared_ptr<const Volume> volume;
    };
    std::vector<SoftwareOption> sw_opts = {
        {"software renderer (today)", st, vol},
        {"software, step " + std::to_string(st / 2).substr(0, 5), st / 2, vol},
    };
    if (!resampled.empty()) {
      sw_opts.push_back({"software, resample 0.5", st, resampled[0]});
      sw_opts.push_back({"software, resample 0.5, step " + std::to_string(st / 2).substr(0, 5),
                         st / 2, resampled[0]});
    }
    std::vector<std::unique_ptr<Renderer>> sws;
    std::vector<Frame> sw_frames(sw_opts.size());
    std::vector<std::vector<double>> sw_ms(sw_opts.size());
    for (size_t i = 0; i < sw_opts.size(); ++i) {
      RendererOptions ro;
      ro.threads = a.threads;
      auto sw = make_renderer("software", ro);
      const prep::PrepResult pr = prep::prepare(*sw_opts[i].volume, prep::PrepOptions{});
      sw->set_volume(sw_opts[i].volume);
      sw->set_distance_field(std::make_shared<const DistanceField>(pr.field));
      sw->set_transfer_function(transfer_function_preset("wall"));
      Effects e = base;
      e.step_mm = sw_opts[i].step_mm;
      sw->set_effects(e);
      sw_frames[i] = sw->render(nv.camera, n, n);
      sws.push_back(std::move(sw));
    }
    for (int k = 0; k < std::max(1, a.frames); ++k)
      for (size_t i = 0; i < sws.size(); ++i) {
        sw_frames[i] = sws[i]->render(nv.camera, n, n);
        sw_ms[i].push_back(sw_frames[i].stats.ms);
      }
    const Frame& today = sw_frames[0];
    const Image& T = out[0].image;
    const std::vector<uint8_t> cls = classify(out[0].hits, out[1].hits, n);
    double count[3] = {0, 0, 0};
    for (uint8_t c : cls) count[c] += 1.0;
    char line[1024];
    std::snprintf(line, sizeof line,
                  "| %s | pixel classes (of %d²) | | %.1f %% | %.1f %% | %.1f %% | | | | |\n",
                  view.c_str(), n, 100.0 * count[kSilhouette] / cls.size(),
                  100.0 * count[kSurface] / cls.size(), 100.0 * count[kMiss] / cls.size());
    md << line;
    const auto row = [&](const std::string& label, const Image& im,
                         const std::vector<accuracy::RayHit>* hits, double ms) {
      double sse[3] = {0, 0, 0};
      for (size_t i = 0; i < cls.size(); ++i) sse[cls[i]] += sq_error(T, im, i);
      const double total = sse[0] + sse[1] + sse[2];
      std::string depth = "", normal = "";
      if (hits) {
        std::vector<double> dd;
        double sum = 0.0, ang = 0.0;
        for (size_t i = 0; i < cls.size(); ++i) {
          const auto& p = out[0].hits[i];
          const auto& q = (*hits)[i];
          if (cls[i] != kSurface || !p.hit || !q.hit) continue;
          const double e = q.depth_mm - p.depth_mm;
          dd.push_back(e);
          sum += std::abs(e);
          const double lp = glm::length(p.gradient), lq = glm::length(q.gradient);
          if (lp > 0 && lq > 0) {
            const double c = std::min(1.0, std::abs(glm::dot(p.gradient, q.gradient)) / (lp * lq));
            ang += std::acos(c) * 180.0 / M_PI;
          }
        }
        if (!dd.empty()) {
          std::nth_element(dd.begin(), dd.begin() + long(dd.size() / 2), dd.end());
          char b[128];
          std::snprintf(b, sizeof b, "%+.3f, %.3f", dd[dd.size() / 2], sum / double(dd.size()));
          depth = b;
          std::snprintf(b, sizeof b, "%.2f", ang / double(dd.size()));
          normal = b;
        }
      }
      std::snprintf(
          line, sizeof line,
          "| %s | %s | %.2f | %.2f | %.2f | %.2f | %.0f / %.0f / %.0f | %s | %s | %.0f |\n",
          view.c_str(), label.c_str(), db(total, 3.0 * double(cls.size())),
          db(sse[kSilhouette], 3.0 * count[kSilhouette]), db(sse[kSurface], 3.0 * count[kSurface]),
          db(sse[kMiss], 3.0 * count[kMiss]), 100.0 * sse[kSilhouette] / total,
          100.0 * sse[kSurface] / total, 100.0 * sse[kMiss] / total, depth.c_str(), normal.c_str(),
          ms);
      md << line;
    };
    for (size_t i = 0; i < sws.size(); ++i) {
      char label[160];
      std::snprintf(label, sizeof label, "%s (%.2f x today's ms)", sw_opts[i].name.c_str(),
                    median(sw_ms[i]) / median(sw_ms[0]));
      row(label, sw_frames[i].image, nullptr, median(sw_ms[i]));
    }
    for (size_t i = 1; i < rs.size(); ++i) row(rs[i].name, out[i].image, &out[i].hits, out[i].ms);
    std::snprintf(line, sizeof line,
                  "| %s | (check) software vs double-precision voxels | %.2f | | | | | | | |\n",
                  view.c_str(), psnr_rgb(out[1].image, today.image));
    md << line;
    if (!a.out_dir.empty()) {
      imageio::write_image(class_image(cls, n), out_path(view + "_classes.png"));
      imageio::write_image(T, out_path(view + "_truth.png"));
      imageio::write_image(today.image, out_path(view + "_today.png"));
      imageio::write_image(accuracy::error_map(T, today.image),
                           out_path(view + "_today_error.png"));
      for (size_t i = 1; i < rs.size(); ++i) {
        imageio::write_image(out[i].image, out_path(view + "_" + rs[i].stem + ".png"));
        imageio::write_image(accuracy::error_map(T, out[i].image),
                             out_path(view + "_" + rs[i].stem + "_error.png"));
        imageio::write_image(depth_map(out[0].hits, out[i].hits, n, 1.0),
                             out_path(view + "_" + rs[i].stem + "_depth.png"));
      }
    }
  }
  if (!a.out_dir.empty()) {
    imageio::write_text_file((fs::path(a.out_dir) / "decompose.md").string(), md.str());
  }
  outputs.keep();
  std::printf("%s", md.str().c_str());
  return 0;
}

}  // namespace leapcast::app
