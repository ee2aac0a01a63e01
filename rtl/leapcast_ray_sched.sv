// One ray pipeline: the ray scheduler with its ray slots, the per-ray operation sequence of
// dp::trace_ray (the Op enum of model/sc/src/pipeline.cpp), one datapath unit per stage, the cell
// and neighbourhood registers, and the memory request ports.
//
// Scheduling. Each slot holds one ray and its next operation. A slot whose operation is waiting
// carries the cycle it became ready (arr_q); each stage issues, every cycle, the waiting slot with
// the smallest (ready cycle, slot index): the order of a FIFO that takes the rays finishing in
// one cycle in slot order. A unit's result is written back in the cycle it leaves the unit, and
// the slot may issue its next operation in that same cycle: operands are forwarded from the
// write-back ports (the *_fw values), so an operation of latency L occupies its slot L cycles.
// Memory stages issue when the bank arbiter (leapcast_bank_arb) has granted every read; the
// memory answers on the *_rsp_* ports with the request's tag a fixed latency later.
module leapcast_ray_sched #(
  parameter int unsigned Slots = 64,
  parameter int unsigned MaxPrefetch = 4  // the brick cache's prefetch boxes per lookup
) (
  input  logic                clk_i,
  input  logic                rst_ni,

  // Frame control: start_i (one cycle, frame inputs stable from then to the end) initialises the
  // slots; cycle 0 of the frame is the cycle after it. now_i counts frame cycles.
  input  logic                start_i,
  input  logic                run_i,
  input  logic [31:0]         now_i,
  input  logic [7:0]          pipe_i,          // this pipeline's index
  input  logic [7:0]          pipes_i,         // pipelines in use (pixels interleave)
  input  logic [7:0]          slots_i,         // ray slots in use, <= Slots
  input  logic [3:0]          banks_i,         // physical banks 1, 2, 4 or 8
  input  logic                cell_reuse_i,
  input  logic                gradient_block_i,
  // memory=cache: the brick cache (leapcast_brick_cache) serves the voxel stage, one lookup a
  // cycle, and a central gradient's six neighbour cells come with the sample's cell.
  input  logic                cache_i,
  input  logic                prefetch_i,
  input  logic [2:0]          prefetch_bricks_i,  // boxes ahead, 1..MaxPrefetch
  input  logic [6:0]          ways_i,
  input  logic [15:0]         sets_i,
  input  logic [2:0]          brick_log2_i,
  input  logic [8:0]          ray_tile_i,      // 0: pixels interleaved; N: N wide tiles
  input  logic [8:0]          ray_tile_rows_i, // their height (0: N, square tiles)
  // ray_end_early: the loop test runs in the write-back of the operation that moved the index,
  // so a finished ray goes to its pixel write without a last trip through the position stage.
  input  logic                ray_end_early_i,
  // ray_wave_sync: a slot whose ray is written back waits for the pipeline's other rays; the
  // last one's write-back starts the next wave in every slot at once (model/sc start_wave).
  input  logic                ray_wave_sync_i,
  // memory=cache: miss slots (0..64). A lookup that misses issues anyway when a slot is free: the
  // ray parks there until its last fill, which hands it on without a second lookup turn.
  input  logic [6:0]          cache_miss_slots_i,

  // Frame registers.
  input  logic [15:0]         img_w_i,
  input  logic [15:0]         img_h_i,
  input  logic [1:0]          shading_i,       // 0 none, 1 diffuse, 2 phong
  input  logic                grad_cell_i,     // 0 central, 1 cell
  input  logic [1:0]          leap_i,          // 0 pure, 1 lossless, 2 paper
  input  logic                ert_i,
  input  logic [3*32-1:0]     dims_i,
  input  logic [3*32-1:0]     eye_i,
  input  logic [3*32-1:0]     dir_base_i,
  input  logic [3*32-1:0]     dir_du_i,
  input  logic [3*32-1:0]     dir_dv_i,
  input  logic [3*32-1:0]     org_du_i,
  input  logic [3*32-1:0]     org_dv_i,
  input  logic [3*32-1:0]     step_idx_i,
  input  logic [3*32-1:0]     grad_scale_i,
  input  logic [31:0]         margin_i,
  input  logic [31:0]         inv_step_i,
  input  logic [31:0]         ert_threshold_i,
  input  logic [15:0]         ka_i,
  input  logic [15:0]         kd_i,
  input  logic [15:0]         ks_i,

  // Bank arbitration: reads still needed per physical bank by the head of each memory stage,
  // and what the arbiter grants this cycle.
  output logic [8*5-1:0]      vox_need_o,
  input  logic [8*5-1:0]      vox_grant_i,
  output logic [8*5-1:0]      ds_need_o,
  input  logic [8*5-1:0]      ds_grant_i,

  // Voxel memory: up to seven cells of 8 bank words (a sample cell uses cell 0, a gradient
  // block cells 0-5, the cache's fused access the sample cell and its neighbours in 1-6).
  output logic                vox_req_o,
  output logic [7:0]          vox_req_tag_o,
  output logic [7*8*32-1:0]   vox_req_addr_o,
  output logic [7*8-1:0]      vox_req_valid_o,
  input  logic                vox_rsp_i,
  input  logic [7:0]          vox_rsp_tag_i,
  input  logic [7*8*16-1:0]   vox_rsp_data_i,   // bank order, invalid banks 0

  // memory=cache: the cache's DRAM requests (in order) and their fills.
  output logic [8*(1+MaxPrefetch)-1:0]    dram_req_o,
  output logic [8*(1+MaxPrefetch)*32-1:0] dram_addr_o,
  input  logic                fill_i,

  // Distance memory: one cell of 8 bank words (lossless reads one of them).
  output logic                ds_req_o,
  output logic [7:0]          ds_req_tag_o,
  output logic [8*32-1:0]     ds_req_addr_o,
  output logic [7:0]          ds_req_valid_o,
  input  logic                ds_rsp_i,
  input  logic [7:0]          ds_rsp_tag_i,
  input  logic [8*16-1:0]     ds_rsp_data_i,

  // Classification LUT and specular LUT.
  output logic                lut_req_o,
  output logic [7:0]          lut_req_tag_o,
  output logic [11:0]         lut_req_addr_o,
  input  logic                lut_rsp_i,
  input  logic [7:0]          lut_rsp_tag_i,
  input  logic [63:0]         lut_rsp_data_i,
  output logic                spec_req_o,
  output logic [7:0]          spec_req_tag_o,
  output logic [2*11-1:0]     spec_req_addr_o,
  input  logic                spec_rsp_i,
  input  logic [7:0]          spec_rsp_tag_i,
  input  logic [2*32-1:0]     spec_rsp_data_i,

  // Frame buffer.
  output logic                fb_we_o,
  output logic [31:0]         fb_addr_o,       // pixel index
  output logic [31:0]         fb_data_o,       // RGBA8, R in the low byte

  output logic                work_o,          // some stage has an operation waiting
  output logic                pixel_issue_o,   // a Pixel operation issued (a ray ends)
  output logic [63:0]         cnt_iterations_o,
  output logic [63:0]         cnt_samples_o,
  output logic [63:0]         cnt_shaded_o,
  output logic [63:0]         cnt_leaps_o,
  output logic [63:0]         cnt_hit_steps_o,
  output logic [31:0]         cnt_rays_o,
  output logic [31:0]         cnt_rays_hit_o,
  output logic [31:0]         cnt_terminated_o,
  output logic [31:0]         cnt_brick_hits_o,
  output logic [31:0]         cnt_brick_misses_o,
  output logic [31:0]         cnt_access_hits_o,
  output logic [31:0]         cnt_access_misses_o,
  output logic [31:0]         cnt_prefetches_o,
  // memory=cache with miss slots: misses parked in a miss slot, and voxel-stage turns spent on a
  // second try after a fill (sc::FrameCounters cache_miss_parks, cache_replays).
  output logic [31:0]         cnt_miss_parks_o,
  output logic [31:0]         cnt_replays_o,

  // Per-cycle strobes for the frame's priced counters, which the harness sums: the stages that
  // issue an operation this cycle (unit.<stage>.ops, ST_* order), whether this cycle's voxel
  // request is a gradient fetch, and the bank words it reads (the arbiter's need: the sample or
  // neighbour cell, or a gradient block less the words the slot holds).
  output logic [14:0]         stage_iss_o,
  output logic                vox_req_grad_o,
  output logic [7:0]          vox_req_reads_o
);
  // The operations of a ray, in trace_ray order, and the stage each runs on.
  localparam logic [4:0] OP_SETUP = 5'd0, OP_POSITION = 5'd1, OP_SKIP_ADDR = 5'd2,
      OP_DS_READ = 5'd3, OP_SKIP_DECIDE = 5'd4, OP_DS_ADDR = 5'd5, OP_DS_FETCH = 5'd6,
      OP_DS_INTERP = 5'd7, OP_ADDRESS = 5'd8, OP_VOX_FETCH = 5'd9, OP_INTERP = 5'd10,
      OP_CLASSIFY = 5'd11, OP_GRAD_ADDR = 5'd12, OP_GRAD_FETCH = 5'd13, OP_GRAD_INTERP = 5'd14,
      OP_GRADIENT = 5'd15, OP_SHADE_COS = 5'd16, OP_SPEC_READ = 5'd17, OP_SHADE = 5'd18,
      OP_COMPOSITE = 5'd19, OP_PIXEL = 5'd20;
  localparam int ST_SETUP = 0, ST_POSITION = 1, ST_SKIP = 2, ST_SKIP_DECIDE = 3, ST_DS_MEM = 4,
      ST_ADDRESS = 5, ST_VOX_MEM = 6, ST_INTERP = 7, ST_CLASSIFY = 8, ST_GRADIENT = 9,
      ST_SHADE_COS = 10, ST_SPEC = 11, ST_SHADE = 12, ST_COMPOSITE = 13, ST_PIXEL = 14;
  localparam int STAGES = 15;
  localparam int SW = $clog2(Slots);  // slot index bits
  if (SW > 8) begin : g_too_many_slots
    $error("the memory ports' slot tags are 8 bits: at most 256 slots");
  end
  localparam int TF = leapcast_hw_pkg::PAPER_T_FRAC_BITS;
  localparam int VF = leapcast_hw_pkg::VALUE_FRAC_BITS;
  localparam logic [4:0] VF5 = 5'(VF);  // unsigned: a signed port connection re-elaborates too
  localparam int ONE = 1 << leapcast_hw_pkg::POS_FRAC_BITS;
  localparam logic [10:0] SPEC_LAST = 11'(1 << leapcast_hw_pkg::SPEC_LUT_LOG2);
  localparam logic [1:0] LEAP_PURE = 2'd0, LEAP_LOSSLESS = 2'd1, LEAP_PAPER = 2'd2;
  localparam logic [1:0] SHADE_NONE = 2'd0, SHADE_PHONG = 2'd2;

  function automatic int stage_of(logic [4:0] op);
    unique case (op)
      OP_SETUP:                                 stage_of = ST_SETUP;
      OP_POSITION:                              stage_of = ST_POSITION;
      OP_SKIP_ADDR:                             stage_of = ST_SKIP;
      OP_SKIP_DECIDE:                           stage_of = ST_SKIP_DECIDE;
      OP_DS_READ, OP_DS_FETCH:                  stage_of = ST_DS_MEM;
      OP_DS_ADDR, OP_ADDRESS, OP_GRAD_ADDR:     stage_of = ST_ADDRESS;
      OP_VOX_FETCH, OP_GRAD_FETCH:              stage_of = ST_VOX_MEM;
      OP_DS_INTERP, OP_INTERP, OP_GRAD_INTERP:  stage_of = ST_INTERP;
      OP_CLASSIFY:                              stage_of = ST_CLASSIFY;
      OP_GRADIENT:                              stage_of = ST_GRADIENT;
      OP_SHADE_COS:                             stage_of = ST_SHADE_COS;
      OP_SPEC_READ:                             stage_of = ST_SPEC;
      OP_SHADE:                                 stage_of = ST_SHADE;
      OP_COMPOSITE:                             stage_of = ST_COMPOSITE;
      default:                                  stage_of = ST_PIXEL;
    endcase
  endfunction

  // Bank b of a cell holds corner b ^ parity; an invalid bank reads 0.
  function automatic logic [8*16-1:0] gather(logic [2:0] parity, logic [7:0] bv,
                                             logic [8*16-1:0] data);
    logic [8*16-1:0] c;
    logic [2:0] bk;
    for (int k = 0; k < 8; k++) begin
      bk = 3'(k) ^ parity;
      c[16*k +: 16] = bv[bk] ? data[16*int'(bk) +: 16] : 16'd0;
    end
    gather = c;
  endfunction

  // Where neighbour value n (+x, -x, +y, -y, +z, -z) sits in the gradient's {minus, plus} input.
  // Unsigned: Yosys 0.55 builds an invalid shift for a part-select write at a signed offset.
  function automatic logic [2:0] gin_slot(logic [2:0] n);
    gin_slot = {1'b0, n[2:1]} + (n[0] ? 3'd3 : 3'd0);
  endfunction

  // Reads of each physical bank (logical bank b lives in b mod banks).
  function automatic logic [8*5-1:0] cell_need(logic [7:0] bv, logic [3:0] banks);
    logic [8*5-1:0] n;
    logic [2:0] pb;
    n = '0;
    for (int b = 0; b < 8; b++) begin
      pb = 3'(b) & 3'(banks - 4'd1);
      if (bv[b]) n[5*pb +: 5] = n[5*pb +: 5] + 5'd1;
    end
    cell_need = n;
  endfunction

  // Tiled ray order (model/sc Pipeline::next_pixel): a cursor walks this pipeline's tiles
  // (pipe_i, pipe_i + pipes_i, ...) of t x th pixels in row order within each, past the parts of
  // the edge tiles that lie outside the image. It steps without dividing: it keeps the tile's
  // origin (x0 < the tiles' padded width, y0) and the pixel index itself, and moves to the next
  // tile by the frame's constant step (tile_step_t), carrying once from x into y.
  typedef struct packed {
    logic [16:0] x0;    // the tile's left column
    logic [31:0] y0;    // its top row (past the image's bottom edge once the tiles run out)
    logic [8:0]  ix;    // column within the tile
    logic [8:0]  iy;    // row within the tile
    logic [31:0] tb;    // y0 x image width (mod 2^32, as the pixel index)
    logic [31:0] pix;   // the pixel: (y0 + iy) x width + x0 + ix
  } tile_cur_t;
  // Per frame: the tiles' padded width (tiles_x x t), and the step of pipes_i tiles as whole tile
  // rows (q) and a remainder (r): x0 advances by r x t, y0 by q x th, tb by q x th x width.
  typedef struct packed {
    logic [16:0] wp;     // tiles_x x t
    logic [16:0] rx;     // r x t
    logic [31:0] qy;     // q x th
    logic [31:0] qtb;    // q x th x width
    logic [31:0] thw;    // th x width
  } tile_step_t;
  // Shift-subtract quotient and remainder of an 8-bit count by a tile count: only the frame's
  // constants divide (tiles of pipes_i and pipe_i), never the cursor.
  function automatic logic [15:0] divmod8(logic [7:0] n, logic [16:0] d);
    logic [17:0] rem;
    logic [7:0] q;
    rem = '0;
    q = '0;
    for (int i = 7; i >= 0; i--) begin
      rem = {rem[16:0], n[i]};
      if (rem >= 18'(d)) begin
        rem = rem - 18'(d);
        q[i] = 1'b1;
      end
    end
    divmod8 = {q, rem[7:0]};
  endfunction
  // ceil(w / t) for a 16-bit width and a 9-bit tile, by shift and subtract.
  function automatic logic [16:0] tiles_across(logic [15:0] w, logic [8:0] t);
    logic [16:0] n, q;
    logic [9:0] rem;
    n = 17'(w) + 17'(t) - 17'd1;
    rem = '0;
    q = '0;
    for (int i = 16; i >= 0; i--) begin
      rem = {rem[8:0], n[i]};
      if (rem >= 10'(t)) begin
        rem = rem - 10'(t);
        q[i] = 1'b1;
      end
    end
    tiles_across = q;
  endfunction
  // (Yosys 0.55 infers latches for struct members assigned in a function's branches, so these
  // build their results from locals and assign them whole.)
  function automatic tile_step_t tile_step(logic [15:0] w, logic [8:0] t, logic [8:0] th,
                                           logic [7:0] pipes);
    logic [16:0] tiles_x;
    logic [15:0] qr;
    logic [31:0] thw;
    tiles_x = tiles_across(w, t);
    qr = divmod8(pipes, tiles_x);
    thw = 32'(th) * 32'(w);
    tile_step = {17'(tiles_x * 17'(t)), 17'(qr[7:0]) * 17'(t), 32'(qr[15:8]) * 32'(th),
                 32'(qr[15:8]) * thw, thw};
  endfunction
  // The frame's first cursor: tile pipe_i, its top-left pixel.
  function automatic tile_cur_t tile_first(logic [15:0] w, logic [8:0] t, logic [8:0] th,
                                           logic [7:0] pipe);
    logic [15:0] qr;
    logic [16:0] x0;
    logic [31:0] y0, tb;
    qr = divmod8(pipe, tiles_across(w, t));
    x0 = 17'(qr[7:0]) * 17'(t);
    y0 = 32'(qr[15:8]) * 32'(th);
    tb = y0 * 32'(w);
    tile_first = {x0, y0, 9'd0, 9'd0, tb, tb + 32'(x0)};
  endfunction
  // Whether the cursor is on a tile: its tile row y0 / th < the tile rows, i.e. y0 < the image
  // height (and no tiles at all in an image of width 0).
  function automatic logic tile_more(logic [31:0] y0, logic [15:0] w, logic [15:0] h);
    tile_more = y0 < 32'(h) && w != '0;
  endfunction
  function automatic tile_cur_t tile_next(tile_cur_t c, tile_step_t k, logic [15:0] w,
                                          logic [15:0] h, logic [8:0] t, logic [8:0] th);
    logic [17:0] xs;
    logic [16:0] x0;
    logic [31:0] y0, tb, pix;
    logic [8:0] ix, iy;
    x0 = c.x0;
    y0 = c.y0;
    ix = c.ix;
    iy = c.iy;
    tb = c.tb;
    pix = c.pix;
    xs = 18'(c.x0) + 18'(k.rx);
    if (32'(c.ix) + 32'd1 < 32'(t) && 32'(c.x0) + 32'(c.ix) + 32'd1 < 32'(w)) begin
      ix = c.ix + 9'd1;
      pix = c.pix + 32'd1;
    end else if (32'(c.iy) + 32'd1 < 32'(th) && c.y0 + 32'(c.iy) + 32'd1 < 32'(h)) begin
      ix = '0;
      iy = c.iy + 9'd1;
      pix = c.pix - 32'(c.ix) + 32'(w);
    end else begin
      // pipes_i tiles on: q whole tile rows and r tiles across, carrying into y once at most.
      ix = '0;
      iy = '0;
      if (xs >= 18'(k.wp)) begin
        x0 = 17'(xs - 18'(k.wp));
        y0 = c.y0 + k.qy + 32'(th);
        tb = c.tb + k.qtb + k.thw;
      end else begin
        x0 = 17'(xs);
        y0 = c.y0 + k.qy;
        tb = c.tb + k.qtb;
      end
      pix = tb + 32'(x0);
    end
    tile_next = {x0, y0, ix, iy, tb, pix};
  endfunction

  // ---------------------------------------------------------------------------------------------
  // Slot state.
  // ---------------------------------------------------------------------------------------------
  logic              wait_q  [Slots];
  logic [31:0]       arr_q   [Slots];
  logic [4:0]        op_q    [Slots];
  logic [31:0]       pix_q   [Slots];
  logic [3*64-1:0]   org_q   [Slots];
  logic [3*32-1:0]   inc_q   [Slots];
  logic [3*32-1:0]   light_q [Slots];
  logic [39:0]       idx_q   [Slots];
  logic [39:0]       end_q   [Slots];
  logic [3*32-1:0]   pos_q   [Slots];
  logic [31:0]       t_q     [Slots];
  logic [2:0]        sab_q   [Slots];  // skip unit: bank and word of the nearest voxel
  logic [31:0]       saa_q   [Slots];
  logic [15:0]       ds_q    [Slots];
  logic              dsv_q   [Slots];
  logic [3*16-1:0]   base_q  [Slots];  // the sample cell
  logic [3*10-1:0]   w_q     [Slots];
  logic [2:0]        par_q   [Slots];
  logic [8*32-1:0]   ba_q    [Slots];
  logic [7:0]        bv_q    [Slots];
  logic [8*16-1:0]   cor_q   [Slots];  // the cell register
  logic              held_q  [Slots];
  logic [3*16-1:0]   hbase_q [Slots];
  logic [3*10-1:0]   xw_q    [Slots];  // the Ds cell (paper mode)
  logic [2:0]        xpar_q  [Slots];
  logic [8*32-1:0]   xba_q   [Slots];
  logic [7:0]        xbv_q   [Slots];
  logic [8*16-1:0]   xcor_q  [Slots];
  logic [6*3*10-1:0] nw_q    [Slots];  // the six neighbour cells (+x, -x, +y, -y, +z, -z)
  logic [6*3-1:0]    npar_q  [Slots];
  logic [6*8*32-1:0] nba_q   [Slots];
  logic [6*8-1:0]    nbv_q   [Slots];
  logic [6*8*16-1:0] ncor_q  [Slots];  // the neighbourhood register
  logic              bheld_q [Slots];
  logic [3*16-1:0]   bbase_q [Slots];
  logic [2:0]        gn_q    [Slots];
  logic [31:0]       val_q   [Slots];
  logic [4*16-1:0]   col_q   [Slots];
  logic [6*32-1:0]   gin_q   [Slots];  // plus x, y, z then minus x, y, z
  logic [3*32-1:0]   g_q     [Slots];
  logic [16:0]       cos_q   [Slots];
  logic [10:0]       sidx_q  [Slots];
  logic [5:0]        sfrac_q [Slots];
  logic [16:0]       slo_q   [Slots];
  logic [16:0]       shi_q   [Slots];
  logic [4*17-1:0]   acc_q   [Slots];
  logic              hit_q   [Slots];
  logic              filled_q[Slots];  // memory=cache: the fill it waited for has arrived
  logic              fwait_q [Slots];  // memory=cache: out of the queue, waiting for a fill
  logic [31:0]       need_q  [Slots];  // the request number of that fill
  logic              park_q  [Slots];  // memory=cache: in a miss slot, its fill not yet arrived
  logic              hold_q  [Slots];  // parked, its voxel data back, waiting for that fill
  logic [31:0]       next_pix_q;
  tile_cur_t         cur_q;            // ray_tile_i > 0: the cursor of the next pixel
  logic [31:0]       nxt_pix;          // the pixel the next ray takes
  // memory=cache with a central gradient: the six neighbour cells are addressed with the sample
  // cell, fetched with it in one cache access and interpolated with it (model/sc fused_gradient).
  logic              fused;
  assign fused = cache_i && shading_i != SHADE_NONE && !grad_cell_i;
  logic [31:0]       pix_count;
  assign pix_count = 32'(img_w_i) * 32'(img_h_i);

  // ---------------------------------------------------------------------------------------------
  // Units and their write-back ports (valid, slot tag, results).
  // ---------------------------------------------------------------------------------------------
  logic [STAGES-1:0] iss;        // stage s issues its selected slot this cycle
  // Packed, so that a stage's slot is a plain signal where it feeds a unit's port (Yosys
  // re-elaborates a module that connects an array word to a port, and fails on a derived one).
  logic [STAGES-1:0][SW-1:0] sel;
  logic [STAGES-1:0][4:0]    sel_op;

  // Tags through the fixed-latency units.
  logic       su_v, po_v, ka_v, kd_v, ad_v, tr_v, cx_v, cl_v, gr_v, co_v, sh_v, cm_v, px_v;
  logic [SW-1:0] su_t, po_t, ka_t, kd_t, ad_t, tr_t, cx_t, cl_t, gr_t, co_t, sh_t, cm_t, px_t;
  logic [4:0] ad_op, tr_op;

  // Ray set-up.
  logic            su_ray_valid;
  logic [3*64-1:0] su_org;
  logic [3*32-1:0] su_inc, su_light;
  logic [31:0]     su_begin, su_end;
  logic [31:0]     pix_fw;
  leapcast_ray_setup u_ray_setup (
    .clk_i, .rst_ni,
    .valid_i    (iss[ST_SETUP]),
    .pix_i      (pix_fw),
    .img_w_i, .img_h_i, .dims_i, .eye_i, .dir_base_i, .dir_du_i, .dir_dv_i, .org_du_i,
    .org_dv_i, .step_idx_i,
    .valid_o    (su_v),
    .ray_valid_o(su_ray_valid),
    .origin_o   (su_org),
    .inc_o      (su_inc),
    .light_o    (su_light),
    .i_begin_o  (su_begin),
    .i_end_o    (su_end)
  );
  logic unused_su_v;
  leapcast_delay #(.Width(SW), .Depth(leapcast_hw_pkg::RAY_SETUP_CYCLES)) u_su_tag (
    .clk_i, .rst_ni, .valid_i(iss[ST_SETUP]), .data_i(sel[ST_SETUP]), .valid_o(unused_su_v),
    .data_o(su_t)
  );

  // Position.
  logic [39:0]     idx_fw, end_fw;
  logic [3*64-1:0] org_fw;
  logic [3*32-1:0] inc_fw;
  logic            po_done;
  logic [31:0]     po_tt;
  logic [3*32-1:0] po_pos;
  leapcast_position u_position (
    .clk_i, .rst_ni,
    .valid_i (iss[ST_POSITION]),
    .paper_i (leap_i == LEAP_PAPER),
    .idx_i   (idx_fw),
    .end_i   (end_fw),
    .origin_i(org_fw),
    .inc_i   (inc_fw),
    .valid_o (po_v),
    .done_o  (po_done),
    .t_o     (po_tt),
    .pos_o   (po_pos)
  );
  logic unused_po_v;
  leapcast_delay #(.Width(SW), .Depth(leapcast_hw_pkg::POSITION_CYCLES)) u_po_tag (
    .clk_i, .rst_ni, .valid_i(iss[ST_POSITION]), .data_i(sel[ST_POSITION]),
    .valid_o(unused_po_v), .data_o(po_t)
  );

  // Skip unit: address channel and decision channel.
  logic [3*32-1:0] ska_pos_fw;
  logic            ka_inside;
  logic [2:0]      ka_bank;
  logic [31:0]     ka_addr;
  logic            skd_dsv_fw;
  logic [15:0]     skd_ds_fw;
  logic [31:0]     kd_adv;
  leapcast_skip_unit u_skip (
    .clk_i, .rst_ni,
    .addr_valid_i(iss[ST_SKIP]),
    .pos_i       (ska_pos_fw),
    .dims_i      ({dims_i[64 +: 11], dims_i[32 +: 11], dims_i[0 +: 11]}),
    .addr_valid_o(ka_v),
    .inside_o    (ka_inside),
    .bank_o      (ka_bank),
    .addr_o      (ka_addr),
    .valid_i     (iss[ST_SKIP_DECIDE]),
    .mode_i      (leap_i),
    .ds_valid_i  (skd_dsv_fw),
    .ds_i        (skd_ds_fw),
    .margin_i    (leap_i == LEAP_LOSSLESS ? margin_i : 32'd0),
    .inv_step_i,
    .valid_o     (kd_v),
    .advance_o   (kd_adv)
  );
  logic unused_ka_v, unused_kd_v;
  leapcast_delay #(.Width(SW), .Depth(leapcast_hw_pkg::SKIP_ADDR_CYCLES)) u_ka_tag (
    .clk_i, .rst_ni, .valid_i(iss[ST_SKIP]), .data_i(sel[ST_SKIP]), .valid_o(unused_ka_v),
    .data_o(ka_t)
  );
  leapcast_delay #(.Width(SW), .Depth(leapcast_hw_pkg::SKIP_CYCLES)) u_kd_tag (
    .clk_i, .rst_ni, .valid_i(iss[ST_SKIP_DECIDE]), .data_i(sel[ST_SKIP_DECIDE]),
    .valid_o(unused_kd_v), .data_o(kd_t)
  );

  // Sample addressing (sample cells, Ds cells and neighbour cells).
  logic [3*32-1:0] ad_pos_in;
  logic [3*16-1:0] ad_base;
  logic [3*10-1:0] ad_w;
  logic [2:0]      ad_par;
  logic [8*32-1:0] ad_ba;
  logic [7:0]      ad_bv;
  leapcast_sample_addr u_sample_addr (
    .clk_i, .rst_ni,
    .valid_i     (iss[ST_ADDRESS]),
    .pos_i       (ad_pos_in),
    .dims_i      ({dims_i[64 +: 11], dims_i[32 +: 11], dims_i[0 +: 11]}),
    .valid_o     (ad_v),
    .base_o      (ad_base),
    .w_o         (ad_w),
    .parity_o    (ad_par),
    .bank_addr_o (ad_ba),
    .bank_valid_o(ad_bv)
  );
  // memory=cache, fused gradient: six more address units, one per neighbour (instances below).
  logic [6*3*10-1:0] nb_ad_w;
  logic [6*3-1:0]    nb_ad_par;
  logic [6*8*32-1:0] nb_ad_ba;
  logic [6*8-1:0]    nb_ad_bv;
  // ... and six more interpolators.
  logic [6*32-1:0]   nb_tr_val;
  logic unused_ad_v;
  leapcast_delay #(.Width(5 + SW), .Depth(leapcast_hw_pkg::SAMPLE_ADDR_CYCLES)) u_ad_tag (
    .clk_i, .rst_ni, .valid_i(iss[ST_ADDRESS]), .data_i({sel_op[ST_ADDRESS], sel[ST_ADDRESS]}),
    .valid_o(unused_ad_v), .data_o({ad_op, ad_t})
  );

  // Trilinear interpolation (sample values, Ds values and neighbour values).
  logic [8*16-1:0] tr_cor_in;
  logic [3*10-1:0] tr_w_in;
  logic [31:0]     tr_val;
  leapcast_trilinear u_trilinear (
    .clk_i, .rst_ni,
    .valid_i        (iss[ST_INTERP]),
    .corners_i      (tr_cor_in),
    .w_i            (tr_w_in),
    .out_frac_bits_i(sel_op[ST_INTERP] == OP_DS_INTERP ? 5'd0 : VF5),
    .valid_o        (tr_v),
    .value_o        (tr_val)
  );
  logic unused_tr_v;
  leapcast_delay #(.Width(5 + SW), .Depth(leapcast_hw_pkg::TRILINEAR_CYCLES)) u_tr_tag (
    .clk_i, .rst_ni, .valid_i(iss[ST_INTERP]), .data_i({sel_op[ST_INTERP], sel[ST_INTERP]}),
    .valid_o(unused_tr_v), .data_o({tr_op, tr_t})
  );

  // Classification: index channel, LUT read (outside), classify channel.
  logic [31:0]     cls_val_fw;
  logic [11:0]     cx_idx;
  logic [4*16-1:0] cl_rgba;
  logic            cl_transp;
  leapcast_classifier u_classifier (
    .clk_i, .rst_ni,
    .idx_valid_i  (iss[ST_CLASSIFY]),
    .value_i      (cls_val_fw),
    .idx_valid_o  (cx_v),
    .lut_index_o  (cx_idx),
    .valid_i      (lut_rsp_i),
    .lut_word_i   (lut_rsp_data_i),
    .valid_o      (cl_v),
    .rgba_o       (cl_rgba),
    .transparent_o(cl_transp)
  );
  logic unused_cx_v, unused_cl_v;
  leapcast_delay #(.Width(SW), .Depth(leapcast_hw_pkg::LUT_INDEX_CYCLES)) u_cx_tag (
    .clk_i, .rst_ni, .valid_i(iss[ST_CLASSIFY]), .data_i(sel[ST_CLASSIFY]),
    .valid_o(unused_cx_v), .data_o(cx_t)
  );
  leapcast_delay #(.Width(SW), .Depth(leapcast_hw_pkg::CLASSIFY_CYCLES)) u_cl_tag (
    .clk_i, .rst_ni, .valid_i(lut_rsp_i), .data_i(lut_rsp_tag_i[SW-1:0]), .valid_o(unused_cl_v),
    .data_o(cl_t)
  );
  assign lut_req_o      = cx_v;
  assign lut_req_tag_o  = 8'(cx_t);
  assign lut_req_addr_o = cx_idx;

  // Gradient.
  logic [6*32-1:0] gr_gin_fw;
  logic [8*16-1:0] gr_cor;
  logic [3*10-1:0] gr_w;
  assign gr_cor = cor_q[sel[ST_GRADIENT]];
  assign gr_w = w_q[sel[ST_GRADIENT]];
  logic [3*32-1:0] gr_g;
  leapcast_gradient u_gradient (
    .clk_i, .rst_ni,
    .valid_i  (iss[ST_GRADIENT]),
    .mode_i   (grad_cell_i),
    .plus_i   (gr_gin_fw[0 +: 96]),
    .minus_i  (gr_gin_fw[96 +: 96]),
    .corners_i(gr_cor),
    .w_i      (gr_w),
    .valid_o  (gr_v),
    .g_o      (gr_g)
  );
  logic unused_gr_v;
  leapcast_delay #(.Width(SW), .Depth(leapcast_hw_pkg::GRADIENT_CYCLES)) u_gr_tag (
    .clk_i, .rst_ni, .valid_i(iss[ST_GRADIENT]), .data_i(sel[ST_GRADIENT]),
    .valid_o(unused_gr_v), .data_o(gr_t)
  );

  // Shader: cosine channel, specular read (outside), shade channel.
  logic [3*32-1:0] co_g_fw;
  logic [16:0]     co_cos;
  logic [10:0]     co_sidx;
  logic [5:0]      co_sfrac;
  logic [16:0]     sh_cos_fw, sh_slo_fw, sh_shi_fw;
  logic [5:0]      sh_sfrac_fw;
  logic [4*16-1:0] sh_rgba;
  logic [4*16-1:0] sh_col;
  assign sh_col = col_q[sel[ST_SHADE]];
  logic [3*18-1:0] co_light;
  always_comb begin
    for (int a = 0; a < 3; a++) co_light[18*a +: 18] = light_q[sel[ST_SHADE_COS]][32*a +: 18];
  end
  leapcast_shader u_shader (
    .clk_i, .rst_ni,
    .cos_valid_i (iss[ST_SHADE_COS]),
    .g_i         (co_g_fw),
    .grad_scale_i({grad_scale_i[64 +: 17], grad_scale_i[32 +: 17], grad_scale_i[0 +: 17]}),
    .light_i     (co_light),
    .cos_valid_o (co_v),
    .cos_o       (co_cos),
    .spec_index_o(co_sidx),
    .spec_frac_o (co_sfrac),
    .valid_i     (iss[ST_SHADE]),
    .mode_i      (shading_i),
    .rgba_i      (sh_col),
    .cos_i       (sh_cos_fw),
    .spec_lo_i   (sh_slo_fw),
    .spec_hi_i   (sh_shi_fw),
    .spec_frac_i (sh_sfrac_fw),
    .ka_i, .kd_i, .ks_i,
    .valid_o     (sh_v),
    .rgba_o      (sh_rgba)
  );
  logic unused_co_v, unused_sh_v;
  leapcast_delay #(.Width(SW), .Depth(leapcast_hw_pkg::SHADE_COSINE_CYCLES)) u_co_tag (
    .clk_i, .rst_ni, .valid_i(iss[ST_SHADE_COS]), .data_i(sel[ST_SHADE_COS]),
    .valid_o(unused_co_v), .data_o(co_t)
  );
  leapcast_delay #(.Width(SW), .Depth(leapcast_hw_pkg::SHADE_CYCLES)) u_sh_tag (
    .clk_i, .rst_ni, .valid_i(iss[ST_SHADE]), .data_i(sel[ST_SHADE]), .valid_o(unused_sh_v),
    .data_o(sh_t)
  );

  // Compositor: composite channel and pixel channel.
  logic [4*16-1:0] cm_col_fw;
  logic [4*17-1:0] cm_acc, px_acc_fw, cm_acc_in;
  assign cm_acc_in = acc_q[sel[ST_COMPOSITE]];
  logic            cm_term;
  logic [4*8-1:0]  px_pixel;
  leapcast_compositor u_compositor (
    .clk_i, .rst_ni,
    .valid_i        (iss[ST_COMPOSITE]),
    .acc_i          (cm_acc_in),
    .sample_i       (cm_col_fw),
    .ert_i,
    .ert_threshold_i(ert_threshold_i[16:0]),
    .valid_o        (cm_v),
    .acc_o          (cm_acc),
    .terminate_o    (cm_term),
    .pix_valid_i    (iss[ST_PIXEL]),
    .pix_acc_i      (px_acc_fw),
    .pix_valid_o    (px_v),
    .pixel_o        (px_pixel)
  );
  logic unused_cm_v, unused_px_v;
  leapcast_delay #(.Width(SW), .Depth(leapcast_hw_pkg::COMPOSITE_CYCLES)) u_cm_tag (
    .clk_i, .rst_ni, .valid_i(iss[ST_COMPOSITE]), .data_i(sel[ST_COMPOSITE]),
    .valid_o(unused_cm_v), .data_o(cm_t)
  );
  leapcast_delay #(.Width(SW), .Depth(leapcast_hw_pkg::PIXEL_CYCLES)) u_px_tag (
    .clk_i, .rst_ni, .valid_i(iss[ST_PIXEL]), .data_i(sel[ST_PIXEL]), .valid_o(unused_px_v),
    .data_o(px_t)
  );

  // ---------------------------------------------------------------------------------------------
  // Write-back: each port's next operation and new values.
  // ---------------------------------------------------------------------------------------------
  logic [39:0] step;
  assign step = leap_i == LEAP_PAPER ? 40'(1 << TF) : 40'd1;
  logic        ds_v, vx_v, sp_v;
  logic [SW-1:0] ds_t, vx_t, sp_t;
  assign ds_v = ds_rsp_i;
  assign ds_t = ds_rsp_tag_i[SW-1:0];
  assign vx_v = vox_rsp_i;
  assign vx_t = vox_rsp_tag_i[SW-1:0];
  assign sp_v = spec_rsp_i;
  assign sp_t = spec_rsp_tag_i[SW-1:0];

  logic [4:0]  su_next, po_next, ka_next, kd_next, ad_next, ds_next, vx_next, tr_next, cl_next;
  logic [4:0]  gr_next, co_next, sp_next, sh_next, cm_next;
  logic [39:0] su_idx, kd_idx, cl_idx, cm_idx;
  logic [2:0]  ad_gn, tr_gn;
  logic        ad_reuse;
  logic        new_ray;
  logic        wave;       // ray_wave_sync: this write-back ends the wave's last ray
  logic [8:0]  live_q;     // rays taken and not yet written back
  assign wave = ray_wave_sync_i && px_v && live_q == 9'd1;
  logic [15:0] ds_word;
  logic [8*16-1:0]   vx_cor;
  logic [6*8*16-1:0] vx_ncor;
  logic [39:0] su_end40;
  always_comb begin
    su_idx  = leap_i == LEAP_PAPER ? {su_begin, 8'd0} : {8'd0, su_begin};
    su_end40 = leap_i == LEAP_PAPER ? {su_end, 8'd0} : {8'd0, su_end};
    su_next = !su_ray_valid                         ? OP_PIXEL :
              ray_end_early_i && su_idx > su_end40  ? OP_PIXEL : OP_POSITION;

    po_next = po_done                    ? OP_PIXEL :
              leap_i == LEAP_LOSSLESS    ? OP_SKIP_ADDR :
              leap_i == LEAP_PAPER       ? OP_DS_ADDR : OP_ADDRESS;
    ka_next = ka_inside ? OP_DS_READ : OP_SKIP_DECIDE;
    kd_idx  = idx_q[kd_t] + {8'd0, kd_adv};
    kd_next = kd_adv == 0                                   ? OP_ADDRESS :
              ray_end_early_i && kd_idx > end_q[kd_t]       ? OP_PIXEL : OP_POSITION;

    ad_gn = gn_q[ad_t];
    ad_reuse = 1'b0;
    unique case (ad_op)
      OP_DS_ADDR: ad_next = OP_DS_FETCH;
      OP_ADDRESS: begin
        ad_reuse = cell_reuse_i && held_q[ad_t] && ad_base == hbase_q[ad_t];
        ad_next = ad_reuse ? OP_INTERP : OP_VOX_FETCH;
      end
      default: begin  // OP_GRAD_ADDR
        if (!gradient_block_i) begin
          ad_next = OP_GRAD_FETCH;
        end else if (gn_q[ad_t] == 3'd5) begin
          ad_gn = 3'd0;
          ad_reuse = cell_reuse_i && bheld_q[ad_t] && base_q[ad_t] == bbase_q[ad_t];
          ad_next = ad_reuse ? OP_GRAD_INTERP : OP_GRAD_FETCH;
        end else begin
          ad_gn = gn_q[ad_t] + 3'd1;
          ad_next = OP_GRAD_ADDR;
        end
      end
    endcase

    ds_word = ds_rsp_data_i[16*sab_q[ds_t] +: 16];
    ds_next = op_q[ds_t] == OP_DS_READ ? OP_SKIP_DECIDE : OP_DS_INTERP;

    vx_next = op_q[vx_t] == OP_VOX_FETCH ? OP_INTERP : OP_GRAD_INTERP;
    vx_cor = gather(par_q[vx_t], bv_q[vx_t], vox_rsp_data_i[0 +: 128]);
    vx_ncor = ncor_q[vx_t];
    if (fused) begin
      for (int n = 0; n < 6; n++) begin
        vx_ncor[128*n +: 128] = gather(npar_q[vx_t][3*n +: 3], nbv_q[vx_t][8*n +: 8],
                                       vox_rsp_data_i[128*(n + 1) +: 128]);
      end
    end else if (gradient_block_i) begin
      for (int n = 0; n < 6; n++) begin
        vx_ncor[128*n +: 128] = gather(npar_q[vx_t][3*n +: 3], nbv_q[vx_t][8*n +: 8],
                                       vox_rsp_data_i[128*n +: 128]);
      end
    end else begin
      vx_ncor[128*gn_q[vx_t] +: 128] = gather(npar_q[vx_t][3*gn_q[vx_t] +: 3],
                                              nbv_q[vx_t][8*gn_q[vx_t] +: 8],
                                              vox_rsp_data_i[0 +: 128]);
    end

    tr_gn = gn_q[tr_t] + 3'd1;
    unique case (tr_op)
      OP_DS_INTERP: tr_next = OP_SKIP_DECIDE;
      OP_INTERP:    tr_next = OP_CLASSIFY;
      default:      tr_next = gn_q[tr_t] == 3'd5 ? OP_GRADIENT :
                              gradient_block_i   ? OP_GRAD_INTERP : OP_GRAD_ADDR;
    endcase

    cl_idx  = idx_q[cl_t] + step;
    cl_next = cl_transp                ? (ray_end_early_i && cl_idx > end_q[cl_t] ? OP_PIXEL
                                                                                : OP_POSITION) :
              shading_i == SHADE_NONE  ? OP_COMPOSITE :
              fused                    ? OP_GRADIENT :
              !grad_cell_i             ? OP_GRAD_ADDR : OP_GRADIENT;
    gr_next = OP_SHADE_COS;
    co_next = shading_i == SHADE_PHONG ? OP_SPEC_READ : OP_SHADE;
    sp_next = OP_SHADE;
    sh_next = OP_COMPOSITE;
    cm_idx  = idx_q[cm_t] + step;
    cm_next = (ert_i && cm_term)                           ? OP_PIXEL :
              ray_end_early_i && cm_idx > end_q[cm_t]        ? OP_PIXEL : OP_POSITION;
    new_ray = ray_tile_i != '0 ? tile_more(cur_q.y0, img_w_i, img_h_i)
                               : next_pix_q < pix_count;
  end

  // ---------------------------------------------------------------------------------------------
  // Operands of the selected slots, forwarded from this cycle's write-backs.
  // ---------------------------------------------------------------------------------------------
  logic [3*32-1:0] ad_pos_fw, nb_pos;
  logic [2:0]      gn_ad_fw, gn_vx_fw, gn_tr_fw;
  logic [3*10-1:0] nw_sel;
  logic [8*32-1:0] vx_ba_fw, dsf_ba_fw;
  logic [7:0]      vx_bv_fw, dsf_bv_fw;
  logic [6*8*32-1:0] blk_ba_fw;
  logic [6*8-1:0]    blk_bv_fw;
  logic [6*8*16-1:0] tr_ncor_fw;
  logic [6*3*10-1:0] tr_nw_fw;
  logic [6*8*32-1:0] fu_ba_fw;
  logic [6*8-1:0]    fu_bv_fw;
  logic [3*16-1:0]   vx_base_fw;
  always_comb begin
    logic [SW-1:0] s;
    // Setup: the pixel a finished ray's slot takes next.
    s = sel[ST_SETUP];
    pix_fw = wave ? start_pix[s] : (px_v && px_t == s) ? nxt_pix : pix_q[s];

    // Position: the loop index and the ray state.
    s = sel[ST_POSITION];
    idx_fw = idx_q[s];
    end_fw = end_q[s];
    org_fw = org_q[s];
    inc_fw = inc_q[s];
    if (su_v && su_t == s) begin
      idx_fw = su_idx;
      end_fw = su_end40;
      org_fw = su_org;
      inc_fw = su_inc;
    end
    if (kd_v && kd_t == s) idx_fw = kd_idx;
    if (cl_v && cl_t == s) idx_fw = cl_idx;
    if (cm_v && cm_t == s) idx_fw = cm_idx;

    s = sel[ST_SKIP];
    ska_pos_fw = (po_v && po_t == s) ? po_pos : pos_q[s];

    s = sel[ST_SKIP_DECIDE];
    skd_dsv_fw = dsv_q[s];
    skd_ds_fw = ds_q[s];
    if (ka_v && ka_t == s) begin
      skd_dsv_fw = ka_inside;
      skd_ds_fw = 16'd0;
    end
    if (ds_v && ds_t == s) begin
      skd_dsv_fw = 1'b1;
      skd_ds_fw = ds_word;
    end
    if (tr_v && tr_t == s) begin
      skd_dsv_fw = 1'b1;
      skd_ds_fw = tr_val[15:0];
    end

    // Address: the sample position, or a neighbour of it.
    s = sel[ST_ADDRESS];
    ad_pos_fw = (po_v && po_t == s) ? po_pos : pos_q[s];
    gn_ad_fw = gn_q[s];
    if (ad_v && ad_t == s) gn_ad_fw = ad_gn;
    if (tr_v && tr_t == s) gn_ad_fw = tr_gn;
    if (cl_v && cl_t == s) gn_ad_fw = 3'd0;
    nb_pos = pos_q[s];
    nb_pos[32*gn_ad_fw[2:1] +: 32] = pos_q[s][32*gn_ad_fw[2:1] +: 32] +
                                        (gn_ad_fw[0] ? -32'(ONE) : 32'(ONE));
    ad_pos_in = sel_op[ST_ADDRESS] == OP_GRAD_ADDR ? nb_pos : ad_pos_fw;

    // Voxel fetch: the cell just addressed.
    s = sel[ST_VOX_MEM];
    gn_vx_fw = (ad_v && ad_t == s) ? ad_gn : gn_q[s];
    blk_ba_fw = nba_q[s];
    blk_bv_fw = nbv_q[s];
    if (ad_v && ad_t == s && ad_op == OP_GRAD_ADDR) begin
      blk_ba_fw[256*gn_q[s] +: 256] = ad_ba;
      blk_bv_fw[8*gn_q[s] +: 8] = ad_bv;
    end
    fu_ba_fw = (ad_v && ad_t == s && ad_op == OP_ADDRESS) ? nb_ad_ba : nba_q[s];
    fu_bv_fw = (ad_v && ad_t == s && ad_op == OP_ADDRESS) ? nb_ad_bv : nbv_q[s];
    vx_base_fw = (ad_v && ad_t == s) ? ad_base : base_q[s];
    if (sel_op[ST_VOX_MEM] == OP_VOX_FETCH) begin
      vx_ba_fw = (ad_v && ad_t == s) ? ad_ba : ba_q[s];
      vx_bv_fw = (ad_v && ad_t == s) ? ad_bv : bv_q[s];
    end else begin
      vx_ba_fw = blk_ba_fw[256*gn_vx_fw +: 256];
      vx_bv_fw = blk_bv_fw[8*gn_vx_fw +: 8];
    end

    s = sel[ST_DS_MEM];
    dsf_ba_fw = (ad_v && ad_t == s) ? ad_ba : xba_q[s];
    dsf_bv_fw = (ad_v && ad_t == s) ? ad_bv : xbv_q[s];

    // Interpolation: the cell's corners and weights.
    s = sel[ST_INTERP];
    gn_tr_fw = gn_q[s];
    if (tr_v && tr_t == s) gn_tr_fw = tr_gn;
    if (ad_v && ad_t == s) gn_tr_fw = ad_gn;
    tr_ncor_fw = (vx_v && vx_t == s) ? vx_ncor : ncor_q[s];
    tr_nw_fw = (ad_v && ad_t == s && ad_op == OP_ADDRESS) ? nb_ad_w : nw_q[s];
    nw_sel = nw_q[s][30*gn_tr_fw +: 30];
    if (ad_v && ad_t == s && ad_op == OP_GRAD_ADDR && gn_q[s] == gn_tr_fw) nw_sel = ad_w;
    unique case (sel_op[ST_INTERP])
      OP_DS_INTERP: begin
        tr_cor_in = (ds_v && ds_t == s) ? gather(xpar_q[s], xbv_q[s], ds_rsp_data_i) : xcor_q[s];
        tr_w_in = xw_q[s];
      end
      OP_INTERP: begin
        tr_cor_in = (vx_v && vx_t == s) ? vx_cor : cor_q[s];
        tr_w_in = (ad_v && ad_t == s) ? ad_w : w_q[s];
      end
      default: begin
        tr_cor_in = tr_ncor_fw[128*gn_tr_fw +: 128];
        tr_w_in = nw_sel;
      end
    endcase

    s = sel[ST_CLASSIFY];
    cls_val_fw = (tr_v && tr_t == s) ? tr_val : val_q[s];

    s = sel[ST_GRADIENT];
    gr_gin_fw = gin_q[s];
    if (tr_v && tr_t == s && tr_op == OP_GRAD_INTERP) begin
      gr_gin_fw[32*gin_slot(gn_q[s]) +: 32] = tr_val;
    end

    s = sel[ST_SHADE_COS];
    co_g_fw = (gr_v && gr_t == s) ? gr_g : g_q[s];

    s = sel[ST_SHADE];
    sh_cos_fw = (co_v && co_t == s) ? co_cos : cos_q[s];
    sh_sfrac_fw = (co_v && co_t == s) ? co_sfrac : sfrac_q[s];
    sh_slo_fw = (co_v && co_t == s) ? 17'd0 : slo_q[s];
    sh_shi_fw = (co_v && co_t == s) ? 17'd0 : shi_q[s];
    if (sp_v && sp_t == s) begin
      sh_slo_fw = spec_rsp_data_i[0 +: 17];
      sh_shi_fw = spec_rsp_data_i[32 +: 17];
    end

    s = sel[ST_COMPOSITE];
    cm_col_fw = col_q[s];
    if (cl_v && cl_t == s) cm_col_fw = cl_rgba;
    if (sh_v && sh_t == s) cm_col_fw = sh_rgba;

    s = sel[ST_PIXEL];
    px_acc_fw = (cm_v && cm_t == s) ? cm_acc : acc_q[s];
  end

  // memory=cache, fused gradient: the neighbour cells of the sample (+x, -x, +y, -y, +z, -z),
  // addressed in the sample's Address operation and interpolated in its Interp operation.
  for (genvar n = 0; n < 6; n++) begin : g_nb
    logic [3*32-1:0] pos;
    logic [3*16-1:0] nb_unused_base;
    logic            nb_unused_ad_v, nb_unused_tr_v;
    always_comb begin
      pos = ad_pos_fw;
      pos[32*(n/2) +: 32] = ad_pos_fw[32*(n/2) +: 32] + (n % 2 == 1 ? -32'(ONE) : 32'(ONE));
    end
    leapcast_sample_addr u_sample_addr (
      .clk_i, .rst_ni,
      .valid_i     (iss[ST_ADDRESS]),
      .pos_i       (pos),
      .dims_i      ({dims_i[64 +: 11], dims_i[32 +: 11], dims_i[0 +: 11]}),
      .valid_o     (nb_unused_ad_v),
      .base_o      (nb_unused_base),
      .w_o         (nb_ad_w[30*n +: 30]),
      .parity_o    (nb_ad_par[3*n +: 3]),
      .bank_addr_o (nb_ad_ba[256*n +: 256]),
      .bank_valid_o(nb_ad_bv[8*n +: 8])
    );
    leapcast_trilinear u_trilinear (
      .clk_i, .rst_ni,
      .valid_i        (iss[ST_INTERP]),
      .corners_i      (tr_ncor_fw[128*n +: 128]),
      .w_i            (tr_nw_fw[30*n +: 30]),
      .out_frac_bits_i(VF5),
      .valid_o        (nb_unused_tr_v),
      .value_o        (nb_tr_val[32*n +: 32])
    );
  end

  // The brick cache's answer to the voxel stage's head (instance below the memory stages).
  logic        c_lookup, c_hit, c_miss, c_park;
  logic [31:0] c_need, c_done;
  // The fill of request need_q arrives this cycle: a parked ray leaves its miss slot.
  logic        arrive [Slots];
  logic [6:0]  n_parked;  // miss slots taken this cycle, less those whose fill arrives now
  always_comb begin
    n_parked = '0;
    for (int k = 0; k < int'(Slots); k++) begin
      arrive[k] = fill_i && c_done == need_q[k];
      if (park_q[k] && !arrive[k]) n_parked = n_parked + 7'd1;
    end
  end

  // ---------------------------------------------------------------------------------------------
  // Selection: per stage the waiting slot with the smallest (ready cycle, index).
  // ---------------------------------------------------------------------------------------------
  logic [4:0]  op_eff  [Slots];
  logic        wait_eff[Slots];
  logic [31:0] arr_eff [Slots];
  logic [STAGES-1:0] cand;
  always_comb begin
    logic [31:0] best [STAGES];
    logic [3:0] st;
    for (int k = 0; k < int'(Slots); k++) begin
      op_eff[k] = op_q[k];
      wait_eff[k] = wait_q[k];
      arr_eff[k] = arr_q[k];
    end
    if (su_v) begin op_eff[su_t] = su_next; wait_eff[su_t] = 1'b1; arr_eff[su_t] = now_i; end
    if (po_v) begin op_eff[po_t] = po_next; wait_eff[po_t] = 1'b1; arr_eff[po_t] = now_i; end
    if (ka_v) begin op_eff[ka_t] = ka_next; wait_eff[ka_t] = 1'b1; arr_eff[ka_t] = now_i; end
    if (ds_v) begin op_eff[ds_t] = ds_next; wait_eff[ds_t] = 1'b1; arr_eff[ds_t] = now_i; end
    if (kd_v) begin op_eff[kd_t] = kd_next; wait_eff[kd_t] = 1'b1; arr_eff[kd_t] = now_i; end
    if (ad_v) begin op_eff[ad_t] = ad_next; wait_eff[ad_t] = 1'b1; arr_eff[ad_t] = now_i; end
    if (vx_v) begin
      op_eff[vx_t] = vx_next;
      // A parked ray's data are back before its fill: it waits for the fill (hold_d below).
      wait_eff[vx_t] = !(park_q[vx_t] && !arrive[vx_t]);
      arr_eff[vx_t] = now_i;
    end
    if (tr_v) begin op_eff[tr_t] = tr_next; wait_eff[tr_t] = 1'b1; arr_eff[tr_t] = now_i; end
    if (cl_v) begin op_eff[cl_t] = cl_next; wait_eff[cl_t] = 1'b1; arr_eff[cl_t] = now_i; end
    if (gr_v) begin op_eff[gr_t] = gr_next; wait_eff[gr_t] = 1'b1; arr_eff[gr_t] = now_i; end
    if (co_v) begin op_eff[co_t] = co_next; wait_eff[co_t] = 1'b1; arr_eff[co_t] = now_i; end
    if (sp_v) begin op_eff[sp_t] = sp_next; wait_eff[sp_t] = 1'b1; arr_eff[sp_t] = now_i; end
    if (sh_v) begin op_eff[sh_t] = sh_next; wait_eff[sh_t] = 1'b1; arr_eff[sh_t] = now_i; end
    if (cm_v) begin op_eff[cm_t] = cm_next; wait_eff[cm_t] = 1'b1; arr_eff[cm_t] = now_i; end
    if (px_v) begin
      op_eff[px_t] = OP_SETUP;
      wait_eff[px_t] = new_ray && !ray_wave_sync_i;
      arr_eff[px_t] = now_i;
    end
    if (wave) begin
      for (int k = 0; k < int'(Slots); k++) begin
        op_eff[k] = OP_SETUP;
        wait_eff[k] = k < int'(slots_i) && start_ok[k];
        arr_eff[k] = now_i;
      end
    end
    // A fill forwards its brick to the rays that waited for it: they rejoin the voxel stage's
    // queue in the cycle it arrives, as a write-back would.
    for (int k = 0; k < int'(Slots); k++) begin
      if ((fwait_q[k] || hold_q[k]) && arrive[k]) begin
        wait_eff[k] = 1'b1;
        arr_eff[k] = now_i;
      end
    end
    cand = '0;
    for (int k = 0; k < STAGES; k++) begin
      best[k] = '1;
      sel[k] = '0;
    end
    for (int k = 0; k < int'(Slots); k++) begin
      st = 4'(stage_of(op_eff[k]));
      if (run_i && wait_eff[k] && (!cand[st] || arr_eff[k] < best[st])) begin
        cand[st] = 1'b1;
        best[st] = arr_eff[k];
        sel[st] = SW'(k);
      end
    end
    for (int k = 0; k < STAGES; k++) sel_op[k] = op_eff[sel[k]];
  end
  assign work_o = |cand;

  // The scheduler state of the next cycle: the write-backs, less the slots that issue, or the
  // frame's first rays at START (slot k of pipeline p takes pixel p + k P).
  logic [4:0]  op_d  [Slots];
  logic        wait_d[Slots];
  logic [31:0] arr_d [Slots];
  logic [31:0] pix_d [Slots];
  logic        filled_d[Slots];
  logic        fwait_d [Slots];
  logic [31:0] need_d  [Slots];
  logic        park_d  [Slots];
  logic        hold_d  [Slots];
  // The frame's first pixels: slot k takes the pipeline's k-th; the cursor after them.
  logic [31:0] start_pix [Slots];
  logic        start_ok  [Slots];
  tile_cur_t   start_cur;
  logic [8:0]  n_take;     // slots that take a ray at START or at a wave's start
  // The tile's width and height, 1 when pixels interleave (no division by zero).
  logic [8:0]  tile_t, tile_h;
  assign tile_t = ray_tile_i == '0 ? 9'd1 : ray_tile_i;
  assign tile_h = ray_tile_i == '0 ? 9'd1 : ray_tile_rows_i == '0 ? ray_tile_i : ray_tile_rows_i;
  tile_step_t  tstep;
  assign tstep = tile_step(img_w_i, tile_t, tile_h, pipes_i);
  // The same at a wave's start (ray_wave_sync): slot k takes the k-th pixel from the cursor.
  // Computed only then: the cursor moves with every ray.
  always_comb begin
    logic [31:0] pix0;
    tile_cur_t cur;
    cur = start_i ? tile_first(img_w_i, tile_t, tile_h, pipe_i) : cur_q;
    pix0 = start_i ? 32'(pipe_i) : next_pix_q;
    n_take = '0;
    for (int k = 0; k < int'(Slots); k++) begin
      start_pix[k] = '0;
      start_ok[k] = 1'b0;
    end
    if (start_i || wave) begin
      for (int k = 0; k < int'(Slots); k++) begin
        if (ray_tile_i == '0) begin
          start_pix[k] = pix0 + 32'(k) * 32'(pipes_i);
          start_ok[k] = start_pix[k] < pix_count;
        end else begin
          start_pix[k] = cur.pix;
          start_ok[k] = tile_more(cur.y0, img_w_i, img_h_i);
          if (k < int'(slots_i)) begin
            cur = tile_next(cur, tstep, img_w_i, img_h_i, tile_t, tile_h);
          end
        end
        if (k < int'(slots_i) && start_ok[k]) n_take = n_take + 9'd1;
      end
    end
    start_cur = cur;
  end
  assign nxt_pix = ray_tile_i != '0 ? cur_q.pix : next_pix_q;

  always_comb begin
    for (int k = 0; k < int'(Slots); k++) begin
      op_d[k] = op_eff[k];
      wait_d[k] = wait_eff[k];
      arr_d[k] = arr_eff[k];
      pix_d[k] = wave ? start_pix[k] : pix_q[k];
      filled_d[k] = filled_q[k];
      fwait_d[k] = fwait_q[k];
      need_d[k] = need_q[k];
      park_d[k] = park_q[k];
      hold_d[k] = hold_q[k];
    end
    for (int st = 0; st < STAGES; st++) begin
      if (iss[st]) wait_d[sel[st]] = 1'b0;
    end
    for (int k = 0; k < int'(Slots); k++) begin
      if (fwait_q[k] && arrive[k]) fwait_d[k] = 1'b0;
      if (arrive[k]) begin
        park_d[k] = 1'b0;
        hold_d[k] = 1'b0;
      end
    end
    if (vx_v && park_q[vx_t] && !arrive[vx_t]) hold_d[vx_t] = 1'b1;
    // A miss with a miss slot free issues (the port's access reads the resident bricks) and
    // parks the ray until the fill it needs.
    if (c_park) begin
      park_d[sel[ST_VOX_MEM]] = 1'b1;
      need_d[sel[ST_VOX_MEM]] = c_need;
    end
    // A miss takes the ray out of the queue until its last brick arrives; the lookup was this
    // cycle's use of the cache port, and the ray's next try needs none.
    if (c_miss && !c_park) begin
      wait_d[sel[ST_VOX_MEM]] = 1'b0;
      fwait_d[sel[ST_VOX_MEM]] = 1'b1;
      filled_d[sel[ST_VOX_MEM]] = 1'b1;
      need_d[sel[ST_VOX_MEM]] = c_need;
    end
    if (iss[ST_VOX_MEM]) filled_d[sel[ST_VOX_MEM]] = 1'b0;
    if (px_v && !wave) pix_d[px_t] = nxt_pix;
    if (start_i) begin
      for (int k = 0; k < int'(Slots); k++) begin
        op_d[k] = OP_SETUP;
        filled_d[k] = 1'b0;
        fwait_d[k] = 1'b0;
        park_d[k] = 1'b0;
        hold_d[k] = 1'b0;
        wait_d[k] = k < int'(slots_i) && start_ok[k];
        arr_d[k] = '0;
        pix_d[k] = start_pix[k];
      end
    end
  end

  // ---------------------------------------------------------------------------------------------
  // Memory stages: the head's reads still needed, granted bank by bank.
  // ---------------------------------------------------------------------------------------------
  logic            vcur_v_q, dcur_v_q;
  logic [SW-1:0]   vcur_q, dcur_q;
  logic [8*5-1:0]  vneed_q, dneed_q, vneed_init, dneed_init, vleft, dleft;
  always_comb begin
    logic [7:0] words;
    logic dup;
    logic [2:0] pb;
    words = '0;
    dup = 1'b0;
    pb = '0;
    // Voxel stage.
    vneed_init = '0;
    if (sel_op[ST_VOX_MEM] == OP_GRAD_FETCH && gradient_block_i) begin
      for (int b = 0; b < 8; b++) begin
        // The 24 voxels of the six neighbour cells less the sample cell's words (held).
        words = '0;
        for (int n = 0; n < 6; n++) begin
          dup = bv_q[sel[ST_VOX_MEM]][b] &&
                ba_q[sel[ST_VOX_MEM]][32*b +: 32] == blk_ba_fw[256*n + 32*b +: 32];
          for (int m = 0; m < n; m++) begin
            if (blk_bv_fw[8*m + b] && blk_ba_fw[256*m + 32*b +: 32] == blk_ba_fw[256*n + 32*b +: 32])
              dup = 1'b1;
          end
          if (blk_bv_fw[8*n + b] && !dup) words = words + 8'd1;
        end
        pb = 3'(b) & 3'(banks_i - 4'd1);
        vneed_init[5*pb +: 5] = vneed_init[5*pb +: 5] + words[4:0];
      end
    end else begin
      vneed_init = cell_need(vx_bv_fw, banks_i);
    end
    vox_need_o = '0;
    if (cand[ST_VOX_MEM] && !cache_i) vox_need_o = (vcur_v_q && vcur_q == sel[ST_VOX_MEM]) ? vneed_q : vneed_init;

    // Distance stage.
    if (sel_op[ST_DS_MEM] == OP_DS_READ) begin
      dneed_init = '0;
      pb = ((ka_v && ka_t == sel[ST_DS_MEM]) ? ka_bank : sab_q[sel[ST_DS_MEM]]) & 3'(banks_i - 4'd1);
      dneed_init[5*pb +: 5] = 5'd1;
    end else begin
      dneed_init = cell_need(dsf_bv_fw, banks_i);
    end
    ds_need_o = '0;
    if (cand[ST_DS_MEM]) ds_need_o = (dcur_v_q && dcur_q == sel[ST_DS_MEM]) ? dneed_q : dneed_init;
  end
  always_comb begin
    for (int b = 0; b < 8; b++) begin
      vleft[5*b +: 5] = vox_need_o[5*b +: 5] - vox_grant_i[5*b +: 5];
      dleft[5*b +: 5] = ds_need_o[5*b +: 5] - ds_grant_i[5*b +: 5];
    end
  end

  always_comb begin
    iss = cand;
    iss[ST_VOX_MEM] = cache_i ? cand[ST_VOX_MEM] && (filled_q[sel[ST_VOX_MEM]] || c_hit || c_park)
                              : cand[ST_VOX_MEM] && vleft == '0;
    iss[ST_DS_MEM] = cand[ST_DS_MEM] && dleft == '0;
  end

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      vcur_v_q <= 1'b0;
      dcur_v_q <= 1'b0;
      vcur_q <= '0;
      dcur_q <= '0;
      vneed_q <= '0;
      dneed_q <= '0;
    end else begin
      vcur_v_q <= cand[ST_VOX_MEM] && !iss[ST_VOX_MEM];
      vcur_q <= sel[ST_VOX_MEM];
      vneed_q <= vleft;
      dcur_v_q <= cand[ST_DS_MEM] && !iss[ST_DS_MEM];
      dcur_q <= sel[ST_DS_MEM];
      dneed_q <= dleft;
    end
  end

  // memory=cache: the head's box (its cell, or with the fused gradient the 4x4x4 voxels around
  // it) and, with prefetch, the same box one brick further along the ray's main axis: the rays
  // of a tile cross brick boundaries together, so without it they would all wait for DRAM.
  logic [3*18-1:0] c_lo, c_hi, c_pf_lo, c_pf_hi, c_pf_step;
  always_comb begin
    logic [3*32-1:0] inc;
    logic [31:0] mag [3];
    int axis;
    logic signed [17:0] b, shift;
    inc = inc_q[sel[ST_VOX_MEM]];
    for (int a = 0; a < 3; a++) begin
      mag[a] = inc[32*a + 31] ? 32'd0 - inc[32*a +: 32] : inc[32*a +: 32];
    end
    axis = 0;
    if (mag[1] > mag[axis]) axis = 1;
    if (mag[2] > mag[axis]) axis = 2;
    shift = 18'sd1 <<< brick_log2_i;
    if (inc[32*axis + 31]) shift = 18'sd0 - shift;
    for (int a = 0; a < 3; a++) begin
      b = 18'($signed(vx_base_fw[16*a +: 16]));
      c_lo[18*a +: 18] = b - (fused ? 18'sd1 : 18'sd0);
      c_hi[18*a +: 18] = b + (fused ? 18'sd2 : 18'sd1);
      c_pf_lo[18*a +: 18] = c_lo[18*a +: 18] + (a == axis ? shift : 18'sd0);
      c_pf_hi[18*a +: 18] = c_hi[18*a +: 18] + (a == axis ? shift : 18'sd0);
      c_pf_step[18*a +: 18] = a == axis ? shift : 18'sd0;
    end
  end
  assign c_lookup = cache_i && cand[ST_VOX_MEM] && !filled_q[sel[ST_VOX_MEM]];
  assign c_miss = c_lookup && !c_hit;
  assign c_park = c_miss && n_parked < cache_miss_slots_i;
  leapcast_brick_cache #(.MaxPrefetch(MaxPrefetch)) u_cache (
    .clk_i, .rst_ni,
    .start_i,
    .ways_i, .sets_i, .brick_log2_i, .dims_i,
    .lookup_i           (c_lookup),
    .lo_i               (c_lo),
    .hi_i               (c_hi),
    .prefetch_i         (c_lookup && prefetch_i),
    .pf_lo_i            (c_pf_lo),
    .pf_hi_i            (c_pf_hi),
    .pf_n_i             (prefetch_bricks_i),
    .pf_step_i          (c_pf_step),
    .hit_o              (c_hit),
    .need_o             (c_need),
    .dram_req_o,
    .dram_addr_o,
    .fill_i,
    .done_o             (c_done),
    .cnt_brick_hits_o,
    .cnt_brick_misses_o,
    .cnt_access_hits_o,
    .cnt_access_misses_o,
    .cnt_prefetches_o
  );

  // Memory requests, sent when the last read is granted.
  always_comb begin
    logic [SW-1:0] s;
    s = sel[ST_VOX_MEM];
    vox_req_o = iss[ST_VOX_MEM];
    vox_req_tag_o = 8'(s);
    vox_req_addr_o = '0;
    vox_req_valid_o = '0;
    if (sel_op[ST_VOX_MEM] == OP_GRAD_FETCH && gradient_block_i) begin
      vox_req_addr_o[0 +: 1536] = blk_ba_fw;
      vox_req_valid_o[0 +: 48] = blk_bv_fw;
    end else begin
      vox_req_addr_o[0 +: 256] = vx_ba_fw;
      vox_req_valid_o[0 +: 8] = vx_bv_fw;
      if (fused) begin
        vox_req_addr_o[256 +: 1536] = fu_ba_fw;
        vox_req_valid_o[8 +: 48] = fu_bv_fw;
      end
    end
    s = sel[ST_DS_MEM];
    ds_req_o = iss[ST_DS_MEM];
    ds_req_tag_o = 8'(s);
    ds_req_addr_o = '0;
    ds_req_valid_o = '0;
    if (sel_op[ST_DS_MEM] == OP_DS_READ) begin
      if (ka_v && ka_t == s) begin
        ds_req_addr_o[32*ka_bank +: 32] = ka_addr;
        ds_req_valid_o[ka_bank] = 1'b1;
      end else begin
        ds_req_addr_o[32*sab_q[s] +: 32] = saa_q[s];
        ds_req_valid_o[sab_q[s]] = 1'b1;
      end
    end else begin
      ds_req_addr_o = dsf_ba_fw;
      ds_req_valid_o = dsf_bv_fw;
    end
    s = sel[ST_SPEC];
    spec_req_o = iss[ST_SPEC];
    spec_req_tag_o = 8'(s);
    spec_req_addr_o[0 +: 11] = (co_v && co_t == s) ? co_sidx : sidx_q[s];
    spec_req_addr_o[11 +: 11] = spec_req_addr_o[0 +: 11] < SPEC_LAST ? spec_req_addr_o[0 +: 11] + 11'd1
                                                                      : SPEC_LAST;
  end

  assign stage_iss_o = iss;
  assign vox_req_grad_o = iss[ST_VOX_MEM] && sel_op[ST_VOX_MEM] == OP_GRAD_FETCH;
  always_comb begin
    vox_req_reads_o = '0;
    for (int b = 0; b < 8; b++) vox_req_reads_o = vox_req_reads_o + 8'(vneed_init[5*b +: 5]);
    if (!iss[ST_VOX_MEM]) vox_req_reads_o = '0;
  end

  assign fb_we_o   = px_v;
  assign fb_addr_o = pix_q[px_t];
  assign fb_data_o = px_pixel;
  assign pixel_issue_o = iss[ST_PIXEL];

  // ---------------------------------------------------------------------------------------------
  // State update.
  // ---------------------------------------------------------------------------------------------
  // Slot by slot (Yosys takes no whole unpacked array, and Verilator no delayed assignment to
  // one in a loop it keeps).
  for (genvar k = 0; k < int'(Slots); k++) begin : g_slot_q
    always_ff @(posedge clk_i) begin
      op_q[k] <= op_d[k];
      wait_q[k] <= wait_d[k];
      arr_q[k] <= arr_d[k];
      pix_q[k] <= pix_d[k];
      filled_q[k] <= filled_d[k];
      fwait_q[k] <= fwait_d[k];
      need_q[k] <= need_d[k];
      park_q[k] <= park_d[k];
      hold_q[k] <= hold_d[k];
    end
  end
  always_ff @(posedge clk_i) begin
    if (start_i) begin
      next_pix_q <= 32'(pipe_i) + 32'(slots_i) * 32'(pipes_i);
      cur_q <= start_cur;
      live_q <= n_take;
    end else begin
      // A ray's registers start empty: its set-up issues before anything reads them.
      if (iss[ST_SETUP]) begin
        held_q[sel[ST_SETUP]] <= 1'b0;
        bheld_q[sel[ST_SETUP]] <= 1'b0;
        hit_q[sel[ST_SETUP]] <= 1'b0;
        acc_q[sel[ST_SETUP]] <= '0;
      end
      if (su_v) begin
        org_q[su_t]   <= su_org;
        inc_q[su_t]   <= su_inc;
        light_q[su_t] <= su_light;
        idx_q[su_t]   <= su_idx;
        end_q[su_t]   <= su_end40;
      end
      if (po_v) begin
        pos_q[po_t] <= po_pos;
        t_q[po_t] <= po_tt;
      end
      if (ka_v) begin
        sab_q[ka_t] <= ka_bank;
        saa_q[ka_t] <= ka_addr;
        dsv_q[ka_t] <= ka_inside;
        ds_q[ka_t] <= '0;
      end
      if (ds_v) begin
        if (op_q[ds_t] == OP_DS_READ) begin
          ds_q[ds_t] <= ds_word;
          dsv_q[ds_t] <= 1'b1;
        end else begin
          xcor_q[ds_t] <= gather(xpar_q[ds_t], xbv_q[ds_t], ds_rsp_data_i);
        end
      end
      if (kd_v && kd_adv != 0) idx_q[kd_t] <= kd_idx;
      if (ad_v) begin
        unique case (ad_op)
          OP_DS_ADDR: begin
            xw_q[ad_t] <= ad_w;
            xpar_q[ad_t] <= ad_par;
            xba_q[ad_t] <= ad_ba;
            xbv_q[ad_t] <= ad_bv;
          end
          OP_ADDRESS: begin
            base_q[ad_t] <= ad_base;
            w_q[ad_t] <= ad_w;
            par_q[ad_t] <= ad_par;
            ba_q[ad_t] <= ad_ba;
            bv_q[ad_t] <= ad_bv;
            if (fused) begin
              nw_q[ad_t] <= nb_ad_w;
              npar_q[ad_t] <= nb_ad_par;
              nba_q[ad_t] <= nb_ad_ba;
              nbv_q[ad_t] <= nb_ad_bv;
            end
          end
          default: begin
            nw_q[ad_t][30*gn_q[ad_t] +: 30] <= ad_w;
            npar_q[ad_t][3*gn_q[ad_t] +: 3] <= ad_par;
            nba_q[ad_t][256*gn_q[ad_t] +: 256] <= ad_ba;
            nbv_q[ad_t][8*gn_q[ad_t] +: 8] <= ad_bv;
            gn_q[ad_t] <= ad_gn;
          end
        endcase
      end
      if (vx_v) begin
        if (op_q[vx_t] == OP_VOX_FETCH) begin
          cor_q[vx_t] <= vx_cor;
          held_q[vx_t] <= 1'b1;
          hbase_q[vx_t] <= base_q[vx_t];
          if (fused) ncor_q[vx_t] <= vx_ncor;
        end else begin
          ncor_q[vx_t] <= vx_ncor;
          if (gradient_block_i) begin
            bheld_q[vx_t] <= 1'b1;
            bbase_q[vx_t] <= base_q[vx_t];
          end
        end
      end
      if (tr_v) begin
        unique case (tr_op)
          OP_DS_INTERP: begin
            ds_q[tr_t] <= tr_val[15:0];
            dsv_q[tr_t] <= 1'b1;
          end
          OP_INTERP: begin
            val_q[tr_t] <= tr_val;
            if (fused) begin
              for (int n = 0; n < 6; n++) gin_q[tr_t][32*gin_slot(3'(n)) +: 32] <= nb_tr_val[32*n +: 32];
            end
          end
          default: begin
            gin_q[tr_t][32*gin_slot(gn_q[tr_t]) +: 32] <= tr_val;
            gn_q[tr_t] <= tr_gn;
          end
        endcase
      end
      if (cl_v) begin
        if (cl_transp) begin
          idx_q[cl_t] <= cl_idx;
        end else begin
          col_q[cl_t] <= cl_rgba;
          hit_q[cl_t] <= 1'b1;
          gn_q[cl_t] <= '0;
        end
      end
      if (gr_v) g_q[gr_t] <= gr_g;
      if (co_v) begin
        cos_q[co_t] <= co_cos;
        sidx_q[co_t] <= co_sidx;
        sfrac_q[co_t] <= co_sfrac;
        slo_q[co_t] <= '0;
        shi_q[co_t] <= '0;
      end
      if (sp_v) begin
        slo_q[sp_t] <= spec_rsp_data_i[0 +: 17];
        shi_q[sp_t] <= spec_rsp_data_i[32 +: 17];
      end
      if (sh_v) col_q[sh_t] <= sh_rgba;
      if (cm_v) begin
        acc_q[cm_t] <= cm_acc;
        if (!(ert_i && cm_term)) idx_q[cm_t] <= cm_idx;
      end
      // The slot takes the pipeline's next pixel.
      if (wave) begin
        next_pix_q <= next_pix_q + 32'(slots_i) * 32'(pipes_i);
        cur_q <= start_cur;
        live_q <= n_take;
      end else if (px_v) begin
        if (new_ray && !ray_wave_sync_i) begin
          next_pix_q <= next_pix_q + 32'(pipes_i);
          cur_q <= tile_next(cur_q, tstep, img_w_i, img_h_i, tile_t, tile_h);
        end else begin
          live_q <= live_q - 9'd1;
        end
      end
    end
  end

  // Event counters (the frame totals of the per-ray counts).
  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      cnt_iterations_o <= '0;
      cnt_samples_o <= '0;
      cnt_shaded_o <= '0;
      cnt_leaps_o <= '0;
      cnt_hit_steps_o <= '0;
      cnt_rays_o <= '0;
      cnt_rays_hit_o <= '0;
      cnt_terminated_o <= '0;
    end else if (start_i) begin
      cnt_iterations_o <= '0;
      cnt_samples_o <= '0;
      cnt_shaded_o <= '0;
      cnt_leaps_o <= '0;
      cnt_hit_steps_o <= '0;
      cnt_rays_o <= '0;
      cnt_rays_hit_o <= '0;
      cnt_terminated_o <= '0;
    end else begin
      if (po_v && !po_done) cnt_iterations_o <= cnt_iterations_o + 64'd1;
      if (ad_v && ad_op == OP_ADDRESS) cnt_samples_o <= cnt_samples_o + 64'd1;
      if (kd_v && kd_adv != 0) cnt_leaps_o <= cnt_leaps_o + 64'd1;
      if (cl_v && !cl_transp) begin
        cnt_shaded_o <= cnt_shaded_o + 64'd1;
        if (!hit_q[cl_t]) begin
          cnt_rays_hit_o <= cnt_rays_hit_o + 32'd1;
          cnt_hit_steps_o <= cnt_hit_steps_o +
                             (leap_i == LEAP_PAPER ? 64'(t_q[cl_t]) : 64'(t_q[cl_t][31:8]));
        end
      end
      if (cm_v && ert_i && cm_term) cnt_terminated_o <= cnt_terminated_o + 32'd1;
      if (px_v) cnt_rays_o <= cnt_rays_o + 32'd1;
    end
  end

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      cnt_miss_parks_o <= '0;
      cnt_replays_o <= '0;
    end else if (start_i) begin
      cnt_miss_parks_o <= '0;
      cnt_replays_o <= '0;
    end else begin
      if (c_park) cnt_miss_parks_o <= cnt_miss_parks_o + 32'd1;
      if (cache_i && iss[ST_VOX_MEM] && filled_q[sel[ST_VOX_MEM]]) begin
        cnt_replays_o <= cnt_replays_o + 32'd1;
      end
    end
  end

  // Tags are 8 bits on the ports; the frame registers and LUT words are wider than the units'
  // inputs, which take the bits their formats define.
  logic unused;
  assign unused = ^{LEAP_PURE, vox_rsp_tag_i[7:SW], ds_rsp_tag_i[7:SW], lut_rsp_tag_i[7:SW],
                    spec_rsp_tag_i[7:SW], spec_rsp_data_i[63:49], spec_rsp_data_i[31:17],
                    grad_scale_i[95:81], grad_scale_i[63:49], grad_scale_i[31:17],
                    ert_threshold_i[31:17]};
endmodule
