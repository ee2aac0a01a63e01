#include "synthetic_scene.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "frame_fixture.hpp"
#include "leapcast/hw/config.hpp"

namespace leapcast::sc::test {

namespace r = hw::reg;

SyntheticScene::SyntheticScene(int wall_z) {
  const int n = dims[0] * dims[1] * dims[2];
  std::vector<uint16_t> v(static_cast<size_t>(n));
  auto idx = [&](int x, int y, int z) { return (z * dims[1] + y) * dims[0] + x; };
  for (int z = 0; z < dims[2]; ++z)
    for (int y = 0; y < dims[1]; ++y)
      for (int x = 0; x < dims[0]; ++x) {
        const bool floor = y == 0 && (x + z) % 3 != 0;
        v[size_t(idx(x, y, z))] = (z >= wall_z || x == 11 || floor) ? 1500 : 0;
      }
  const std::vector<uint16_t> d = dp::test::brute_force_ds(v, dims);
  vox = dp::split_banks(v, dims);
  ds = dp::split_banks(d, dims);
  lut.resize(4096);
  for (int i = 0; i < 4096; ++i) {
    const uint32_t a = i < 1000 ? 0 : uint32_t(std::min(4095, (i - 1000) / 2));
    lut[size_t(i)] = dp::pack_lut_word(230, 150, 120, a);
  }
  spec = dp::make_spec_lut(24.0);
}

dp::DeviceMemory SyntheticScene::memory() const {
  dp::DeviceMemory m;
  for (int b = 0; b < 8; ++b) {
    m.voxel_banks[b] = vox[b];
    m.ds_banks[b] = ds[b];
  }
  m.lut = lut;
  m.spec_lut = spec;
  return m;
}

dp::FrameRegs synthetic_frame(const SyntheticScene& s, std::array<double, 3> eye, int w, int h,
                              double step, dp::FrameFlags flags) {
  dp::FrameRegs g;
  g.flags = flags;
  g.img_w = uint16_t(w);
  g.img_h = uint16_t(h);
  g.dims = s.dims;
  const double scale = 0.5 * double(1 << 30);
  const double half_pixel = 0.5 / h;  // tan(fov/2) = 0.5
  const std::array<double, 3> fwd{0.05, 0.1, 1.0};
  for (int a = 0; a < 3; ++a) {
    g.eye[a] = int32_t(std::lround(eye[a] * 65536));
    g.dir_base[a] = int32_t(std::lround(fwd[a] * scale));
  }
  g.dir_du = {int32_t(std::lround(half_pixel * scale)), 0, 0};
  g.dir_dv = {0, int32_t(std::lround(half_pixel * scale)), 0};
  dp::test::set_step_registers(g, step);
  return g;
}

MemoryMap load_scene(SimTop& sim, const SyntheticScene& s) {
  MemoryMap m;
  m.stride = (uint64_t(dp::bank_words(s.dims)) * 2 + 63) / 64 * 64;
  m.vox = 0;
  m.ds = 8 * m.stride;
  m.lut = 16 * m.stride;
  m.spec = m.lut + 4096 * 8;
  m.fb = m.spec + 4096 * 4;
  for (int b = 0; b < 8; ++b) {
    sim.mem_write(m.vox + uint64_t(b) * m.stride, s.vox[b].data(), s.vox[b].size() * 2);
    sim.mem_write(m.ds + uint64_t(b) * m.stride, s.ds[b].data(), s.ds[b].size() * 2);
  }
  sim.mem_write(m.lut, s.lut.data(), s.lut.size() * 8);
  sim.mem_write(m.spec, s.spec.data(), s.spec.size() * 4);
  return m;
}

FrameOut run_frame(SimTop& sim, const MemoryMap& m, const dp::FrameRegs& regs) {
  for (const auto& [off, val] : dp::frame_register_writes(regs)) sim.write_reg(off, val);
  sim.write_reg(r::VOX_BASE, uint32_t(m.vox));
  sim.write_reg(r::DS_BASE, uint32_t(m.ds));
  sim.write_reg(r::BANK_STRIDE, uint32_t(m.stride));
  sim.write_reg(r::LUT_BASE, uint32_t(m.lut));
  sim.write_reg(r::SPEC_BASE, uint32_t(m.spec));
  sim.write_reg(r::FB_BASE, uint32_t(m.fb));
  sim.write_reg(r::IRQ_STATUS, r::IRQ_STATUS_FRAME_DONE_MASK);
  sim.write_reg(r::CTRL, r::CTRL_IRQ_EN_MASK | r::CTRL_START_MASK);
  if (!sim.run_until_irq(1.0)) throw std::runtime_error("no interrupt within 1 s of device time");
  FrameOut out;
  out.status = sim.read_reg(r::STATUS);
  out.counters = sim.device().last_counters();
  out.rgba.resize(size_t(regs.img_w) * regs.img_h * 4);
  if (!(out.status & r::STATUS_ERROR_MASK)) sim.mem_read(m.fb, out.rgba.data(), out.rgba.size());
  sim.write_reg(r::IRQ_STATUS, r::IRQ_STATUS_FRAME_DONE_MASK);
  return out;
}

Reference reference_frame(const SyntheticScene& s, const dp::FrameRegs& regs) {
  Reference ref;
  const dp::DeviceMemory mem = s.memory();
  const dp::DatapathConfig cfg;
  for (int y = 0; y < regs.img_h; ++y)
    for (int x = 0; x < regs.img_w; ++x) {
      const dp::RayResult rr = dp::trace_ray(regs, cfg, mem, uint16_t(x), uint16_t(y));
      ref.rgba.insert(ref.rgba.end(), rr.rgba.begin(), rr.rgba.end());
      ref.iterations += rr.iterations;
      ref.samples += rr.samples;
      ref.shaded += rr.shaded;
      ref.leaps += rr.leaps;
      ref.terminated += rr.terminated;
      ref.hit += rr.hit;
    }
  return ref;
}

}  // namespace leapcast::sc::test
