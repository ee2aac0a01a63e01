// Runs the pinned WebAssembly Yosys (npm @yowasp/yosys) as if it were a native binary.
// The package has no executable: runYosys(args, files) works on an in-memory file tree. This
// script mounts a work directory as that tree, runs Yosys inside it and writes back every file
// Yosys created or changed, so callers use relative paths and read the results from disk.
//
// Usage: node yosys.mjs <npm prefix holding node_modules/@yowasp/yosys> <workdir> <yosys args...>
// Exit status: Yosys's own (0 on success).
import fs from 'node:fs';
import path from 'node:path';
import { loadYosys } from './load_yosys.mjs';

const [prefix, workdir, ...args] = process.argv.slice(2);
if (!prefix || !workdir) {
  process.stderr.write('usage: node yosys.mjs <npm prefix> <workdir> <yosys args...>\n');
  process.exit(2);
}
if (!fs.statSync(workdir, { throwIfNoEntry: false })?.isDirectory()) {
  process.stderr.write(`yosys.mjs: work directory ${workdir} does not exist\n`);
  process.exit(2);
}

function readTree(dir) {
  const tree = {};
  for (const entry of fs.readdirSync(dir, { withFileTypes: true })) {
    const full = path.join(dir, entry.name);
    if (entry.isDirectory()) tree[entry.name] = readTree(full);
    else if (entry.isFile()) tree[entry.name] = new Uint8Array(fs.readFileSync(full));
  }
  return tree;
}

function writeTree(dir, tree, before) {
  for (const [name, value] of Object.entries(tree)) {
    const full = path.join(dir, name);
    const old = before ? before[name] : undefined;
    if (value instanceof Uint8Array || typeof value === 'string') {
      const bytes = typeof value === 'string' ? Buffer.from(value) : Buffer.from(value);
      if (!(old instanceof Uint8Array) || !Buffer.from(old).equals(bytes)) {
        fs.writeFileSync(full, bytes);
      }
    } else {
      fs.mkdirSync(full, { recursive: true });
      writeTree(full, value, old instanceof Uint8Array ? undefined : old);
    }
  }
}

let runYosys;
try {
  ({ runYosys } = await loadYosys(prefix));
} catch (e) {
  process.stderr.write(`yosys.mjs: ${e.message}\n`);
  process.exit(2);
}
const input = readTree(workdir);
const out = (stream) => (bytes) => { if (bytes) stream.write(bytes); };
let files;
let code = 0;
try {
  files = await runYosys(args, input, {
    stdout: out(process.stdout),
    stderr: out(process.stderr),
    decodeASCII: false,
  });
} catch (e) {
  if (e && typeof e.code === 'number' && e.files) {
    files = e.files;
    code = e.code;
  } else {
    throw e;
  }
}
if (files) writeTree(workdir, files, input);
process.exitCode = code;
