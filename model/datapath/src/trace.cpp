#include "leapcast/dp/trace.hpp"

#include <algorithm>

#include "leapcast/dp/address.hpp"
#include "leapcast/dp/classify.hpp"
#include "leapcast/dp/composite.hpp"
#include "leapcast/dp/gradient.hpp"
#include "leapcast/dp/interpolate.hpp"
#include "leapcast/dp/shade.hpp"
#include "leapcast/dp/skip.hpp"

namespace leapcast::dp {

namespace {

constexpr int kTFrac = hw::kPaperTFracBits;
constexpr uint32_t kSpecLast = 1u << hw::kSpecLutLog2;

struct Fetched {
  AddressOut addr;
  std::array<uint16_t, 8> corners;
};

Fetched fetch(const std::array<std::span<const uint16_t>, 8>& banks, const Vec3i32& pos,
              const Vec3i32& dims, const DatapathConfig& cfg) {
  Fetched f;
  f.addr = sample_address({pos, dims}, cfg);
  std::array<uint16_t, 8> data{};
  for (int b = 0; b < 8; ++b) {
    if (f.addr.bank_valid[b]) data[b] = banks[b][f.addr.bank_addr[b]];
  }
  f.corners = gather_corners(f.addr, data);
  return f;
}

// A cell's weights and corners, read from the banks or from their linear copy.
struct Cell {
  std::array<uint16_t, 3> w;
  std::array<uint16_t, 8> corners;
};

template <bool kLinear>
[[gnu::always_inline]] inline Cell fetch_cell(const PaddedGrid* grid,
                                              const std::array<std::span<const uint16_t>, 8>& banks,
                                              const Vec3i32& pos, const Vec3i32& dims,
                                              const DatapathConfig& cfg) {
  if constexpr (kLinear) {
    const CellPos c = cell_of(pos, cfg);
    if (grid->holds_cell(c.base)) {
      const uint16_t* p = grid->at(c.base);
      const int64_t y = grid->sy, z = grid->sz;
      return {c.w, {p[0], p[1], p[y], p[y + 1], p[z], p[z + 1], p[y + z], p[y + z + 1]}};
    }
  }
  const Fetched f = fetch(banks, pos, dims, cfg);
  return {f.addr.w, f.corners};
}

// One ray, specialised on the effect set so that a disabled effect is not even a branch.
// How a ray reads the memories, and whether the widths are the defaults: with kLinearDefault
// the unit functions inline against a constant DatapathConfig, so every shift and mask is an
// immediate (the same functions, the same values).
enum class Path { kBanked, kLinear, kLinearDefault };
constexpr DatapathConfig kDefaultConfig{};

template <Path kPath, LeapMode kLeap, ShadeMode kShade, GradMode kGrad, bool kErt>
RayResult run(const FrameRegs& regs, const DatapathConfig& runtime_cfg, const DeviceMemory& mem,
              const RayState& ray) {
  constexpr bool kLinear = kPath != Path::kBanked;
  const DatapathConfig& cfg = kPath == Path::kLinearDefault ? kDefaultConfig : runtime_cfg;
  RayResult res;
  Acc acc{};
  const int vf = cfg.value_frac_bits;

  auto voxel_cell = [&](const Vec3i32& pos) {
    return fetch_cell<kLinear>(mem.voxel_grid, mem.voxel_banks, pos, regs.dims, cfg);
  };
  auto value_at = [&](const Vec3i32& pos) {
    const Cell f = voxel_cell(pos);
    return trilinear({f.corners, f.w, vf}, cfg).value;
  };

  // Returns true when the ray terminates.
  auto sample = [&](const Vec3i32& pos, uint32_t t) {
    ++res.samples;
    const Cell f = voxel_cell(pos);
    const uint32_t value = trilinear({f.corners, f.w, vf}, cfg).value;
    const ClassifyOut cl = classify(mem.lut[lut_index(value, cfg)], cfg);
    if (cl.transparent) return false;
    ++res.shaded;
    if (!res.hit) {
      res.hit = true;
      res.first_hit_t = t;
    }
    Rgba colour = cl.rgba;
    if constexpr (kShade != ShadeMode::kNone) {
      Grad3 g;
      if constexpr (kGrad == GradMode::kCentral) {
        GradCentralIn gi;
        for (int a = 0; a < 3; ++a) {
          gi.plus[a] = value_at(neighbour_position(pos, a, +1, cfg));
          gi.minus[a] = value_at(neighbour_position(pos, a, -1, cfg));
        }
        g = gradient_central(gi);
      } else {
        g = gradient_cell({f.corners, f.w}, cfg);
      }
      const ShadeCosOut sc = shade_cosine({g, regs.grad_scale, ray.light}, cfg);
      ShadeIn si;
      si.mode = kShade;
      si.rgba = colour;
      si.cos = sc.cos;
      si.spec_frac = sc.spec_frac;
      si.ka = regs.ka;
      si.kd = regs.kd;
      si.ks = regs.ks;
      if constexpr (kShade == ShadeMode::kPhong) {
        si.spec_lo = mem.spec_lut[sc.spec_index];
        si.spec_hi = mem.spec_lut[std::min<uint32_t>(sc.spec_index + 1u, kSpecLast)];
      }
      colour = shade(si, cfg);
    }
    const CompositeOut co = composite({acc, colour, kErt, regs.ert_threshold}, cfg);
    acc = co.acc;
    if constexpr (kErt) {
      if (co.terminate) {
        res.terminated = true;
        return true;
      }
    }
    return false;
  };

  if (ray.valid) {
    PositionIn pin{ray.origin, ray.inc, 0};
    if constexpr (kLeap == LeapMode::kPaper) {
      const uint64_t t_end = uint64_t(ray.i_end) << kTFrac;
      for (uint64_t t = uint64_t(ray.i_begin) << kTFrac; t <= t_end;) {
        ++res.iterations;
        pin.t = uint32_t(t);
        const Vec3i32 pos = position_at(pin, cfg);
        const Cell d = fetch_cell<kLinear>(mem.ds_grid, mem.ds_banks, pos, regs.dims, cfg);
        const uint32_t ds = trilinear({d.corners, d.w, 0}, cfg).value;
        const SkipOut so = skip({kLeap, true, uint16_t(ds), 0, regs.inv_step});
        if (so.advance > 0) {
          ++res.leaps;
          t += so.advance;
          continue;
        }
        if (sample(pos, uint32_t(t))) break;
        t += uint64_t(1) << kTFrac;
      }
    } else {
      for (uint64_t i = ray.i_begin; i <= ray.i_end;) {
        ++res.iterations;
        pin.t = uint32_t(i << kTFrac);
        const Vec3i32 pos = position_at(pin, cfg);
        if constexpr (kLeap == LeapMode::kLossless) {
          bool inside;
          uint16_t ds = 0;
          if constexpr (kLinear) {
            Vec3i32 v;
            inside = nearest_voxel(pos, regs.dims, cfg, v);
            if (inside) ds = *mem.ds_grid->at(v);
          } else {
            const SkipAddressOut sa = skip_address({pos, regs.dims}, cfg);
            inside = sa.inside;
            if (inside) ds = mem.ds_banks[sa.bank][sa.addr];
          }
          const SkipOut so = skip({kLeap, inside, ds, regs.margin, regs.inv_step});
          if (so.advance > 0) {
            ++res.leaps;
            i += so.advance;
            continue;
          }
        }
        if (sample(pos, pin.t)) break;
        ++i;
      }
    }
  }
  res.rgba = pixel_of(acc, cfg);
  return res;
}

using RunFn = RayResult (*)(const FrameRegs&, const DatapathConfig&, const DeviceMemory&,
                            const RayState&);

template <Path K, LeapMode L, ShadeMode S, GradMode G>
RunFn pick_ert(bool ert) {
  return ert ? &run<K, L, S, G, true> : &run<K, L, S, G, false>;
}
template <Path K, LeapMode L, ShadeMode S>
RunFn pick_grad(const FrameFlags& f) {
  return f.gradient == GradMode::kCell ? pick_ert<K, L, S, GradMode::kCell>(f.ert)
                                       : pick_ert<K, L, S, GradMode::kCentral>(f.ert);
}
template <Path K, LeapMode L>
RunFn pick_shade(const FrameFlags& f) {
  switch (f.shading) {
    case ShadeMode::kDiffuse:
      return pick_grad<K, L, ShadeMode::kDiffuse>(f);
    case ShadeMode::kPhong:
      return pick_grad<K, L, ShadeMode::kPhong>(f);
    case ShadeMode::kNone:
      break;
  }
  // Without shading the gradient method is irrelevant: one instantiation.
  return pick_ert<K, L, ShadeMode::kNone, GradMode::kCentral>(f.ert);
}
template <Path K>
RunFn pick_leap(const FrameFlags& f) {
  switch (f.leap) {
    case LeapMode::kLossless:
      return pick_shade<K, LeapMode::kLossless>(f);
    case LeapMode::kPaper:
      return pick_shade<K, LeapMode::kPaper>(f);
    case LeapMode::kPure:
      break;
  }
  return pick_shade<K, LeapMode::kPure>(f);
}
RunFn pick(const FrameFlags& f, const DeviceMemory& mem, const DatapathConfig& cfg) {
  const bool linear = mem.voxel_grid && (f.leap == LeapMode::kPure || mem.ds_grid);
  if (!linear) return pick_leap<Path::kBanked>(f);
  return cfg == kDefaultConfig ? pick_leap<Path::kLinearDefault>(f) : pick_leap<Path::kLinear>(f);
}

}  // namespace

RayResult trace_ray(const FrameRegs& regs, const DatapathConfig& cfg, const DeviceMemory& mem,
                    const RayState& ray) {
  return pick(regs.flags, mem, cfg)(regs, cfg, mem, ray);
}

RayResult trace_ray(const FrameRegs& regs, const DatapathConfig& cfg, const DeviceMemory& mem,
                    uint16_t px, uint16_t py) {
  return trace_ray(regs, cfg, mem, ray_setup(ray_setup_in(regs, px, py), cfg));
}

}  // namespace leapcast::dp
