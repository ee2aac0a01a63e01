// Electronic biopsy speed-up: at a fixed camera, wall TF then biopsy TF, with and without
// biopsy_reuse; prints the best-of-5 time of the biopsy frame and checks the images agree.
#include <algorithm>
#include <cstdio>
#include <memory>
#include "leapcast/io/volume_io.hpp"
#include "leapcast/prep/prep.hpp"
#include "leapcast/renderer.hpp"
using namespace leapcast;
int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: leapcast_nav_biopsy_bench VOLUME\n");
    return 2;
  }
  auto v = std::make_shared<Volume>(io::read_volume(argv[1]));
  auto r0 = prep::prepare_cached(argv[1], *v);
  auto f = std::make_shared<DistanceField>(r0.field);
  const Camera cam = r0.camera;
  TransferFunction wall = transfer_function_preset("wall"),
                   biopsy = transfer_function_preset("biopsy");
  for (bool reuse : {false, true}) {
    double best = 1e9;
    Image img;
    double reused = 0;
    for (int rep = 0; rep < 5; ++rep) {
      auto r = make_renderer("software");
      r->set_volume(v);
      r->set_distance_field(f);
      r->set_lighting({});
      Effects fx;
      fx.biopsy_reuse = reuse;
      r->set_effects(fx);
      r->set_transfer_function(wall);
      r->render(cam, 512, 512);
      r->set_transfer_function(biopsy);
      Frame fr = r->render(cam, 512, 512);
      best = std::min(best, fr.stats.ms);
      img = fr.image;
      reused = fr.stats.counters["biopsy_reused"];
      if (rep == 4)
        std::printf("reuse=%d biopsy frame %.2f ms (best of 5), iter/ray %.1f, reused=%g\n", reuse,
                    best, fr.stats.mean_iterations_per_ray(), reused);
    }
    static Image ref;
    if (!reuse)
      ref = img;
    else
      std::printf("identical to full render: %s\n", ref.rgba == img.rgba ? "yes" : "NO");
  }
}
