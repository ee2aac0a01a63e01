// A valid-qualified shift register of Depth stages (Depth = 0 is a wire). Used to carry a
// transaction's context past a unit of fixed latency; the data flops load only with a valid
// transaction, so idle cycles do not toggle them.
module leapcast_delay #(
  parameter int unsigned Width = 1,
  parameter int unsigned Depth = 1
) (
  input  logic              clk_i,
  input  logic              rst_ni,
  input  logic              valid_i,
  input  logic [Width-1:0]  data_i,
  output logic              valid_o,
  output logic [Width-1:0]  data_o
);
  if (Depth == 0) begin : g_wire
    assign valid_o = valid_i;
    assign data_o  = data_i;
  end else begin : g_regs
    logic             valid_q [Depth];
    logic [Width-1:0] data_q  [Depth];
    for (genvar s = 0; s < Depth; s++) begin : g_stage
      logic             valid_in;
      logic [Width-1:0] data_in;
      if (s == 0) begin : g_first
        assign valid_in = valid_i;
        assign data_in  = data_i;
      end else begin : g_next
        assign valid_in = valid_q[s-1];
        assign data_in  = data_q[s-1];
      end
      always_ff @(posedge clk_i or negedge rst_ni) begin
        if (!rst_ni) valid_q[s] <= 1'b0;
        else         valid_q[s] <= valid_in;
      end
      always_ff @(posedge clk_i) begin
        if (valid_in) data_q[s] <= data_in;
      end
    end
    assign valid_o = valid_q[Depth-1];
    assign data_o  = data_q[Depth-1];
  end
endmodule
