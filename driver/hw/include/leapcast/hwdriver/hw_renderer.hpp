// The hardware backends `systemc` and `rtl`: a driver that programs the accelerator through the
// Device contract exactly as it would program a board, on the SystemC model whose datapath
// stages call the C++ units (`systemc`) or the Verilated SystemVerilog units (`rtl`).
#pragma once

#include <array>
#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "leapcast/hwdriver/sc_device.hpp"
#include "leapcast/params.hpp"
#include "leapcast/program/device_images.hpp"
#include "leapcast/program/frame_program.hpp"
#include "leapcast/renderer.hpp"
#include "leapcast/sc/sim_config.hpp"

namespace leapcast::hwdriver {

// The parameters of both hardware backends (docs/params.md lists them), and the SimConfig read
// from them; errors name `backend`. trace_path receives "trace" when given.
std::vector<ParamSpec> hw_params();
sc::SimConfig sim_config_from(const std::string& backend, const RendererOptions& options,
                              std::string* trace_path);

class HwRenderer final : public Renderer {
 public:
  HwRenderer(sc::UnitImpl impl, const RendererOptions& options);

  std::string name() const override;
  bool supports(Capability c) const override {
    return c == Capability::kFixedPoint || c == Capability::kDeviceModel;
  }
  void set_volume(std::shared_ptr<const Volume> volume) override;
  void set_distance_field(std::shared_ptr<const DistanceField> field) override;
  void set_transfer_function(const TransferFunction& tf) override;
  void set_lighting(const Lighting& lighting) override;
  void set_effects(const Effects& effects) override;
  Frame render(const Camera& camera, int width, int height) override;

 private:
  struct Layout {
    uint64_t vox = 0, ds = 0, stride = 0, lut = 0, spec = 0, fb = 0;
  };
  // DMAs an image into a region unless the device already holds this version of it.
  void upload(const std::string& region, uint64_t version, uint64_t addr, const void* data,
              size_t bytes);
  // The device memory map of a frame; throws InputError if it does not fit 32 bits.
  Layout layout(int width, int height) const;
  // The frame's images into the device (those it does not hold yet); returns the bytes sent.
  uint64_t upload_images(const Layout& m, bool leap, bool phong);
  // The configuration counters (every knob's value), the frame's time and its price (model/cost)
  // from the counters already in `st`.
  void describe_frame(FrameStats& st, double cycles, uint64_t dma_in) const;
  // rtl_top=frame: the frame on the Verilated frame top, from the same images and registers.
  Frame render_frame_top(const program::FrameProgram& fp, const LeapPlan& plan, int width,
                         int height, std::chrono::steady_clock::time_point t0);

  sc::UnitImpl impl_;
  sc::SimConfig sim_cfg_;
  ScDevice device_;
  uint64_t id_;
  dp::DatapathConfig cfg_;

  program::DeviceImages images_;
  bool frame_top_ = false;
  std::string frame_trace_;
};

}  // namespace leapcast::hwdriver
