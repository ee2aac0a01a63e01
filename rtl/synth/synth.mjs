// Synthesizes the RTL units with the pinned WebAssembly Yosys (npm @yowasp/yosys) and either
// checks the figures against the committed rtl/synth/results.json or writes that file.
//
//   node synth.mjs --prefix <npm prefix> --sources "<a.svh,b.sv,...>" --results <results.json>
//                  check <unit>...    generic synthesis; cells, flops, transistors and logic
//                                     depth must match
//                  report <unit>...   generic + FPGA synthesis of every unit; writes results.json
//                                     (--only generic|fpga: one of the two, for a merge)
//     --keep <dir>    writes each Yosys log there when Yosys exits
//     --trace <dir>   streams each Yosys log there while it runs (<unit>.generic.trace), every
//                     line stamped [wall seconds, CPU seconds] since Yosys started
//   node synth.mjs --results <results.json> table
//                  prints the per-unit table of docs/synthesis.md from results.json
//   node synth.mjs --results <results.json> merge <part.json>...
//                  adds the units of reports run separately (e.g. in parallel) and recomputes
//                  the pipeline figures
//
// Every figure is derived here, from Yosys's own reports, so the flow, the numbers and the
// document cannot drift apart:
//   cells, flops   `synth -flatten` then `stat` (generic gates, flops of every kind)
//   transistors    CMOS_TRANSISTORS per cell after `dfflegalize` (plain and reset flops only);
//                  the table is Yosys's own `stat -tech cmos` cost table (kernel/cost.h)
//   ge             transistors / 4 (a NAND2 has 4)
//   logic_depth    `ltp -noff` after `dfflegalize`: the longest path between flops (or ports)
//                  in cells, so a flop's enable mux counts; critical_path names its two ends
//   fmax_mhz       1e6 / (logic_depth * GATE_DELAY_PS + FLOP_OVERHEAD_PS)
//   fpga           `synth_ecp5` cell counts (report only)
// Exit status: 0 success, 1 a figure differs or Yosys failed, 2 bad arguments or input.
import fs from 'node:fs';
import path from 'node:path';
import { loadYosys } from './load_yosys.mjs';

// The technology the estimates assume; docs/synthesis.md cites every figure.
const TECH = {
  node_nm: 45,
  // NanGate FreePDK45 Open Cell Library, NAND2_X1 cell area.
  ge_area_um2: 0.798,
  // One gate level = one FO4 inverter delay; FO4 ~ 360 ps/um x 45 nm drawn length.
  gate_delay_ps: 16.2,
  // Flop setup + clock-to-Q plus clock skew and jitter: 3 FO4.
  flop_overhead_ps: 48.6,
};

// Yosys kernel/cost.h, CellCosts::cmos_gate_cost(); $_DFF_PN0_ is not in it: a flop with an
// asynchronous reset is counted as the plain flop plus a 4-transistor reset (NanGate's DFFR_X1 is
// 18 % larger than DFF_X1, 5.320 against 4.522 um^2).
const CMOS_TRANSISTORS = {
  $_NOT_: 2, $_NAND_: 4, $_NOR_: 4, $_AND_: 6, $_OR_: 6, $_ANDNOT_: 6, $_ORNOT_: 6,
  $_XOR_: 12, $_XNOR_: 12, $_AOI3_: 6, $_OAI3_: 6, $_AOI4_: 8, $_OAI4_: 8, $_MUX_: 12,
  $_NMUX_: 10, $_DFF_P_: 16, $_DFF_N_: 16, $_DFF_PN0_: 20,
};

// One pipeline: the datapath (pipe top), the skip unit beside it, and the frame RTL's per-ray
// units (set-up, position). The bank arbiters (voxel and distance) are shared by all pipelines, so
// they are priced once, in `shared`. The ray scheduler is synthesized at 2 slots (UNIT_SETUP) but
// not summed: its slots are priced as memory, and 2 slots are not the design point's
// (docs/synthesis.md).
const PIPE_MODULES = ['leapcast_pipe_top', 'leapcast_skip_unit', 'leapcast_ray_setup',
                      'leapcast_position'];
const SHARED_MODULES = ['leapcast_bank_arb', 'leapcast_bank_arb'];

// Units synthesized at parameters of their own and with the units they instantiate as black boxes
// (each of those has its own row, or is not synthesized): the ray scheduler's slot state and
// oldest-slot selection grow with Slots, so it is synthesized at the smallest count that still has
// a choice to make, and its datapath units, set-up, position and brick cache are left out.
const UNIT_SETUP = {
  leapcast_ray_sched: {
    params: { Slots: 2 },
    blackbox: ['leapcast_skip_unit', 'leapcast_sample_addr', 'leapcast_trilinear',
               'leapcast_gradient', 'leapcast_classifier', 'leapcast_shader',
               'leapcast_compositor', 'leapcast_ray_setup', 'leapcast_position',
               '*leapcast_brick_cache*'],
  },
};

// The commands that elaborate a unit. With a setup, hierarchy derives the top at its parameters,
// the black boxes are made after that (read_verilog -lib trips Yosys 0.55's re-elaboration of a
// derived top), and a second hierarchy drops the modules only they used.
function elaborate(unit) {
  const s = UNIT_SETUP[unit];
  if (!s) return [`hierarchy -check -top ${unit}`];
  const chparam = Object.entries(s.params).map(([k, v]) => ` -chparam ${k} ${v}`).join('');
  return [`hierarchy -check -top ${unit}${chparam}`, `blackbox ${s.blackbox.join(' ')}`,
          'hierarchy'];
}
// Before `ltp`: a black box is a cell with every input feeding every output, so the paths of a
// unit that feeds its own inputs back through one (the scheduler's issue into a datapath unit,
// the result back to the write-back) would be loops. The units register their outputs, so their
// cells are deleted: an output starts a path at level 0, and a path into an input ends there
// (the unit's own input stage is in its row). The brick cache's lookup is combinational, so the
// scheduler's depth then stops at the cache's ports (docs/synthesis.md).
const cutBlackboxes = (unit) => {
  const s = UNIT_SETUP[unit];
  return s ? [`delete ${s.blackbox.map((b) => `t:${b}`).join(' ')}`] : [];
};
// The derived top keeps the `top` attribute, so synth needs no -top (its name carries the
// parameters).
const topArg = (unit) => (UNIT_SETUP[unit] ? '' : ` -top ${unit}`);
// The top's entry in `stat -json` (black boxes are not listed, but a flattened unit has one).
const topKey = (modules, unit) =>
    Object.keys(modules).find((k) => k.includes(unit)) ?? Object.keys(modules)[0];
const setupText = (unit) => {
  const s = UNIT_SETUP[unit];
  if (!s) return undefined;
  return Object.entries(s.params).map(([k, v]) => `${k}=${v}`).join(' ') +
         `; black boxes: ${s.blackbox.join(' ')} (deleted before ltp)`;
};

const fmax = (depth) => 1e6 / (depth * TECH.gate_delay_ps + TECH.flop_overhead_ps);
const round = (x, digits) => Number(x.toFixed(digits));

function fail(code, message) {
  process.stderr.write(`synth.mjs: ${message}\n`);
  process.exit(code);
}

function parseArgs(argv) {
  const opts = { units: [] };
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i];
    if (['--prefix', '--sources', '--results', '--keep', '--only', '--trace'].includes(a)) {
      if (i + 1 >= argv.length) fail(2, `${a} needs a value`);
      opts[a.slice(2)] = argv[++i];
    } else if (a.startsWith('--')) {
      fail(2, `unknown option ${a}`);
    } else if (!opts.mode) {
      opts.mode = a;
    } else {
      opts.units.push(a);
    }
  }
  if (!['check', 'report', 'table', 'merge'].includes(opts.mode)) {
    fail(2, 'mode must be check, report, table or merge');
  }
  if (!opts.results) fail(2, '--results is required');
  if (opts.only && opts.only !== 'generic' && opts.only !== 'fpga') {
    fail(2, '--only takes generic or fpga');
  }
  if (opts.mode === 'table') return opts;
  if (opts.mode === 'merge') {
    if (opts.units.length === 0) fail(2, 'merge needs at least one part file');
    return opts;
  }
  for (const k of ['prefix', 'sources']) if (!opts[k]) fail(2, `--${k} is required`);
  if (opts.units.length === 0) fail(2, 'no units given');
  return opts;
}

const opts = parseArgs(process.argv.slice(2));

if (opts.mode === 'table') {
  if (!fs.existsSync(opts.results)) fail(2, `results file ${opts.results} does not exist`);
  const r = JSON.parse(fs.readFileSync(opts.results, 'utf8'));
  const fo4x2 = (d) => (1e6 / (2 * d * r.gate_delay_ps + r.flop_overhead_ps)).toFixed(0);
  const fp = (f, k) => (f ? f[k] : 'n/a');
  console.log('| unit | cells | flops | transistors | GE | um^2 | depth | longest path | ' +
              'Fmax MHz | Fmax at 2 FO4/level | ECP5 LUT4 | CCU2C | FF | DSP | BRAM |');
  console.log('|---|---:|---:|---:|---:|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|');
  for (const [name, u] of Object.entries(r.units)) {
    console.log(`| \`${name}\` | ${u.cells} | ${u.flops} | ${u.transistors} | ${u.ge} | ` +
                `${u.area_um2} | ${u.logic_depth} | \`${u.critical_path.from}\` → ` +
                `\`${u.critical_path.to}\` | ${u.fmax_mhz} | ` +
                `${fo4x2(u.logic_depth)} | ${fp(u.fpga, 'luts')} | ` +
                `${fp(u.fpga, 'carry_ccu2c')} | ` +
                `${fp(u.fpga, 'ffs')} | ${fp(u.fpga, 'dsps')} | ${fp(u.fpga, 'brams')} |`);
  }
  for (const [label, p] of [['pipeline', r.pipeline], ['shared', r.shared]]) {
    if (!p) continue;
    console.log(`| ${label} (${p.modules.join(' + ')}) | ${p.cells} | ${p.flops} | ` +
                `${p.transistors} | ${p.ge} | ${p.area_um2} | ${p.logic_depth} | | ` +
                `${p.fmax_mhz} | ${fo4x2(p.logic_depth)} | ${fp(p.fpga, 'luts')} | | ` +
                `${fp(p.fpga, 'ffs')} | ${fp(p.fpga, 'dsps')} | ${fp(p.fpga, 'brams')} |`);
  }
  process.exit(0);
}
if (opts.mode === 'merge') {
  if (!fs.existsSync(opts.results)) fail(2, `results file ${opts.results} does not exist`);
  const results = JSON.parse(fs.readFileSync(opts.results, 'utf8'));
  for (const part of opts.units) {
    if (!fs.existsSync(part)) fail(2, `part file ${part} does not exist`);
    const other = JSON.parse(fs.readFileSync(part, 'utf8'));
    // The files read may differ (the report reads the scheduler's two files as well); what
    // must match is the tool and the passes after the read.
    const passes = (flow) => flow.replace(/^read_verilog -sv [^;]*; /, '');
    if (other.tool !== results.tool || passes(other.flow) !== passes(results.flow)) {
      fail(2, `${part} comes from another tool or flow than ${opts.results}`);
    }
    for (const [name, unit] of Object.entries(other.units ?? {})) {
      // Older reports carried run times; the file keeps only what synthesis determines.
      const { synth_seconds: _s, ...rest } = unit;
      const { seconds: _f, ...fpgaRest } = rest.fpga ?? {};
      // A part may hold only the generic or only the FPGA figures of a unit.
      const merged = { ...results.units[name], ...rest };
      if (rest.fpga) merged.fpga = fpgaRest;
      results.units[name] = merged;
    }
  }
  writeResults(results);
  process.exit(0);
}

let runYosys;
try {
  ({ runYosys } = await loadYosys(opts.prefix));
} catch (e) {
  fail(2, e.message);
}

// The sources, flat in the virtual file system, so `include "x.svh"` finds its file.
const sources = opts.sources.split(/[;,]/).filter((s) => s.length > 0);
const files = {};
for (const s of sources) {
  if (!fs.existsSync(s)) fail(2, `source ${s} does not exist`);
  files[path.basename(s)] = new Uint8Array(fs.readFileSync(s));
}
const svFiles = sources.map((s) => path.basename(s)).filter((n) => n.endsWith('.sv'));

async function yosys(script, name) {
  let log = '';
  let sink = (bytes) => { if (bytes) log += Buffer.from(bytes).toString(); };
  let args = ['-q', '-l', 'run.log', '-s', 'run.ys'];
  // The log file reaches the host only when Yosys exits; --trace streams the whole log, every
  // line stamped with the wall and CPU seconds since Yosys started (Yosys's own -t would stamp
  // the files `tee -o` writes too), so a long run shows the pass it is in and what each took.
  let traceFd;
  if (opts.trace) {
    fs.mkdirSync(opts.trace, { recursive: true });
    traceFd = fs.openSync(path.join(opts.trace, `${name}.trace`), 'w');
    const t0 = process.hrtime.bigint();
    const c0 = process.cpuUsage();
    let partial = '';
    sink = (bytes) => {
      if (!bytes) return;
      const lines = (partial + Buffer.from(bytes).toString()).split('\n');
      partial = lines.pop();
      const wall = (Number(process.hrtime.bigint() - t0) / 1e9).toFixed(1);
      const c = process.cpuUsage(c0);
      const cpu = ((c.user + c.system) / 1e6).toFixed(1);
      for (const l of lines) fs.writeSync(traceFd, `[${wall} ${cpu}] ${l}\n`);
    };
    args = ['-l', 'run.log', '-s', 'run.ys'];
  }
  const tree = { ...files, 'run.ys': script };
  let out;
  try {
    out = await runYosys(args, tree, { stdout: sink, stderr: sink, decodeASCII: false });
    if (traceFd !== undefined) fs.closeSync(traceFd);
  } catch (e) {
    if (traceFd !== undefined) fs.closeSync(traceFd);
    const detail = e && e.files && e.files['run.log'] ? Buffer.from(e.files['run.log']).toString()
                                                       : log || String(e);
    if (opts.keep) {
      fs.mkdirSync(opts.keep, { recursive: true });
      fs.writeFileSync(path.join(opts.keep, `${name}.log`), detail);
    }
    const errors = detail.split('\n').filter((l) => /ERROR/.test(l));
    fail(1, `Yosys failed on ${name}: ${errors.join(' | ') || detail.slice(-2000)}`);
  }
  if (opts.keep) {
    fs.mkdirSync(opts.keep, { recursive: true });
    fs.writeFileSync(path.join(opts.keep, `${name}.log`), Buffer.from(out['run.log']));
    // The reports too, so that a figure can be re-derived without running Yosys again.
    for (const f of ['stat.json', 'legal.json', 'ltp.txt']) {
      if (out[f]) fs.writeFileSync(path.join(opts.keep, `${name}.${f}`), Buffer.from(out[f]));
    }
  }
  return out;
}

const text = (bytes) => Buffer.from(bytes).toString();
const readCmd = `read_verilog -sv ${svFiles.join(' ')}`;

function countCells(stat, match) {
  let n = 0;
  for (const [type, count] of Object.entries(stat)) if (match(type)) n += count;
  return n;
}
// `flatten` leaves $scopeinfo cells that record the hierarchy; they are no hardware.
const cellsOnly = (byType) =>
    Object.fromEntries(Object.entries(byType).filter(([type]) => type !== '$scopeinfo'));

// A unit's own cells: the instances of its black boxes (UNIT_SETUP) are other rows' logic.
const glob = (pattern) =>
    new RegExp('^' + pattern.replace(/[.+?^${}()|[\]\\]/g, '\\$&').replace(/\*/g, '.*') + '$');
function unitCells(unit) {
  const boxes = (UNIT_SETUP[unit]?.blackbox ?? []).map(glob);
  return (byType) => Object.fromEntries(
      Object.entries(byType).filter(([type]) => !boxes.some((b) => b.test(type))));
}

// `ltp -noff`: the longest path between flops or ports, in cells, with the net it starts from
// (line 0) and the register or port it ends in (the `ff:` line, else the last net).
function criticalPath(ltp) {
  const head = ltp.match(/Longest topological path in \S+ \(length=(\d+)\)/);
  if (!head) return undefined;
  const lines = ltp.slice(head.index).split('\n').map((l) => l.trim()).filter((l) => l);
  const net = (l) => l.replace(/^\S+:\s*/, '').replace(/\s*\(via .*\)$/, '')
                      .replace(/^\\/, '').replace(/\s+\[/, '[');
  const first = lines.find((l) => /^0:/.test(l));
  const ff = lines.find((l) => /^ff:/.test(l));
  const last = lines.filter((l) => /^\d+:/.test(l)).pop();
  return { depth: Number(head[1]), from: first ? net(first) : '', to: net(ff ?? last ?? '') };
}

const isFlop = (type) => /^\$_(S?DFF|DFFE|SDFFE|SDFFCE|ALDFF|DFFSR|DFFSRE|DLATCH)/.test(type);

async function generic(unit) {
  const t0 = process.hrtime.bigint();
  const out = await yosys([
    readCmd,
    ...elaborate(unit),
    `synth -flatten${topArg(unit)}`,
    'tee -q -o stat.json stat -json',
    // Enable and synchronous-reset flops become plain flops plus their gates: the enable mux
    // then counts as the gate level it is, and every cell has a transistor count.
    'dfflegalize -cell $_DFF_P_ 01 -cell $_DFF_PN0_ 01',
    'tee -q -o legal.json stat -json',
    ...cutBlackboxes(unit),
    'tee -q -o ltp.txt ltp -noff',
  ].join('\n'), `${unit}.generic`);
  const seconds = Number(process.hrtime.bigint() - t0) / 1e9;
  const key = topKey(JSON.parse(text(out['stat.json'])).modules, unit);
  const own = unitCells(unit);
  const stat = own(cellsOnly(JSON.parse(text(out['stat.json'])).modules[key].num_cells_by_type));
  const legal = own(cellsOnly(JSON.parse(text(out['legal.json'])).modules[key].num_cells_by_type));
  let transistors = 0;
  for (const [type, count] of Object.entries(legal)) {
    if (!(type in CMOS_TRANSISTORS)) fail(1, `${unit}: no transistor count for cell ${type}`);
    transistors += CMOS_TRANSISTORS[type] * count;
  }
  const longest = criticalPath(text(out['ltp.txt']));
  if (!longest) fail(1, `${unit}: no longest path in the ltp output`);
  const cells = countCells(stat, () => true);
  const flops = countCells(stat, isFlop);
  return { cells, flops, transistors, depth: longest.depth, path: longest, seconds };
}

async function fpga(unit) {
  const t0 = process.hrtime.bigint();
  const out = await yosys([
    readCmd,
    ...elaborate(unit),
    `synth_ecp5${topArg(unit)}`,
    'tee -q -o stat.json stat -json',
  ].join('\n'), `${unit}.ecp5`);
  const seconds = Number(process.hrtime.bigint() - t0) / 1e9;
  const key = topKey(JSON.parse(text(out['stat.json'])).modules, unit);
  const stat = JSON.parse(text(out['stat.json'])).modules[key].num_cells_by_type;
  const n = (t) => stat[t] ?? 0;
  return [seconds, {
    flow: 'synth_ecp5',
    luts: n('LUT4'),
    ffs: n('TRELLIS_FF'),
    dsps: n('MULT18X18D') + n('ALU54B'),
    brams: n('DP16KD'),
    carry_ccu2c: n('CCU2C'),
    lutram_dpr16x4: n('TRELLIS_DPR16X4'),
  }];
}

if (opts.mode === 'check') {
  if (!fs.existsSync(opts.results)) fail(2, `results file ${opts.results} does not exist`);
  const committed = JSON.parse(fs.readFileSync(opts.results, 'utf8'));
  let ok = true;
  for (const unit of opts.units) {
    const want = committed.units?.[unit];
    if (!want) fail(2, `${unit} is not in ${opts.results}`);
    const got = await generic(unit);
    const line = `${unit}: cells ${got.cells} flops ${got.flops} depth ${got.depth} ` +
                 `transistors ${got.transistors} (${got.seconds.toFixed(1)} s)`;
    console.log(line);
    for (const [field, value] of [['cells', got.cells], ['flops', got.flops],
                                  ['transistors', got.transistors], ['logic_depth', got.depth]]) {
      if (want[field] !== value) {
        console.log(`  MISMATCH ${field}: synthesized ${value}, committed ${want[field]} ` +
                    '(re-run rtl/synth/run_synth.sh and commit rtl/synth/results.json)');
        ok = false;
      }
    }
  }
  process.exit(ok ? 0 : 1);
}

// Report: every unit, then the pipeline and the shared logic (addPipeline), then write atomically.
const version = await (async () => {
  let v = '';
  await runYosys(['-V'], {}, { stdout: (b) => { if (b) v += Buffer.from(b).toString(); },
                              stderr: null, decodeASCII: false });
  return v.trim();
})();
const results = {
  tool: version,
  tool_package: '@yowasp/yosys@' +
      JSON.parse(fs.readFileSync(path.join(opts.prefix, 'node_modules', '@yowasp', 'yosys',
                                           'package.json'), 'utf8')).version,
  flow: `${readCmd}; hierarchy -check -top U; synth -flatten -top U; stat; ` +
        'dfflegalize -cell $_DFF_P_ 01 -cell $_DFF_PN0_ 01; stat (transistors); ltp -noff ' +
        '(logic depth) | FPGA: synth_ecp5 -top U; stat',
  ...TECH,
  fmax_formula: '1e6 / (logic_depth * gate_delay_ps + flop_overhead_ps)',
  units: {},
};
for (const unit of opts.units) {
  if (opts.only === 'fpga') {
    const [fpgaSeconds, f] = await fpga(unit);
    results.units[unit] = { fpga: f };
    console.log(`${unit}: ECP5 ${fpgaSeconds.toFixed(1)} s: ${JSON.stringify(f)}`);
    continue;
  }
  const g = await generic(unit);
  const [fpgaSeconds, f] = opts.only === 'generic' ? [0, undefined] : await fpga(unit);
  results.units[unit] = {
    cells: g.cells,
    flops: g.flops,
    transistors: g.transistors,
    ge: round(g.transistors / 4, 1),
    area_um2: round(g.transistors / 4 * TECH.ge_area_um2, 1),
    logic_depth: g.depth,
    fmax_mhz: round(fmax(g.depth), 1),
    critical_path: { from: g.path.from, to: g.path.to },
    ...(setupText(unit) ? { setup: setupText(unit) } : {}),
    fpga: f,
  };
  // Run times depend on the machine's load, so they are printed, not written: the file holds
  // only what synthesis determines.
  const fpgaTime = opts.only === 'generic' ? '' : `, ECP5 ${fpgaSeconds.toFixed(1)} s`;
  console.log(`${unit}: generic ${g.seconds.toFixed(1)} s${fpgaTime}: ` +
              JSON.stringify(results.units[unit]));
}
writeResults(results);

function writeResults(results) {
  addPipeline(results);
  const tmp = `${opts.results}.tmp`;
  fs.writeFileSync(tmp, JSON.stringify(results, null, 2) + '\n');
  fs.renameSync(tmp, opts.results);
  console.log(`wrote ${opts.results}`);
}

function sumOf(results, mods) {
  const u = mods.map((m) => results.units[m]);
  const sum = (f) => u.reduce((s, x) => s + f(x), 0);
  const ge = sum((x) => x.ge);
  const withFpga = u.every((x) => x.fpga);
  return {
    modules: mods,
    cells: sum((x) => x.cells),
    flops: sum((x) => x.flops),
    transistors: sum((x) => x.transistors),
    ge: round(ge, 1),
    area_um2: round(ge * TECH.ge_area_um2, 1),
    logic_depth: Math.max(...u.map((x) => x.logic_depth)),
    fmax_mhz: Math.min(...u.map((x) => x.fmax_mhz)),
    fpga: withFpga ? {
      flow: 'synth_ecp5',
      luts: sum((x) => x.fpga.luts),
      ffs: sum((x) => x.fpga.ffs),
      dsps: sum((x) => x.fpga.dsps),
      brams: sum((x) => x.fpga.brams),
    } : undefined,
  };
}

function addPipeline(results) {
  delete results.pipeline;
  delete results.shared;
  const required = ['leapcast_pipe_top', 'leapcast_skip_unit'];
  if (!required.every((m) => results.units[m]?.ge !== undefined)) return;
  // A frame unit not (yet) in the file is left out; `modules` records what was summed.
  const present = (mods) => mods.filter((m) => results.units[m]?.ge !== undefined);
  const p = sumOf(results, present(PIPE_MODULES));
  const shared = present(SHARED_MODULES);
  if (shared.length > 0) {
    results.shared = sumOf(results, shared);
    // The clock every pipeline stage and the shared arbitration must reach.
    p.fmax_mhz = Math.min(p.fmax_mhz, results.shared.fmax_mhz);
    p.logic_depth = Math.max(p.logic_depth, results.shared.logic_depth);
  }
  p.skip_unit_share = round(results.units.leapcast_skip_unit.ge / p.ge, 4);
  results.pipeline = p;
}
