// Shading unit (model/datapath shade.hpp): headlight along the ray, none / diffuse / Phong with a
// specular power LUT. Two channels, one per datapath function, because the specular LUT read sits
// between them:
//   cosine (shade_cosine): g_i, grad_scale_i, light_i -> cos_o = |N.L| in Q.16, spec_index_o,
//          spec_frac_o; COS_LATENCY. gw_a = trunc(g_a * scale_a / 2^(8+VF)),
//          n = isqrt(sum gw_a^2 << 16), cos = min(2^16, (|gw.l| << 8) / n), cos = 2^16 if n = 0.
//          The root and the division are pipelined (leapcast_isqrt, leapcast_sat_div), one
//          result bit per stage, so the channel still takes one transaction per cycle.
//   shade  (shade): colour = rgb * (ka + kd*cos) [+ ks * spec] per channel, clamped to 2^AF - 1,
//          spec interpolated between spec_lo_i and spec_hi_i; alpha passes; LATENCY.
// Input domain (as the datapath produces it): |gw_a| < 2^21 (12-bit voxels), scale <= 1.0,
// |light_a| <= 1.0; checked by an assertion.
module leapcast_shader (
  input  logic                                              clk_i,
  input  logic                                              rst_ni,

  input  logic                                              cos_valid_i,
  input  logic [2:0][31:0]                                  g_i,           // signed
  input  logic [2:0][leapcast_rtl_pkg::GRAD_SCALE_BITS-1:0] grad_scale_i,  // Q1.16
  input  logic [2:0][leapcast_rtl_pkg::LIGHT_BITS-1:0]      light_i,       // signed Q1.16
  output logic                                              cos_valid_o,
  output logic [leapcast_rtl_pkg::COS_BITS-1:0]             cos_o,
  output logic [leapcast_rtl_pkg::SPEC_INDEX_BITS-1:0]      spec_index_o,
  output logic [leapcast_rtl_pkg::SPEC_FRAC_BITS-1:0]       spec_frac_o,

  input  logic                                              valid_i,
  input  logic [1:0]                                        mode_i,  // 0 none, 1 diffuse, 2 phong
  input  logic [3:0][leapcast_rtl_pkg::CHAN_BITS-1:0]       rgba_i,
  input  logic [leapcast_rtl_pkg::COS_BITS-1:0]             cos_i,
  input  logic [leapcast_rtl_pkg::COS_BITS-1:0]             spec_lo_i,
  input  logic [leapcast_rtl_pkg::COS_BITS-1:0]             spec_hi_i,
  input  logic [leapcast_rtl_pkg::SPEC_FRAC_BITS-1:0]       spec_frac_i,
  input  logic [leapcast_hw_pkg::LIGHT_COEF_BITS-1:0]       ka_i,          // Q4.12
  input  logic [leapcast_hw_pkg::LIGHT_COEF_BITS-1:0]       kd_i,
  input  logic [leapcast_hw_pkg::LIGHT_COEF_BITS-1:0]       ks_i,
  output logic                                              valid_o,
  output logic [3:0][leapcast_rtl_pkg::CHAN_BITS-1:0]       rgba_o
);
  // The package constants used below, by name: Yosys reads no package import.
  localparam int ACC_FRAC_BITS        = leapcast_hw_pkg::ACC_FRAC_BITS;
  localparam int LIGHT_COEF_BITS      = leapcast_hw_pkg::LIGHT_COEF_BITS;
  localparam int LIGHT_COEF_FRAC_BITS = leapcast_hw_pkg::LIGHT_COEF_FRAC_BITS;
  localparam int SHADE_FRAC_BITS      = leapcast_hw_pkg::SHADE_FRAC_BITS;
  localparam int VALUE_FRAC_BITS      = leapcast_hw_pkg::VALUE_FRAC_BITS;
  localparam int CHAN_BITS            = leapcast_rtl_pkg::CHAN_BITS;
  localparam int COS_BITS             = leapcast_rtl_pkg::COS_BITS;
  localparam int SPEC_FRAC_BITS       = leapcast_rtl_pkg::SPEC_FRAC_BITS;
  localparam int GRAD_SCALE_BITS      = leapcast_rtl_pkg::GRAD_SCALE_BITS;
  localparam int LIGHT_BITS           = leapcast_rtl_pkg::LIGHT_BITS;
  localparam int GW_BITS              = leapcast_rtl_pkg::GW_BITS;
  localparam int NORM_RADICAND_BITS   = leapcast_rtl_pkg::NORM_RADICAND_BITS;
  localparam int NORM_BITS            = leapcast_rtl_pkg::NORM_BITS;
  localparam int COS_QUOT_BITS        = leapcast_rtl_pkg::COS_QUOT_BITS;
  localparam int SHADE_COSINE_LATENCY = leapcast_rtl_pkg::SHADE_COSINE_LATENCY;
  localparam int SHADE_LATENCY        = leapcast_rtl_pkg::SHADE_LATENCY;

  localparam int COS_LATENCY /*verilator public*/ = SHADE_COSINE_LATENCY;
  localparam int LATENCY /*verilator public*/ = SHADE_LATENCY;

  localparam int GW_SHIFT = 8 + VALUE_FRAC_BITS;
  localparam int PROD_BITS = 32 + GRAD_SCALE_BITS;             // signed g * unsigned scale
  localparam int DOT_BITS = GW_BITS + LIGHT_BITS + 2;          // signed sum of three products
  localparam int NUM_BITS = DOT_BITS + 8;                      // |dot| << 8
  localparam int SUMSQ_BITS = NORM_RADICAND_BITS - 16;
  localparam logic [1:0] SHADE_NONE = 2'd0;
  localparam logic [1:0] SHADE_PHONG = 2'd2;

  // ---------------------------------------------------------------------------------------------
  // Cosine channel, stage 1: the world gradient, truncated toward zero.
  // ---------------------------------------------------------------------------------------------
  logic                               c1_valid_q;
  logic [2:0][GW_BITS-1:0]            c1_gw_d, c1_gw_q;
  logic [2:0][LIGHT_BITS-1:0]         c1_light_q;
  logic [2:0][PROD_BITS-GW_SHIFT-1:0] gw_mag;
  logic [2:0][PROD_BITS-1:0]          prod;
  logic [2:0][GW_SHIFT-1:0]           gw_frac;   // truncated away
  always_comb begin
    for (int a = 0; a < 3; a++) begin
      prod[a] = PROD_BITS'($signed(PROD_BITS'($signed(g_i[a]))) *
                           $signed(PROD_BITS'(grad_scale_i[a])));
      {gw_mag[a], gw_frac[a]} = prod[a][PROD_BITS-1] ? -prod[a] : prod[a];
      c1_gw_d[a] = prod[a][PROD_BITS-1] ? GW_BITS'(0) - GW_BITS'(gw_mag[a]) : GW_BITS'(gw_mag[a]);
    end
  end
  logic unused_gw_frac;
  assign unused_gw_frac = ^gw_frac;

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) c1_valid_q <= 1'b0;
    else         c1_valid_q <= cos_valid_i;
  end
  always_ff @(posedge clk_i) begin
    if (cos_valid_i) begin
      c1_gw_q    <= c1_gw_d;
      c1_light_q <= light_i;
    end
  end

  // Stage 2: |gw|^2 << 16 for the root, |gw . light| << 8 for the division.
  logic                             c2_valid_q;
  logic [NORM_RADICAND_BITS-1:0]    c2_radicand_d, c2_radicand_q;
  logic [NUM_BITS-1:0]              c2_num_d, c2_num_q;
  always_comb begin
    logic [SUMSQ_BITS-1:0] sumsq;
    logic [DOT_BITS-1:0]   dot, dot_mag;
    sumsq = '0;
    dot = '0;
    for (int a = 0; a < 3; a++) begin
      sumsq += SUMSQ_BITS'($signed(SUMSQ_BITS'($signed(c1_gw_q[a]))) *
                           $signed(SUMSQ_BITS'($signed(c1_gw_q[a]))));
      dot += DOT_BITS'($signed(DOT_BITS'($signed(c1_gw_q[a]))) *
                       $signed(DOT_BITS'($signed(c1_light_q[a]))));
    end
    dot_mag = dot[DOT_BITS-1] ? -dot : dot;
    c2_radicand_d = {sumsq, 16'b0};
    c2_num_d = {dot_mag, 8'b0};
  end
  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) c2_valid_q <= 1'b0;
    else         c2_valid_q <= c1_valid_q;
  end
  always_ff @(posedge clk_i) begin
    if (c1_valid_q) begin
      c2_radicand_q <= c2_radicand_d;
      c2_num_q      <= c2_num_d;
    end
  end

  // The norm, then the saturating division; the numerator rides along with the root.
  logic                  root_valid;
  logic [NORM_BITS-1:0]  root;
  logic [NUM_BITS-1:0]   root_num;
  leapcast_isqrt #(
    .Width    (NORM_RADICAND_BITS),
    .UserWidth(NUM_BITS)
  ) u_isqrt (
    .clk_i,
    .rst_ni,
    .valid_i   (c2_valid_q),
    .radicand_i(c2_radicand_q),
    .user_i    (c2_num_q),
    .valid_o   (root_valid),
    .root_o    (root),
    .user_o    (root_num)
  );

  logic                  quot_valid;
  logic [COS_BITS-1:0]   quot;
  logic                  unused_div_user;
  leapcast_sat_div #(
    .NumBits  (NUM_BITS),
    .DenBits  (NORM_BITS),
    .QuotBits (COS_QUOT_BITS),
    .UserWidth(1)
  ) u_sat_div (
    .clk_i,
    .rst_ni,
    .valid_i(root_valid),
    .num_i  (root_num),
    .den_i  (root),
    .user_i (1'b0),
    .valid_o(quot_valid),
    .quot_o (quot),
    .user_o (unused_div_user)
  );

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) cos_valid_o <= 1'b0;
    else         cos_valid_o <= quot_valid;
  end
  always_ff @(posedge clk_i) begin
    if (quot_valid) begin
      cos_o        <= quot;
      spec_index_o <= quot[COS_BITS-1:SPEC_FRAC_BITS];
      spec_frac_o  <= quot[SPEC_FRAC_BITS-1:0];
    end
  end

  // ---------------------------------------------------------------------------------------------
  // Shade channel, stage 1: the diffuse factor ka + round(kd * cos) (Q.12) and the specular term
  // round(ks * spec / 2^12) with spec = lo + round((hi - lo) * frac / 64), halves away from zero.
  // ---------------------------------------------------------------------------------------------
  localparam int DIFFUSE_BITS = LIGHT_COEF_BITS + 2;
  localparam int SPEC_TERM_BITS = LIGHT_COEF_BITS + COS_BITS + 1 - LIGHT_COEF_FRAC_BITS;
  localparam int SPEC_DIFF_BITS = COS_BITS + 1;                     // signed hi - lo
  localparam int SPEC_PROD_BITS = SPEC_DIFF_BITS + SPEC_FRAC_BITS;  // signed (hi - lo) * frac
  localparam int SPEC_SUM_BITS = COS_BITS + 2;                      // signed lo + step

  logic                            s1_valid_q;
  logic [1:0]                      s1_mode_q;
  logic [3:0][CHAN_BITS-1:0]       s1_rgba_q;
  logic [DIFFUSE_BITS-1:0]         s1_diffuse_d, s1_diffuse_q;
  logic [SPEC_TERM_BITS-1:0]       s1_spec_term_d, s1_spec_term_q;
  always_comb begin
    logic [LIGHT_COEF_BITS+COS_BITS-1:0]  kd_cos;
    logic [SPEC_PROD_BITS-1:0]            step, step_mag, step_rounded;
    logic [SPEC_SUM_BITS-1:0]             spec;
    logic [COS_BITS-1:0]                  spec_pos;
    logic [LIGHT_COEF_BITS+COS_BITS:0]    ks_spec;
    kd_cos = (LIGHT_COEF_BITS + COS_BITS)'(kd_i) * (LIGHT_COEF_BITS + COS_BITS)'(cos_i);
    s1_diffuse_d = DIFFUSE_BITS'(ka_i) +
                   DIFFUSE_BITS'((kd_cos + (1 << (SHADE_FRAC_BITS - 1))) >> SHADE_FRAC_BITS);
    step = SPEC_PROD_BITS'($signed(SPEC_PROD_BITS'(spec_hi_i) - SPEC_PROD_BITS'(spec_lo_i)) *
                           $signed(SPEC_PROD_BITS'(spec_frac_i)));
    step_mag = step[SPEC_PROD_BITS-1] ? -step : step;
    step_rounded = (step_mag + SPEC_PROD_BITS'(1 << (SPEC_FRAC_BITS - 1))) >> SPEC_FRAC_BITS;
    if (step[SPEC_PROD_BITS-1]) step_rounded = -step_rounded;
    spec = SPEC_SUM_BITS'(spec_lo_i) + SPEC_SUM_BITS'(step_rounded);
    spec_pos = spec[SPEC_SUM_BITS-1] ? '0 : COS_BITS'(spec);
    ks_spec = (LIGHT_COEF_BITS + COS_BITS + 1)'(ks_i) * (LIGHT_COEF_BITS + COS_BITS + 1)'(spec_pos);
    s1_spec_term_d = '0;
    if (mode_i == SHADE_PHONG) begin
      // The model shifts by coef + cos - AF fraction bits; with AF = 16 that is the coef's 12.
      s1_spec_term_d = SPEC_TERM_BITS'(
          (ks_spec + (1 << (LIGHT_COEF_FRAC_BITS + SHADE_FRAC_BITS - ACC_FRAC_BITS - 1)))
          >> (LIGHT_COEF_FRAC_BITS + SHADE_FRAC_BITS - ACC_FRAC_BITS));
    end
  end

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) s1_valid_q <= 1'b0;
    else         s1_valid_q <= valid_i;
  end
  always_ff @(posedge clk_i) begin
    if (valid_i) begin
      s1_mode_q      <= mode_i;
      s1_rgba_q      <= rgba_i;
      s1_diffuse_q   <= s1_diffuse_d;
      s1_spec_term_q <= s1_spec_term_d;
    end
  end

  // Stage 2: per channel round(c * diffuse / 2^12) + spec, clamped; alpha and mode none pass.
  localparam int CH_PROD_BITS = CHAN_BITS + DIFFUSE_BITS;
  logic [3:0][CHAN_BITS-1:0] s2_rgba_d;
  always_comb begin
    s2_rgba_d = s1_rgba_q;
    for (int ch = 0; ch < 3; ch++) begin
      logic [CH_PROD_BITS:0] v;
      v = '0;
      if (s1_mode_q != SHADE_NONE) begin
        v = (CH_PROD_BITS + 1)'((CH_PROD_BITS'(s1_rgba_q[ch]) * CH_PROD_BITS'(s1_diffuse_q) +
                                 CH_PROD_BITS'(1 << (LIGHT_COEF_FRAC_BITS - 1))) >>
                                LIGHT_COEF_FRAC_BITS) +
            (CH_PROD_BITS + 1)'(s1_spec_term_q);
        s2_rgba_d[ch] = v > (CH_PROD_BITS + 1)'({CHAN_BITS{1'b1}}) ? {CHAN_BITS{1'b1}}
                                                                   : CHAN_BITS'(v);
      end
    end
  end

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) valid_o <= 1'b0;
    else         valid_o <= s1_valid_q;
  end
  always_ff @(posedge clk_i) begin
    if (s1_valid_q) rgba_o <= s2_rgba_d;
  end

`ifndef SYNTHESIS
`include "leapcast_assert.svh"
  // Outside this domain the squares and the dot product need wider adders than are built.
  for (genvar a = 0; a < 3; a++) begin : g_gw_range
    `ASSERT(ScaledGradientInRange, cos_valid_i |-> gw_mag[a] < (1 << (GW_BITS - 1)))
  end
  leapcast_latency_check #(.Latency(COS_LATENCY)) u_cos_latency_check (
    .clk_i, .rst_ni, .valid_i(cos_valid_i), .valid_o(cos_valid_o)
  );
  leapcast_latency_check #(.Latency(LATENCY)) u_latency_check (
    .clk_i, .rst_ni, .valid_i, .valid_o
  );
`endif
endmodule
