#include "leapcast/sc/pipeline.hpp"

#include <algorithm>
#include <cstdlib>
#include <limits>

namespace leapcast::sc {

namespace {
constexpr int kTFrac = hw::kPaperTFracBits;
constexpr uint32_t kSpecLast = 1u << hw::kSpecLutLog2;
}  // namespace

// The operations of a ray, in trace_ray order. Each runs on one stage (stage_of).
enum class Pipeline::Op : uint8_t {
  kSetup,        // ray_setup
  kPosition,     // loop test, ++iterations, position_at
  kSkipAddress,  // lossless: skip_address
  kDsRead,       // lossless: the nearest voxel's distance word
  kSkipDecide,   // skip: leap or sample
  kDsAddress,    // paper: sample_address of the Ds cell
  kDsFetch,      // paper: the Ds cell, gather_corners
  kDsInterp,     // paper: trilinear Ds
  kAddress,      // ++samples, sample_address
  kVoxFetch,     // the sample's cell, gather_corners
  kInterp,       // trilinear value
  kClassify,     // lut_index, LUT read, classify
  kGradAddress,  // central: neighbour_position, sample_address
  kGradFetch,    // central: the neighbour's cell
  kGradInterp,   // central: trilinear neighbour value
  kGradient,     // gradient_central / gradient_cell
  kShadeCos,     // shade_cosine
  kSpecRead,     // Phong: two specular LUT words
  kShade,        // shade
  kComposite,    // composite, early termination
  kPixel,        // pixel_of, frame-buffer write
};

struct Pipeline::Ray {
  Op op = Op::kSetup;
  bool active = false;
  uint16_t px = 0, py = 0;
  dp::RayState state;
  dp::RayResult res;
  dp::Acc acc{};
  uint64_t idx = 0;  // sample index i, or t in Q.8 steps in paper mode
  uint64_t end = 0;
  uint32_t t = 0;  // the current position's ray parameter, Q.8 steps
  dp::Vec3i32 pos{0, 0, 0};
  dp::AddressOut addr;  // the sample's cell
  std::array<uint16_t, 8> corners{};
  // The cell register: the base of the cell whose corners `corners` holds.
  bool cell_held = false;
  dp::Vec3i32 held_base{0, 0, 0};
  // With gradient_block, the neighbourhood register: the six neighbour cells of block_base.
  bool block_held = false;
  dp::Vec3i32 block_base{0, 0, 0};
  dp::AddressOut aux_addr;  // the Ds cell (paper mode)
  std::array<uint16_t, 8> aux_corners{};
  std::array<dp::AddressOut, 6> nb_addr;  // central gradient: +x, -x, +y, -y, +z, -z
  std::array<std::array<uint16_t, 8>, 6> nb_corners{};
  dp::SkipAddressOut sa;
  uint16_t ds = 0;
  bool ds_valid = false;
  uint32_t value = 0;
  dp::Rgba colour;
  dp::GradCentralIn grad_in;
  int grad_n = 0;
  dp::Grad3 g{0, 0, 0};
  dp::ShadeCosOut cos;
  uint32_t spec_lo = 0, spec_hi = 0;
  BankPorts::Need need{};
  bool need_set = false;
  // Cycles the request needs by itself beyond its first (a gradient block's 3 reads per bank);
  // only waits past these count as bank conflicts.
  int own_beats = 0;
  // memory=cache: the fetch waited for a fill, whose data the cache forwards on its arrival.
  bool filled = false;
};

struct Pipeline::StageUnit {
  Stage stage;
  bool memory = false;
  std::vector<uint16_t> ring;  // FIFO of waiting ray slots
  size_t head = 0, size = 0;
  StageCounters* cnt = nullptr;

  void push(uint16_t slot) {
    ring[(head + size) % ring.size()] = slot;
    ++size;
  }
  uint16_t front() const { return ring[head]; }
  void pop() {
    head = (head + 1) % ring.size();
    --size;
  }
};

std::array<int, kStageCount> stage_latencies(const SimConfig& sim) {
  // The latencies section of leapcast_hw.json, which also sets the RTL units' LATENCY.
  std::array<int, kStageCount> l{};
  l[int(Stage::kRaySetup)] = sim.unit_latency("ray_setup_cycles");  // leapcast_ray_setup
  l[int(Stage::kPosition)] = sim.unit_latency("position_cycles");   // leapcast_position
  l[int(Stage::kSkip)] = sim.unit_latency("skip_addr_cycles");
  l[int(Stage::kSkipDecide)] = sim.unit_latency("skip_cycles");
  l[int(Stage::kDsMem)] = sim.ds_mem_latency;
  l[int(Stage::kAddress)] = sim.unit_latency("sample_addr_cycles");
  l[int(Stage::kVoxMem)] =
      sim.memory == SimConfig::Memory::kCache ? sim.cache_latency : sim.voxel_mem_latency;
  l[int(Stage::kInterp)] = sim.unit_latency("trilinear_cycles");
  l[int(Stage::kClassify)] =
      sim.unit_latency("lut_index_cycles") + sim.lut_latency + sim.unit_latency("classify_cycles");
  l[int(Stage::kGradient)] = sim.unit_latency("gradient_cycles");
  l[int(Stage::kShadeCos)] = sim.unit_latency("shade_cosine_cycles");
  l[int(Stage::kSpecLut)] = sim.lut_latency;
  l[int(Stage::kShade)] = sim.unit_latency("shade_cycles");
  l[int(Stage::kComposite)] = sim.unit_latency("composite_cycles");
  l[int(Stage::kPixel)] = sim.unit_latency("pixel_cycles");
  return l;
}

std::array<uint8_t, 8> gradient_block_words(const dp::AddressOut& cell,
                                            const std::array<dp::AddressOut, 6>& nb) {
  std::array<uint8_t, 8> words{};
  for (int b = 0; b < 8; ++b) {
    // The 32 voxels of the six cells hold 4 per bank; the sample cell's word is already read.
    std::array<uint32_t, 5> seen{};
    int n = 0;
    if (cell.bank_valid[b]) seen[n++] = cell.bank_addr[b];
    const int held = n;
    for (const dp::AddressOut& a : nb) {
      if (!a.bank_valid[b]) continue;
      if (std::find(seen.begin(), seen.begin() + n, a.bank_addr[b]) == seen.begin() + n) {
        seen[n++] = a.bank_addr[b];
      }
    }
    words[b] = uint8_t(n - held);
  }
  return words;
}

bool stage_needed(Stage s, const dp::FrameFlags& f) {
  switch (s) {
    case Stage::kSkip:
    case Stage::kSkipDecide:
    case Stage::kDsMem:
      return f.leap != dp::LeapMode::kPure;
    case Stage::kGradient:
    case Stage::kShadeCos:
    case Stage::kShade:
      return f.shading != dp::ShadeMode::kNone;
    case Stage::kSpecLut:
      return f.shading == dp::ShadeMode::kPhong;
    default:
      return true;
  }
}

Stage Pipeline::stage_of(Op op) {
  switch (op) {
    case Op::kSetup:
      return Stage::kRaySetup;
    case Op::kPosition:
      return Stage::kPosition;
    case Op::kSkipAddress:
      return Stage::kSkip;
    case Op::kSkipDecide:
      return Stage::kSkipDecide;
    case Op::kDsRead:
    case Op::kDsFetch:
      return Stage::kDsMem;
    case Op::kDsAddress:
    case Op::kAddress:
    case Op::kGradAddress:
      return Stage::kAddress;
    case Op::kVoxFetch:
    case Op::kGradFetch:
      return Stage::kVoxMem;
    case Op::kDsInterp:
    case Op::kInterp:
    case Op::kGradInterp:
      return Stage::kInterp;
    case Op::kClassify:
      return Stage::kClassify;
    case Op::kGradient:
      return Stage::kGradient;
    case Op::kShadeCos:
      return Stage::kShadeCos;
    case Op::kSpecRead:
      return Stage::kSpecLut;
    case Op::kShade:
      return Stage::kShade;
    case Op::kComposite:
      return Stage::kComposite;
    case Op::kPixel:
      return Stage::kPixel;
  }
  return Stage::kPixel;
}

Pipeline::Pipeline(int index, const FrameSetup& setup, BankPorts& vox_ports, BankPorts& ds_ports,
                   Dram& dram, FrameCounters& counters)
    : index_(index),
      setup_(setup),
      vox_ports_(vox_ports),
      ds_ports_(ds_ports),
      dram_(dram),
      cnt_(counters),
      u_(*setup.units),
      latency_(stage_latencies(setup.sim)) {
  const int slots = setup.sim.rays_in_flight;
  if (setup.sim.memory == SimConfig::Memory::kCache) {
    cache_ = std::make_unique<VoxelCache>(setup.sim, setup.regs.dims);
    fused_gradient_ = setup.regs.flags.shading != dp::ShadeMode::kNone &&
                      setup.regs.flags.gradient == dp::GradMode::kCentral;
  }
  for (int s = 0; s < kStageCount; ++s) {
    if (!stage_needed(Stage(s), setup.regs.flags)) continue;
    auto unit = std::make_unique<StageUnit>();
    unit->stage = Stage(s);
    unit->memory = Stage(s) == Stage::kVoxMem || Stage(s) == Stage::kDsMem;
    unit->ring.assign(size_t(slots), 0);
    unit->cnt = &cnt_.stage[s];
    ++unit->cnt->built;
    built_.push_back(unit.get());
    stages_[s] = std::move(unit);
  }
  pixel_count_ = uint64_t(setup.regs.img_w) * setup.regs.img_h;
  // Interleaved: the first pixel is this pipeline's index; tiled: a count of its tile pixels.
  next_pixel_ = setup.sim.ray_tile == 0 ? uint64_t(index) : 0;
  rays_.resize(size_t(slots));
  slot_free_since_.assign(size_t(slots), 0);
  for (int s = 0; s < slots; ++s) {
    if (start_ray(rays_[s])) schedule(uint16_t(s), 0);
  }
}

Pipeline::~Pipeline() = default;

bool Pipeline::next_pixel(uint16_t& px, uint16_t& py) {
  const uint64_t w = setup_.regs.img_w, h = setup_.regs.img_h;
  const uint64_t pipes = uint64_t(setup_.sim.pipelines);
  const int tile = setup_.sim.ray_tile;
  if (tile == 0) {
    if (next_pixel_ >= pixel_count_) return false;
    px = uint16_t(next_pixel_ % w);
    py = uint16_t(next_pixel_ / w);
    next_pixel_ += pipes;
    return true;
  }
  // next_pixel_ counts this pipeline's tile pixels: tile index_ + k * pipelines, row order within.
  // A tile is t pixels wide and th high (ray_tile_rows, 0: square).
  const uint64_t t = uint64_t(tile);
  const uint64_t th = setup_.sim.ray_tile_rows > 0 ? uint64_t(setup_.sim.ray_tile_rows) : t;
  const uint64_t tiles_x = (w + t - 1) / t, tiles = tiles_x * ((h + th - 1) / th);
  for (;;) {
    const uint64_t tix = uint64_t(index_) + pipes * (next_pixel_ / (t * th));
    if (tix >= tiles) return false;
    const uint64_t in = next_pixel_ % (t * th);
    ++next_pixel_;
    const uint64_t x = (tix % tiles_x) * t + in % t, y = (tix / tiles_x) * th + in / t;
    if (x < w && y < h) {
      px = uint16_t(x);
      py = uint16_t(y);
      return true;
    }
  }
}

bool Pipeline::start_ray(Ray& r) {
  uint16_t px = 0, py = 0;
  if (!next_pixel(px, py)) {
    r.active = false;
    return false;
  }
  r = Ray{};
  r.active = true;
  r.px = px;
  r.py = py;
  r.op = Op::kSetup;
  ++active_;
  return true;
}

void Pipeline::schedule(uint16_t slot, uint64_t ready) {
  pending_.emplace(ready, slot);
}

bool Pipeline::release(uint64_t now) {
  while (!pending_.empty() && pending_.top().first <= now) {
    const uint16_t slot = pending_.top().second;
    pending_.pop();
    stages_[int(stage_of(rays_[slot].op))]->push(slot);
    ++queued_;
  }
  return queued_ > 0;
}

uint64_t Pipeline::next_event() const {
  return pending_.empty() ? std::numeric_limits<uint64_t>::max() : pending_.top().first;
}

uint64_t Pipeline::idle_slot_cycles(uint64_t end) const {
  uint64_t idle = 0;
  for (size_t s = 0; s < rays_.size(); ++s) {
    if (!rays_[s].active && end > slot_free_since_[s]) idle += end - slot_free_since_[s];
  }
  return idle;
}

void Pipeline::issue(uint64_t now) {
  for (StageUnit* st : built_) {
    if (st->size == 0) continue;
    const uint16_t slot = st->front();
    Ray& r = rays_[slot];
    bool issued = true;
    uint64_t data_at = now;  // a parked miss: its operation completes after its last fill
    if (st->stage == Stage::kVoxMem && cache_) {
      ++st->cnt->busy;
      data_at = cache_fetch(r, slot, now);
      if (data_at == kLeftStage) {
        // The ray leaves the queue until its fill arrives; the port was this cycle's lookup.
        st->pop();
        --queued_;
        if (st->size > 0) ++st->cnt->stall;
        continue;
      }
    } else if (st->memory) {
      BankPorts& ports = st->stage == Stage::kVoxMem ? vox_ports_ : ds_ports_;
      if (!r.need_set) {
        if (r.op == Op::kDsRead) {
          r.need = ports.word(r.sa.bank);
        } else if (r.op == Op::kGradFetch && setup_.sim.gradient_block) {
          const std::array<uint8_t, 8> words = gradient_block_words(r.addr, r.nb_addr);
          r.need = ports.words(words);
          const int most = *std::max_element(words.begin(), words.end());
          r.own_beats = std::max(0, (most + ports.ports() - 1) / ports.ports() - 1);
        } else {
          const dp::AddressOut& a = r.op == Op::kVoxFetch    ? r.addr
                                    : r.op == Op::kGradFetch ? r.nb_addr[size_t(r.grad_n)]
                                                             : r.aux_addr;
          r.need = ports.cell(a.bank_valid);
        }
        r.need_set = true;
      }
      const int granted = ports.serve(r.need);
      issued = BankPorts::complete(r.need);
      if (granted > 0 || issued) ++st->cnt->busy;
      if (!issued) {
        if (r.own_beats > 0) {
          --r.own_beats;
        } else {
          ++cnt_.bank_conflict_cycles;
        }
      }
    } else {
      ++st->cnt->busy;
    }
    if (issued) {
      st->pop();
      --queued_;
      r.need_set = false;
      r.own_beats = 0;
      ++st->cnt->ops;
      const int lat = latency_[int(st->stage)];
      execute(r, now);
      if (r.active) {
        schedule(slot, std::max(now + uint64_t(lat), data_at));
      } else if (setup_.sim.ray_wave_sync) {
        // The slot waits for the rest of its wave; the last ray out starts the next wave in
        // every slot at once, so a wave's rays cross brick layers together.
        parked_.push_back(slot);
        if (active_ == 0) start_wave(now + uint64_t(lat));
      } else if (start_ray(r)) {
        schedule(slot, now + uint64_t(lat));
      } else {
        slot_free_since_[slot] = now + uint64_t(lat);
        cnt_.pipe_done_cycle[index_] = std::max(cnt_.pipe_done_cycle[index_], now + uint64_t(lat));
      }
    }
    if (st->size > 0) ++st->cnt->stall;
  }
}

void Pipeline::start_wave(uint64_t at) {
  std::sort(parked_.begin(), parked_.end());
  for (const uint16_t slot : parked_) {
    if (start_ray(rays_[slot])) {
      schedule(slot, at);
    } else {
      slot_free_since_[slot] = at;
      cnt_.pipe_done_cycle[index_] = std::max(cnt_.pipe_done_cycle[index_], at);
    }
  }
  parked_.clear();
}

bool Pipeline::take_miss_slot(uint64_t now, uint64_t until) {
  std::erase_if(miss_slot_until_, [now](uint64_t u) { return u <= now; });
  if (miss_slot_until_.size() >= size_t(setup_.sim.cache_miss_slots)) return false;
  miss_slot_until_.push_back(until);
  return true;
}

uint64_t Pipeline::cache_fetch(Ray& r, uint16_t slot, uint64_t now) {
  if (r.filled) {
    r.filled = false;
    ++cnt_.cache_replays;
    return now;
  }
  // The cell, or with the fused gradient the 4x4x4 box around it that holds its six neighbours.
  const int grow = fused_gradient_ ? 1 : 0;
  dp::Vec3i32 lo{}, hi{};
  for (int a = 0; a < 3; ++a) {
    lo[a] = r.addr.base[a] - grow;
    hi[a] = r.addr.base[a] + 1 + grow;
  }
  const uint64_t ready = cache_->access(lo, hi, now, dram_, cnt_);
  if (setup_.sim.cache_prefetch) {
    // The same box one brick further along the ray's main axis: the rays of a tile cross brick
    // boundaries together, so without it they would all wait for DRAM at once.
    int axis = 0;
    for (int a = 1; a < 3; ++a) {
      if (std::abs(r.state.inc[a]) > std::abs(r.state.inc[axis])) axis = a;
    }
    const int shift = (r.state.inc[axis] < 0 ? -1 : 1) << setup_.sim.brick_log2;
    for (int d = 0; d < setup_.sim.cache_prefetch_bricks; ++d) {
      lo[axis] += shift;
      hi[axis] += shift;
      cache_->prefetch(lo, hi, now, dram_, cnt_);
    }
  }
  if (ready <= now) return now;
  // A miss slot takes the bricks the box lacks from the fills as they arrive (the resident ones
  // are read now), so the port is free for the next ray and this one needs no second turn.
  if (take_miss_slot(now, ready)) {
    ++cnt_.cache_miss_parks;
    return ready;
  }
  r.filled = true;
  schedule(slot, ready);
  return kLeftStage;
}

void Pipeline::next_iteration(Ray& r) {
  r.idx += setup_.regs.flags.leap == dp::LeapMode::kPaper ? (uint64_t(1) << kTFrac) : 1;
  r.op = loop_op(r);
}

Pipeline::Op Pipeline::loop_op(const Ray& r) const {
  // ray_end_early: the operation that moved the index tests it against the end itself, so the
  // position stage never spends a trip on a ray that has nothing left to sample.
  return setup_.sim.ray_end_early != 0 && r.idx > r.end ? Op::kPixel : Op::kPosition;
}

namespace {
// The words of cell `a` from `banks`, counting each read in `counter`.
std::array<uint16_t, 8> read_cell(const std::array<std::span<const uint16_t>, 8>& banks,
                                  const dp::AddressOut& a, uint64_t& counter) {
  std::array<uint16_t, 8> data{};
  for (int b = 0; b < 8; ++b) {
    if (a.bank_valid[b]) {
      data[b] = banks[b][a.bank_addr[b]];
      ++counter;
    }
  }
  return data;
}
}  // namespace

void Pipeline::execute(Ray& r, uint64_t /*now*/) {
  switch (r.op) {
    case Op::kSetup:
    case Op::kPosition:
    case Op::kSkipAddress:
    case Op::kDsRead:
    case Op::kDsAddress:
    case Op::kDsFetch:
    case Op::kDsInterp:
    case Op::kSkipDecide:
      execute_loop(r);
      break;
    case Op::kAddress:
    case Op::kVoxFetch:
    case Op::kInterp:
    case Op::kClassify:
      execute_sample(r);
      break;
    case Op::kGradAddress:
    case Op::kGradFetch:
    case Op::kGradInterp:
    case Op::kGradient:
      execute_gradient(r);
      break;
    case Op::kShadeCos:
    case Op::kSpecRead:
    case Op::kShade:
    case Op::kComposite:
      execute_shade(r);
      break;
    case Op::kPixel:
      finish_ray(r);
      break;
  }
}

// Set-up, the loop trip and the skip unit's operations (lossless and paper leaps).
void Pipeline::execute_loop(Ray& r) {
  const dp::FrameRegs& regs = setup_.regs;
  const dp::DeviceMemory& mem = setup_.mem;
  const dp::FrameFlags& f = setup_.regs.flags;
  switch (r.op) {
    case Op::kSetup: {
      r.state = u_.ray_setup(dp::ray_setup_in(regs, r.px, r.py));
      ++cnt_.unit_calls;
      if (!r.state.valid) {
        r.op = Op::kPixel;
        break;
      }
      if (f.leap == dp::LeapMode::kPaper) {
        r.idx = uint64_t(r.state.i_begin) << kTFrac;
        r.end = uint64_t(r.state.i_end) << kTFrac;
      } else {
        r.idx = r.state.i_begin;
        r.end = r.state.i_end;
      }
      r.op = loop_op(r);
      break;
    }
    case Op::kPosition: {
      if (r.idx > r.end) {
        r.op = Op::kPixel;
        break;
      }
      ++r.res.iterations;
      r.t = f.leap == dp::LeapMode::kPaper ? uint32_t(r.idx) : uint32_t(r.idx << kTFrac);
      r.pos = u_.position_at({r.state.origin, r.state.inc, r.t});
      ++cnt_.unit_calls;
      if (f.leap == dp::LeapMode::kLossless) {
        r.op = Op::kSkipAddress;
      } else if (f.leap == dp::LeapMode::kPaper) {
        r.op = Op::kDsAddress;
      } else {
        r.op = Op::kAddress;
      }
      break;
    }
    case Op::kSkipAddress:
      r.sa = u_.skip_address({r.pos, regs.dims});
      ++cnt_.unit_calls;
      r.ds_valid = r.sa.inside;
      r.ds = 0;
      r.op = r.sa.inside ? Op::kDsRead : Op::kSkipDecide;
      break;
    case Op::kDsRead:
      r.ds = mem.ds_banks[r.sa.bank][r.sa.addr];
      ++cnt_.distance_reads;
      r.op = Op::kSkipDecide;
      break;
    case Op::kDsAddress:
      r.aux_addr = u_.sample_address({r.pos, regs.dims});
      ++cnt_.unit_calls;
      r.op = Op::kDsFetch;
      break;
    case Op::kDsFetch:
      r.aux_corners =
          u_.gather_corners(r.aux_addr, read_cell(mem.ds_banks, r.aux_addr, cnt_.distance_reads));
      ++cnt_.unit_calls;
      r.op = Op::kDsInterp;
      break;
    case Op::kDsInterp:
      r.ds = uint16_t(u_.trilinear({r.aux_corners, r.aux_addr.w, 0}).value);
      ++cnt_.unit_calls;
      r.ds_valid = true;
      r.op = Op::kSkipDecide;
      break;
    case Op::kSkipDecide: {
      const bool lossless = f.leap == dp::LeapMode::kLossless;
      const dp::SkipOut so =
          u_.skip({f.leap, r.ds_valid, r.ds, lossless ? regs.margin : 0u, regs.inv_step});
      ++cnt_.unit_calls;
      if (so.advance > 0) {
        ++r.res.leaps;
        r.idx += so.advance;
        r.op = loop_op(r);
      } else {
        r.op = Op::kAddress;
      }
      break;
    }
    default:
      break;
  }
}

// A sample: its address, cell fetch (with the fused gradient's neighbours), value and class.
void Pipeline::execute_sample(Ray& r) {
  const dp::FrameRegs& regs = setup_.regs;
  const dp::DeviceMemory& mem = setup_.mem;
  const dp::FrameFlags& f = setup_.regs.flags;
  const int vf = hw::kValueFracBits;
  switch (r.op) {
    case Op::kAddress:
      ++r.res.samples;
      r.addr = u_.sample_address({r.pos, regs.dims});
      ++cnt_.unit_calls;
      if (fused_gradient_) {
        // The six neighbour addresses in the same operation (six more address units).
        for (int n = 0; n < 6; ++n) {
          const dp::Vec3i32 np = u_.neighbour_position(r.pos, n / 2, n % 2 == 0 ? +1 : -1);
          r.nb_addr[size_t(n)] = u_.sample_address({np, regs.dims});
        }
        cnt_.unit_calls += 12;
      }
      // Same cell base, same corners: the volume does not change within a frame.
      if (setup_.sim.cell_reuse && r.cell_held && r.addr.base == r.held_base) {
        ++cnt_.cell_reuses;
        r.op = Op::kInterp;
      } else {
        r.op = Op::kVoxFetch;
      }
      break;
    case Op::kVoxFetch:
      r.corners = u_.gather_corners(r.addr, read_cell(mem.voxel_banks, r.addr, cnt_.voxel_reads));
      ++cnt_.unit_calls;
      if (fused_gradient_) {
        for (size_t n = 0; n < 6; ++n) {
          uint64_t ignored = 0;
          r.nb_corners[n] =
              u_.gather_corners(r.nb_addr[n], read_cell(mem.voxel_banks, r.nb_addr[n], ignored));
        }
        const std::array<uint8_t, 8> words = gradient_block_words(r.addr, r.nb_addr);
        for (uint8_t w : words) cnt_.gradient_reads += w;
        cnt_.unit_calls += 6;
      }
      r.cell_held = true;
      r.held_base = r.addr.base;
      r.op = Op::kInterp;
      break;
    case Op::kInterp:
      r.value = u_.trilinear({r.corners, r.addr.w, vf}).value;
      ++cnt_.unit_calls;
      if (fused_gradient_) {
        // Six more interpolators: the neighbours' values, from the corners already fetched.
        for (int n = 0; n < 6; ++n) {
          const uint32_t v =
              u_.trilinear({r.nb_corners[size_t(n)], r.nb_addr[size_t(n)].w, vf}).value;
          (n % 2 == 0 ? r.grad_in.plus : r.grad_in.minus)[n / 2] = v;
        }
        cnt_.unit_calls += 6;
      }
      r.op = Op::kClassify;
      break;
    case Op::kClassify: {
      const uint16_t li = u_.lut_index(r.value);
      ++cnt_.lut_reads;
      const dp::ClassifyOut cl = u_.classify(mem.lut[li]);
      cnt_.unit_calls += 2;
      if (cl.transparent) {
        next_iteration(r);
        break;
      }
      ++r.res.shaded;
      if (!r.res.hit) {
        r.res.hit = true;
        r.res.first_hit_t = r.t;
      }
      r.colour = cl.rgba;
      if (f.shading == dp::ShadeMode::kNone) {
        r.op = Op::kComposite;
      } else if (fused_gradient_) {
        r.op = Op::kGradient;
      } else if (f.gradient == dp::GradMode::kCentral) {
        r.grad_n = 0;
        r.op = Op::kGradAddress;
      } else {
        r.op = Op::kGradient;
      }
      break;
    }
    default:
      break;
  }
}

// A shaded sample's gradient: the six neighbours of the central difference, or the cell's.
void Pipeline::execute_gradient(Ray& r) {
  const dp::FrameRegs& regs = setup_.regs;
  const dp::DeviceMemory& mem = setup_.mem;
  const dp::FrameFlags& f = setup_.regs.flags;
  const int vf = hw::kValueFracBits;
  switch (r.op) {
    // Six neighbours, each address -> fetch -> interp; with gradient_block the six addresses
    // come first, then one fetch of the 24 voxels around the cell, then the six interpolations.
    case Op::kGradAddress: {
      const int axis = r.grad_n / 2;
      const int sign = (r.grad_n % 2 == 0) ? +1 : -1;
      const dp::Vec3i32 np = u_.neighbour_position(r.pos, axis, sign);
      r.nb_addr[size_t(r.grad_n)] = u_.sample_address({np, regs.dims});
      cnt_.unit_calls += 2;
      if (!setup_.sim.gradient_block) {
        r.op = Op::kGradFetch;
      } else if (++r.grad_n == 6) {
        r.grad_n = 0;
        // The same sample cell has the same six neighbours (their weights are the sample's).
        if (setup_.sim.cell_reuse && r.block_held && r.addr.base == r.block_base) {
          ++cnt_.block_reuses;
          r.op = Op::kGradInterp;
        } else {
          r.op = Op::kGradFetch;
        }
      }
      break;
    }
    case Op::kGradFetch:
      if (setup_.sim.gradient_block) {
        for (size_t n = 0; n < 6; ++n) {
          uint64_t ignored = 0;
          r.nb_corners[n] =
              u_.gather_corners(r.nb_addr[n], read_cell(mem.voxel_banks, r.nb_addr[n], ignored));
        }
        const std::array<uint8_t, 8> words = gradient_block_words(r.addr, r.nb_addr);
        for (uint8_t w : words) cnt_.gradient_reads += w;
        cnt_.unit_calls += 6;
        r.block_held = true;
        r.block_base = r.addr.base;
      } else {
        const size_t n = size_t(r.grad_n);
        r.nb_corners[n] = u_.gather_corners(
            r.nb_addr[n], read_cell(mem.voxel_banks, r.nb_addr[n], cnt_.gradient_reads));
        ++cnt_.unit_calls;
      }
      r.op = Op::kGradInterp;
      break;
    case Op::kGradInterp: {
      const size_t n = size_t(r.grad_n);
      const uint32_t v = u_.trilinear({r.nb_corners[n], r.nb_addr[n].w, vf}).value;
      ++cnt_.unit_calls;
      const int axis = r.grad_n / 2;
      if (r.grad_n % 2 == 0) {
        r.grad_in.plus[axis] = v;
      } else {
        r.grad_in.minus[axis] = v;
      }
      ++r.grad_n;
      r.op = r.grad_n == 6               ? Op::kGradient
             : setup_.sim.gradient_block ? Op::kGradInterp
                                         : Op::kGradAddress;
      break;
    }
    case Op::kGradient:
      r.g = f.gradient == dp::GradMode::kCentral ? u_.gradient_central(r.grad_in)
                                                 : u_.gradient_cell({r.corners, r.addr.w});
      ++cnt_.unit_calls;
      r.op = Op::kShadeCos;
      break;
    default:
      break;
  }
}

// Shading and compositing.
void Pipeline::execute_shade(Ray& r) {
  const dp::FrameRegs& regs = setup_.regs;
  const dp::DeviceMemory& mem = setup_.mem;
  const dp::FrameFlags& f = setup_.regs.flags;
  switch (r.op) {
    case Op::kShadeCos:
      r.cos = u_.shade_cosine({r.g, regs.grad_scale, r.state.light});
      ++cnt_.unit_calls;
      r.spec_lo = r.spec_hi = 0;
      r.op = f.shading == dp::ShadeMode::kPhong ? Op::kSpecRead : Op::kShade;
      break;
    case Op::kSpecRead:
      r.spec_lo = mem.spec_lut[r.cos.spec_index];
      r.spec_hi = mem.spec_lut[std::min<uint32_t>(r.cos.spec_index + 1u, kSpecLast)];
      cnt_.spec_reads += 2;
      r.op = Op::kShade;
      break;
    case Op::kShade: {
      dp::ShadeIn si;
      si.mode = f.shading;
      si.rgba = r.colour;
      si.cos = r.cos.cos;
      si.spec_frac = r.cos.spec_frac;
      si.spec_lo = r.spec_lo;
      si.spec_hi = r.spec_hi;
      si.ka = regs.ka;
      si.kd = regs.kd;
      si.ks = regs.ks;
      r.colour = u_.shade(si);
      ++cnt_.unit_calls;
      r.op = Op::kComposite;
      break;
    }
    case Op::kComposite: {
      const dp::CompositeOut co = u_.composite({r.acc, r.colour, f.ert, regs.ert_threshold});
      ++cnt_.unit_calls;
      r.acc = co.acc;
      if (f.ert && co.terminate) {
        r.res.terminated = true;
        r.op = Op::kPixel;
      } else {
        next_iteration(r);
      }
      break;
    }
    default:
      break;
  }
}

// The Pixel operation: the ray's pixel, and its counts into the frame's.
void Pipeline::finish_ray(Ray& r) {
  const dp::FrameRegs& regs = setup_.regs;
  const dp::FrameFlags& f = setup_.regs.flags;
  r.res.rgba = u_.pixel_of(r.acc);
  ++cnt_.unit_calls;
  const size_t at = (size_t(r.py) * regs.img_w + r.px) * 4;
  std::copy(r.res.rgba.begin(), r.res.rgba.end(), setup_.framebuffer + at);
  ++cnt_.fb_writes;
  ++cnt_.rays;
  ++cnt_.pipe_rays[index_];
  cnt_.iterations += r.res.iterations;
  cnt_.samples += r.res.samples;
  cnt_.shaded += r.res.shaded;
  cnt_.leaps += r.res.leaps;
  if (r.res.terminated) ++cnt_.terminated;
  if (r.res.hit) {
    ++cnt_.rays_hit;
    // CNT_HIT_STEPS counts sample indices on the grid and Q.8 steps in paper mode.
    cnt_.hit_steps +=
        f.leap == dp::LeapMode::kPaper ? r.res.first_hit_t : (r.res.first_hit_t >> kTFrac);
  }
  ++rays_done_;
  --active_;
  r.active = false;
}

}  // namespace leapcast::sc
