#include "leapcast/sc/sim_config.hpp"

#include <cmath>
#include <stdexcept>

namespace leapcast::sc {

namespace {
void check(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}
}  // namespace

void SimConfig::validate() const {
  check(pipelines >= 1 && pipelines <= kMaxPipelines,
        "pipelines must be in [1, " + std::to_string(kMaxPipelines) + "]");
  check(rays_in_flight >= 1 && rays_in_flight <= kMaxRaysInFlight,
        "rays_in_flight must be in [1, " + std::to_string(kMaxRaysInFlight) + "]");
  check(voxel_mem_latency >= 1 && voxel_mem_latency <= 4096,
        "voxel_mem_latency must be in [1, 4096] cycles");
  check(ds_mem_latency >= 1 && ds_mem_latency <= 4096,
        "ds_mem_latency must be in [1, 4096] cycles");
  check(lut_latency >= 1 && lut_latency <= 64, "lut_latency must be in [1, 64] cycles");
  check(banks == 1 || banks == 2 || banks == 4 || banks == 8, "banks must be 1, 2, 4 or 8");
  check(mem_ports >= 1 && mem_ports <= 64, "mem_ports must be in [1, 64]");
  check(std::isfinite(clock_mhz) && clock_mhz >= 1.0 && clock_mhz <= 10000.0,
        "clock_mhz must be in [1, 10000]");
  check(quantum >= 1 && quantum <= (1 << 20), "quantum must be in [1, 2^20] cycles");
}

}  // namespace leapcast::sc
