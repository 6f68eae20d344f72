// Lints the GitHub workflows (.github/workflows/*.yml) with actionlint, run offline from
// the npm package `actionlint` (actionlint compiled to WebAssembly). They cannot run on
// this machine, so this is what keeps them valid. Exits with 1 on any finding.
//
//     node scripts/check_workflows.mjs [DIR_WITH_node_modules]
import { readdir, readFile } from "node:fs/promises";
import { createRequire } from "node:module";
import path from "node:path";

const root = path.resolve(path.dirname(new URL(import.meta.url).pathname), "..");
const modules = process.argv[2] ?? path.join(root, ".tools");
const require = createRequire(path.join(modules, "package.json"));
const { createLinter } = await import(require.resolve("actionlint"));
const lint = await createLinter();
const dir = path.join(root, ".github", "workflows");
let findings = 0;
const files = (await readdir(dir)).filter((f) => f.endsWith(".yml") || f.endsWith(".yaml"));
for (const f of files) {
  const file = path.join(".github", "workflows", f);
  for (const r of lint(await readFile(path.join(root, file), "utf8"), file)) {
    console.log(`${r.file}:${r.line}:${r.column}: ${r.message} [${r.kind}]`);
    findings += 1;
  }
}
console.log(`actionlint: ${files.length} workflows, ${findings} findings`);
process.exit(findings === 0 && files.length > 0 ? 0 : 1);
