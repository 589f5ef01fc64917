// Export: a plot as PNG (its canvases stacked on the panel colour, titled, with a caption that
// states the parameters), its data as CSV, the whole configuration as a JSON file.

export function save(name, blob) {
  const a = document.createElement("a");
  a.href = URL.createObjectURL(blob);
  a.download = name;
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 10_000);
}

/** Wraps `s` into lines no wider than `width` on `ctx`. */
function wrap(ctx, s, width) {
  const lines = [];
  let line = "";
  for (const word of s.split(" ")) {
    const next = line ? `${line} ${word}` : word;
    if (ctx.measureText(next).width > width && line) {
      lines.push(line);
      line = word;
    } else {
      line = next;
    }
  }
  if (line) lines.push(line);
  return lines;
}

/** One PNG of `uplots` (top to bottom) under `title`, with `caption` below; `scale` as drawn. */
export function pngBlob(title, caption, uplots, scale = 1) {
  const canvases = uplots.map((u) => u.ctx.canvas);
  const k = devicePixelRatio * scale;
  const width = Math.max(...canvases.map((c) => c.width));
  const out = document.createElement("canvas");
  const measure = out.getContext("2d");
  measure.font = `${Math.round(12 * k)}px system-ui, sans-serif`;
  const lines = wrap(measure, caption, width - 20 * k);
  const head = Math.round(30 * k), foot = Math.round((lines.length * 17 + 12) * k);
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
  ctx.fillStyle = css.getPropertyValue("--muted").trim() || ink;
  lines.forEach((l, i) => ctx.fillText(l, 10 * k, y + (10 + 17 * i + 8) * k));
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
