// Pipelined integer square root: root_o = floor(sqrt(radicand_i)) by the restoring
// digit-by-digit method, BitsPerStage root bits per stage (1 by default: the
// shallowest stage), so a new radicand enters every cycle. user_i travels with its radicand so
// that callers need no separate delay line. Latency LATENCY = ceil(Width / 2 / BitsPerStage).
module leapcast_isqrt #(
  parameter int unsigned Width = 62,     // radicand bits, even
  parameter int unsigned UserWidth = 1,
  parameter int unsigned BitsPerStage = 1
) (
  input  logic                   clk_i,
  input  logic                   rst_ni,

  input  logic                   valid_i,
  input  logic [Width-1:0]       radicand_i,
  input  logic [UserWidth-1:0]   user_i,

  output logic                   valid_o,
  output logic [Width/2-1:0]     root_o,
  output logic [UserWidth-1:0]   user_o
);
  localparam int ROOT_BITS = Width / 2;
  localparam int STAGES = (ROOT_BITS + int'(BitsPerStage) - 1) / int'(BitsPerStage);
  localparam int LATENCY /*verilator public*/ = STAGES;
  // The partial remainder never exceeds 2 * root, so ROOT_BITS + 2 bits hold rem * 4 + 3.
  localparam int REM_BITS = ROOT_BITS + 2;

  // Index s holds the state entering stage s; index 0 is the input, the others are flops.
  logic                   valid_q [STAGES+1];
  logic [REM_BITS-1:0]    rem_q   [STAGES+1];
  logic [ROOT_BITS-1:0]   root_q  [STAGES+1];
  logic [Width-1:0]       rad_q   [STAGES+1];  // remaining bit pairs, consumed from the top
  logic [UserWidth-1:0]   user_q  [STAGES+1];

  always_comb begin
    valid_q[0] = valid_i;
    rem_q[0]   = '0;
    root_q[0]  = '0;
    rad_q[0]   = radicand_i;
    user_q[0]  = user_i;
  end

  for (genvar s = 0; s < STAGES; s++) begin : g_stage
    // Root bits decided in this stage (the last stage may decide fewer).
    localparam int BITS = ROOT_BITS - s * int'(BitsPerStage) < int'(BitsPerStage)
                              ? ROOT_BITS - s * int'(BitsPerStage) : int'(BitsPerStage);
    logic [REM_BITS-1:0]  rem_shift, trial, rem_d;
    logic [ROOT_BITS-1:0] root_d;
    logic [Width-1:0]     rad_d;
    always_comb begin
      rem_d  = rem_q[s];
      root_d = root_q[s];
      rad_d  = rad_q[s];
      rem_shift = '0;
      trial = '0;
      for (int k = 0; k < BITS; k++) begin
        rem_shift = {rem_d[REM_BITS-3:0], rad_d[Width-1 -: 2]};
        trial = {root_d, 2'b01};
        rad_d = {rad_d[Width-3:0], 2'b00};
        if (rem_shift >= trial) begin
          rem_d  = rem_shift - trial;
          root_d = {root_d[ROOT_BITS-2:0], 1'b1};
        end else begin
          rem_d  = rem_shift;
          root_d = {root_d[ROOT_BITS-2:0], 1'b0};
        end
      end
    end
    // The bounds above make the dropped top bits of rem and root zero.
    logic unused_top;
    assign unused_top = ^{rem_q[s][REM_BITS-1 -: 2], root_q[s][ROOT_BITS-1]};

    always_ff @(posedge clk_i or negedge rst_ni) begin
      if (!rst_ni) valid_q[s+1] <= 1'b0;
      else         valid_q[s+1] <= valid_q[s];
    end
    always_ff @(posedge clk_i) begin
      if (valid_q[s]) begin
        rem_q[s+1]  <= rem_d;
        root_q[s+1] <= root_d;
        rad_q[s+1]  <= rad_d;
        user_q[s+1] <= user_q[s];
      end
    end
  end

  assign valid_o = valid_q[STAGES];
  assign root_o  = root_q[STAGES];
  assign user_o  = user_q[STAGES];

  // The last remainder and the fully consumed radicand are not results.
  logic unused_tail;
  assign unused_tail = ^{rem_q[STAGES], rad_q[STAGES]};

`ifndef SYNTHESIS
  leapcast_latency_check #(.Latency(LATENCY)) u_latency_check (
    .clk_i, .rst_ni, .valid_i, .valid_o
  );
`endif
endmodule
