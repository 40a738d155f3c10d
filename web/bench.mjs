// Benchmark of the wasm build under Node: steps the bench bed as
// `tetherdem bench` does and prints the same line, measured in CPU time.
// Usage: node web/bench.mjs PKG_DIR BED.csv SIDE STEPS GRAVITY DT
import { readFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import path from 'node:path';

const [pkg, bedPath, side, steps, gravity, dt] = process.argv.slice(2);
const require = createRequire(import.meta.url);
const wasm = require(path.resolve(pkg, 'tetherdem_web.js'));
// The core parses the bed (and checks its header).
const bed = readFileSync(bedPath, 'utf8');
const t0 = process.cpuUsage();
const n = wasm.bench_steps(bed, Number(side), Number(steps), Number(gravity), Number(dt));
const u = process.cpuUsage(t0);
const cpu = (u.user + u.system) / 1e6;
console.log(`natoms=${n} steps=${steps} cpu_s=${cpu.toFixed(3)} particle_steps_per_cpu_s=${(n * steps / cpu).toExponential(4)}`);
