// Compositing unit (model/datapath composite.hpp): front to back with early ray termination.
// Two channels, one per datapath function:
//   composite (composite): t = round((2^AF - A) * alpha / 2^AF); A += t; C += round(t * colour
//             / 2^AF); terminate_o = ert_i && A >= ert_threshold_i; LATENCY.
//   pixel     (pixel_of):  round(255 * x / 2^AF) per channel, at most 255; PIXEL_LAT.
// Input domain: the accumulator invariants r, g, b <= a <= 2^AF, under which every result
// channel stays within ACC_BITS (checked by an assertion). One transaction per cycle each.
module leapcast_compositor (
  input  logic                                         clk_i,
  input  logic                                         rst_ni,

  input  logic                                         valid_i,
  input  logic [3:0][leapcast_rtl_pkg::ACC_BITS-1:0]   acc_i,
  input  logic [3:0][leapcast_rtl_pkg::CHAN_BITS-1:0]  sample_i,
  input  logic                                         ert_i,
  input  logic [leapcast_rtl_pkg::ACC_BITS-1:0]        ert_threshold_i,
  output logic                                         valid_o,
  output logic [3:0][leapcast_rtl_pkg::ACC_BITS-1:0]   acc_o,
  output logic                                         terminate_o,

  input  logic                                         pix_valid_i,
  input  logic [3:0][leapcast_rtl_pkg::ACC_BITS-1:0]   pix_acc_i,
  output logic                                         pix_valid_o,
  output logic [3:0][leapcast_rtl_pkg::PIXEL_BITS-1:0] pixel_o
);
  // The package constants used below, by name: Yosys reads no package import.
  localparam int ACC_FRAC_BITS     = leapcast_hw_pkg::ACC_FRAC_BITS;
  localparam int CHAN_BITS         = leapcast_rtl_pkg::CHAN_BITS;
  localparam int ACC_BITS          = leapcast_rtl_pkg::ACC_BITS;
  localparam int PIXEL_BITS        = leapcast_rtl_pkg::PIXEL_BITS;
  localparam int COMPOSITE_LATENCY = leapcast_rtl_pkg::COMPOSITE_LATENCY;
  localparam int PIXEL_LATENCY     = leapcast_rtl_pkg::PIXEL_LATENCY;

  localparam int LATENCY /*verilator public*/ = COMPOSITE_LATENCY;
  localparam int PIXEL_LAT /*verilator public*/ = PIXEL_LATENCY;

  localparam int AF = ACC_FRAC_BITS;
  localparam int T_PROD_BITS = ACC_BITS + CHAN_BITS;
  localparam logic [ACC_BITS-1:0] ONE = ACC_BITS'(1) << AF;

  // Stage 1: the transmitted fraction t of this sample's opacity.
  logic                          s1_valid_q;
  logic [ACC_BITS-1:0]           s1_t_d, s1_t_q;
  logic [3:0][ACC_BITS-1:0]      s1_acc_q;
  logic [2:0][CHAN_BITS-1:0]     s1_colour_q;
  logic                          s1_ert_q;
  logic [ACC_BITS-1:0]           s1_thr_q;
  logic [T_PROD_BITS-1:0]        t_rounded;
  logic [ACC_BITS-1:0]           remaining;
  always_comb begin
    remaining = ONE - acc_i[3];
    t_rounded = ((T_PROD_BITS'(remaining) * T_PROD_BITS'(sample_i[3])) +
                 T_PROD_BITS'(1 << (AF - 1))) >> AF;
    s1_t_d = ACC_BITS'(t_rounded);
  end
  // (2^AF - A) * alpha < 2^(AF + CHAN_BITS), so t < 2^CHAN_BITS: the top bits are always zero.
  logic unused_t;
  assign unused_t = ^t_rounded[T_PROD_BITS-1:ACC_BITS];

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) s1_valid_q <= 1'b0;
    else         s1_valid_q <= valid_i;
  end
  always_ff @(posedge clk_i) begin
    if (valid_i) begin
      s1_t_q      <= s1_t_d;
      s1_acc_q    <= acc_i;
      s1_colour_q <= sample_i[2:0];
      s1_ert_q    <= ert_i;
      s1_thr_q    <= ert_threshold_i;
    end
  end

  // Stage 2: accumulate; the comparison uses the updated opacity.
  logic [3:0][ACC_BITS-1:0] s2_acc_d;
  logic [2:0][T_PROD_BITS-1:0] c_rounded;
  always_comb begin
    s2_acc_d[3] = s1_acc_q[3] + s1_t_q;
    for (int ch = 0; ch < 3; ch++) begin
      c_rounded[ch] = ((T_PROD_BITS'(s1_t_q) * T_PROD_BITS'(s1_colour_q[ch])) +
                       T_PROD_BITS'(1 << (AF - 1))) >> AF;
      s2_acc_d[ch] = s1_acc_q[ch] + ACC_BITS'(c_rounded[ch]);
    end
  end
  logic unused_c;
  assign unused_c = ^{c_rounded[0][T_PROD_BITS-1:ACC_BITS], c_rounded[1][T_PROD_BITS-1:ACC_BITS],
                      c_rounded[2][T_PROD_BITS-1:ACC_BITS]};

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) valid_o <= 1'b0;
    else         valid_o <= s1_valid_q;
  end
  always_ff @(posedge clk_i) begin
    if (s1_valid_q) begin
      acc_o       <= s2_acc_d;
      terminate_o <= s1_ert_q && s2_acc_d[3] >= s1_thr_q;
    end
  end

  // Pixel channel.
  localparam int PIX_PROD_BITS = ACC_BITS + PIXEL_BITS;
  logic [3:0][PIXEL_BITS-1:0] pixel_d;
  always_comb begin
    for (int ch = 0; ch < 4; ch++) begin
      logic [PIX_PROD_BITS-1:0] p;
      p = ((PIX_PROD_BITS'(pix_acc_i[ch]) * PIX_PROD_BITS'(255)) +
           PIX_PROD_BITS'(1 << (AF - 1))) >> AF;
      pixel_d[ch] = p > PIX_PROD_BITS'(255) ? 8'd255 : PIXEL_BITS'(p);
    end
  end

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) pix_valid_o <= 1'b0;
    else         pix_valid_o <= pix_valid_i;
  end
  always_ff @(posedge clk_i) begin
    if (pix_valid_i) pixel_o <= pixel_d;
  end

`ifndef SYNTHESIS
`include "leapcast_assert.svh"
  // The accumulator invariant r, g, b <= a <= 2^AF, under which every result fits ACC_BITS.
  for (genvar ch = 0; ch < 3; ch++) begin : g_invariant
    `ASSERT(ChannelAtMostAlpha, valid_i |-> acc_i[ch] <= acc_i[3] && acc_i[3] <= ONE)
  end
  leapcast_latency_check #(.Latency(LATENCY)) u_latency_check (
    .clk_i, .rst_ni, .valid_i, .valid_o
  );
  leapcast_latency_check #(.Latency(PIXEL_LAT)) u_pix_latency_check (
    .clk_i, .rst_ni, .valid_i(pix_valid_i), .valid_o(pix_valid_o)
  );
`endif
endmodule
