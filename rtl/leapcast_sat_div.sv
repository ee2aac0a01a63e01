// Pipelined saturating divider: quot_o = min(2^QuotBits, floor(num_i / den_i)), and 2^QuotBits
// when den_i = 0. Saturation is decided first (num >= den << QuotBits), so the restoring division
// needs only QuotBits quotient bits, BitsPerStage per stage (1 by default: the shallowest stage);
// a new division enters every cycle. user_i travels with its operands.
// Latency LATENCY = ceil(QuotBits / BitsPerStage).
module leapcast_sat_div #(
  parameter int unsigned NumBits = 50,
  parameter int unsigned DenBits = 31,
  parameter int unsigned QuotBits = 16,
  parameter int unsigned UserWidth = 1,
  parameter int unsigned BitsPerStage = 1
) (
  input  logic                   clk_i,
  input  logic                   rst_ni,

  input  logic                   valid_i,
  input  logic [NumBits-1:0]     num_i,
  input  logic [DenBits-1:0]     den_i,
  input  logic [UserWidth-1:0]   user_i,

  output logic                   valid_o,
  output logic [QuotBits:0]      quot_o,
  output logic [UserWidth-1:0]   user_o
);
  localparam int STAGES = (QuotBits + BitsPerStage - 1) / BitsPerStage;
  localparam int LATENCY /*verilator public*/ = STAGES;
  localparam int REM_BITS = (NumBits > DenBits + QuotBits ? NumBits : DenBits + QuotBits) + 1;

  // Index s holds the state entering stage s; index 0 is the input, the others are flops.
  logic                  valid_q [STAGES+1];
  logic                  sat_q   [STAGES+1];
  logic [REM_BITS-1:0]   rem_q   [STAGES+1];
  logic [DenBits-1:0]    den_q   [STAGES+1];
  logic [QuotBits-1:0]   quot_q  [STAGES+1];
  logic [UserWidth-1:0]  user_q  [STAGES+1];

  always_comb begin
    valid_q[0] = valid_i;
    sat_q[0]   = den_i == '0 || REM_BITS'(num_i) >= (REM_BITS'(den_i) << QuotBits);
    rem_q[0]   = REM_BITS'(num_i);
    den_q[0]   = den_i;
    quot_q[0]  = '0;
    user_q[0]  = user_i;
  end

  // Stage s decides quotient bits i = QuotBits-1-s*BitsPerStage downwards; without saturation
  // rem < den << (i+1) holds before bit i.
  for (genvar s = 0; s < STAGES; s++) begin : g_stage
    localparam int FIRST = int'(QuotBits) - 1 - s * int'(BitsPerStage);
    logic [REM_BITS-1:0] trial, rem_d;
    logic [QuotBits-1:0] quot_d;
    always_comb begin
      rem_d = rem_q[s];
      quot_d = quot_q[s];
      trial = '0;
      for (int k = 0; k < int'(BitsPerStage); k++) begin
        if (FIRST - k >= 0) begin
          trial = REM_BITS'(den_q[s]) << (FIRST - k);
          if (rem_d >= trial) begin
            rem_d = rem_d - trial;
            quot_d[FIRST - k] = 1'b1;
          end
        end
      end
    end

    always_ff @(posedge clk_i or negedge rst_ni) begin
      if (!rst_ni) valid_q[s+1] <= 1'b0;
      else         valid_q[s+1] <= valid_q[s];
    end
    always_ff @(posedge clk_i) begin
      if (valid_q[s]) begin
        sat_q[s+1]  <= sat_q[s];
        rem_q[s+1]  <= rem_d;
        den_q[s+1]  <= den_q[s];
        quot_q[s+1] <= quot_d;
        user_q[s+1] <= user_q[s];
      end
    end
  end

  assign valid_o = valid_q[STAGES];
  assign quot_o  = sat_q[STAGES] ? (QuotBits + 1)'(1) << QuotBits
                                 : {1'b0, quot_q[STAGES]};
  assign user_o  = user_q[STAGES];

  // The final remainder and divisor are not results.
  logic unused_tail;
  assign unused_tail = ^{rem_q[STAGES], den_q[STAGES]};

`ifndef SYNTHESIS
  leapcast_latency_check #(.Latency(LATENCY)) u_latency_check (
    .clk_i, .rst_ni, .valid_i, .valid_o
  );
`endif
endmodule
