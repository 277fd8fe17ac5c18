// The control panel, built from the parameter schema the server serves (/api/params/schema):
// one lil-gui folder per object ("camera", "sss", ...), one control per leaf, chosen by type
// and the schema's x-ui hints (label, step, unit, presets). Adding a parameter to the schema
// adds it here; nothing in this file names a parameter.
//
// lil-gui binds controls to plain objects, so each folder gets a small "model" object; the
// ParamStore stays the single truth, and the models are refreshed from it when anything else
// (a drag, the URL, a reset) changes the state.
//
// The same builder makes the B section of a comparison (compare_panel.js): built into a
// folder of this panel (`gui`), over a store-like view of B (`store`), with its data-param and
// data-folder names under a prefix ("compare.b."). A patch node (compare.b) gets no controls
// here: its controls are that B section.
import GUI from "../vendor/lil-gui.esm.js";
import { RecordList } from "./record_list.js";
import { isPatchNode, titleFor } from "./schema.js";

// A slider over more steps than this is useless (yaw spans ten turns, time a million
// seconds): such numbers get a plain number field.
const MAX_SLIDER_STEPS = 5000;

export class Panel {
  /**
   * @param {object} o
   * @param {object} o.schema   render_params.schema.json
   * @param {import('./params_store.js').ParamStore} o.store
   * @param {Array<{label:string, run:Function, id:string, title?:string}>} o.actions
   *        buttons at the top (Save PNG, Reset, ...)
   * @param {Object<string, Array>} o.folderActions  extra buttons per folder: {camera: [...]}
   * @param {object} o.gui     build into this lil-gui folder instead of a new panel
   * @param {string} o.prefix  prepended to data-param / data-folder names
   */
  constructor({ schema, store, actions = [], folderActions = {}, container, gui, prefix = "" }) {
    this.store = store;
    this.prefix = prefix;
    this.folders = {}; // dotted path -> lil-gui folder, for sections built into them later
    this.gui = gui ?? new GUI({ title: "Controls", container, width: 290 });
    if (!gui) this.gui.domElement.id = "panel";
    this.bindings = []; // { path, index?, model, prop, controller }
    this.lists = []; // RecordList per list of records (the lights)
    for (const a of actions) this.#button(this.gui, a);
    this.#build(this.gui, schema, [], folderActions);
    store.addEventListener("change", (e) => {
      // Our own controls already show what they set; refreshing them mid-drag would fight
      // the slider. Otherwise only the controls of the changed leaves are redrawn (a camera
      // drag changes five of them sixty times a second).
      if (e.detail.source !== "panel") this.refresh(e.detail.paths);
    });
    // A phone starts with the panel folded so the view is visible (a small desktop window
    // keeps it open: a mouse can reach the view beside it).
    if (!gui && window.matchMedia?.("(max-width: 600px) and (pointer: coarse)").matches) this.gui.close();
  }

  refresh(paths) {
    const keys = paths && new Set(paths.map((p) => p.join(".")));
    for (const list of this.lists) if (!keys || keys.has(list.key)) list.refresh();
    for (const b of this.bindings) {
      if (keys && !keys.has(b.path.join("."))) continue;
      const v = this.store.get(b.path);
      b.model[b.prop] = b.read ? b.read(v) : b.index === undefined ? v : v?.[b.index];
      b.controller.updateDisplay();
    }
  }

  #button(folder, { label, run, id, title }) {
    const model = { [id]: run };
    const c = folder.add(model, id).name(label);
    c.domElement.dataset.action = id;
    if (title) c.domElement.title = title;
    return c;
  }

  #build(folder, node, path, folderActions) {
    for (const [name, child] of Object.entries(node.properties ?? {})) {
      const p = [...path, name];
      if (isPatchNode(child)) continue;
      if (child.type === "object" && child.properties) {
        const sub = folder.addFolder(titleFor(child, name));
        sub.domElement.dataset.folder = this.prefix + p.join(".");
        this.folders[p.join(".")] = sub;
        this.#build(sub, child, p, folderActions);
        for (const a of folderActions[p.join(".")] ?? []) this.#button(sub, a);
        // The camera is steered with the mouse, and time by the server while animating:
        // their folders start closed to keep the panel as short as the seed's.
        if (name === "camera") sub.close();
      } else {
        this.#leaf(folder, child, p);
      }
    }
  }

  #leaf(folder, node, path) {
    const ui = node["x-ui"] ?? {};
    if (ui.panel === false) return; // its control lives elsewhere (the model menu)
    const key = this.prefix + path.join(".");
    const label = ui.label ?? path[path.length - 1];
    const withUnit = (s) => (ui.unit ? `${s} (${ui.unit})` : s);
    const model = {};
    const add = (prop, value, make, index) => {
      model[prop] = value;
      const c = make(model, prop);
      c.domElement.dataset.param = index === undefined ? key : `${key}[${index}]`;
      if (node.description) c.domElement.title = node.description;
      this.bindings.push({ path, index, model, prop, controller: c });
      return c;
    };
    const value = this.store.get(path);

    if (node.type === "boolean") {
      add("v", value, (m, k) => folder.add(m, k).name(label)).onChange((v) => this.#set(path, v));
      return;
    }
    if (node.type === "string") {
      const options = ui.presets ?? node.enum ?? [];
      add("v", value, (m, k) => folder.add(m, k, options).name(label)).onChange((v) =>
        this.#set(path, v),
      );
      return;
    }
    if ((node.type === "number" || node.type === "integer") && node.enum) {
      // A few allowed values (kernel taps 11 / 17 / 25): a dropdown, never a slider in between.
      add("v", value, (m, k) => folder.add(m, k, ui.presets ?? node.enum).name(label)).onChange((v) =>
        this.#set(path, Number(v)),
      );
      return;
    }
    if (node.type === "number" || node.type === "integer") {
      const presets = ui.presets;
      const coversRange =
        presets &&
        node.type === "integer" &&
        Object.keys(presets).length >= node.maximum - node.minimum + 1;
      if (coversRange) {
        // Fitzpatrick I..VI: the presets are the whole range; a dropdown says it best.
        add("v", value, (m, k) => folder.add(m, k, presets).name(label)).onChange((v) =>
          this.#set(path, v),
        );
        return;
      }
      add("v", value, (m, k) => this.#number(folder, m, k, node, ui).name(withUnit(label)))
        .onChange((v) => this.#set(path, v));
      if (presets) {
        // Colour temperature: the seed's presets, plus the slider for values in between.
        const c = add("p", value, (m, k) => folder.add(m, k, presets).name(`${label} preset`));
        c.onChange((v) => this.#set(path, v));
      }
      return;
    }
    if (node.type === "array" && node.items?.type === "object") {
      this.#records(folder, node, path, label);
      return;
    }
    if (node.type === "array" && node.maxItems && node.maxItems <= 4) {
      // Light X/Y/Z (or the schema's component names, R/G/B): one slider per component, each
      // sending the whole array.
      const names = ui.components ?? ["X", "Y", "Z", "W"];
      for (let i = 0; i < node.maxItems; i++) {
        add(
          `c${i}`,
          value?.[i],
          (m, k) => this.#number(folder, m, k, node.items ?? {}, ui).name(withUnit(`${label} ${names[i]}`)),
          i,
        ).onChange((v) => {
          const arr = [...this.store.get(path)];
          arr[i] = v;
          this.#set(path, arr);
        });
      }
      return;
    }
    console.warn(`sss: no control for parameter ${key} (type ${node.type})`);
  }

  // A list of records (the fill and rim lights): its own folder, with Add and Remove
  // (record_list.js).
  #records(folder, node, path, label) {
    const sub = folder.addFolder(label);
    sub.domElement.dataset.folder = this.prefix + path.join(".");
    const number = (f, model, prop, n, ui) => this.#number(f, model, prop, n, ui);
    this.lists.push(new RecordList({ folder: sub, node, path, label, store: this.store, number, prefix: this.prefix }));
  }

  #number(folder, model, prop, node, ui) {
    const step = ui.step ?? (node.type === "integer" ? 1 : undefined);
    const hasRange = node.minimum !== undefined && node.maximum !== undefined;
    const steps = hasRange && step ? (node.maximum - node.minimum) / step : Infinity;
    let c;
    if (hasRange && steps <= MAX_SLIDER_STEPS) c = folder.add(model, prop, node.minimum, node.maximum);
    else c = folder.add(model, prop);
    if (step) c.step(step);
    return c;
  }

  #set(path, v) {
    const stored = this.store.set(path, v, { source: "panel" });
    // The store may have clamped it (a typed number beyond the range): show what is sent.
    if (JSON.stringify(stored) !== JSON.stringify(v)) this.refresh();
    else {
      // Keep sibling controls of the same parameter in step (slider <-> preset dropdown).
      for (const b of this.bindings)
        if (b.path === path || b.path.join(".") === path.join(".")) {
          const cur = b.index === undefined ? stored : stored?.[b.index];
          if (b.model[b.prop] !== cur) {
            b.model[b.prop] = cur;
            b.controller.updateDisplay();
          }
        }
    }
  }
}
