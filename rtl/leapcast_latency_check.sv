// Simulation-only check that a unit channel's valid_o is its valid_i delayed by exactly Latency
// cycles: leapcast_pipe_top aligns its context delay lines with the LATENCY localparams, so a
// stage added without updating leapcast_rtl_pkg would silently mix up transactions.
module leapcast_latency_check #(
  parameter int unsigned Latency = 1
) (
  input logic clk_i,
  input logic rst_ni,
  input logic valid_i,
  input logic valid_o
);
  logic [Latency-1:0] valid_q;

  if (Latency == 1) begin : g_one
    always_ff @(posedge clk_i or negedge rst_ni) begin
      if (!rst_ni) valid_q <= '0;
      else         valid_q <= valid_i;
    end
  end else begin : g_many
    always_ff @(posedge clk_i or negedge rst_ni) begin
      if (!rst_ni) valid_q <= '0;
      else         valid_q <= {valid_q[Latency-2:0], valid_i};
    end
  end

`ifndef SYNTHESIS
`include "leapcast_assert.svh"
  // valid_o is valid_i delayed by exactly Latency cycles.
  `ASSERT(ValidDelayedByLatency, valid_o == valid_q[Latency-1])
`endif
endmodule
