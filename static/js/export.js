// Export: a plot as PNG (its canvases stacked on the panel colour, titled, with its key — the
// marks the page explains beside it, A's included — and a caption that states the parameters),
// its data as CSV, the whole configuration as a JSON file.

import { wrap } from "./plot/kit.js";

export function save(name, blob) {
  const a = document.createElement("a");
  a.href = URL.createObjectURL(blob);
  a.download = name;
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 10_000);
}

/** The marks a key can show, by the class the page gives each (style.css `.mark-*`). */
const MARKS = ["line", "dash", "ghost", "cross", "square", "dot", "cloud", "band"];

/** A chart's key as the page shows it: the list after its last element, each item's mark (its
 * kind and colour) and words. */
export function legendOf(chart) {
  const last = document.getElementById(chart.ids.at(-1));
  const list = last?.nextElementSibling?.classList.contains("legend") ? last.nextElementSibling : null;
  if (!list) return [];
  return [...list.children].filter((li) => !li.hidden).map((li) => {
    const mark = li.querySelector(".mark");
    const kind = MARKS.find((m) => mark?.classList.contains(`mark-${m}`)) ?? "line";
    const color = mark ? getComputedStyle(mark).borderTopColor : "";
    return { kind, color, text: li.textContent.trim() };
  });
}

/** One mark of a key, `s` canvas px wide, centred at (x, y). */
function drawMark(ctx, { kind, color }, x, y, s, css) {
  const v = (n) => css.getPropertyValue(n).trim();
  const ink = v("--ink"), run = v("--run"), stall = v("--stall");
  ctx.save();
  ctx.lineWidth = Math.max(1, s / 8);
  if (kind === "line" || kind === "dash" || kind === "ghost") {
    ctx.strokeStyle = color || ink;
    ctx.lineWidth = Math.max(1, s / (kind === "line" ? 5 : 7));
    if (kind !== "line") ctx.setLineDash([s / 4, s / 6]);
    ctx.beginPath();
    ctx.moveTo(x - s / 2, y);
    ctx.lineTo(x + s / 2, y);
    ctx.stroke();
  } else if (kind === "cross") {
    ctx.strokeStyle = ink;
    const h = s / 3;
    ctx.beginPath();
    ctx.moveTo(x - h, y - h);
    ctx.lineTo(x + h, y + h);
    ctx.moveTo(x + h, y - h);
    ctx.lineTo(x - h, y + h);
    ctx.stroke();
  } else if (kind === "square") {
    ctx.strokeStyle = ink;
    ctx.strokeRect(x - s / 4, y - s / 4, s / 2, s / 2);
  } else if (kind === "band") {
    ctx.fillStyle = v("--c5");
    ctx.globalAlpha = 0.25;
    ctx.fillRect(x - s / 2, y - s / 4, s, s / 2);
  } else {
    // A dot or a cloud: green where they run, red where they stall.
    const r = kind === "dot" ? s / 4 : s / 6;
    for (const [dx, c] of [[-r, run], [r, stall]]) {
      ctx.fillStyle = c;
      ctx.beginPath();
      ctx.arc(x + dx, y, r, 0, 2 * Math.PI);
      ctx.fill();
    }
  }
  ctx.restore();
}

/** One PNG of `uplots` (top to bottom) under `title`, with its key (`legend`, legendOf) and
 * `caption` below; `scale` as drawn. */
export function pngBlob(title, caption, uplots, scale = 1, legend = []) {
  const canvases = uplots.map((u) => u.ctx.canvas);
  const k = devicePixelRatio * scale;
  const width = Math.max(...canvases.map((c) => c.width));
  const out = document.createElement("canvas");
  const measure = out.getContext("2d");
  measure.font = `${Math.round(12 * k)}px system-ui, sans-serif`;
  const markW = 22 * k, lineH = 17 * k;
  const keyLines = legend.map((item) => wrap(measure, item.text, width - 20 * k - markW - 6 * k));
  const lines = wrap(measure, caption, width - 20 * k);
  const key = keyLines.reduce((n, l) => n + l.length, 0) * lineH + (legend.length ? 8 * k : 0);
  const head = Math.round(30 * k), foot = Math.round(key + lines.length * lineH + 12 * k);
  out.width = width;
  out.height = head + canvases.reduce((h, c) => h + c.height, 0) + foot;
  const ctx = out.getContext("2d");
  const css = getComputedStyle(document.documentElement);
  ctx.fillStyle = css.getPropertyValue("--panel").trim() || "#fff";
  ctx.fillRect(0, 0, out.width, out.height);
  const ink = css.getPropertyValue("--ink").trim() || "#000";
  ctx.fillStyle = ink;
  ctx.font = `600 ${Math.round(15 * k)}px system-ui, sans-serif`;
  ctx.textBaseline = "middle";
  ctx.fillText(title, 10 * k, head / 2);
  let y = head;
  for (const c of canvases) {
    ctx.drawImage(c, 0, y);
    y += c.height;
  }
  ctx.font = `${Math.round(12 * k)}px system-ui, sans-serif`;
  y += 10 * k;
  legend.forEach((item, i) => {
    drawMark(ctx, item, 10 * k + markW / 2, y + 8 * k, markW * 0.8, css);
    ctx.fillStyle = ink;
    keyLines[i].forEach((l, j) => ctx.fillText(l, 10 * k + markW + 6 * k, y + 8 * k + j * lineH));
    y += keyLines[i].length * lineH;
  });
  if (legend.length) y += 8 * k;
  ctx.fillStyle = css.getPropertyValue("--muted").trim() || ink;
  lines.forEach((l, i) => ctx.fillText(l, 10 * k, y + (17 * i + 8) * k));
  return new Promise((resolve) => out.toBlob(resolve, "image/png"))
    .then(async (blob) => new Blob([withText(new Uint8Array(await blob.arrayBuffer()), { Title: title, Description: caption })], { type: "image/png" }));
}

const CRC_TABLE = Array.from({ length: 256 }, (_, n) => {
  let c = n;
  for (let k = 0; k < 8; k++) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
  return c >>> 0;
});
function crc32(bytes) {
  let c = 0xffffffff;
  for (const b of bytes) c = CRC_TABLE[(c ^ b) & 0xff] ^ (c >>> 8);
  return (c ^ 0xffffffff) >>> 0;
}

/**
 * The PNG `png` with its title and caption also as text the file carries (iTXt chunks, UTF-8,
 * after the header), so that the parameters travel with the image when it is filed or searched.
 */
function withText(png, fields) {
  const enc = new TextEncoder();
  const chunks = Object.entries(fields).map(([key, value]) => {
    // keyword, NUL, not compressed (0, 0), no language tag, NUL, no translated keyword, NUL, text
    const data = new Uint8Array([...enc.encode(key), 0, 0, 0, 0, 0, ...enc.encode(value)]);
    const typed = new Uint8Array([...enc.encode("iTXt"), ...data]);
    const out = new Uint8Array(12 + data.length);
    const view = new DataView(out.buffer);
    view.setUint32(0, data.length);
    out.set(typed, 4);
    view.setUint32(8 + data.length, crc32(typed));
    return out;
  });
  const headerEnd = 8 + 25; // the signature, then IHDR (13 bytes of data, 12 of length, type, CRC)
  const parts = [png.subarray(0, headerEnd), ...chunks, png.subarray(headerEnd)];
  const all = new Uint8Array(parts.reduce((n, p) => n + p.length, 0));
  let at = 0;
  for (const p of parts) {
    all.set(p, at);
    at += p.length;
  }
  return all;
}

/** RFC 4180 CSV: numbers at full precision, text quoted when it must be; a row of one cell that
 * begins with "#" is a comment line, written as it is (what the table is of: `comment="#"` in
 * pandas, `#` in gnuplot and R's `comment.char`). */
export function toCsv(rows) {
  const cell = (v) => {
    const s = v == null ? "" : String(v);
    return /[",\n]/.test(s) ? `"${s.replace(/"/g, '""')}"` : s;
  };
  const line = (r) => (r.length === 1 && String(r[0]).startsWith("#") ? String(r[0]).replace(/[\r\n]+/g, " ") : r.map(cell).join(","));
  return rows.map(line).join("\r\n") + "\r\n";
}

export function downloadCsv(file, rows) {
  save(file, new Blob([toCsv(rows)], { type: "text/csv" }));
}

export function downloadJson(file, value) {
  save(file, new Blob([JSON.stringify(value, null, 2) + "\n"], { type: "application/json" }));
}
