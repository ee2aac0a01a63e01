// Widths derived from the generated number formats and the latency of every unit channel.
// The latencies live here, not only in the units, because leapcast_pipe_top aligns its side
// channels (context delay lines) with them; each unit checks its own structure against them.
package leapcast_rtl_pkg;
  import leapcast_hw_pkg::*;

  // Integer part of a sample position: floor(pos / 2^F) is a signed 16-bit voxel coordinate.
  localparam int POS_INT_BITS = POS_WORD_BITS - POS_FRAC_BITS;
  // A bank word: 12-bit voxels and 16-bit distance words share the memory layout.
  localparam int CORNER_BITS = 16;
  // Half a dimension (a coordinate >> 1), the per-bank word coordinate.
  localparam int HALF_BITS = DIM_BITS - 1;
  // Interpolated values: a corner with VALUE_FRAC_BITS fraction bits.
  localparam int VALUE_BITS = 32;
  // Sample colour/opacity channels reach 2^AF - 1; accumulators reach 2^AF (a <= 1.0).
  localparam int CHAN_BITS = ACC_FRAC_BITS;
  localparam int ACC_BITS = ACC_FRAC_BITS + 1;
  // |N.L| in Q.16 including 1.0, and the specular LUT entries (c^n <= 1.0).
  localparam int COS_BITS = SHADE_FRAC_BITS + 1;
  localparam int SPEC_INDEX_BITS = SPEC_LUT_LOG2 + 1;
  localparam int SPEC_FRAC_BITS = SHADE_FRAC_BITS - SPEC_LUT_LOG2;
  // Gradient scale min(spacing)/spacing_a <= 1.0 and the light vector |l_a| <= 1.0 (signed).
  localparam int GRAD_SCALE_BITS = GRAD_SCALE_FRAC_BITS + 1;
  localparam int LIGHT_BITS = LIGHT_FRAC_BITS + 2;
  // World gradient gw_a = trunc(g_a * scale_a / 2^(8+VF)): |gw_a| < 2^21 for 12-bit voxels
  // (|g_a| <= 2 * 4095 * 2^VF), so 22 signed bits hold it.
  localparam int GW_BITS = 22;
  // isqrt(sum gw_a^2 << 16): an even-width radicand and a root of half its width.
  localparam int NORM_RADICAND_BITS = 2 * GW_BITS + 2 + 16;  // with margin, even
  localparam int NORM_BITS = NORM_RADICAND_BITS / 2;
  // Quotient bits of |N.L| below the saturation at 1.0.
  localparam int COS_QUOT_BITS = SHADE_FRAC_BITS;
  localparam int PIXEL_BITS = 8;

  // Latency in cycles from valid_i to valid_o of every unit channel.
  localparam int SKIP_ADDR_LATENCY = 2;
  localparam int SKIP_LATENCY = 2;
  localparam int SAMPLE_ADDR_LATENCY = 2;
  localparam int TRILINEAR_LATENCY = 3;
  localparam int GRADIENT_LATENCY = 3;
  localparam int LUT_INDEX_LATENCY = 1;
  localparam int CLASSIFY_LATENCY = 1;
  localparam int ISQRT_LATENCY = NORM_BITS;
  localparam int SAT_DIV_LATENCY = COS_QUOT_BITS;
  // Two stages (world gradient, then squares and dot), the root, the division, the output.
  localparam int SHADE_COSINE_LATENCY = 2 + ISQRT_LATENCY + SAT_DIV_LATENCY + 1;
  localparam int SHADE_LATENCY = 2;
  localparam int COMPOSITE_LATENCY = 2;
  localparam int PIXEL_LATENCY = 1;
endpackage
