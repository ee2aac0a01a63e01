// Bank-port arbitration of one banked memory (voxel or distance) shared by the pipelines: each
// cycle a physical bank serves at most ports_i reads. Pipelines claim in rotating order
// (rot_i first, then rot_i + 1, ... modulo pipes_i); each takes what it still needs of every
// bank up to the budget left, so a request larger than one cycle's budget (a gradient block, or
// fewer physical banks than logical ones) completes over several cycles. need_i / grant_o hold
// 8 counts of NeedBits per pipeline, pipeline p at bits [p*8*NeedBits +: 8*NeedBits].
// rot_i < pipes_i (the frame top wraps it), so (rot_i + k) mod pipes_i is one conditional
// subtraction, not a divider. Combinational: it sits between the schedulers' need and issue.
module leapcast_bank_arb #(
  parameter int unsigned MaxPipes = 4,
  parameter int unsigned NeedBits = 5
) (
  input  logic [7:0]                       pipes_i,
  input  logic [7:0]                       rot_i,
  input  logic [6:0]                       ports_i,
  input  logic [MaxPipes*8*NeedBits-1:0]   need_i,
  output logic [MaxPipes*8*NeedBits-1:0]   grant_o
);
  // The claim order is a run-time rotation. Each claim first selects its pipeline's needs (a
  // MaxPipes-way mux), then takes from the budget once, so the budget passes through MaxPipes
  // compare-and-subtract steps; every index is a constant, so nothing becomes a shifter.
  always_comb begin
    logic [7:0] budget [8];
    logic [7:0] need [8];
    logic [7:0] give [8];
    int unsigned p;
    logic active;
    for (int b = 0; b < 8; b++) budget[b] = {1'b0, ports_i};
    grant_o = '0;
    for (int k = 0; k < int'(MaxPipes); k++) begin
      active = k < int'(pipes_i);
      p = int'(rot_i) + k;
      if (p >= int'(pipes_i)) p = p - int'(pipes_i);
      for (int b = 0; b < 8; b++) begin
        need[b] = '0;
        for (int q = 0; q < int'(MaxPipes); q++) begin
          if (p == q) need[b] = 8'(need_i[(q * 8 + b) * NeedBits +: NeedBits]);
        end
        give[b] = !active ? 8'd0 : need[b] < budget[b] ? need[b] : budget[b];
        budget[b] = budget[b] - give[b];
        for (int q = 0; q < int'(MaxPipes); q++) begin
          if (active && p == q) grant_o[(q * 8 + b) * NeedBits +: NeedBits] = give[b][NeedBits-1:0];
        end
      end
    end
  end
endmodule
