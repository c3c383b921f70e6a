// Runs the Khronos glTF validator (npm's gltf-validator) on each .glb given;
// prints its counts and messages, and exits 1 when any has an error or a warning.
import { readFileSync } from 'node:fs';
import validator from 'gltf-validator';

let failed = false;
for (const file of process.argv.slice(2)) {
  const report = await validator.validateBytes(new Uint8Array(readFileSync(file)));
  const { numErrors, numWarnings, numInfos } = report.issues;
  console.log(`${file}: ${numErrors} errors, ${numWarnings} warnings, ${numInfos} infos (validator ${report.validatorVersion})`);
  for (const m of report.issues.messages) if (m.severity <= 1) console.log(`  ${m.code} at ${m.pointer}: ${m.message}`);
  failed ||= numErrors > 0 || numWarnings > 0;
}
process.exit(failed ? 1 : 0);
