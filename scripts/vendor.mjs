// Copies the pinned uPlot from node_modules into static/vendor/uplot/ with its licence, so the
// page works offline and no CDN is ever asked. Run after changing uPlot's version in package.json.
import { copyFileSync, mkdirSync, readFileSync, writeFileSync } from "node:fs";

const dest = "static/vendor/uplot";
mkdirSync(dest, { recursive: true });
for (const f of ["dist/uPlot.esm.js", "dist/uPlot.min.css", "LICENSE"]) {
  copyFileSync(`node_modules/uplot/${f}`, `${dest}/${f.split("/").pop()}`);
}
const { version } = JSON.parse(readFileSync("node_modules/uplot/package.json", "utf8"));
writeFileSync(`${dest}/VERSION`, `${version}\n`);
console.log(`vendored uPlot ${version} into ${dest}`);
