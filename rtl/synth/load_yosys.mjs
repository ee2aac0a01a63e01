// Loads the pinned WebAssembly Yosys (npm @yowasp/yosys) with one change to its runtime's
// in-memory file system, so that large files do not take quadratic time to write.
//
// The runtime (@yowasp/runtime, bundled into gen/bundle.js) grows a file on every write by
// allocating a new array of the old length plus the new bytes and copying the old contents: a
// file written in n chunks costs O(n^2) bytes copied. Yosys writes every file it makes through it,
// the log (-l), write_rtlil checkpoints and the netlists ABC reads and writes
// (<abc-temp-dir>/input.blif, output.blif), so the large units spent most of their CPU time
// copying: a 5 MB file written 4096 bytes at a time takes 4 s of user time and 4 s of system
// time; a 50 MB netlist 100 times that. Here the file's storage doubles when it is full and the
// file is a view of its first bytes, so a write copies only its own bytes (amortised). Yosys and
// ABC are the same WebAssembly; only the host's copying changes, so every figure is the same.
//
// The patched bundle is imported from a data: URL (nothing is written into the installed
// package); its one relative import, the WebAssembly resources, is made absolute. If the bundle
// does not have the expected text (another runtime version), this fails rather than running the
// slow runtime unnoticed.
import fs from 'node:fs';
import path from 'node:path';
import { pathToFileURL } from 'node:url';

const SLOW_WRITE = `  write(contents) {
    const newData = new Uint8Array(this.file.data.length + contents.length);
    newData.set(this.file.data);
    newData.subarray(Number(this.offset)).set(contents);
    this.file.data = newData;
    this.offset += BigInt(contents.length);
  }`;
// file.data stays a Uint8Array of exactly the file's length (every reader uses its length and
// subarrays); the bytes past it in the same buffer are the room to grow.
const FAST_WRITE = `  write(contents) {
    const at = Number(this.offset);
    const data = this.file.data;
    const length = Math.max(data.length, at + contents.length);
    let store = this.file.store;
    if (store === undefined || store.buffer !== data.buffer || store.byteOffset !== data.byteOffset ||
        store.length < length) {
      const grown = new Uint8Array(Math.max(length, 2 * data.length, 65536));
      grown.set(data);
      store = grown;
      this.file.store = store;
    }
    store.set(contents, at);
    this.file.data = store.subarray(0, length);
    this.offset += BigInt(contents.length);
  }`;
const RESOURCES = 'import("./resources-yosys.js")';

export async function loadYosys(prefix) {
  const gen = path.join(prefix, 'node_modules', '@yowasp', 'yosys', 'gen');
  const bundle = path.join(gen, 'bundle.js');
  if (!fs.existsSync(bundle)) {
    throw new Error(`no @yowasp/yosys under ${prefix} (rtl/synth/setup.sh)`);
  }
  let source = fs.readFileSync(bundle, 'utf8');
  if (!source.includes(SLOW_WRITE) || !source.includes(RESOURCES)) {
    throw new Error(`${bundle}: not the runtime load_yosys.mjs knows (write or resources)`);
  }
  source = source.replace(SLOW_WRITE, FAST_WRITE).replace(
      RESOURCES, `import(${JSON.stringify(pathToFileURL(path.join(gen, 'resources-yosys.js')).href)})`);
  const url = 'data:text/javascript;base64,' + Buffer.from(source).toString('base64');
  return import(url);
}
