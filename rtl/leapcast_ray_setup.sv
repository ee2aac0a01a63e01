// Ray set-up unit (dp::ray_setup): pixel index -> ray state, fully pipelined (a new pixel every
// cycle) and built only from bit-serial dividers and square root, so that it synthesizes:
//   split    (3)  py = pix / W: leapcast_sat_div, 12 quotient bits, 4 a stage; px = pix - py W (1)
//   direction(1)  D = dir_base + (2px+1-W) dir_du + (H-2py-1) dir_dv, clamped to +-2^30, and
//                 the origin eye 2^8 + (2px+1-W) org_du + (H-2py-1) org_dv beside it (the
//                 orthographic camera's; a perspective frame has org_du = org_dv = 0)
//   norm     (1)  |D|^2, and the dividends |D_a| step_a and |D_a| 2^16
//   isqrt    (8)  N = floor(sqrt(|D|^2)): leapcast_isqrt, 31 root bits, 4 a stage
//   inc     (11)  inc_a = round(|D_a| step_a / N): leapcast_sat_div, 32 quotient bits, 3 a stage;
//                 light_a = round(|D_a| 2^16 / N) beside it (16 bits, 1 a stage, then 2 flops)
//   clip     (7)  the bounds' numerators from the origin (1); the exact floor/ceil divisions
//                 by |inc_a| (6: 24 quotient bits, saturated at 2^24, 4 a stage): only [0, 2^24)
//                 matters, since the range is clipped to sample_index_bits anyway
//   range    (1)  first = max, last = min over the axes; the ray is valid if first <= last
// = 33 cycles, ray_setup_cycles of leapcast_hw.json (a deeper config value pads with a delay line).
// The frame inputs are read at the stage that needs them: they are stable for a frame. i_begin_o
// and i_end_o are 0 for a ray that is not valid (nothing reads them then).
module leapcast_ray_setup (
  input  logic                 clk_i,
  input  logic                 rst_ni,

  input  logic                 valid_i,
  input  logic [31:0]          pix_i,       // linear pixel index y * W + x, below W * H
  input  logic [15:0]          img_w_i,     // 1 .. max_image_dim
  input  logic [15:0]          img_h_i,
  input  logic [3*32-1:0]      dims_i,      // below 2^dim_bits
  input  logic [3*32-1:0]      eye_i,       // Q15.16
  input  logic [3*32-1:0]      dir_base_i,  // Q1.30
  input  logic [3*32-1:0]      dir_du_i,
  input  logic [3*32-1:0]      dir_dv_i,
  input  logic [3*32-1:0]      org_du_i,    // Q7.24, origin step per half pixel
  input  logic [3*32-1:0]      org_dv_i,
  input  logic [3*32-1:0]      step_idx_i,  // Q8.24, unsigned

  output logic                 valid_o,
  output logic                 ray_valid_o,
  output logic [3*64-1:0]      origin_o,    // Q.24
  output logic [3*32-1:0]      inc_o,       // Q7.24
  output logic [3*32-1:0]      light_o,     // Q1.16
  output logic [31:0]          i_begin_o,
  output logic [31:0]          i_end_o
);
  localparam int ISQRT_WIDTH = 62;
  localparam int NB = ISQRT_WIDTH / 2;  // bits of N
  localparam int PIX_BITS = $clog2(leapcast_hw_pkg::MAX_IMAGE_DIM);  // px, py
  localparam int IDX_BITS = leapcast_hw_pkg::SAMPLE_INDEX_BITS;
  localparam int SPLIT_STEP = 4, ISQRT_STEP = 4, INC_STEP = 3, CLIP_STEP = 4;
  localparam int SPLIT_CYCLES = (PIX_BITS + SPLIT_STEP - 1) / SPLIT_STEP;
  localparam int ISQRT_CYCLES = (NB + ISQRT_STEP - 1) / ISQRT_STEP;
  localparam int INC_CYCLES = (32 + INC_STEP - 1) / INC_STEP;
  localparam int CLIP_CYCLES = (IDX_BITS + CLIP_STEP - 1) / CLIP_STEP;
  // split, px, direction, norm, isqrt, inc, numerators, clip, range.
  localparam int STRUCT_LATENCY = SPLIT_CYCLES + 3 + ISQRT_CYCLES + INC_CYCLES + 1 +
                                  CLIP_CYCLES + 1;
  // The light division runs beside inc, the numerators and the clip.
  localparam int LIGHT_PAD = INC_CYCLES + 1 + CLIP_CYCLES - 16;
  localparam int LATENCY /*verilator public*/ = leapcast_hw_pkg::RAY_SETUP_CYCLES;
  localparam int PAD = LATENCY - STRUCT_LATENCY;
  localparam int INC_FRAC = leapcast_hw_pkg::INC_FRAC_BITS;
  localparam int POS_FRAC = leapcast_hw_pkg::POS_FRAC_BITS;
  localparam int EYE_SHIFT = INC_FRAC - leapcast_hw_pkg::EYE_FRAC_BITS;
  localparam int DIM_BITS = leapcast_hw_pkg::DIM_BITS;
  // The origin: |eye 2^8| <= 2^39 and |m org| < 2^(PIX_BITS+31) for |m| < 2^PIX_BITS, so the
  // sum of the three stays below 2^(PIX_BITS+33): ORG_BITS signed.
  localparam int ORG_BITS = PIX_BITS + 34;
  // Bounds of x = origin + i inc (Q.24) inside (-1, n_a): x >= LO and x <= hi_a. |x0| <
  // 2^(ORG_BITS-1), hi_a < 2^(DIM_BITS+24) <= 2^(ORG_BITS-1) and den < 2^32 <= 2^(ORG_BITS-1),
  // so the numerators fit ORG_BITS + 2 signed.
  localparam longint LO = (longint'(1) - (longint'(1) << POS_FRAC)) *
                          (longint'(1) << (INC_FRAC - POS_FRAC));
  // The program compiler keeps |D_a| <= 2^30; the clamp keeps any register values in range.
  localparam longint D_MAX = longint'(1) << 30;
  localparam longint D_MIN = longint'(0) - D_MAX;
  localparam int NUM_BITS = ORG_BITS + 2;
  localparam logic [IDX_BITS:0] INDEX_LIMIT = (IDX_BITS + 1)'((longint'(1) << IDX_BITS) - 1);

  // ---- split: py = pix / W, then px = pix - py W --------------------------------------------
  logic                sp_v;
  logic [PIX_BITS:0]   sp_q;
  logic [31:0]         sp_pix;
  leapcast_sat_div #(.NumBits(32), .DenBits(16), .QuotBits(PIX_BITS), .UserWidth(32),
                     .BitsPerStage(SPLIT_STEP)) u_split (
    .clk_i, .rst_ni,
    .valid_i, .num_i(pix_i), .den_i(img_w_i), .user_i(pix_i),
    .valid_o(sp_v), .quot_o(sp_q), .user_o(sp_pix)
  );
  // pix < W H and H <= 2^PIX_BITS: the quotient never saturates.
  logic unused_sp_q;
  assign unused_sp_q = sp_q[PIX_BITS];

  logic                p1_v;
  logic [PIX_BITS-1:0] p1_px, p1_py;
  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) p1_v <= 1'b0;
    else         p1_v <= sp_v;
  end
  always_ff @(posedge clk_i) begin
    if (sp_v) begin
      p1_py <= sp_q[PIX_BITS-1:0];
      p1_px <= PIX_BITS'(sp_pix - 32'(sp_q[PIX_BITS-1:0]) * 32'(img_w_i));
    end
  end

  // ---- direction --------------------------------------------------------------------------
  logic [3*32-1:0]       d2;
  logic [3*ORG_BITS-1:0] o2;
  always_comb begin
    logic signed [PIX_BITS+2:0] mx, my;
    logic signed [PIX_BITS+35:0] da;
    mx = (PIX_BITS + 3)'(2 * p1_px) + (PIX_BITS + 3)'(1) - (PIX_BITS + 3)'(img_w_i);
    my = (PIX_BITS + 3)'(img_h_i) - (PIX_BITS + 3)'(2 * p1_py) - (PIX_BITS + 3)'(1);
    for (int a = 0; a < 3; a++) begin
      da = (PIX_BITS + 36)'($signed(dir_base_i[32*a +: 32])) +
           (PIX_BITS + 36)'(mx) * (PIX_BITS + 36)'($signed(dir_du_i[32*a +: 32])) +
           (PIX_BITS + 36)'(my) * (PIX_BITS + 36)'($signed(dir_dv_i[32*a +: 32]));
      if (da < (PIX_BITS + 36)'(D_MIN)) da = (PIX_BITS + 36)'(D_MIN);
      if (da > (PIX_BITS + 36)'(D_MAX)) da = (PIX_BITS + 36)'(D_MAX);
      d2[32*a +: 32] = da[31:0];
      o2[ORG_BITS*a +: ORG_BITS] =
          (ORG_BITS'($signed(eye_i[32*a +: 32])) <<< EYE_SHIFT) +
          ORG_BITS'(mx) * ORG_BITS'($signed(org_du_i[32*a +: 32])) +
          ORG_BITS'(my) * ORG_BITS'($signed(org_dv_i[32*a +: 32]));
    end
  end
  logic                  p2_v;
  logic [3*32-1:0]       p2_d;
  logic [3*ORG_BITS-1:0] p2_org;
  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) p2_v <= 1'b0;
    else         p2_v <= p1_v;
  end
  always_ff @(posedge clk_i) begin
    if (p1_v) begin
      p2_d <= d2;
      p2_org <= o2;
    end
  end

  // ---- norm and dividends -----------------------------------------------------------------
  // |D_a| <= 2^30: the squares sum below 2^62, |D_a| step_a < 2^62.
  logic [ISQRT_WIDTH-1:0] n2;
  logic [2:0]             neg3;
  logic [3*63-1:0]        pinc3;
  logic [3*47-1:0]        plight3;
  always_comb begin
    logic [30:0] ad;
    n2 = '0;
    for (int a = 0; a < 3; a++) begin
      neg3[a] = p2_d[32*a + 31];
      ad = neg3[a] ? 31'(32'd0 - p2_d[32*a +: 32]) : p2_d[32*a +: 31];
      n2 = n2 + ISQRT_WIDTH'(ad) * ISQRT_WIDTH'(ad);
      pinc3[63*a +: 63] = 63'(ad) * 63'(step_idx_i[32*a +: 32]);
      plight3[47*a +: 47] = {ad, 16'd0};
    end
  end
  logic                   p3_v;
  logic [ISQRT_WIDTH-1:0] p3_n2;
  logic [2:0]             p3_neg;
  logic [3*63-1:0]        p3_pinc;
  logic [3*47-1:0]        p3_plight;
  logic [3*ORG_BITS-1:0]  p3_org;
  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) p3_v <= 1'b0;
    else         p3_v <= p2_v;
  end
  always_ff @(posedge clk_i) begin
    if (p2_v) begin
      p3_n2 <= n2;
      p3_neg <= neg3;
      p3_pinc <= pinc3;
      p3_plight <= plight3;
      p3_org <= p2_org;
    end
  end

  // ---- isqrt --------------------------------------------------------------------------------
  logic            rt_v;
  logic [NB-1:0]   rt_n;
  logic [2:0]      rt_neg;
  logic [3*63-1:0] rt_pinc;
  logic [3*47-1:0] rt_plight;
  logic [3*ORG_BITS-1:0] rt_org;
  leapcast_isqrt #(.Width(ISQRT_WIDTH), .UserWidth(3 + 3 * 63 + 3 * 47 + 3 * ORG_BITS),
                   .BitsPerStage(ISQRT_STEP)) u_isqrt (
    .clk_i, .rst_ni,
    .valid_i   (p3_v),
    .radicand_i(p3_n2),
    .user_i    ({p3_neg, p3_pinc, p3_plight, p3_org}),
    .valid_o   (rt_v),
    .root_o    (rt_n),
    .user_o    ({rt_neg, rt_pinc, rt_plight, rt_org})
  );

  // ---- inc and light: round(m / N) = floor((m + floor(N / 2)) / N) --------------------------
  // m = |D_a| step_a <= N step_a, so the quotient stays below 2^32 and never saturates; the light
  // quotient is at most 2^16, which the saturation returns exactly.
  logic            iv_v [3];
  logic [32:0]     iv_q [3];
  logic [1:0]      iv_user [3];  // {N == 0, D_a < 0}
  logic [ORG_BITS-1:0] iv_org [3];
  logic            lv_v [3];
  logic [16:0]     lv_q [3];
  logic            lv_neg [3];
  for (genvar a = 0; a < 3; a++) begin : g_inc
    leapcast_sat_div #(.NumBits(63), .DenBits(NB), .QuotBits(32), .UserWidth(2 + ORG_BITS),
                       .BitsPerStage(INC_STEP)) u_inc (
      .clk_i, .rst_ni,
      .valid_i(rt_v),
      .num_i  (rt_pinc[63*a +: 63] + (63'(rt_n) >> 1)),
      .den_i  (rt_n),
      .user_i ({rt_n == '0, rt_neg[a], rt_org[ORG_BITS*a +: ORG_BITS]}),
      .valid_o(iv_v[a]),
      .quot_o (iv_q[a]),
      .user_o ({iv_user[a], iv_org[a]})
    );
    leapcast_sat_div #(.NumBits(47), .DenBits(NB), .QuotBits(16), .UserWidth(1)) u_light (
      .clk_i, .rst_ni,
      .valid_i(rt_v),
      .num_i  (rt_plight[47*a +: 47] + (47'(rt_n) >> 1)),
      .den_i  (rt_n),
      .user_i (rt_neg[a]),
      .valid_o(lv_v[a]),
      .quot_o (lv_q[a]),
      .user_o (lv_neg[a])
    );
  end
  logic unused_div;
  assign unused_div = ^{iv_v[1], iv_v[2], iv_q[0][32], iv_q[1][32], iv_q[2][32], iv_user[1][1],
                        iv_user[2][1]};

  // ---- clip numerators ----------------------------------------------------------------------
  // inc > 0: first = ceil((LO - x0) / inc), last = floor((hi - x0) / inc); inc < 0 the same with
  // x0 - hi, x0 - lo and -inc. A numerator <= 0 for first leaves first at 0; one < 0 for last
  // makes the range empty; inc = 0 keeps the range if x0 is inside [LO, hi].
  logic [3*32-1:0]       c1_inc;
  logic [3*NUM_BITS-1:0] c1_numf, c1_numl;
  logic [3*32-1:0]       c1_den;
  logic [2:0]            c1_zero, c1_inside, c1_fact, c1_lneg;
  always_comb begin
    logic [31:0] q, inc, den;
    logic signed [NUM_BITS-1:0] x0, hi, nf, nl;
    for (int a = 0; a < 3; a++) begin
      q = iv_q[a][31:0];
      inc = iv_user[a][0] ? 32'd0 - q : q;
      c1_inc[32*a +: 32] = inc;
      den = inc[31] ? 32'd0 - inc : inc;
      c1_den[32*a +: 32] = den;
      x0 = NUM_BITS'($signed(iv_org[a]));
      hi = $signed(NUM_BITS'({dims_i[32*a +: DIM_BITS], INC_FRAC'(0)})) - NUM_BITS'(1);
      nf = inc[31] ? x0 - hi : NUM_BITS'(LO) - x0;
      nl = inc[31] ? x0 - NUM_BITS'(LO) : hi - x0;
      c1_zero[a] = inc == '0;
      c1_inside[a] = x0 >= NUM_BITS'(LO) && x0 <= hi;
      c1_fact[a] = inc != '0 && nf > 0;
      c1_lneg[a] = inc != '0 && nl < 0;
      c1_numf[NUM_BITS*a +: NUM_BITS] = c1_fact[a] ? nf + NUM_BITS'(den) - NUM_BITS'(1) : '0;
      c1_numl[NUM_BITS*a +: NUM_BITS] = nl < 0 ? '0 : nl;
    end
  end
  logic                  c1_v;
  logic                  c1_nz;  // N != 0
  logic [3*32-1:0]       c1q_inc, c1q_den;
  logic [3*ORG_BITS-1:0] c1q_org;
  logic [3*NUM_BITS-1:0] c1q_numf, c1q_numl;
  logic [2:0]            c1q_zero, c1q_inside, c1q_fact, c1q_lneg;
  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) c1_v <= 1'b0;
    else         c1_v <= iv_v[0];
  end
  always_ff @(posedge clk_i) begin
    if (iv_v[0]) begin
      c1_nz <= !iv_user[0][1];
      c1q_inc <= c1_inc;
      c1q_org <= {iv_org[2], iv_org[1], iv_org[0]};
      c1q_den <= c1_den;
      c1q_numf <= c1_numf;
      c1q_numl <= c1_numl;
      c1q_zero <= c1_zero;
      c1q_inside <= c1_inside;
      c1q_fact <= c1_fact;
      c1q_lneg <= c1_lneg;
    end
  end

  // ---- clip divisions -----------------------------------------------------------------------
  // User of the first-bound divider: inc and the axis flags; the last-bound divider carries the
  // origin.
  localparam int CU = 32 + 4;
  logic              cf_v [3];
  logic [IDX_BITS:0] cf_q [3], cl_q [3];
  logic [CU-1:0]     cf_user [3];
  logic              cl_v [3];
  logic              cl_nz [3];
  logic [ORG_BITS-1:0] cl_org [3];
  for (genvar a = 0; a < 3; a++) begin : g_clip
    leapcast_sat_div #(.NumBits(NUM_BITS), .DenBits(32), .QuotBits(IDX_BITS), .UserWidth(CU),
                       .BitsPerStage(CLIP_STEP)) u_first (
      .clk_i, .rst_ni,
      .valid_i(c1_v),
      .num_i  (c1q_numf[NUM_BITS*a +: NUM_BITS]),
      .den_i  (c1q_den[32*a +: 32]),
      .user_i ({c1q_inc[32*a +: 32], c1q_zero[a], c1q_inside[a], c1q_fact[a], c1q_lneg[a]}),
      .valid_o(cf_v[a]),
      .quot_o (cf_q[a]),
      .user_o (cf_user[a])
    );
    leapcast_sat_div #(.NumBits(NUM_BITS), .DenBits(32), .QuotBits(IDX_BITS),
                       .UserWidth(1 + ORG_BITS), .BitsPerStage(CLIP_STEP)) u_last (
      .clk_i, .rst_ni,
      .valid_i(c1_v),
      .num_i  (c1q_numl[NUM_BITS*a +: NUM_BITS]),
      .den_i  (c1q_den[32*a +: 32]),
      .user_i ({c1_nz, c1q_org[ORG_BITS*a +: ORG_BITS]}),
      .valid_o(cl_v[a]),
      .quot_o (cl_q[a]),
      .user_o ({cl_nz[a], cl_org[a]})
    );
  end
  logic unused_clip;
  assign unused_clip = ^{cf_v[1], cf_v[2], cl_v[0], cl_v[1], cl_v[2], cl_nz[1], cl_nz[2]};

  // The light quotients wait for the clip.
  logic              lt_v;
  logic [3*17-1:0]   lt_q;
  logic [2:0]        lt_neg;
  leapcast_delay #(.Width(3 * 17 + 3), .Depth(LIGHT_PAD)) u_light_pad (
    .clk_i, .rst_ni,
    .valid_i(lv_v[0] && lv_v[1] && lv_v[2]),
    .data_i ({lv_q[2], lv_q[1], lv_q[0], lv_neg[2], lv_neg[1], lv_neg[0]}),
    .valid_o(lt_v),
    .data_o ({lt_q, lt_neg})
  );
  logic unused_lt_v;
  assign unused_lt_v = lt_v;

  // ---- range --------------------------------------------------------------------------------
  logic            rg_ok;
  logic [IDX_BITS:0] rg_first, rg_last;
  logic [3*64-1:0] rg_origin;
  logic [3*32-1:0] rg_inc, rg_light;
  always_comb begin
    logic [31:0] l;
    l = '0;
    rg_ok = cl_nz[0];
    rg_first = '0;
    rg_last = INDEX_LIMIT;
    for (int a = 0; a < 3; a++) begin
      // cf_user[a] = {inc, zero, inside, first active, last negative}
      if (cf_user[a][3] && !cf_user[a][2]) rg_ok = 1'b0;
      if (cf_user[a][0]) rg_ok = 1'b0;
      if (cf_user[a][1] && cf_q[a] > rg_first) rg_first = cf_q[a];
      if (!cf_user[a][3] && cl_q[a] < rg_last) rg_last = cl_q[a];
    end
    rg_origin = '0;
    rg_inc = '0;
    rg_light = '0;
    if (cl_nz[0]) begin
      for (int a = 0; a < 3; a++) begin
        rg_origin[64*a +: 64] = 64'($signed(cl_org[a]));
        rg_inc[32*a +: 32] = cf_user[a][CU-1 -: 32];
        l = 32'(lt_q[17*a +: 17]);
        rg_light[32*a +: 32] = lt_neg[a] ? 32'd0 - l : l;
      end
    end
  end

  logic            s2_valid, s2_ray_valid;
  logic [3*64-1:0] s2_origin;
  logic [3*32-1:0] s2_inc, s2_light;
  logic [31:0]     s2_begin, s2_end;
  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) s2_valid <= 1'b0;
    else         s2_valid <= cf_v[0];
  end
  always_ff @(posedge clk_i) begin
    if (cf_v[0]) begin
      s2_ray_valid <= rg_ok && rg_first <= rg_last;
      s2_origin <= rg_origin;
      s2_inc <= rg_inc;
      s2_light <= rg_light;
      s2_begin <= rg_ok && rg_first <= rg_last ? 32'(rg_first) : '0;
      s2_end <= rg_ok && rg_first <= rg_last ? 32'(rg_last) : '0;
    end
  end

  if (PAD < 0) begin : g_too_short
    $error("ray_setup_cycles is shorter than the ray set-up unit's structure");
  end
  if (PAD > 0) begin : g_pad
    leapcast_delay #(.Width(1 + 3 * 64 + 6 * 32 + 64), .Depth(PAD)) u_pad (
      .clk_i,
      .rst_ni,
      .valid_i(s2_valid),
      .data_i ({s2_ray_valid, s2_origin, s2_inc, s2_light, s2_begin, s2_end}),
      .valid_o,
      .data_o ({ray_valid_o, origin_o, inc_o, light_o, i_begin_o, i_end_o})
    );
  end else begin : g_no_pad
    assign valid_o = s2_valid;
    assign {ray_valid_o, origin_o, inc_o, light_o, i_begin_o, i_end_o} =
        {s2_ray_valid, s2_origin, s2_inc, s2_light, s2_begin, s2_end};
  end

`ifndef SYNTHESIS
`include "leapcast_assert.svh"
  // The input domain the widths above rely on.
  `ASSERT(PixelInImage,
          valid_i |-> img_w_i != '0 && 32'(img_w_i) <= leapcast_hw_pkg::MAX_IMAGE_DIM &&
                      32'(img_h_i) <= leapcast_hw_pkg::MAX_IMAGE_DIM &&
                      pix_i < 32'(img_w_i) * 32'(img_h_i))
  `ASSERT(DimsFitDimBits,
          valid_i |-> dims_i[32 +: 32] < 32'(1 << DIM_BITS) &&
                      dims_i[0 +: 32] < 32'(1 << DIM_BITS) &&
                      dims_i[64 +: 32] < 32'(1 << DIM_BITS))
  leapcast_latency_check #(.Latency(LATENCY)) u_latency_check (
    .clk_i, .rst_ni, .valid_i, .valid_o
  );
`endif
endmodule
