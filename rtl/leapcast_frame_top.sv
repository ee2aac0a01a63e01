// The ray engine of one frame: MaxPipes ray pipelines (leapcast_ray_sched; pipes_i of them run)
// around the datapath units, and the bank arbiters of the shared voxel and distance memories.
// Pixel k belongs to pipeline k mod pipes_i. Every memory is outside, behind request/response
// ports per pipeline with a slot tag: the memory answers a request of cycle c in cycle c + its
// latency (the voxel, distance, LUT and specular latencies of the configuration).
//
// start_i (one cycle) begins a frame; the frame inputs must stay stable until done_o. cycles_o
// counts from the cycle after start_i to the cycle the last ray's Pixel operation issued, plus
// one: the figure the SystemC model reports as the frame's cycles.
module leapcast_frame_top #(
  parameter int unsigned MaxPipes = 4,
  parameter int unsigned Slots = leapcast_hw_pkg::RTL_RAY_SLOTS,
  parameter int unsigned MaxPrefetch = 4  // cache_prefetch_bricks up to this
) (
  input  logic                          clk_i,
  input  logic                          rst_ni,

  input  logic                          start_i,
  output logic                          busy_o,
  output logic                          done_o,
  output logic [63:0]                   cycles_o,

  // Build-time knobs of the modelled device (run-time here so one model serves every test).
  input  logic [7:0]                    pipes_i,
  input  logic [7:0]                    slots_i,
  input  logic [3:0]                    banks_i,
  input  logic [6:0]                    ports_i,
  input  logic                          cell_reuse_i,
  input  logic                          gradient_block_i,
  // memory=cache: a brick cache per pipeline (leapcast_brick_cache) instead of the banks.
  input  logic                          cache_i,
  input  logic                          prefetch_i,
  input  logic [2:0]                    prefetch_bricks_i,  // 1..MaxPrefetch
  input  logic [6:0]                    ways_i,
  input  logic [15:0]                   sets_i,
  input  logic [2:0]                    brick_log2_i,
  input  logic [8:0]                    ray_tile_i,    // 0: pixels interleaved; N: N wide tiles
  input  logic [8:0]                    ray_tile_rows_i,  // their height (0: N)
  input  logic                          ray_end_early_i,  // the loop test in the write-backs
  input  logic                          ray_wave_sync_i,  // rays start in waves
  input  logic [6:0]                    cache_miss_slots_i,  // memory=cache: miss slots, 0..64

  // Frame registers.
  input  logic [15:0]                   img_w_i,
  input  logic [15:0]                   img_h_i,
  input  logic [1:0]                    shading_i,
  input  logic                          grad_cell_i,
  input  logic [1:0]                    leap_i,
  input  logic                          ert_i,
  input  logic [3*32-1:0]               dims_i,
  input  logic [3*32-1:0]               eye_i,
  input  logic [3*32-1:0]               dir_base_i,
  input  logic [3*32-1:0]               dir_du_i,
  input  logic [3*32-1:0]               dir_dv_i,
  input  logic [3*32-1:0]               org_du_i,
  input  logic [3*32-1:0]               org_dv_i,
  input  logic [3*32-1:0]               step_idx_i,
  input  logic [3*32-1:0]               grad_scale_i,
  input  logic [31:0]                   margin_i,
  input  logic [31:0]                   inv_step_i,
  input  logic [31:0]                   ert_threshold_i,
  input  logic [15:0]                   ka_i,
  input  logic [15:0]                   kd_i,
  input  logic [15:0]                   ks_i,

  // Memory ports, pipeline p in slice p.
  output logic [MaxPipes-1:0]           vox_req_o,
  output logic [MaxPipes*8-1:0]         vox_req_tag_o,
  output logic [MaxPipes*7*8*32-1:0]    vox_req_addr_o,
  output logic [MaxPipes*7*8-1:0]       vox_req_valid_o,
  input  logic [MaxPipes-1:0]           vox_rsp_i,
  input  logic [MaxPipes*8-1:0]         vox_rsp_tag_i,
  input  logic [MaxPipes*7*8*16-1:0]    vox_rsp_data_i,
  output logic [MaxPipes-1:0]           ds_req_o,
  output logic [MaxPipes*8-1:0]         ds_req_tag_o,
  output logic [MaxPipes*8*32-1:0]      ds_req_addr_o,
  output logic [MaxPipes*8-1:0]         ds_req_valid_o,
  input  logic [MaxPipes-1:0]           ds_rsp_i,
  input  logic [MaxPipes*8-1:0]         ds_rsp_tag_i,
  input  logic [MaxPipes*8*16-1:0]      ds_rsp_data_i,
  output logic [MaxPipes-1:0]           lut_req_o,
  output logic [MaxPipes*8-1:0]         lut_req_tag_o,
  output logic [MaxPipes*12-1:0]        lut_req_addr_o,
  input  logic [MaxPipes-1:0]           lut_rsp_i,
  input  logic [MaxPipes*8-1:0]         lut_rsp_tag_i,
  input  logic [MaxPipes*64-1:0]        lut_rsp_data_i,
  output logic [MaxPipes-1:0]           spec_req_o,
  output logic [MaxPipes*8-1:0]         spec_req_tag_o,
  output logic [MaxPipes*22-1:0]        spec_req_addr_o,
  input  logic [MaxPipes-1:0]           spec_rsp_i,
  input  logic [MaxPipes*8-1:0]         spec_rsp_tag_i,
  input  logic [MaxPipes*64-1:0]        spec_rsp_data_i,
  output logic [MaxPipes-1:0]           fb_we_o,
  output logic [MaxPipes*32-1:0]        fb_addr_o,
  output logic [MaxPipes*32-1:0]        fb_data_o,

  // memory=cache: the caches' DRAM requests, pipeline p in slice p, each cycle's in the order
  // pipelines rot_o, rot_o + 1, ... (mod pipes_i) and, within one, slice order; and their
  // fills, each pipeline's in the order of its requests.
  output logic [7:0]                    rot_o,
  output logic [MaxPipes*8*(1+MaxPrefetch)-1:0]    dram_req_o,
  output logic [MaxPipes*8*(1+MaxPrefetch)*32-1:0] dram_addr_o,
  input  logic [MaxPipes-1:0]           fill_i,

  // Frame counters, summed over the pipelines.
  output logic [63:0]                   cnt_iterations_o,
  output logic [63:0]                   cnt_samples_o,
  output logic [63:0]                   cnt_shaded_o,
  output logic [63:0]                   cnt_leaps_o,
  output logic [63:0]                   cnt_hit_steps_o,
  output logic [31:0]                   cnt_rays_o,
  output logic [31:0]                   cnt_rays_hit_o,
  output logic [31:0]                   cnt_terminated_o,
  output logic [63:0]                   cnt_brick_hits_o,
  output logic [63:0]                   cnt_brick_misses_o,
  output logic [63:0]                   cnt_access_hits_o,
  output logic [63:0]                   cnt_access_misses_o,
  output logic [63:0]                   cnt_prefetches_o,
  output logic [63:0]                   cnt_miss_parks_o,
  output logic [63:0]                   cnt_replays_o,

  // Per-cycle strobes of each pipeline (leapcast_ray_sched), pipeline p in slice p: the stages
  // that issue (15 per pipeline), and the voxel request's kind and bank words read.
  output logic [MaxPipes*15-1:0]        stage_iss_o,
  output logic [MaxPipes-1:0]           vox_req_grad_o,
  output logic [MaxPipes*8-1:0]         vox_req_reads_o
);
  localparam int DramReqs = 8 * (1 + int'(MaxPrefetch));  // per pipeline per cycle
  logic        run_q;
  logic [31:0] now_q;
  logic [31:0] issued_q;   // Pixel operations issued: rays finished
  logic [7:0]  rot_q;      // the pipeline with the first claim on the bank ports
  logic [MaxPipes-1:0] work, pix_iss;
  logic [MaxPipes*8*5-1:0] vox_need, vox_grant, ds_need, ds_grant;
  logic [31:0] pix_count;
  assign pix_count = 32'(img_w_i) * 32'(img_h_i);

  logic [63:0] c_iter [MaxPipes];
  logic [63:0] c_samp [MaxPipes];
  logic [63:0] c_shad [MaxPipes];
  logic [63:0] c_leap [MaxPipes];
  logic [63:0] c_hits [MaxPipes];
  logic [31:0] c_rays [MaxPipes];
  logic [31:0] c_rhit [MaxPipes];
  logic [31:0] c_term [MaxPipes];
  logic [31:0] c_bhit [MaxPipes];
  logic [31:0] c_bmis [MaxPipes];
  logic [31:0] c_ahit [MaxPipes];
  logic [31:0] c_amis [MaxPipes];
  logic [31:0] c_pref [MaxPipes];
  logic [31:0] c_park [MaxPipes];
  logic [31:0] c_rply [MaxPipes];

  for (genvar p = 0; p < int'(MaxPipes); p++) begin : g_pipe
    leapcast_ray_sched #(.Slots(Slots), .MaxPrefetch(MaxPrefetch)) u_sched (
      .clk_i, .rst_ni,
      .start_i,
      .run_i           (run_q && 8'(p) < pipes_i),
      .now_i           (now_q),
      .pipe_i          (8'(p)),
      .pipes_i, .slots_i, .banks_i, .cell_reuse_i, .gradient_block_i,
      .cache_i, .prefetch_i, .prefetch_bricks_i, .ways_i, .sets_i, .brick_log2_i, .ray_tile_i, .ray_tile_rows_i,
      .ray_end_early_i, .ray_wave_sync_i, .cache_miss_slots_i,
      .img_w_i, .img_h_i, .shading_i, .grad_cell_i, .leap_i, .ert_i, .dims_i, .eye_i,
      .dir_base_i, .dir_du_i, .dir_dv_i, .org_du_i, .org_dv_i, .step_idx_i, .grad_scale_i,
      .margin_i, .inv_step_i,
      .ert_threshold_i, .ka_i, .kd_i, .ks_i,
      .vox_need_o      (vox_need[p*40 +: 40]),
      .vox_grant_i     (vox_grant[p*40 +: 40]),
      .ds_need_o       (ds_need[p*40 +: 40]),
      .ds_grant_i      (ds_grant[p*40 +: 40]),
      .vox_req_o       (vox_req_o[p]),
      .vox_req_tag_o   (vox_req_tag_o[p*8 +: 8]),
      .vox_req_addr_o  (vox_req_addr_o[p*1792 +: 1792]),
      .vox_req_valid_o (vox_req_valid_o[p*56 +: 56]),
      .vox_rsp_i       (vox_rsp_i[p]),
      .vox_rsp_tag_i   (vox_rsp_tag_i[p*8 +: 8]),
      .vox_rsp_data_i  (vox_rsp_data_i[p*896 +: 896]),
      .dram_req_o      (dram_req_o[p*DramReqs +: DramReqs]),
      .dram_addr_o     (dram_addr_o[p*DramReqs*32 +: DramReqs*32]),
      .fill_i          (fill_i[p]),
      .ds_req_o        (ds_req_o[p]),
      .ds_req_tag_o    (ds_req_tag_o[p*8 +: 8]),
      .ds_req_addr_o   (ds_req_addr_o[p*256 +: 256]),
      .ds_req_valid_o  (ds_req_valid_o[p*8 +: 8]),
      .ds_rsp_i        (ds_rsp_i[p]),
      .ds_rsp_tag_i    (ds_rsp_tag_i[p*8 +: 8]),
      .ds_rsp_data_i   (ds_rsp_data_i[p*128 +: 128]),
      .lut_req_o       (lut_req_o[p]),
      .lut_req_tag_o   (lut_req_tag_o[p*8 +: 8]),
      .lut_req_addr_o  (lut_req_addr_o[p*12 +: 12]),
      .lut_rsp_i       (lut_rsp_i[p]),
      .lut_rsp_tag_i   (lut_rsp_tag_i[p*8 +: 8]),
      .lut_rsp_data_i  (lut_rsp_data_i[p*64 +: 64]),
      .spec_req_o      (spec_req_o[p]),
      .spec_req_tag_o  (spec_req_tag_o[p*8 +: 8]),
      .spec_req_addr_o (spec_req_addr_o[p*22 +: 22]),
      .spec_rsp_i      (spec_rsp_i[p]),
      .spec_rsp_tag_i  (spec_rsp_tag_i[p*8 +: 8]),
      .spec_rsp_data_i (spec_rsp_data_i[p*64 +: 64]),
      .fb_we_o         (fb_we_o[p]),
      .fb_addr_o       (fb_addr_o[p*32 +: 32]),
      .fb_data_o       (fb_data_o[p*32 +: 32]),
      .work_o          (work[p]),
      .pixel_issue_o   (pix_iss[p]),
      .cnt_iterations_o(c_iter[p]),
      .cnt_samples_o   (c_samp[p]),
      .cnt_shaded_o    (c_shad[p]),
      .cnt_leaps_o     (c_leap[p]),
      .cnt_hit_steps_o (c_hits[p]),
      .cnt_rays_o      (c_rays[p]),
      .cnt_rays_hit_o  (c_rhit[p]),
      .cnt_terminated_o(c_term[p]),
      .cnt_brick_hits_o(c_bhit[p]),
      .cnt_brick_misses_o(c_bmis[p]),
      .cnt_access_hits_o(c_ahit[p]),
      .cnt_access_misses_o(c_amis[p]),
      .cnt_prefetches_o(c_pref[p]),
      .cnt_miss_parks_o(c_park[p]),
      .cnt_replays_o   (c_rply[p]),
      .stage_iss_o     (stage_iss_o[p*15 +: 15]),
      .vox_req_grad_o  (vox_req_grad_o[p]),
      .vox_req_reads_o (vox_req_reads_o[p*8 +: 8])
    );
  end

  leapcast_bank_arb #(.MaxPipes(MaxPipes)) u_vox_arb (
    .pipes_i, .rot_i(rot_q), .ports_i, .need_i(vox_need), .grant_o(vox_grant)
  );
  leapcast_bank_arb #(.MaxPipes(MaxPipes)) u_ds_arb (
    .pipes_i, .rot_i(rot_q), .ports_i, .need_i(ds_need), .grant_o(ds_grant)
  );

  assign rot_o = rot_q;

  logic [31:0] issued_d;
  always_comb begin
    issued_d = issued_q;
    for (int p = 0; p < int'(MaxPipes); p++) issued_d = issued_d + 32'(pix_iss[p]);
  end

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      run_q <= 1'b0;
      now_q <= '0;
      issued_q <= '0;
      rot_q <= '0;
      cycles_o <= '0;
    end else if (start_i) begin
      run_q <= 1'b1;
      now_q <= '0;
      issued_q <= '0;
      rot_q <= '0;
      cycles_o <= '0;
    end else if (run_q) begin
      now_q <= now_q + 32'd1;
      issued_q <= issued_d;
      // The rotation advances in cycles in which some pipeline has work.
      if (|work) rot_q <= rot_q + 8'd1 == pipes_i ? 8'd0 : rot_q + 8'd1;
      if (issued_d == pix_count) begin
        run_q <= 1'b0;
        cycles_o <= 64'(now_q) + 64'd1;
      end
    end
  end

  // The last frame-buffer writes leave the pixel units after the last issue.
  logic [leapcast_hw_pkg::PIXEL_CYCLES-1:0] drain_q;
  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) drain_q <= '0;
    else if (start_i) drain_q <= '1;
    else if (!run_q) drain_q <= drain_q >> 1;
  end
  assign busy_o = run_q || drain_q != '0;
  assign done_o = !busy_o;

  always_comb begin
    cnt_iterations_o = '0;
    cnt_samples_o = '0;
    cnt_shaded_o = '0;
    cnt_leaps_o = '0;
    cnt_hit_steps_o = '0;
    cnt_rays_o = '0;
    cnt_rays_hit_o = '0;
    cnt_terminated_o = '0;
    cnt_brick_hits_o = '0;
    cnt_brick_misses_o = '0;
    cnt_access_hits_o = '0;
    cnt_access_misses_o = '0;
    cnt_prefetches_o = '0;
    cnt_miss_parks_o = '0;
    cnt_replays_o = '0;
    for (int p = 0; p < int'(MaxPipes); p++) begin
      cnt_iterations_o += c_iter[p];
      cnt_samples_o += c_samp[p];
      cnt_shaded_o += c_shad[p];
      cnt_leaps_o += c_leap[p];
      cnt_hit_steps_o += c_hits[p];
      cnt_rays_o += c_rays[p];
      cnt_rays_hit_o += c_rhit[p];
      cnt_terminated_o += c_term[p];
      cnt_brick_hits_o += 64'(c_bhit[p]);
      cnt_brick_misses_o += 64'(c_bmis[p]);
      cnt_access_hits_o += 64'(c_ahit[p]);
      cnt_access_misses_o += 64'(c_amis[p]);
      cnt_prefetches_o += 64'(c_pref[p]);
      cnt_miss_parks_o += 64'(c_park[p]);
      cnt_replays_o += 64'(c_rply[p]);
    end
  end
endmodule
