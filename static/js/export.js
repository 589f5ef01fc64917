// Export: a plot as PNG (its canvases stacked on the panel colour, titled) and its data as CSV;
// the whole configuration as a JSON file.

function save(name, blob) {
  const a = document.createElement("a");
  a.href = URL.createObjectURL(blob);
  a.download = name;
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 10_000);
}

/** One PNG of `uplots` (top to bottom) under `title`. */
export function pngBlob(title, uplots) {
  const canvases = uplots.map((u) => u.ctx.canvas);
  const dpr = devicePixelRatio;
  const head = Math.round(28 * dpr);
  const width = Math.max(...canvases.map((c) => c.width));
  const height = head + canvases.reduce((h, c) => h + c.height, 0);
  const out = document.createElement("canvas");
  out.width = width;
  out.height = height;
  const ctx = out.getContext("2d");
  const css = getComputedStyle(document.documentElement);
  ctx.fillStyle = css.getPropertyValue("--panel").trim() || "#fff";
  ctx.fillRect(0, 0, width, height);
  ctx.fillStyle = css.getPropertyValue("--ink").trim() || "#000";
  ctx.font = `600 ${Math.round(14 * dpr)}px system-ui, sans-serif`;
  ctx.textBaseline = "middle";
  ctx.fillText(title, 10 * dpr, head / 2);
  let y = head;
  for (const c of canvases) {
    ctx.drawImage(c, 0, y);
    y += c.height;
  }
  return new Promise((resolve) => out.toBlob(resolve, "image/png"));
}

export async function downloadPng(file, title, uplots) {
  save(file, await pngBlob(title, uplots));
}

/** RFC 4180 CSV: numbers at full precision, text quoted when it must be. */
export function toCsv(rows) {
  const cell = (v) => {
    const s = v == null ? "" : String(v);
    return /[",\n]/.test(s) ? `"${s.replace(/"/g, '""')}"` : s;
  };
  return rows.map((r) => r.map(cell).join(",")).join("\r\n") + "\r\n";
}

export function downloadCsv(file, rows) {
  save(file, new Blob([toCsv(rows)], { type: "text/csv" }));
}

export function downloadJson(file, value) {
  save(file, new Blob([JSON.stringify(value, null, 2) + "\n"], { type: "application/json" }));
}
