#include "leapcast/rtl/frame_top.hpp"

#include <algorithm>
#include <deque>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "Vleapcast_frame_top.h"
#include "leapcast/sc/voxel_cache.hpp"
#include "verilated.h"
#include "verilated_fst_c.h"

namespace leapcast::rtl {

namespace {

// The knobs the frame top and the SystemC model share, each pair once: both conversions below
// read this table.
template <class T>
struct Knob {
  T FrameTopConfig::*top;
  T sc::SimConfig::*sim;
};
constexpr Knob<int> kIntKnobs[] = {
    {&FrameTopConfig::pipelines, &sc::SimConfig::pipelines},
    {&FrameTopConfig::rays_in_flight, &sc::SimConfig::rays_in_flight},
    {&FrameTopConfig::banks, &sc::SimConfig::banks},
    {&FrameTopConfig::mem_ports, &sc::SimConfig::mem_ports},
    {&FrameTopConfig::voxel_mem_latency, &sc::SimConfig::voxel_mem_latency},
    {&FrameTopConfig::ds_mem_latency, &sc::SimConfig::ds_mem_latency},
    {&FrameTopConfig::lut_latency, &sc::SimConfig::lut_latency},
    {&FrameTopConfig::ray_tile, &sc::SimConfig::ray_tile},
    {&FrameTopConfig::ray_tile_rows, &sc::SimConfig::ray_tile_rows},
    {&FrameTopConfig::cache_bricks, &sc::SimConfig::cache_bricks},
    {&FrameTopConfig::cache_ways, &sc::SimConfig::cache_ways},
    {&FrameTopConfig::brick_log2, &sc::SimConfig::brick_log2},
    {&FrameTopConfig::cache_latency, &sc::SimConfig::cache_latency},
    {&FrameTopConfig::cache_prefetch_bricks, &sc::SimConfig::cache_prefetch_bricks},
    {&FrameTopConfig::cache_miss_slots, &sc::SimConfig::cache_miss_slots},
    {&FrameTopConfig::dram_bytes_per_cycle, &sc::SimConfig::dram_bytes_per_cycle},
    {&FrameTopConfig::dram_banks, &sc::SimConfig::dram_banks},
    {&FrameTopConfig::dram_row_bytes, &sc::SimConfig::dram_row_bytes},
    {&FrameTopConfig::dram_row_hit_cycles, &sc::SimConfig::dram_row_hit_cycles},
    {&FrameTopConfig::dram_row_miss_cycles, &sc::SimConfig::dram_row_miss_cycles},
    {&FrameTopConfig::dram_brick_order, &sc::SimConfig::dram_brick_order},
};
constexpr Knob<bool> kBoolKnobs[] = {
    {&FrameTopConfig::skip_unit, &sc::SimConfig::skip_unit},
    {&FrameTopConfig::cell_reuse, &sc::SimConfig::cell_reuse},
    {&FrameTopConfig::gradient_block, &sc::SimConfig::gradient_block},
    {&FrameTopConfig::cache_prefetch, &sc::SimConfig::cache_prefetch},
    {&FrameTopConfig::ray_wave_sync, &sc::SimConfig::ray_wave_sync},
};
}  // namespace

FrameTopConfig frame_top_config(const sc::SimConfig& s) {
  FrameTopConfig c;
  for (const auto& k : kIntKnobs) c.*k.top = s.*k.sim;
  for (const auto& k : kBoolKnobs) c.*k.top = s.*k.sim;
  c.ray_end_early = s.ray_end_early != 0;
  c.cache = s.memory == sc::SimConfig::Memory::kCache;
  return c;
}

sc::SimConfig sim_config(const FrameTopConfig& c) {
  sc::SimConfig s;
  for (const auto& k : kIntKnobs) s.*k.sim = c.*k.top;
  for (const auto& k : kBoolKnobs) s.*k.sim = c.*k.top;
  s.ray_end_early = c.ray_end_early ? 1 : 0;
  s.memory = c.cache ? sc::SimConfig::Memory::kCache : sc::SimConfig::Memory::kBanks;
  return s;
}

namespace {

constexpr int kP = kFrameTopMaxPipelines;
constexpr int kStages = kFrameTopStages;
// DRAM requests a pipeline's cache may send in one cycle: 8 bricks of the access's box and of
// each prefetch box.
constexpr int kDramReqs = 8 * (1 + kFrameTopMaxPrefetchBricks);

// Bit fields of Verilated ports: wide ports are arrays of 32-bit words, narrow ones integers.
template <size_t N>
uint64_t get(const VlWide<N>& w, int lsb, int width) {
  uint64_t v = 0;
  for (int i = 0; i < width; ++i) {
    const int b = lsb + i;
    v |= uint64_t((w[size_t(b / 32)] >> (b % 32)) & 1u) << i;
  }
  return v;
}
template <class T>
uint64_t get(const T& w, int lsb, int width) {
  const uint64_t v = uint64_t(w) >> lsb;
  return width >= 64 ? v : v & ((uint64_t(1) << width) - 1);
}
template <size_t N>
void put(VlWide<N>& w, int lsb, int width, uint64_t v) {
  for (int i = 0; i < width; ++i) {
    const int b = lsb + i;
    const uint32_t m = 1u << (b % 32);
    if ((v >> i) & 1u) {
      w[size_t(b / 32)] |= m;
    } else {
      w[size_t(b / 32)] &= ~m;
    }
  }
}
// 32-bit aligned fields (most of them) go word by word.
template <size_t N>
void put32(VlWide<N>& w, int word, uint32_t v) {
  w[size_t(word)] = v;
}
template <class T>
void put(T& w, int lsb, int width, uint64_t v) {
  const uint64_t m = (width >= 64 ? ~uint64_t(0) : ((uint64_t(1) << width) - 1)) << lsb;
  w = T((uint64_t(w) & ~m) | ((v << lsb) & m));
}

template <size_t N>
void put_vec3(VlWide<N>& w, const std::array<int32_t, 3>& v) {
  for (int a = 0; a < 3; ++a) put32(w, a, uint32_t(v[size_t(a)]));
}
template <size_t N>
void put_vec3(VlWide<N>& w, const std::array<uint32_t, 3>& v) {
  for (int a = 0; a < 3; ++a) put32(w, a, v[size_t(a)]);
}

// A fixed-latency memory port: answers are queued in request order, each due `latency` cycles
// after its request.
template <class Data>
struct Port {
  struct Answer {
    uint64_t due;
    uint32_t tag;
    Data data;
  };
  int latency = 1;
  std::deque<Answer> q;
  const Answer* due(uint64_t now) const {
    return !q.empty() && q.front().due == now ? &q.front() : nullptr;
  }
  void pop(uint64_t now) {
    if (!q.empty() && q.front().due == now) q.pop_front();
  }
};

// Knobs outside what the Verilated top is built for: std::invalid_argument.
void check_config(const FrameTopConfig& cfg) {
  auto fail = [](const std::string& what) {
    throw std::invalid_argument("rtl frame top: " + what);
  };
  if (cfg.pipelines < 1 || cfg.pipelines > kP) {
    fail("pipelines must be in [1, " + std::to_string(kP) + "]");
  }
  if (cfg.rays_in_flight < 1 || cfg.rays_in_flight > kFrameTopMaxSlots) {
    fail("rays_in_flight must be in [1, " + std::to_string(kFrameTopMaxSlots) + "]");
  }
  if (!(cfg.banks == 1 || cfg.banks == 2 || cfg.banks == 4 || cfg.banks == 8)) {
    fail("banks must be 1, 2, 4 or 8");
  }
  // A gradient block needs up to 24 reads of one physical bank (3 per logical bank).
  if (cfg.mem_ports < 1 || cfg.mem_ports > 64) fail("mem_ports must be in [1, 64]");
  if (cfg.voxel_mem_latency < 1 || cfg.ds_mem_latency < 1 || cfg.lut_latency < 1) {
    fail("memory latencies must be at least 1 cycle");
  }
  if (cfg.ray_tile < 0 || cfg.ray_tile > 256 || cfg.ray_tile_rows < 0 || cfg.ray_tile_rows > 256) {
    fail("ray_tile and ray_tile_rows must be in [0, 256]");
  }
  if (cfg.dram_brick_order != 0 && cfg.dram_brick_order != 1) {
    fail("dram_brick_order must be 0 or 1");
  }
  if (!cfg.cache) return;
  if (cfg.cache_ways < 1 || cfg.cache_ways > kFrameTopMaxCacheWays) {
    fail("cache_ways must be in [1, " + std::to_string(kFrameTopMaxCacheWays) + "]");
  }
  const int sets = cfg.cache_bricks / cfg.cache_ways;
  if (cfg.cache_bricks % cfg.cache_ways != 0 || sets < 1 || sets > kFrameTopMaxCacheSets ||
      (sets & (sets - 1)) != 0) {
    fail("cache_bricks / cache_ways must be a power of two of at most " +
         std::to_string(kFrameTopMaxCacheSets) + " sets");
  }
  // A box of 4 voxels per axis (the fused gradient's) spans at most 2 bricks of 4 or more.
  if (cfg.brick_log2 < 2 || cfg.brick_log2 > 4) fail("cache_brick_log2 must be in [2, 4]");
  if (cfg.cache_latency < 1) fail("cache_latency must be at least 1 cycle");
  if (cfg.cache_prefetch_bricks < 1 || cfg.cache_prefetch_bricks > kFrameTopMaxPrefetchBricks) {
    fail("cache_prefetch_bricks must be in [1, " + std::to_string(kFrameTopMaxPrefetchBricks) +
         "]");
  }
  if (cfg.cache_miss_slots < 0 || cfg.cache_miss_slots > 64)
    fail("cache_miss_slots must be in [0, 64]");
  if (cfg.dram_bytes_per_cycle < 1 || cfg.dram_banks < 1 || cfg.dram_row_bytes < 1 ||
      cfg.dram_row_hit_cycles < 1 || cfg.dram_row_miss_cycles < cfg.dram_row_hit_cycles) {
    fail("DRAM knobs must be positive, dram_row_miss_cycles >= dram_row_hit_cycles");
  }
}

// Device knobs and frame registers, stable for the whole frame.
void drive_inputs(Vleapcast_frame_top& top, const dp::FrameRegs& regs, const FrameTopConfig& cfg) {
  top.pipes_i = uint8_t(cfg.pipelines);
  top.slots_i = uint8_t(cfg.rays_in_flight);
  top.banks_i = uint8_t(cfg.banks);
  top.ports_i = uint8_t(cfg.mem_ports);
  top.cell_reuse_i = cfg.cell_reuse;
  top.gradient_block_i = cfg.gradient_block;
  top.cache_i = cfg.cache;
  top.prefetch_i = cfg.cache_prefetch;
  top.prefetch_bricks_i = uint8_t(cfg.cache ? cfg.cache_prefetch_bricks : 1);
  top.ways_i = uint8_t(cfg.cache ? cfg.cache_ways : 1);
  top.sets_i = uint16_t(cfg.cache ? cfg.cache_bricks / cfg.cache_ways : 1);
  top.brick_log2_i = uint8_t(cfg.cache ? cfg.brick_log2 : 2);
  top.fill_i = 0;
  top.ray_tile_i = uint16_t(cfg.ray_tile);
  top.ray_tile_rows_i = uint16_t(cfg.ray_tile_rows);
  top.ray_end_early_i = cfg.ray_end_early;
  top.ray_wave_sync_i = cfg.ray_wave_sync;
  top.cache_miss_slots_i = uint8_t(cfg.cache_miss_slots);
  top.img_w_i = regs.img_w;
  top.img_h_i = regs.img_h;
  top.shading_i = uint8_t(regs.flags.shading);
  top.grad_cell_i = regs.flags.gradient == dp::GradMode::kCell;
  top.leap_i = uint8_t(regs.flags.leap);
  top.ert_i = regs.flags.ert;
  put_vec3(top.dims_i, regs.dims);
  put_vec3(top.eye_i, regs.eye);
  put_vec3(top.dir_base_i, regs.dir_base);
  put_vec3(top.dir_du_i, regs.dir_du);
  put_vec3(top.dir_dv_i, regs.dir_dv);
  put_vec3(top.org_du_i, regs.org_du);
  put_vec3(top.org_dv_i, regs.org_dv);
  put_vec3(top.step_idx_i, regs.step_idx);
  put_vec3(top.grad_scale_i, regs.grad_scale);
  top.margin_i = regs.margin;
  top.inv_step_i = regs.inv_step;
  top.ert_threshold_i = regs.ert_threshold;
  top.ka_i = uint16_t(regs.ka);
  top.kd_i = uint16_t(regs.kd);
  top.ks_i = uint16_t(regs.ks);
  top.start_i = 0;
  top.vox_rsp_i = 0;
  top.ds_rsp_i = 0;
  top.lut_rsp_i = 0;
  top.spec_rsp_i = 0;
}

// The Verilated top and the C++ memories behind its ports, stepped one clock cycle at a time.
class FrameHarness {
 public:
  FrameHarness(const dp::FrameRegs& regs, const dp::DeviceMemory& mem, const FrameTopConfig& cfg,
               uint8_t* framebuffer, const std::string& fst_path)
      : cfg_(cfg),
        mem_(mem),
        framebuffer_(framebuffer),
        pixels_(uint64_t(regs.img_w) * regs.img_h),
        dram_cfg_(sim_config(cfg)),  // the DRAM behind the caches: the model's timing and knobs
        dram_(dram_cfg_),
        brick_bytes_(2u << (3 * cfg.brick_log2)),
        fused_(cfg.cache && regs.flags.shading != dp::ShadeMode::kNone &&
               regs.flags.gradient == dp::GradMode::kCentral) {
    ctx_->traceEverOn(!fst_path.empty());
    top_ = std::make_unique<Vleapcast_frame_top>(ctx_.get(), "frame");
    if (!fst_path.empty()) {
      fst_ = std::make_unique<VerilatedFstC>();
      top_->trace(fst_.get(), 99);
      fst_->open(fst_path.c_str());
    }
    for (int a = 0; a < 3; ++a) {
      bricks_[size_t(a)] = (regs.dims[size_t(a)] + (1 << cfg.brick_log2) - 1) >> cfg.brick_log2;
    }
    for (int p = 0; p < kP; ++p) {
      vox_[size_t(p)].latency = cfg.cache ? cfg.cache_latency : cfg.voxel_mem_latency;
      ds_[size_t(p)].latency = cfg.ds_mem_latency;
      lut_[size_t(p)].latency = cfg.lut_latency;
      spec_[size_t(p)].latency = cfg.lut_latency;
    }
    drive_inputs(*top_, regs, cfg);
  }

  // Reset, START for one cycle, then the frame's cycles until the top is no longer busy.
  FrameTopResult run() {
    Vleapcast_frame_top& top = *top_;
    top.clk_i = 0;
    top.rst_ni = 0;
    eval();
    top.rst_ni = 1;
    eval();
    top.start_i = 1;
    top.clk_i = 1;
    eval();
    top.clk_i = 0;
    top.start_i = 0;
    // Generous: a frame never needs more than this many cycles per sample position.
    const uint64_t limit = uint64_t(1) << 40;
    uint64_t now = 0;
    for (; now < limit; ++now) {
      answer(now);
      top.clk_i = 0;
      eval();
      if (!top.busy_o) break;
      if (cfg_.cache) read_dram(now);
      take_requests(now);
      top.clk_i = 1;
      eval();
    }
    if (now >= limit) throw std::runtime_error("rtl frame top: the frame did not finish");
    FrameTopResult r = result();
    r.simulated_cycles = now + 1;
    top.final();
    if (fst_) fst_->close();
    return r;
  }

 private:
  using Cells = std::array<uint16_t, 56>;
  using Cell = std::array<uint16_t, 8>;

  void eval() {
    top_->eval();
    if (fst_) fst_->dump(tick_);
    ++tick_;
  }

  // The answers due in this cycle, and the caches' fills.
  void answer(uint64_t now) {
    Vleapcast_frame_top& top = *top_;
    for (int p = 0; p < kP; ++p) {
      const auto* v = vox_[size_t(p)].due(now);
      put(top.vox_rsp_i, p, 1, v != nullptr);
      if (v) {
        put(top.vox_rsp_tag_i, 8 * p, 8, v->tag);
        for (int k = 0; k < 56; ++k) put(top.vox_rsp_data_i, 896 * p + 16 * k, 16, v->data[k]);
      }
      auto& f = fills_[size_t(p)];
      const bool fill = !f.empty() && f.front() == now;
      put(top.fill_i, p, 1, fill);
      if (fill) f.pop_front();
      const auto* d = ds_[size_t(p)].due(now);
      put(top.ds_rsp_i, p, 1, d != nullptr);
      if (d) {
        put(top.ds_rsp_tag_i, 8 * p, 8, d->tag);
        for (int k = 0; k < 8; ++k) put(top.ds_rsp_data_i, 128 * p + 16 * k, 16, d->data[k]);
      }
      const auto* l = lut_[size_t(p)].due(now);
      put(top.lut_rsp_i, p, 1, l != nullptr);
      if (l) {
        put(top.lut_rsp_tag_i, 8 * p, 8, l->tag);
        put(top.lut_rsp_data_i, 64 * p, 32, uint32_t(l->data));
        put(top.lut_rsp_data_i, 64 * p + 32, 32, uint32_t(l->data >> 32));
      }
      const auto* s = spec_[size_t(p)].due(now);
      put(top.spec_rsp_i, p, 1, s != nullptr);
      if (s) {
        put(top.spec_rsp_tag_i, 8 * p, 8, s->tag);
        put(top.spec_rsp_data_i, 64 * p, 32, s->data[0]);
        put(top.spec_rsp_data_i, 64 * p + 32, 32, s->data[1]);
      }
      vox_[size_t(p)].pop(now);
      ds_[size_t(p)].pop(now);
      lut_[size_t(p)].pop(now);
      spec_[size_t(p)].pop(now);
    }
  }

  // The caches' DRAM reads, in the order the SystemC model's pipelines issue in this cycle.
  void read_dram(uint64_t now) {
    const int rot = int(top_->rot_o);
    for (int k = 0; k < cfg_.pipelines; ++k) {
      const int p = (rot + k) % cfg_.pipelines;
      for (int j = 0; j < kDramReqs; ++j) {
        if (!get(top_->dram_req_o, kDramReqs * p + j, 1)) continue;
        // The cache numbers bricks x fastest; where a brick lives in DRAM is the backing
        // store's layout (dram_brick_order), as in the SystemC model.
        const int64_t id =
            int64_t(get(top_->dram_addr_o, 32 * (kDramReqs * p + j), 32) / brick_bytes_);
        const uint64_t a = sc::dram_brick_address(dram_cfg_, bricks_, int(id % bricks_[0]),
                                                  int(id / bricks_[0] % bricks_[1]),
                                                  int(id / (int64_t(bricks_[0]) * bricks_[1])));
        const uint64_t ready = dram_.read(a, brick_bytes_, now, dram_cnt_);
        auto& f = fills_[size_t(p)];
        if (ready <= now || (!f.empty() && ready <= f.back())) {
          throw std::runtime_error("rtl frame top: DRAM fills out of order");
        }
        f.push_back(ready);
      }
    }
  }

  // This cycle's requests and frame-buffer writes.
  void take_requests(uint64_t now) {
    Vleapcast_frame_top& top = *top_;
    const uint64_t iss = top.stage_iss_o;
    for (int s = 0; s < kStages; ++s) {
      for (int p = 0; p < kP; ++p) stage_ops_[size_t(s)] += (iss >> (kStages * p + s)) & 1u;
    }
    for (int p = 0; p < kP; ++p) {
      if (get(top.vox_req_o, p, 1)) {
        // The RTL's bank reads for this request; a fused gradient's neighbour words come from the
        // cache's data arrays, counted here.
        const uint64_t reads = get(top.vox_req_reads_o, 8 * p, 8);
        if (get(top.vox_req_grad_o, p, 1)) {
          cnt_.gradient_reads += reads;
        } else {
          cnt_.voxel_reads += reads;
          if (fused_) cnt_.gradient_reads += fused_words(p);
        }
        Cells c{};
        for (int n = 0; n < 7; ++n) {
          for (int b = 0; b < 8; ++b) {
            const int k = 8 * n + b;
            if (!get(top.vox_req_valid_o, 56 * p + k, 1)) continue;
            const uint64_t a = get(top.vox_req_addr_o, 1792 * p + 32 * k, 32);
            c[size_t(k)] = mem_.voxel_banks[size_t(b)][a];
          }
        }
        auto& port = vox_[size_t(p)];
        port.q.push_back(
            {now + uint64_t(port.latency), uint32_t(get(top.vox_req_tag_o, 8 * p, 8)), c});
      }
      if (get(top.ds_req_o, p, 1)) {
        Cell c{};
        for (int b = 0; b < 8; ++b) {
          if (!get(top.ds_req_valid_o, 8 * p + b, 1)) continue;
          c[size_t(b)] = mem_.ds_banks[size_t(b)][get(top.ds_req_addr_o, 256 * p + 32 * b, 32)];
        }
        for (int b = 0; b < 8; ++b) cnt_.distance_reads += get(top.ds_req_valid_o, 8 * p + b, 1);
        auto& port = ds_[size_t(p)];
        port.q.push_back(
            {now + uint64_t(port.latency), uint32_t(get(top.ds_req_tag_o, 8 * p, 8)), c});
      }
      if (get(top.lut_req_o, p, 1)) {
        ++cnt_.lut_reads;
        auto& port = lut_[size_t(p)];
        port.q.push_back({now + uint64_t(port.latency), uint32_t(get(top.lut_req_tag_o, 8 * p, 8)),
                          mem_.lut[get(top.lut_req_addr_o, 12 * p, 12)]});
      }
      if (get(top.spec_req_o, p, 1)) {
        cnt_.spec_reads += 2;
        auto& port = spec_[size_t(p)];
        const std::array<uint32_t, 2> w = {
            mem_.spec_lut[get(top.spec_req_addr_o, 22 * p, 11)],
            mem_.spec_lut[get(top.spec_req_addr_o, 22 * p + 11, 11)]};
        port.q.push_back(
            {now + uint64_t(port.latency), uint32_t(get(top.spec_req_tag_o, 8 * p, 8)), w});
      }
      if (get(top.fb_we_o, p, 1)) {
        ++cnt_.fb_writes;
        const uint64_t at = get(top.fb_addr_o, 32 * p, 32);
        if (at >= pixels_) {
          throw std::runtime_error("rtl frame top: frame-buffer write out of range");
        }
        const uint32_t rgba = uint32_t(get(top.fb_data_o, 32 * p, 32));
        for (int c = 0; c < 4; ++c) framebuffer_[at * 4 + size_t(c)] = uint8_t(rgba >> (8 * c));
      }
    }
  }

  // memory=cache with a central gradient: the words of the six neighbour cells (request cells
  // 1-6) the sample cell (cell 0) does not already hold, per bank, as sc::gradient_block_words.
  uint64_t fused_words(int p) const {
    const Vleapcast_frame_top& top = *top_;
    uint64_t n = 0;
    for (int b = 0; b < 8; ++b) {
      std::array<uint64_t, 7> seen{};
      int k = 0;
      if (get(top.vox_req_valid_o, 56 * p + b, 1)) {
        seen[size_t(k++)] = get(top.vox_req_addr_o, 1792 * p + 32 * b, 32);
      }
      const int held = k;
      for (int c = 1; c < 7; ++c) {
        const int w = 8 * c + b;
        if (!get(top.vox_req_valid_o, 56 * p + w, 1)) continue;
        const uint64_t a = get(top.vox_req_addr_o, 1792 * p + 32 * w, 32);
        if (std::find(seen.begin(), seen.begin() + k, a) == seen.begin() + k) seen[size_t(k++)] = a;
      }
      n += uint64_t(k - held);
    }
    return n;
  }

  FrameTopResult result() const {
    const Vleapcast_frame_top& top = *top_;
    FrameTopResult r;
    r.cycles = top.cycles_o;
    r.iterations = top.cnt_iterations_o;
    r.samples = top.cnt_samples_o;
    r.shaded = top.cnt_shaded_o;
    r.leaps = top.cnt_leaps_o;
    r.hit_steps = top.cnt_hit_steps_o;
    r.rays = top.cnt_rays_o;
    r.rays_hit = top.cnt_rays_hit_o;
    r.terminated = top.cnt_terminated_o;
    r.cache_brick_hits = top.cnt_brick_hits_o;
    r.cache_brick_misses = top.cnt_brick_misses_o;
    r.cache_access_hits = top.cnt_access_hits_o;
    r.cache_access_misses = top.cnt_access_misses_o;
    r.cache_prefetches = top.cnt_prefetches_o;
    r.dram_bytes = dram_cnt_.dram_bytes;
    r.dram_row_hits = dram_cnt_.dram_row_hits;
    r.dram_row_misses = dram_cnt_.dram_row_misses;
    r.dram_bank_wait_cycles = dram_cnt_.dram_bank_wait_cycles;
    r.dram_bus_wait_cycles = dram_cnt_.dram_bus_wait_cycles;
    r.dram_bus_cycles = dram_cnt_.dram_bus_cycles;
    r.cache_miss_parks = top.cnt_miss_parks_o;
    r.cache_replays = top.cnt_replays_o;
    r.voxel_reads = cnt_.voxel_reads;
    r.gradient_reads = cnt_.gradient_reads;
    r.distance_reads = cnt_.distance_reads;
    r.lut_reads = cnt_.lut_reads;
    r.spec_reads = cnt_.spec_reads;
    r.fb_writes = cnt_.fb_writes;
    r.stage_ops = stage_ops_;
    return r;
  }

  const FrameTopConfig& cfg_;
  const dp::DeviceMemory& mem_;
  uint8_t* framebuffer_;
  const uint64_t pixels_;
  const sc::SimConfig dram_cfg_;  // before dram_, which keeps a reference to it
  sc::Dram dram_;
  sc::FrameCounters dram_cnt_;
  const uint32_t brick_bytes_;
  const bool fused_;       // memory=cache, central gradient: neighbour cells with the sample's
  sc::FrameCounters cnt_;  // the memory words the harness counts
  std::array<uint64_t, kStages> stage_ops_{};
  dp::Vec3i32 bricks_{};  // bricks per axis
  std::unique_ptr<VerilatedContext> ctx_ = std::make_unique<VerilatedContext>();
  std::unique_ptr<Vleapcast_frame_top> top_;
  std::unique_ptr<VerilatedFstC> fst_;
  uint64_t tick_ = 0;
  std::array<Port<Cells>, kP> vox_;
  std::array<Port<Cell>, kP> ds_;
  std::array<Port<uint64_t>, kP> lut_;
  std::array<Port<std::array<uint32_t, 2>>, kP> spec_;
  // memory=cache: each pipeline's outstanding fills, the cycle each arrives, in request order.
  std::array<std::deque<uint64_t>, kP> fills_;
};

}  // namespace

FrameTopResult run_frame_top(const dp::FrameRegs& regs, const dp::DeviceMemory& mem,
                             const FrameTopConfig& cfg, uint8_t* framebuffer,
                             const std::string& fst_path) {
  check_config(cfg);
  // The SystemC device rejects such a frame (FLAGS.LEAP without a skip unit); so does this one.
  if (!cfg.skip_unit && regs.flags.leap != dp::LeapMode::kPure) {
    throw std::invalid_argument("rtl frame top: FLAGS.LEAP set on a device without a skip unit");
  }
  FrameHarness h(regs, mem, cfg, framebuffer, fst_path);
  return h.run();
}

}  // namespace leapcast::rtl
