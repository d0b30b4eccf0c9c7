// Validates a .glb/.gltf file with the Khronos glTF-Validator and prints its report as JSON.
// Exit status: 0 valid, 1 errors (or warnings with --strict), 2 bad usage or unreadable file.
// Usage: node validate.mjs [--strict] <file>
import { readFile } from 'node:fs/promises';
import { basename } from 'node:path';
import validator from 'gltf-validator';

const args = process.argv.slice(2);
const strict = args.includes('--strict');
const files = args.filter((a) => a !== '--strict');
if (files.length !== 1) {
  console.error('usage: node validate.mjs [--strict] <file.glb>');
  process.exit(2);
}

let bytes;
try {
  bytes = new Uint8Array(await readFile(files[0]));
} catch (e) {
  console.error(`validate: cannot read ${files[0]}: ${e.message}`);
  process.exit(2);
}

// A recording is self-contained: any external resource is itself a defect.
let report;
try {
  report = await validator.validateBytes(bytes, {
    uri: basename(files[0]),
    maxIssues: 200,
    externalResourceFunction: (uri) => Promise.reject(new Error(`external resource ${uri}`)),
  });
} catch (e) {
  // The validator throws (instead of reporting) when the bytes are not glTF at all.
  console.error(`validate: ${files[0]}: not glTF: ${e.message ?? e}`);
  process.exit(1);
}
console.log(JSON.stringify(report, null, 2));
const { numErrors, numWarnings } = report.issues;
console.error(`validate: ${files[0]}: ${numErrors} errors, ${numWarnings} warnings`);
process.exit(numErrors > 0 || (strict && numWarnings > 0) ? 1 : 0);
