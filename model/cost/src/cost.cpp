#include "leapcast/cost/cost.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "leapcast/dp/address.hpp"
#include "leapcast/hw/config.hpp"

namespace leapcast::cost {

namespace e = hw::energy;

namespace {

double get(const Counters& c, const std::string& name) {
  const auto it = c.find(name);
  return it == c.end() ? 0.0 : it->second;
}

double ops(const Counters& c, const char* stage) {
  return get(c, std::string("unit.") + stage + ".ops");
}

constexpr double kVoxelWordBytes = 2.0;  // 16-bit voxel and distance words in the banks
constexpr double kLutWordBytes = 8.0;
constexpr double kSpecWordBytes = 4.0;
constexpr double kFbWordBytes = 4.0;  // RGBA8

double sram_mm2(double bytes) {
  return bytes * 8.0 * hw::memory_cost::kSramBitUm2 * 1e-6;
}

}  // namespace

FrameEnergy frame_energy(const Counters& c) {
  // Each action is counted where the model counts it: a datapath unit's issued operations, or
  // the words a memory served.
  // With memory=cache the voxel words come from the pipeline's brick cache, and DRAM is paid per
  // byte of brick fills; with memory=banks every word is a DRAM read.
  const bool cache = get(c, "memory.cache") > 0;
  const double voxel_words = get(c, "mem.voxel_reads") + get(c, "mem.gradient_reads");
  const std::vector<std::pair<const char*, std::pair<double, double>>> table = {
      {"voxel_read", {cache ? 0.0 : voxel_words, e::kVoxelRead}},
      {"cache_read", {cache ? voxel_words : 0.0, e::kCacheRead}},
      {"dram_byte", {get(c, "mem.dram_bytes"), e::kDramByte}},
      {"distance_read", {get(c, "mem.distance_reads"), e::kDistanceRead}},
      {"lut_read", {get(c, "mem.lut_reads"), e::kLutRead}},
      {"spec_read", {get(c, "mem.spec_reads"), e::kSpecRead}},
      {"fb_write", {get(c, "mem.fb_writes"), e::kFbWrite}},
      {"ray_setup", {ops(c, "ray_setup"), e::kRaySetup}},
      {"position", {ops(c, "position"), e::kPosition}},
      {"skip_address", {ops(c, "skip"), e::kSkipAddress}},
      {"skip_decision", {ops(c, "skip_decide"), e::kSkipDecision}},
      {"address", {ops(c, "address"), e::kAddress}},
      {"interpolation", {ops(c, "interp"), e::kInterpolation}},
      {"classify", {ops(c, "classify"), e::kClassify}},
      {"gradient", {ops(c, "gradient"), e::kGradient}},
      {"shade_cosine", {ops(c, "shade_cos"), e::kShadeCosine}},
      {"spec_interp", {ops(c, "spec_lut"), e::kSpecInterp}},
      {"shade", {ops(c, "shade"), e::kShade}},
      {"composite", {ops(c, "composite"), e::kComposite}},
      {"pixel", {ops(c, "pixel"), e::kPixel}},
  };
  FrameEnergy f;
  for (const auto& [name, v] : table) {
    f.parts.push_back({name, v.first, v.first * v.second});
    f.total_pj += v.first * v.second;
  }
  f.dma_pj = get(c, "dma_in_bytes") * e::kDmaByte;
  return f;
}

Traffic frame_traffic(const Counters& c) {
  Traffic t;
  t.voxel = (get(c, "mem.voxel_reads") + get(c, "mem.gradient_reads")) * kVoxelWordBytes;
  t.distance = get(c, "mem.distance_reads") * kVoxelWordBytes;
  t.lut = get(c, "mem.lut_reads") * kLutWordBytes;
  t.spec = get(c, "mem.spec_reads") * kSpecWordBytes;
  t.fb = get(c, "mem.fb_writes") * kFbWordBytes;
  return t;
}

MemoryArea memory_area(const MemoryConfig& m) {
  const dp::Vec3i32 dims{m.dims[0], m.dims[1], m.dims[2]};
  const double bank_bytes = 8.0 * double(dp::bank_words(dims)) * kVoxelWordBytes;
  const double lut = double(1 << hw::kLutEntriesLog2) * kLutWordBytes;
  const double spec = double((1 << hw::kSpecLutLog2) + 1) * kSpecWordBytes;
  const double slots = double(m.pipelines) * m.rays_in_flight * hw::memory_cost::kSlotBytes;
  const double fb = double(m.image_w) * m.image_h * kFbWordBytes;
  MemoryArea a;
  a.items = {{"voxel_banks", bank_bytes, sram_mm2(bank_bytes), false},
             {"distance_banks", m.distance ? bank_bytes : 0.0,
              m.distance ? sram_mm2(bank_bytes) : 0.0, false},
             {"lut", lut, sram_mm2(lut), true},
             {"spec_lut", spec, sram_mm2(spec), true},
             {"ray_slots", slots, sram_mm2(slots), true},
             {"frame_buffer", fb, sram_mm2(fb), true}};
  if (m.cache_bytes > 0) {
    const double cache = double(m.pipelines) * m.cache_bytes;
    a.items.push_back({"voxel_cache", cache, sram_mm2(cache), true});
  }
  // A miss slot is no table entry: a parked ray's state is in its ray slot (priced above), and
  // cache_miss_slots only bounds how many slots may be parked. The bound's setting is all it adds,
  // per pipeline and independent of the number of miss slots.
  if (m.cache_miss_slots > 0) {
    const double b = double(m.pipelines) * hw::memory_cost::kMissCountBits / 8.0;
    a.items.push_back({"cache_miss_bound", b, sram_mm2(b), true});
  }
  for (const MemoryItem& i : a.items) {
    if (i.on_chip) {
      a.on_chip_mm2 += i.sram_mm2;
    } else {
      a.off_chip_mb += i.bytes / (1024.0 * 1024.0);
      a.banks_sram_mm2 += i.sram_mm2;
    }
  }
  return a;
}

double SynthResults::logic_mm2(int pipelines, bool skip_unit) const {
  const double ge = pipeline_ge - (skip_unit ? 0.0 : skip_unit_ge);
  return (double(pipelines) * ge + (pipelines > 0 ? shared_ge : 0.0)) * ge_area_um2 * 1e-6;
}

std::optional<SynthResults> load_synth_results(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return std::nullopt;
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(path + ": cannot read");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& ex) {
    throw std::invalid_argument(path + ": not JSON (" + ex.what() + ")");
  }
  const auto number = [&](const nlohmann::json& at, const std::string& where) {
    if (!at.is_number() || at.get<double>() < 0) {
      throw std::invalid_argument(path + ": " + where + " must be a non-negative number");
    }
    return at.get<double>();
  };
  const auto field = [&](const nlohmann::json& obj, const std::string& key,
                         const std::string& where) -> const nlohmann::json& {
    if (!obj.is_object() || !obj.contains(key)) {
      throw std::invalid_argument(path + ": no field " + where);
    }
    return obj.at(key);
  };
  SynthResults r;
  r.ge_area_um2 = number(field(j, "ge_area_um2", "ge_area_um2"), "ge_area_um2");
  const nlohmann::json& pipe = field(j, "pipeline", "pipeline");
  r.pipeline_ge = number(field(pipe, "ge", "pipeline.ge"), "pipeline.ge");
  r.fmax_mhz = number(field(pipe, "fmax_mhz", "pipeline.fmax_mhz"), "pipeline.fmax_mhz");
  const nlohmann::json& units = field(j, "units", "units");
  const nlohmann::json& skip = field(units, "leapcast_skip_unit", "units.leapcast_skip_unit");
  r.skip_unit_ge =
      number(field(skip, "ge", "units.leapcast_skip_unit.ge"), "units.leapcast_skip_unit.ge");
  // Optional: results written before the frame RTL was synthesized have no shared logic.
  if (j.contains("shared")) {
    const nlohmann::json& shared = j.at("shared");
    r.shared_ge = number(field(shared, "ge", "shared.ge"), "shared.ge");
    r.fmax_mhz = std::min(r.fmax_mhz,
                          number(field(shared, "fmax_mhz", "shared.fmax_mhz"), "shared.fmax_mhz"));
  }
  if (r.ge_area_um2 <= 0 || r.pipeline_ge <= 0 || r.fmax_mhz <= 0) {
    throw std::invalid_argument(path +
                                ": ge_area_um2, pipeline.ge and pipeline.fmax_mhz must be "
                                "positive");
  }
  if (r.skip_unit_ge > r.pipeline_ge) {
    throw std::invalid_argument(path + ": the skip unit's ge exceeds the pipeline's");
  }
  if (j.contains("tool") && j["tool"].is_string()) r.tool = j["tool"].get<std::string>();
  if (j.contains("node_nm") && j["node_nm"].is_number()) r.node_nm = j["node_nm"].get<int>();
  return r;
}

}  // namespace leapcast::cost
