// Small DOM builders shared by the panels.

/**
 * A label and a number box with its unit, as the parameter grids lay them out. Returns the three
 * elements; the caller appends `label` and `num` and listens on `box`.
 */
export function numberField(id, labelText, unit) {
  const label = document.createElement("label");
  label.htmlFor = id;
  label.textContent = labelText;
  const num = document.createElement("span");
  num.className = "num";
  num.innerHTML = `<input type="number" id="${id}" step="any" inputmode="decimal"><span class="unit"></span>`;
  num.querySelector(".unit").textContent = unit;
  const box = num.querySelector("input");
  box.setAttribute("aria-label", `${labelText}${unit ? ` in ${unit}` : ""}`);
  return { label, num, box };
}

export const $ = (id) => document.getElementById(id);

/** An element `tag` with `props` set and `children` appended. */
export function el(tag, props = {}, ...children) {
  const e = Object.assign(document.createElement(tag), props);
  e.append(...children);
  return e;
}

/** Sets an element's text only when it differs: an unchanged text costs no style or layout. */
export function setText(el, s) {
  if (el.textContent !== s) el.textContent = s;
}
