// The brick cache of one ray pipeline (memory=cache): tags, LRU state and in-flight fills of the
// cache that model/sc/src/voxel_cache.cpp (VoxelCache) models, cycle for cycle.
//
// The volume lives in DRAM as bricks of B^3 voxels (B = 2^brick_log2_i, bricks numbered x
// fastest); brick id sits at byte address id * 2 B^3. A lookup names a box of voxels [lo_i,
// hi_i] (clamped to the volume), which touches at most SPAN bricks per axis; the bricks are
// visited in z, y, x order, then those of the pf_n_i prefetch boxes (the first at [pf_lo_i,
// pf_hi_i], each next one pf_step_i further), each seeing the set state its predecessors in the
// same cycle left (so two bricks of one set behave as in sequence).
//   set   = (bx * 73856093 ^ by * 19349663 ^ bz * 83492791) mod sets_i: the bricks of a tile's
//           column, which share x and y, spread over every set;
//   LRU   = a rank per way (0 least recently used); the ways start ranked by index, which is the
//           order in which SystemC's zero stamps pick victims;
//   miss  = the rank-0 way takes the brick and a DRAM request leaves on dram_req_o, numbered in
//           issue order (the line keeps the number);
//   fills = fill_i pulses once per request, in issue order (the DRAM returns bursts in order), so
//           request n has arrived once done_q > n. A line hit while its fill is in flight makes
//           the lookup wait like a miss: the ray waits for the newest request its box needs
//           (need_o) and nothing is requested twice.
// The data array (64 banks, any 4x4x4 box in one access) is the harness's voxel memory behind
// the scheduler's voxel port; this module decides when that access may go.
module leapcast_brick_cache #(
  parameter int unsigned MaxWays = leapcast_hw_pkg::CACHE_WAYS,
  parameter int unsigned MaxSets = leapcast_hw_pkg::CACHE_BRICKS / leapcast_hw_pkg::CACHE_WAYS,
  parameter int unsigned MaxPrefetch = 4  // prefetch boxes per lookup (cache_prefetch_bricks)
) (
  input  logic                clk_i,
  input  logic                rst_ni,

  input  logic                start_i,       // a new frame: every line empty, numbering from 0
  input  logic [6:0]          ways_i,        // ways in use, 1..MaxWays
  input  logic [15:0]         sets_i,        // sets in use, a power of two <= MaxSets
  input  logic [2:0]          brick_log2_i,  // 1..4
  input  logic [3*32-1:0]     dims_i,

  // The access of the head of the voxel stage: its box, and the prefetch boxes ahead of it.
  input  logic                lookup_i,
  input  logic [3*18-1:0]     lo_i,          // signed voxel coordinates, inclusive
  input  logic [3*18-1:0]     hi_i,
  input  logic                prefetch_i,
  input  logic [2:0]          pf_n_i,        // prefetch boxes, 1..MaxPrefetch
  input  logic [3*18-1:0]     pf_lo_i,       // the first
  input  logic [3*18-1:0]     pf_hi_i,
  input  logic [3*18-1:0]     pf_step_i,     // from one to the next (signed)
  output logic                hit_o,         // every brick of the box is resident and arrived
  output logic [31:0]         need_o,        // else the request whose fill the ray waits for

  // The DRAM behind the cache: this cycle's requests in visiting order, their fills back.
  // Up to 8 bricks per box, the access's then the prefetches'.
  output logic [8*(1+MaxPrefetch)-1:0]    dram_req_o,
  output logic [8*(1+MaxPrefetch)*32-1:0] dram_addr_o,   // byte addresses
  input  logic                fill_i,
  output logic [31:0]         done_o,        // fills received (request n arrived: done_o > n)

  output logic [31:0]         cnt_brick_hits_o,
  output logic [31:0]         cnt_brick_misses_o,
  output logic [31:0]         cnt_access_hits_o,
  output logic [31:0]         cnt_access_misses_o,
  output logic [31:0]         cnt_prefetches_o
);
  localparam int SPAN = 2;                 // bricks per axis of a box (a 4-voxel box, B >= 4)
  localparam int BOX = SPAN * SPAN * SPAN;
  localparam int STEPS = BOX * (1 + int'(MaxPrefetch));  // the access's, then the prefetches'
  localparam int SETW = MaxSets > 1 ? $clog2(MaxSets) : 1;
  localparam int RANKW = MaxWays > 1 ? $clog2(MaxWays) : 1;

  // Lines, per set: valid, brick id, LRU rank, request number of the fill.
  logic [MaxSets-1:0][MaxWays-1:0]       val_q;
  logic [MaxWays*32-1:0]                 tag_q  [MaxSets];
  logic [MaxSets-1:0][MaxWays*RANKW-1:0] rank_q;
  logic [MaxWays*32-1:0]                 seq_q  [MaxSets];
  // A set's ranks at the start of a frame: way w has rank w.
  function automatic logic [MaxWays*RANKW-1:0] rank_init();
    for (int w = 0; w < int'(MaxWays); w++) rank_init[RANKW*w +: RANKW] = RANKW'(w);
  endfunction
  logic [31:0]              req_q, done_q;

  logic [31:0] done_eff;
  assign done_eff = done_q + 32'(fill_i);
  assign done_o = done_q;

  // The bricks of both boxes.
  logic              step_v   [STEPS];
  logic [31:0]       step_id  [STEPS];
  logic [SETW-1:0]   step_set [STEPS];
  logic [3*12-1:0]   step_span;  // bricks per axis of the access box, for the assertion
  always_comb begin
    logic [11:0] nb [3];
    logic [11:0] blo [3];
    logic [11:0] bhi [3];
    logic [11:0] bc [3];
    logic signed [17:0] c;
    logic [31:0] h;
    logic in;
    int j, d;
    step_span = '0;
    for (int a = 0; a < 3; a++) begin
      nb[a] = 12'((dims_i[32*a +: 32] + (32'd1 << brick_log2_i) - 32'd1) >> brick_log2_i);
    end
    for (int k = 0; k < STEPS; k++) begin
      step_v[k] = 1'b0;
      step_id[k] = '0;
      step_set[k] = '0;
    end
    for (int a = 0; a < 3; a++) begin
      blo[a] = '0;
      bhi[a] = '0;
      bc[a] = '0;
    end
    c = '0;
    h = '0;
    in = 1'b0;
    j = 0;
    d = 0;
    // Without a lookup no brick is visited (a prefetch comes only with one); skipping the walk
    // then changes nothing but spares the simulator the brick walks.
    if (lookup_i) for (int k = 0; k < STEPS; k++) begin
      j = k % BOX;
      d = k / BOX - 1;  // the prefetch box, -1 for the access
      in = k < BOX ? lookup_i : prefetch_i && d < int'(pf_n_i);
      for (int a = 0; a < 3; a++) begin
        c = $signed(k < BOX ? lo_i[18*a +: 18] : pf_lo_i[18*a +: 18]) +
            18'(d > 0 ? d : 0) * $signed(pf_step_i[18*a +: 18]);
        if (c < 0) c = '0;
        if (c > $signed(18'(dims_i[32*a +: 32]) - 18'sd1)) c = $signed(18'(dims_i[32*a +: 32])) - 18'sd1;
        blo[a] = 12'(c >>> brick_log2_i);
        c = $signed(k < BOX ? hi_i[18*a +: 18] : pf_hi_i[18*a +: 18]) +
            18'(d > 0 ? d : 0) * $signed(pf_step_i[18*a +: 18]);
        if (c < 0) c = '0;
        if (c > $signed(18'(dims_i[32*a +: 32]) - 18'sd1)) c = $signed(18'(dims_i[32*a +: 32])) - 18'sd1;
        bhi[a] = 12'(c >>> brick_log2_i);
        if (k == 0) step_span[12*a +: 12] = bhi[a] - blo[a] + 12'd1;
      end
      bc[0] = blo[0] + 12'(j % SPAN);
      bc[1] = blo[1] + 12'((j / SPAN) % SPAN);
      bc[2] = blo[2] + 12'(j / (SPAN * SPAN));
      for (int a = 0; a < 3; a++) if (bc[a] > bhi[a]) in = 1'b0;
      step_v[k] = in;
      step_id[k] = (32'(bc[2]) * 32'(nb[1]) + 32'(bc[1])) * 32'(nb[0]) + 32'(bc[0]);
      h = (32'(bc[0]) * 32'd73856093) ^ (32'(bc[1]) * 32'd19349663) ^ (32'(bc[2]) * 32'd83492791);
      step_set[k] = SETW'(h & (32'(sets_i) - 32'd1));
    end
  end

  // The bricks in order, each on the set state its predecessors left.
  logic [MaxWays-1:0]       aft_val  [STEPS];
  logic [MaxWays*32-1:0]    aft_tag  [STEPS];
  logic [MaxWays*RANKW-1:0] aft_rank [STEPS];
  logic [MaxWays*32-1:0]    aft_seq  [STEPS];
  logic [5:0]               n_req;
  logic                     wait_any;
  logic [5:0]               n_bhit, n_bmiss, n_pf;
  always_comb begin
    logic [MaxWays-1:0]       av [STEPS];
    logic [MaxWays*32-1:0]    at [STEPS];
    logic [MaxWays*RANKW-1:0] ar [STEPS];
    logic [MaxWays*32-1:0]    aq [STEPS];
    logic [MaxWays-1:0]       v;
    logic [MaxWays*32-1:0]    t;
    logic [MaxWays*RANKW-1:0] r;
    logic [MaxWays*32-1:0]    q;
    logic                     found;
    int unsigned              way, victim;
    logic [RANKW-1:0]         touched, top;
    logic [31:0]              seq;
    for (int k = 0; k < STEPS; k++) begin
      av[k] = '0;
      at[k] = '0;
      ar[k] = '0;
      aq[k] = '0;
    end
    touched = '0;
    n_req = '0;
    wait_any = 1'b0;
    need_o = '0;
    n_bhit = '0;
    n_bmiss = '0;
    n_pf = '0;
    dram_req_o = '0;
    dram_addr_o = '0;
    top = RANKW'(ways_i - 7'd1);
    v = '0;
    t = '0;
    r = '0;
    q = '0;
    found = 1'b0;
    way = 0;
    victim = 0;
    seq = '0;
    // Steps outside the boxes change no set (and are never forwarded): skipped.
    if (lookup_i) for (int k = 0; k < STEPS; k++) if (step_v[k]) begin
      v = val_q[step_set[k]];
      t = tag_q[step_set[k]];
      r = rank_q[step_set[k]];
      q = seq_q[step_set[k]];
      for (int m = 0; m < k; m++) begin
        if (step_v[m] && step_set[m] == step_set[k]) begin
          v = av[m];
          t = at[m];
          r = ar[m];
          q = aq[m];
        end
      end
      found = 1'b0;
      way = 0;
      victim = 0;
      for (int w = 0; w < int'(MaxWays); w++) begin
        if (w < int'(ways_i)) begin
          if (v[w] && t[32*w +: 32] == step_id[k]) begin
            found = 1'b1;
            way = w;
          end
          if (r[RANKW*w +: RANKW] == '0) victim = w;
        end
      end
      seq = q[32*way +: 32];
      if (step_v[k]) begin
        if (!found) begin
          way = victim;
          seq = req_q + 32'(n_req);
          v[way] = 1'b1;
          t[32*way +: 32] = step_id[k];
          q[32*way +: 32] = seq;
          dram_req_o[k] = 1'b1;
          dram_addr_o[32*k +: 32] = step_id[k] << (3 * int'(brick_log2_i) + 1);
          n_req = n_req + 6'd1;
        end
        touched = r[RANKW*way +: RANKW];
        for (int w = 0; w < int'(MaxWays); w++) begin
          if (w < int'(ways_i) && r[RANKW*w +: RANKW] > touched) begin
            r[RANKW*w +: RANKW] = r[RANKW*w +: RANKW] - RANKW'(1);
          end
        end
        r[RANKW*way +: RANKW] = top;
        if (k < BOX) begin
          if (found) n_bhit = n_bhit + 6'd1;
          else n_bmiss = n_bmiss + 6'd1;
          // Newer requests have later fills: the newest the box needs is the one to wait for.
          if (seq >= done_eff) begin
            if (!wait_any || seq > need_o) need_o = seq;
            wait_any = 1'b1;
          end
        end else if (!found) begin
          n_pf = n_pf + 6'd1;
        end
      end
      av[k] = v;
      at[k] = t;
      ar[k] = r;
      aq[k] = q;
    end
    for (int k = 0; k < STEPS; k++) begin
      aft_val[k] = av[k];
      aft_tag[k] = at[k];
      aft_rank[k] = ar[k];
      aft_seq[k] = aq[k];
    end
    hit_o = lookup_i && !wait_any;
  end

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      val_q <= '0;
      req_q <= '0;
      done_q <= '0;
      cnt_brick_hits_o <= '0;
      cnt_brick_misses_o <= '0;
      cnt_access_hits_o <= '0;
      cnt_access_misses_o <= '0;
      cnt_prefetches_o <= '0;
    end else if (start_i) begin
      val_q <= '0;
      req_q <= '0;
      done_q <= '0;
      cnt_brick_hits_o <= '0;
      cnt_brick_misses_o <= '0;
      cnt_access_hits_o <= '0;
      cnt_access_misses_o <= '0;
      cnt_prefetches_o <= '0;
    end else begin
      for (int d = 0; d <= int'(MaxPrefetch); d++) begin
        for (int j = 0; j < BOX; j++) begin
          if (step_v[d * BOX + j]) val_q[step_set[d * BOX + j]] <= aft_val[d * BOX + j];
        end
      end
      req_q <= req_q + 32'(n_req);
      done_q <= done_eff;
      cnt_brick_hits_o <= cnt_brick_hits_o + 32'(n_bhit);
      cnt_brick_misses_o <= cnt_brick_misses_o + 32'(n_bmiss);
      if (lookup_i) begin
        if (wait_any) cnt_access_misses_o <= cnt_access_misses_o + 32'd1;
        else cnt_access_hits_o <= cnt_access_hits_o + 32'd1;
      end
      cnt_prefetches_o <= cnt_prefetches_o + 32'(n_pf);
    end
  end

  // Tags, ranks and request numbers load with the lines they describe; a new frame re-ranks.
  always_ff @(posedge clk_i) begin
    if (start_i) begin
      rank_q <= {MaxSets{rank_init()}};
    end else begin
      // Box by box: loops short enough for the frame top's Verilator build to unroll (a
      // delayed assignment to an array must not sit in a loop it keeps).
      for (int d = 0; d <= int'(MaxPrefetch); d++) begin
        for (int j = 0; j < BOX; j++) begin
          if (step_v[d * BOX + j]) begin
            tag_q[step_set[d * BOX + j]] <= aft_tag[d * BOX + j];
            rank_q[step_set[d * BOX + j]] <= aft_rank[d * BOX + j];
            seq_q[step_set[d * BOX + j]] <= aft_seq[d * BOX + j];
          end
        end
      end
    end
  end

`ifndef SYNTHESIS
`include "leapcast_assert.svh"
  // The set index is a mask of the hash, and the rank encoding needs the ways it ranks.
  `ASSERT(SetsPowerOfTwo,
          lookup_i |-> sets_i != 0 && (sets_i & (sets_i - 16'd1)) == 0 && 32'(sets_i) <= MaxSets)
  `ASSERT(WaysInRange, lookup_i |-> ways_i >= 7'd1 && 32'(ways_i) <= MaxWays)
  // Only SPAN bricks per axis are visited: a wider box would silently skip bricks.
  `ASSERT(BoxSpansTwoBricks,
          lookup_i |-> step_span[0 +: 12] <= 12'(SPAN) && step_span[12 +: 12] <= 12'(SPAN) &&
                       step_span[24 +: 12] <= 12'(SPAN))
  // A fill answers a request: more fills than requests would mark bricks arrived too early.
  `ASSERT(FillAnswersRequest, fill_i |-> done_q < req_q)
`endif
endmodule
