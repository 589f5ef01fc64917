// Copies the pinned front-end libraries from node_modules into static/vendor/ with their licences,
// so the page works offline and no CDN is ever asked: uPlot (the plots) and qrcode-generator (the
// share and live links as QR codes, made in the page). Run after changing a version in
// package.json.
import { copyFileSync, mkdirSync, readFileSync, writeFileSync } from "node:fs";

function vendor(pkg, dest, files, licence) {
  mkdirSync(dest, { recursive: true });
  for (const f of files) copyFileSync(`node_modules/${pkg}/${f}`, `${dest}/${f.split("/").pop()}`);
  if (licence) writeFileSync(`${dest}/LICENSE`, licence);
  const { version } = JSON.parse(readFileSync(`node_modules/${pkg}/package.json`, "utf8"));
  writeFileSync(`${dest}/VERSION`, `${version}\n`);
  console.log(`vendored ${pkg} ${version} into ${dest}`);
}

vendor("uplot", "static/vendor/uplot", ["dist/uPlot.esm.js", "dist/uPlot.min.css", "LICENSE"]);
// qrcode-generator ships its MIT licence in the source's header only: written out beside it.
vendor("qrcode-generator", "static/vendor/qrcode", ["dist/qrcode.mjs"], `QR Code Generator for JavaScript
Copyright (c) 2009 Kazuhiko Arase
URL: http://www.d-project.com/
Licensed under the MIT license: http://www.opensource.org/licenses/mit-license.php

Permission is hereby granted, free of charge, to any person obtaining a copy of this software and
associated documentation files (the "Software"), to deal in the Software without restriction,
including without limitation the rights to use, copy, modify, merge, publish, distribute,
sublicense, and/or sell copies of the Software, and to permit persons to whom the Software is
furnished to do so, subject to the following conditions:

The above copyright notice and this permission notice shall be included in all copies or
substantial portions of the Software.

THE SOFTWARE IS PROVIDED "AS IS", WITHOUT WARRANTY OF ANY KIND, EXPRESS OR IMPLIED, INCLUDING BUT
NOT LIMITED TO THE WARRANTIES OF MERCHANTABILITY, FITNESS FOR A PARTICULAR PURPOSE AND
NONINFRINGEMENT. IN NO EVENT SHALL THE AUTHORS OR COPYRIGHT HOLDERS BE LIABLE FOR ANY CLAIM, DAMAGES
OR OTHER LIABILITY, WHETHER IN AN ACTION OF CONTRACT, TORT OR OTHERWISE, ARISING FROM, OUT OF OR IN
CONNECTION WITH THE SOFTWARE OR THE USE OR OTHER DEALINGS IN THE SOFTWARE.

The word "QR Code" is a registered trademark of DENSO WAVE INCORPORATED.
`);
