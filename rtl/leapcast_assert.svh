// Named assertions, after Ibex's prim_assert.sv: the label names the rule, so a failure reads
// "<hierarchy>.<Name> failed" and the comment above each use says why the rule holds. Include it
// inside `ifndef SYNTHESIS (Yosys never reads it). Each unit's clock and reset are clk_i, rst_ni.
//   `ASSERT(Name, prop)       prop holds at every rising clk_i edge outside reset
//   `ASSERT_INIT(Name, cond)  cond holds at time zero (a rule on parameters)
`ifndef LEAPCAST_ASSERT_SVH
`define LEAPCAST_ASSERT_SVH

`define ASSERT(__name, __prop) \
  __name: assert property (@(posedge clk_i) disable iff (!rst_ni) (__prop)) \
  else $error("%m failed");

`define ASSERT_INIT(__name, __cond) \
  initial begin : __name \
    assert (__cond) else $error("%m failed"); \
  end

`endif
