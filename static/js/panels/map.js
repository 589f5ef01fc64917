// The design map over two parameters: where the engine runs, coloured by growth or frequency, the
// engine marked on it. It does not depend on the two parameters' own values: it is asked again
// only when another parameter or an axis changes, while it is near the screen; during a drag it is
// coarse, so it keeps up, and full once the drag ends.

import { $, setText } from "../dom.js";
import { createDesignMap, describeMap } from "../plot/map.js";
import { currentParams, loadFieldNames, machineOf, setField } from "../state.js";
import { described } from "../units.js";
import { titled } from "./machine.js";

/** Every value a map axis may be: the parameters, and the load's fields as `load.<field>`. */
const values = (inputs) => ({
  ...currentParams(inputs),
  ...Object.fromEntries(Object.entries(inputs.load ?? {}).filter(([k]) => k !== "kind").map(([k, v]) => [`load.${k}`, v])),
});

const MAP_FULL = [160, 120];
const MAP_COARSE = [64, 48];

export default function map({ store, tip, freqUnit, choice, edit }) {
  const state = store.inputs;
  /** What a map answers: the axes and every other parameter and load field, at a resolution. */
  const answers = (inputs, full) => {
    const rest = values(inputs);
    delete rest[inputs.map_x];
    delete rest[inputs.map_y];
    return { preset: inputs.preset, kind: inputs.load?.kind ?? "none", rest, axes: [inputs.map_x, inputs.map_y], full };
  };
  const chart = {
    ids: ["plot-map"],
    title: () => titled(`Design map ${described(state.map_x)?.symbol} × ${described(state.map_y)?.symbol}`, state.load),
    make: ([el]) => createDesignMap(el, {
      tooltip: tip,
      freqUnit,
      colorBy: () => state.map_color,
      ranges: () => store.result("analysis")?.ranges,
      onPick: (xName, x, yName, y) => edit((s) => {
        setField(s, xName, x);
        setField(s, yName, y);
      }),
    }),
    fill(plot) {
      const m = store.result("map");
      if (m) plot.update(m);
      plot.mark(values(state));
    },
  };
  // The load's fields join the parameters the axes may be.
  store.subscribe((s) => s.inputs.load?.kind ?? "none", () => {
    for (const id of ["map-x", "map-y"]) {
      const select = $(id);
      for (const o of [...select.options]) if (o.value.startsWith("load.")) o.remove();
      for (const name of loadFieldNames(state.load)) select.add(new Option(`${described(name).symbol} (load)`, name));
    }
    $("map-x").value = state.map_x;
    $("map-y").value = state.map_y;
  });
  for (const id of ["map-x", "map-y"]) {
    $(id).addEventListener("change", () => store.change((s) => {
      const x = $("map-x").value, y = $("map-y").value;
      // Two axes must differ: swap instead.
      if (x === y) [s.map_x, s.map_y] = id === "map-x" ? [x, s.map_x] : [s.map_y, y];
      else [s.map_x, s.map_y] = [x, y];
    }));
  }
  store.subscribe((s) => [s.inputs.map_x, s.inputs.map_y], ([x, y]) => {
    $("map-x").value = x;
    $("map-y").value = y;
  });
  choice("color", "map_color");
  let look = null; // the colouring drawn: what it is coloured by, in which unit
  let drawn = null; // the answer drawn
  return {
    key: "map",
    element: "panel-map",
    charts: { map: chart },
    present: { map: "Design map" },
    request(inputs, s) {
      const coarse = s.gesture !== null;
      // A coarse map is not asked for over a full one of the same engine.
      if (coarse && s.current("map", answers(inputs, true))) return null;
      const [x, y] = coarse ? MAP_COARSE : MAP_FULL;
      return {
        op: "design-map",
        lane: "map",
        when: "visible",
        body: { ...machineOf(inputs), x: { param: inputs.map_x, points: x }, y: { param: inputs.map_y, points: y } },
        for: answers(inputs, !coarse),
      };
    },
    watch: (s) => [s.entry("map"), values(s.inputs), s.inputs.map_color, s.inputs.freq_unit],
    render(m) {
      if (look !== `${state.map_color} ${state.freq_unit}`) {
        look = `${state.map_color} ${state.freq_unit}`;
        chart.plot.redraw();
      }
      // The map is painted again only for a new answer; a drag moves the engine's mark on it.
      if (m && store.entry("map") !== drawn) {
        drawn = store.entry("map");
        chart.plot.update(m);
        setText($("map-summary"), describeMap(m));
      }
      chart.plot.mark(values(state));
    },
  };
}
