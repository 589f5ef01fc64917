// A Pareto front: the designs none of which is better in both objectives, one point each, joined
// in order; the design now and the one opened last marked; hovering a point names its variables
// and figures, a click opens it.

import { fitBox, hide, line, nearest, palette, pos, show, xyPlot } from "./kit.js";

/**
 * @param {HTMLElement} el the chart
 * @param {object} o tooltip, onOpen(i) (the i-th design clicked), describe(i) (its hover text)
 */
export function createFront(el, o) {
  const p = palette();
  let pts = { x: [], y: [] }, picked = -1;
  const plot = xyPlot(el, p, {
    // Named on the first update: a label here keeps its room.
    xLabel: " ",
    yLabel: " ",
    series: [line(p.series[0], { width: 1.5, dash: [4, 3] })],
    box: (u) => {
      if (!pts.x.length) return [0, 1, 0, 1];
      // A figure held (nearly) still along the front is given a span its ticks can tell apart.
      const span = (vs) => {
        const lo = Math.min(...vs), hi = Math.max(...vs), least = 1e-3 * Math.max(Math.abs(lo), Math.abs(hi), 1e-12);
        return hi - lo >= least ? [lo, hi] : [(lo + hi) / 2 - least, (lo + hi) / 2 + least];
      };
      return fitBox([...span(pts.x), ...span(pts.y)], u.bbox.width || 400, u.bbox.height || 300, false);
    },
    draw(u) {
      const ctx = u.ctx, d = devicePixelRatio;
      // Where each design is drawn (CSS px in the plot's overlay), for readers of the page's state.
      el.dataset.at = JSON.stringify(pts.x.map((x, i) => [Math.round(u.valToPos(x, "x")), Math.round(u.valToPos(pts.y[i], "y"))]));
      pts.x.forEach((x, i) => {
        const [px, py] = pos(u, x, pts.y[i]);
        ctx.fillStyle = i === picked ? p.run : p.series[0];
        ctx.beginPath();
        ctx.arc(px, py, (i === picked ? 7 : 5) * d, 0, 2 * Math.PI);
        ctx.fill();
      });
    },
    onMove(u, e) {
      const hit = nearest(u, e, [[pts.x, pts.y]], 14);
      u.over.style.cursor = hit ? "pointer" : "";
      if (!hit) return hide(o.tooltip);
      show(o.tooltip, e, `${o.describe(hit.i)}\n(click to open this design)`);
    },
    onLeave: () => hide(o.tooltip),
    onClick(u, e) {
      const hit = nearest(u, e, [[pts.x, pts.y]], 14);
      if (hit) o.onOpen(hit.i);
    },
  });
  return {
    /** The front: its points' two figures and the axes' names. */
    update(x, y, labels) {
      pts = { x, y };
      picked = -1;
      plot.u.axes[0].label = labels.x;
      plot.u.axes[1].label = labels.y;
      el.dataset.points = String(x.length);
      plot.setData([null, [x, y]]);
    },
    /** Marks design `i` as the one open (−1: none of them). */
    mark(i) {
      if (i === picked) return;
      picked = i;
      plot.u.redraw(false, false);
    },
    uplots: () => [plot.u],
    csv: () => null,
  };
}
