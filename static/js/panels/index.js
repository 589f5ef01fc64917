// Every panel of the page, registered once, in the page's order (their work is asked in it: the
// analysis first). A panel is one module: a factory `(ctx) => panel` whose fields registry.js
// describes — its key, its section, its charts, the work it asks for and when, how it renders the
// answer, its CSV, print and presentation forms. To add a panel: write static/js/panels/NAME.js
// and add its line here; `ctx` (app.js) gives it the store, the tooltip and the page's actions.

import analysis from "./readouts.js";
import bode from "./bode.js";
import compare from "./compare.js";
import design from "./design.js";
import fit from "./fit.js";
import hb from "./hb.js";
import load from "./load.js";
import locus from "./locus.js";
import machine from "./machine.js";
import map from "./map.js";
import mc from "./mc.js";
import nyquist from "./nyquist.js";
import sim from "./sim.js";
import tornado from "./tornado.js";

export const PANELS = [
  analysis,
  machine,
  compare,
  locus,
  bode,
  nyquist,
  design,
  map,
  sim,
  hb,
  load,
  fit,
  tornado,
  mc,
];
