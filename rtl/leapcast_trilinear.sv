// Trilinear interpolation (model/datapath interpolate.hpp): lerp in x, then y, then z, each
// exact (a*(2^W - w) + b*w), so the 16+3W-bit product-sum loses nothing; then one rounding to
// out_frac_bits_i fraction bits, halves up. The same unit serves voxel values (VF fraction bits)
// and distance words (0), hence the run-time out_frac_bits_i in [0, 3W].
// Latency LATENCY, one transaction per cycle.
module leapcast_trilinear (
  input  logic                                          clk_i,
  input  logic                                          rst_ni,

  input  logic                                          valid_i,
  input  logic [7:0][leapcast_rtl_pkg::CORNER_BITS-1:0] corners_i,        // c = dx | dy<<1 | dz<<2
  input  logic [2:0][leapcast_hw_pkg::WEIGHT_BITS-1:0]  w_i,  // weights toward the +1 corner
  input  logic [4:0]                                    out_frac_bits_i,

  output logic                                          valid_o,
  output logic [leapcast_rtl_pkg::VALUE_BITS-1:0]       value_o
);
  // The package constants used below, by name: Yosys reads no package import.
  localparam int WEIGHT_BITS       = leapcast_hw_pkg::WEIGHT_BITS;
  localparam int CORNER_BITS       = leapcast_rtl_pkg::CORNER_BITS;
  localparam int VALUE_BITS        = leapcast_rtl_pkg::VALUE_BITS;
  localparam int TRILINEAR_LATENCY = leapcast_rtl_pkg::TRILINEAR_LATENCY;

  localparam int LATENCY /*verilator public*/ = TRILINEAR_LATENCY;

  localparam int W = WEIGHT_BITS;
  localparam int X_BITS = CORNER_BITS + W;
  localparam int Y_BITS = CORNER_BITS + 2 * W;
  localparam int Z_BITS = CORNER_BITS + 3 * W;

  // a * (2^W - w) + b * w: exact, and never above max(a, b) * 2^W.
  function automatic logic [Y_BITS+W-1:0] lerp(input logic [Y_BITS-1:0] a,
                                               input logic [Y_BITS-1:0] b,
                                               input logic [W-1:0] w);
    logic [W:0] w_lo;
    w_lo = (W + 1)'(1 << W) - (W + 1)'(w);
    // Assigned to the function name: Yosys 0.55 rejects a `return` statement here.
    lerp = (Y_BITS + W)'(a) * (Y_BITS + W)'(w_lo) + (Y_BITS + W)'(b) * (Y_BITS + W)'(w);
  endfunction

  // Stage 1: four lerps along x.
  logic                    s1_valid_q;
  logic [3:0][X_BITS-1:0]  s1_x_d, s1_x_q;
  logic [W-1:0]            s1_wy_q, s1_wz_q;
  logic [4:0]              s1_of_q;
  always_comb begin
    for (int j = 0; j < 4; j++) begin
      s1_x_d[j] = X_BITS'(lerp(Y_BITS'(corners_i[2*j]), Y_BITS'(corners_i[2*j+1]), w_i[0]));
    end
  end
  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) s1_valid_q <= 1'b0;
    else         s1_valid_q <= valid_i;
  end
  always_ff @(posedge clk_i) begin
    if (valid_i) begin
      s1_x_q  <= s1_x_d;
      s1_wy_q <= w_i[1];
      s1_wz_q <= w_i[2];
      s1_of_q <= out_frac_bits_i;
    end
  end

  // Stage 2: two lerps along y (x00/x10 -> y0, x01/x11 -> y1).
  logic                    s2_valid_q;
  logic [1:0][Y_BITS-1:0]  s2_y_d, s2_y_q;
  logic [W-1:0]            s2_wz_q;
  logic [4:0]              s2_of_q;
  always_comb begin
    for (int j = 0; j < 2; j++) begin
      s2_y_d[j] = Y_BITS'(lerp(Y_BITS'(s1_x_q[2*j]), Y_BITS'(s1_x_q[2*j+1]), s1_wy_q));
    end
  end
  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) s2_valid_q <= 1'b0;
    else         s2_valid_q <= s1_valid_q;
  end
  always_ff @(posedge clk_i) begin
    if (s1_valid_q) begin
      s2_y_q  <= s2_y_d;
      s2_wz_q <= s1_wz_q;
      s2_of_q <= s1_of_q;
    end
  end

  // Stage 3: the lerp along z and the rounding shift; the result keeps its low 32 bits.
  logic [Z_BITS-1:0] s3_exact;
  logic [Z_BITS:0]   s3_rounded;
  logic [5:0]        s3_drop;
  always_comb begin
    s3_exact = lerp(s2_y_q[0], s2_y_q[1], s2_wz_q);
    s3_drop = 6'(3 * W) - 6'(s2_of_q);
    s3_rounded = {1'b0, s3_exact};
    if (s3_drop != 0) s3_rounded += (Z_BITS + 1)'(1) << (s3_drop - 6'd1);
    s3_rounded >>= s3_drop;
  end
  // Above bit 31 the value wraps as the model's uint32 does; in range it is always 0.
  logic unused_rounded;
  assign unused_rounded = ^s3_rounded[Z_BITS:VALUE_BITS];

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) valid_o <= 1'b0;
    else         valid_o <= s2_valid_q;
  end
  always_ff @(posedge clk_i) begin
    if (s2_valid_q) value_o <= s3_rounded[VALUE_BITS-1:0];
  end

`ifndef SYNTHESIS
`include "leapcast_assert.svh"
  // Beyond 3W fraction bits the model shifts left; no caller needs it, so it is not built.
  `ASSERT(OutFracBitsAtMost3W, valid_i |-> 32'(out_frac_bits_i) <= 3 * W)
  leapcast_latency_check #(.Latency(LATENCY)) u_latency_check (
    .clk_i, .rst_ni, .valid_i, .valid_o
  );
`endif
endmodule
