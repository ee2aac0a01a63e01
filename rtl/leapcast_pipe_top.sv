// One sample through the datapath, as the ray pipeline sequences it:
//   address -> voxel banks -> trilinear -> LUT index -> LUT -> classify
//     -> (non-transparent, shading on) gradient -> cosine -> specular LUT -> shade -> composite
//     -> pixel.
// The three memories are outside: a request in cycle k is answered on the *_data_i / lut_word_i
// inputs in cycle k + <Mem>Latency (a registered-output SRAM has latency 1). The pipeline has a
// fixed latency LATENCY and takes one sample per cycle. A transparent sample ends at
// classification: the gradient, cosine, specular read, shade and composite units see no valid for
// it, and it leaves with its accumulator unchanged and terminate_o = 0. The central gradient's
// six neighbour values (plus_i, minus_i) come from earlier passes through the same address and
// trilinear units, which the ray sequencer schedules; the cell gradient uses the sample's corners.
// The frame inputs (dims_i .. ks_i) must be stable while samples are in flight.
module leapcast_pipe_top #(
  parameter int unsigned VoxLatency = 1,
  parameter int unsigned LutLatency = 1,
  parameter int unsigned SpecLatency = 1
) (
  input  logic                                              clk_i,
  input  logic                                              rst_ni,

  // Frame registers (shade_mode_i: 0 none, 1 diffuse, 2 phong).
  input  logic [2:0][leapcast_hw_pkg::DIM_BITS-1:0]         dims_i,
  input  logic [1:0]                                        shade_mode_i,
  input  logic                                              grad_mode_i,      // 0 central, 1 cell
  input  logic                                              ert_i,
  input  logic [leapcast_rtl_pkg::ACC_BITS-1:0]             ert_threshold_i,
  input  logic [2:0][leapcast_rtl_pkg::GRAD_SCALE_BITS-1:0] grad_scale_i,
  input  logic [leapcast_hw_pkg::LIGHT_COEF_BITS-1:0]       ka_i,
  input  logic [leapcast_hw_pkg::LIGHT_COEF_BITS-1:0]       kd_i,
  input  logic [leapcast_hw_pkg::LIGHT_COEF_BITS-1:0]       ks_i,

  // The sample and its ray's state.
  input  logic                                              valid_i,
  input  logic [2:0][leapcast_hw_pkg::POS_WORD_BITS-1:0]    pos_i,
  input  logic [2:0][leapcast_rtl_pkg::LIGHT_BITS-1:0]      light_i,
  input  logic [3:0][leapcast_rtl_pkg::ACC_BITS-1:0]        acc_i,
  input  logic [2:0][leapcast_rtl_pkg::VALUE_BITS-1:0]      plus_i,
  input  logic [2:0][leapcast_rtl_pkg::VALUE_BITS-1:0]      minus_i,

  // Voxel memory: 8 banks, one word each per request.
  output logic                                              vox_req_o,
  output logic [leapcast_hw_pkg::BANK_COUNT-1:0][31:0]      bank_addr_o,
  output logic [leapcast_hw_pkg::BANK_COUNT-1:0]            bank_valid_o,
  input  logic [leapcast_hw_pkg::BANK_COUNT-1:0][leapcast_rtl_pkg::CORNER_BITS-1:0] bank_data_i,

  // Classification LUT.
  output logic                                              lut_req_o,
  output logic [leapcast_hw_pkg::LUT_ENTRIES_LOG2-1:0]      lut_addr_o,
  input  logic [4*leapcast_hw_pkg::LUT_LANE_BITS-1:0]       lut_word_i,

  // Specular LUT: entries spec_index and min(spec_index + 1, 2^10).
  output logic                                              spec_req_o,
  output logic [1:0][leapcast_rtl_pkg::SPEC_INDEX_BITS-1:0] spec_addr_o,
  input  logic [1:0][leapcast_rtl_pkg::COS_BITS-1:0]        spec_data_i,

  output logic                                              valid_o,
  output logic [leapcast_rtl_pkg::VALUE_BITS-1:0]           value_o,
  output logic                                              transparent_o,
  output logic [3:0][leapcast_rtl_pkg::ACC_BITS-1:0]        acc_o,
  output logic                                              terminate_o,
  output logic [3:0][leapcast_rtl_pkg::PIXEL_BITS-1:0]      pixel_o
);
  // The package constants used below, by name: Yosys reads no package import.
  localparam int BANK_COUNT           = leapcast_hw_pkg::BANK_COUNT;
  localparam int SPEC_LUT_LOG2        = leapcast_hw_pkg::SPEC_LUT_LOG2;
  localparam int VALUE_FRAC_BITS      = leapcast_hw_pkg::VALUE_FRAC_BITS;
  localparam int WEIGHT_BITS          = leapcast_hw_pkg::WEIGHT_BITS;
  localparam int POS_INT_BITS         = leapcast_rtl_pkg::POS_INT_BITS;
  localparam int CORNER_BITS          = leapcast_rtl_pkg::CORNER_BITS;
  localparam int VALUE_BITS           = leapcast_rtl_pkg::VALUE_BITS;
  localparam int CHAN_BITS            = leapcast_rtl_pkg::CHAN_BITS;
  localparam int ACC_BITS             = leapcast_rtl_pkg::ACC_BITS;
  localparam int COS_BITS             = leapcast_rtl_pkg::COS_BITS;
  localparam int SPEC_INDEX_BITS      = leapcast_rtl_pkg::SPEC_INDEX_BITS;
  localparam int SPEC_FRAC_BITS       = leapcast_rtl_pkg::SPEC_FRAC_BITS;
  localparam int LIGHT_BITS           = leapcast_rtl_pkg::LIGHT_BITS;
  localparam int PIXEL_BITS           = leapcast_rtl_pkg::PIXEL_BITS;
  localparam int SAMPLE_ADDR_LATENCY  = leapcast_rtl_pkg::SAMPLE_ADDR_LATENCY;
  localparam int TRILINEAR_LATENCY    = leapcast_rtl_pkg::TRILINEAR_LATENCY;
  localparam int GRADIENT_LATENCY     = leapcast_rtl_pkg::GRADIENT_LATENCY;
  localparam int LUT_INDEX_LATENCY    = leapcast_rtl_pkg::LUT_INDEX_LATENCY;
  localparam int CLASSIFY_LATENCY     = leapcast_rtl_pkg::CLASSIFY_LATENCY;
  localparam int SHADE_COSINE_LATENCY = leapcast_rtl_pkg::SHADE_COSINE_LATENCY;
  localparam int SHADE_LATENCY        = leapcast_rtl_pkg::SHADE_LATENCY;
  localparam int COMPOSITE_LATENCY    = leapcast_rtl_pkg::COMPOSITE_LATENCY;
  localparam int PIXEL_LATENCY        = leapcast_rtl_pkg::PIXEL_LATENCY;

  localparam int TO_LUT = TRILINEAR_LATENCY + LUT_INDEX_LATENCY;
  localparam int TO_CLASS = TO_LUT + LutLatency + CLASSIFY_LATENCY;   // voxel data -> classified
  localparam int TO_SHADE = GRADIENT_LATENCY + SHADE_COSINE_LATENCY + SpecLatency;
  localparam int LATENCY /*verilator public*/ =
      SAMPLE_ADDR_LATENCY + VoxLatency + TO_CLASS + TO_SHADE + SHADE_LATENCY +
      COMPOSITE_LATENCY + PIXEL_LATENCY;

  localparam int CTX_BITS = 3 * LIGHT_BITS + 4 * ACC_BITS + 6 * VALUE_BITS;
  localparam int CELL_BITS = 8 * CORNER_BITS + 3 * WEIGHT_BITS;
  localparam logic [1:0] SHADE_NONE = 2'd0;
  localparam logic [1:0] SHADE_PHONG = 2'd2;
  localparam int SPEC_LAST = 1 << SPEC_LUT_LOG2;

  // ---------------------------------------------------------------------------------------------
  // Address and voxel fetch.
  // ---------------------------------------------------------------------------------------------
  logic [2:0][POS_INT_BITS-1:0] addr_base;
  logic [2:0][WEIGHT_BITS-1:0]  addr_w;
  logic [2:0]                   addr_parity;
  leapcast_sample_addr u_sample_addr (
    .clk_i,
    .rst_ni,
    .valid_i,
    .pos_i,
    .dims_i,
    .valid_o     (vox_req_o),
    .base_o      (addr_base),
    .w_o         (addr_w),
    .parity_o    (addr_parity),
    .bank_addr_o,
    .bank_valid_o
  );
  // The cell's integer position is for the address only.
  logic unused_base;
  assign unused_base = ^addr_base;

  logic                         rsp_valid;
  logic [2:0][WEIGHT_BITS-1:0]  rsp_w;
  logic [2:0]                   rsp_parity;
  logic [BANK_COUNT-1:0]        rsp_bank_valid;
  leapcast_delay #(.Width(3 * WEIGHT_BITS + 3 + BANK_COUNT), .Depth(VoxLatency)) u_vox_wait (
    .clk_i,
    .rst_ni,
    .valid_i(vox_req_o),
    .data_i ({addr_w, addr_parity, bank_valid_o}),
    .valid_o(rsp_valid),
    .data_o ({rsp_w, rsp_parity, rsp_bank_valid})
  );

  // Bank b holds corner b ^ parity; a bank outside the volume reads 0.
  logic [7:0][CORNER_BITS-1:0] corners;
  always_comb begin
    for (int c = 0; c < 8; c++) begin
      corners[c] = rsp_bank_valid[c ^ 32'(rsp_parity)] ? bank_data_i[c ^ 32'(rsp_parity)] : '0;
    end
  end

  // ---------------------------------------------------------------------------------------------
  // Interpolation and classification.
  // ---------------------------------------------------------------------------------------------
  logic                  tri_valid;
  logic [VALUE_BITS-1:0] tri_value;
  leapcast_trilinear u_trilinear (
    .clk_i,
    .rst_ni,
    .valid_i        (rsp_valid),
    .corners_i      (corners),
    .w_i            (rsp_w),
    .out_frac_bits_i(5'(VALUE_FRAC_BITS)),
    .valid_o        (tri_valid),
    .value_o        (tri_value)
  );

  logic                  lut_valid;
  logic                  cls_valid;
  logic [3:0][CHAN_BITS-1:0] cls_rgba;
  logic                  cls_transparent;
  leapcast_classifier u_classifier (
    .clk_i,
    .rst_ni,
    .idx_valid_i  (tri_valid),
    .value_i      (tri_value),
    .idx_valid_o  (lut_req_o),
    .lut_index_o  (lut_addr_o),
    .valid_i      (lut_valid),
    .lut_word_i,
    .valid_o      (cls_valid),
    .rgba_o       (cls_rgba),
    .transparent_o(cls_transparent)
  );

  logic unused_lut_wait;
  leapcast_delay #(.Width(1), .Depth(LutLatency)) u_lut_wait (
    .clk_i,
    .rst_ni,
    .valid_i(lut_req_o),
    .data_i (1'b0),
    .valid_o(lut_valid),
    .data_o (unused_lut_wait)
  );

  // The sample's context, its cell and its value, all aligned to the classification result.
  logic [2:0][LIGHT_BITS-1:0]  p_light;
  logic [3:0][ACC_BITS-1:0]    p_acc;
  logic [2:0][VALUE_BITS-1:0]  p_plus, p_minus;
  logic                        p_ctx_valid;
  leapcast_delay #(
    .Width(CTX_BITS),
    .Depth(SAMPLE_ADDR_LATENCY + VoxLatency + TO_CLASS)
  ) u_ctx_wait (
    .clk_i,
    .rst_ni,
    .valid_i,
    .data_i ({light_i, acc_i, plus_i, minus_i}),
    .valid_o(p_ctx_valid),
    .data_o ({p_light, p_acc, p_plus, p_minus})
  );

  logic [7:0][CORNER_BITS-1:0] p_corners;
  logic [2:0][WEIGHT_BITS-1:0] p_w;
  logic                        p_cell_valid;
  leapcast_delay #(.Width(CELL_BITS), .Depth(TO_CLASS)) u_cell_wait (
    .clk_i,
    .rst_ni,
    .valid_i(rsp_valid),
    .data_i ({corners, rsp_w}),
    .valid_o(p_cell_valid),
    .data_o ({p_corners, p_w})
  );

  logic [VALUE_BITS-1:0] p_value;
  logic                  p_value_valid;
  leapcast_delay #(.Width(VALUE_BITS), .Depth(TO_CLASS - TRILINEAR_LATENCY)) u_value_wait (
    .clk_i,
    .rst_ni,
    .valid_i(tri_valid),
    .data_i (tri_value),
    .valid_o(p_value_valid),
    .data_o (p_value)
  );

  // ---------------------------------------------------------------------------------------------
  // Gradient, cosine and specular read: only non-transparent samples with shading on.
  // ---------------------------------------------------------------------------------------------
  logic p_opaque;
  assign p_opaque = cls_valid && !cls_transparent;

  logic            grad_valid;
  logic [2:0][31:0] grad_g;
  leapcast_gradient u_gradient (
    .clk_i,
    .rst_ni,
    .valid_i  (p_opaque && shade_mode_i != SHADE_NONE),
    .mode_i   (grad_mode_i),
    .plus_i   (p_plus),
    .minus_i  (p_minus),
    .corners_i(p_corners),
    .w_i      (p_w),
    .valid_o  (grad_valid),
    .g_o      (grad_g)
  );

  logic [2:0][LIGHT_BITS-1:0] g_light;
  logic                       unused_g_light_valid;
  leapcast_delay #(.Width(3 * LIGHT_BITS), .Depth(GRADIENT_LATENCY)) u_light_wait (
    .clk_i,
    .rst_ni,
    .valid_i(cls_valid),
    .data_i (p_light),
    .valid_o(unused_g_light_valid),
    .data_o (g_light)
  );

  logic                        cos_valid;
  logic [COS_BITS-1:0]         cos;
  logic [SPEC_INDEX_BITS-1:0]  spec_index;
  logic [SPEC_FRAC_BITS-1:0]   spec_frac;
  logic                        shade_valid;
  logic [3:0][CHAN_BITS-1:0]   shade_rgba;
  logic [3:0][CHAN_BITS-1:0]   s_rgba;
  logic [COS_BITS-1:0]         s_cos;
  logic [SPEC_FRAC_BITS-1:0]   s_spec_frac;
  logic                        s_opaque;
  logic                        s_valid;  // the sample context at the shader (u_shade_wait below)
  leapcast_shader u_shader (
    .clk_i,
    .rst_ni,
    .cos_valid_i (grad_valid),
    .g_i         (grad_g),
    .grad_scale_i,
    .light_i     (g_light),
    .cos_valid_o (cos_valid),
    .cos_o       (cos),
    .spec_index_o(spec_index),
    .spec_frac_o (spec_frac),
    .valid_i     (s_valid && s_opaque),
    .mode_i      (shade_mode_i),
    .rgba_i      (s_rgba),
    .cos_i       (s_cos),
    .spec_lo_i   (spec_data_i[0]),
    .spec_hi_i   (spec_data_i[1]),
    .spec_frac_i (s_spec_frac),
    .ka_i,
    .kd_i,
    .ks_i,
    .valid_o     (shade_valid),
    .rgba_o      (shade_rgba)
  );

  assign spec_req_o = cos_valid && shade_mode_i == SHADE_PHONG;
  assign spec_addr_o[0] = spec_index;
  assign spec_addr_o[1] = spec_index == SPEC_INDEX_BITS'(SPEC_LAST) ? spec_index
                                                                    : spec_index + 1'b1;

  logic unused_spec_wait_valid;
  leapcast_delay #(.Width(COS_BITS + SPEC_FRAC_BITS), .Depth(SpecLatency)) u_spec_wait (
    .clk_i,
    .rst_ni,
    .valid_i(cos_valid),
    .data_i ({cos, spec_frac}),
    .valid_o(unused_spec_wait_valid),
    .data_o ({s_cos, s_spec_frac})
  );

  // Everything the shade and composite stages need, from classification to the shade input.
  logic [3:0][ACC_BITS-1:0]  s_acc;
  logic [VALUE_BITS-1:0]     s_value;
  logic                      s_transparent;
  leapcast_delay #(.Width(1 + 1 + 4 * CHAN_BITS + 4 * ACC_BITS + VALUE_BITS),
                   .Depth(TO_SHADE)) u_shade_wait (
    .clk_i,
    .rst_ni,
    .valid_i(cls_valid),
    .data_i ({p_opaque, cls_transparent, cls_rgba, p_acc, p_value}),
    .valid_o(s_valid),
    .data_o ({s_opaque, s_transparent, s_rgba, s_acc, s_value})
  );

  // ---------------------------------------------------------------------------------------------
  // Composite, then the pixel of the updated (or, when transparent, unchanged) accumulator.
  // ---------------------------------------------------------------------------------------------
  logic                      comp_valid;
  logic [3:0][ACC_BITS-1:0]  comp_acc;
  logic                      comp_terminate;
  logic [3:0][ACC_BITS-1:0]  c_acc;
  logic [VALUE_BITS-1:0]     c_value;
  logic                      c_transparent;
  logic                      c_opaque;
  logic                      c_valid;
  logic [3:0][ACC_BITS-1:0]  c_acc_sel;
  logic                      c_terminate;

  leapcast_delay #(.Width(2 + 4 * ACC_BITS + VALUE_BITS),
                   .Depth(SHADE_LATENCY + COMPOSITE_LATENCY)) u_comp_wait (
    .clk_i,
    .rst_ni,
    .valid_i(s_valid),
    .data_i ({s_opaque, s_transparent, s_acc, s_value}),
    .valid_o(c_valid),
    .data_o ({c_opaque, c_transparent, c_acc, c_value})
  );

  logic [3:0][ACC_BITS-1:0] comp_in_acc;
  logic                     comp_in_valid;
  leapcast_delay #(.Width(4 * ACC_BITS), .Depth(SHADE_LATENCY)) u_acc_wait (
    .clk_i,
    .rst_ni,
    .valid_i(s_valid),
    .data_i (s_acc),
    .valid_o(comp_in_valid),
    .data_o (comp_in_acc)
  );

  logic                     pix_valid;
  logic [3:0][PIXEL_BITS-1:0] pixel;
  leapcast_compositor u_compositor (
    .clk_i,
    .rst_ni,
    .valid_i        (shade_valid),
    .acc_i          (comp_in_acc),
    .sample_i       (shade_rgba),
    .ert_i,
    .ert_threshold_i,
    .valid_o        (comp_valid),
    .acc_o          (comp_acc),
    .terminate_o    (comp_terminate),
    .pix_valid_i    (c_valid),
    .pix_acc_i      (c_acc_sel),
    .pix_valid_o    (pix_valid),
    .pixel_o        (pixel)
  );

  assign c_acc_sel   = c_opaque ? comp_acc : c_acc;
  assign c_terminate = c_opaque && comp_terminate;

  leapcast_delay #(.Width(4 * ACC_BITS + 2 + VALUE_BITS), .Depth(PIXEL_LATENCY)) u_out_wait (
    .clk_i,
    .rst_ni,
    .valid_i(c_valid),
    .data_i ({c_acc_sel, c_terminate, c_transparent, c_value}),
    .valid_o(valid_o),
    .data_o ({acc_o, terminate_o, transparent_o, value_o})
  );
  assign pixel_o = pixel;

  // Every aligned side channel carries the same transactions; they are checked, not used.
  logic unused_valids;
  assign unused_valids = ^{p_ctx_valid, p_cell_valid, p_value_valid, pix_valid, comp_in_valid,
                           unused_g_light_valid, unused_spec_wait_valid};

`ifndef SYNTHESIS
`include "leapcast_assert.svh"
  // The side channels must line up with the units' valid outputs, or context would be mixed up.
  `ASSERT(ContextInStepWithClassify,
          cls_valid == p_ctx_valid && cls_valid == p_cell_valid && cls_valid == p_value_valid)
  `ASSERT(ShadeInStepWithAccumulator, shade_valid |-> comp_in_valid)
  `ASSERT(CompositeInStepWithSample, comp_valid == (c_valid && c_opaque))
  `ASSERT(PixelInStepWithOutput, pix_valid == valid_o)
  leapcast_latency_check #(.Latency(LATENCY)) u_latency_check (
    .clk_i, .rst_ni, .valid_i, .valid_o
  );
  // The memories are registered: each read takes at least one cycle.
  `ASSERT_INIT(MemoryLatenciesAtLeastOne, VoxLatency >= 1 && LutLatency >= 1 && SpecLatency >= 1)
`endif
endmodule
