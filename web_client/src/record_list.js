// A list of records in the panel (the fill and rim lights, `lights` in the schema): a folder
// holding one sub-folder per element, each with a control per member and a Remove button, and
// an Add button that is disabled once the list has the schema's maxItems. Every change sends the
// whole list (merge patches replace arrays). When the list's length changes from elsewhere (the
// URL, Reset all, a reconnect), the sub-folders are rebuilt; otherwise only values are redrawn.
import { clone } from "./schema.js";

const AXES = ["X", "Y", "Z", "W"];

export class RecordList {
  /**
   * @param {object} o
   * @param {object} o.folder  the lil-gui folder of the list
   * @param {object} o.node    the array's schema node (items: an object with properties)
   * @param {string[]} o.path  where the list lives in the state (["lights"])
   * @param {string} o.label   the list's label; elements are "<label> 1", "<label> 2", ...
   * @param {import('./params_store.js').ParamStore} o.store
   * @param {Function} o.number  (folder, model, prop, node, ui) -> a number controller (Panel's)
   * @param {string} [o.prefix]  prepended to data-param / data-folder names (a B panel's "compare.b.")
   */
  constructor({ folder, node, path, label, store, number, prefix = "" }) {
    Object.assign(this, { folder, node, path, label, store, number });
    this.key = prefix + path.join(".");
    this.max = node.maxItems ?? Infinity;
    this.min = node.minItems ?? 0;
    this.bindings = []; // { model, prop, read, controller }
    this.parts = []; // what #build added to the folder (sub-folders and the Add button)
    this.#build();
  }

  get list() {
    return this.store.get(this.path) ?? [];
  }

  /** Redraws the values, or rebuilds the elements when their number changed. */
  refresh() {
    if (this.list.length !== this.built) {
      this.#build();
      return;
    }
    // Only controls whose value differs: the slider being dragged already shows its own.
    for (const b of this.bindings) {
      const v = b.read(this.list);
      if (b.model[b.prop] === v) continue;
      b.model[b.prop] = v;
      b.controller.updateDisplay();
    }
  }

  /** The element Add appends: the schema default's element at that index (the default rig's
   *  fill light first, then its rim light), else a copy of the last element. */
  newElement(index) {
    const fromDefault = this.node.default?.[index] ?? this.node.default?.at?.(-1);
    return clone(fromDefault ?? this.list.at(-1));
  }

  add() {
    const list = this.list;
    if (list.length >= this.max) return;
    const element = this.newElement(list.length);
    if (!element) return;
    this.#write([...clone(list), element], list.length);
  }

  remove(index) {
    const list = clone(this.list);
    if (list.length <= this.min) return;
    list.splice(index, 1);
    this.#write(list);
  }

  #write(list, openIndex) {
    this.store.set(this.path, list, { source: "panel" });
    this.#build(openIndex);
  }

  #build(openIndex) {
    for (const part of this.parts) part.destroy();
    this.parts = [];
    this.bindings = [];
    const list = this.list;
    this.built = list.length;
    list.forEach((_, i) => {
      const sub = this.folder.addFolder(`${this.label} ${i + 1}`);
      sub.domElement.dataset.folder = `${this.key}[${i}]`;
      this.parts.push(sub);
      for (const [name, member] of Object.entries(this.node.items.properties ?? {}))
        this.#member(sub, i, name, member);
      const remove = this.#button(sub, "Remove", () => this.remove(i), `remove-${this.key}[${i}]`);
      remove.domElement.title = `Remove ${this.label} ${i + 1}`;
      if (list.length <= this.min) remove.disable();
      if (i !== openIndex) sub.close();
    });
    const add = this.#button(this.folder, `Add (${list.length} of ${this.max})`, () => this.add(), `add-${this.key}`);
    add.domElement.title = list.length >= this.max ? `At most ${this.max}` : `Add one (at most ${this.max})`;
    if (list.length >= this.max) add.disable();
    this.parts.push(add);
  }

  #button(folder, label, run, action) {
    const c = folder.add({ run }, "run").name(label);
    c.domElement.dataset.action = action;
    return c;
  }

  #member(sub, i, name, member) {
    const ui = member["x-ui"] ?? {};
    const label = ui.label ?? name;
    const param = `${this.key}[${i}].${name}`;
    const write = (update) => {
      const next = clone(this.list);
      if (!next?.[i]) return;
      update(next[i]);
      this.store.set(this.path, next, { source: "panel" });
      this.refresh(); // the store may have clamped a typed value, and presets follow sliders
    };
    const bind = (prop, read, make, dataParam) => {
      const model = { [prop]: read(this.list) };
      const c = make(model, prop);
      c.domElement.dataset.param = dataParam;
      if (member.description) c.domElement.title = member.description;
      this.bindings.push({ model, prop, read, controller: c });
      return c;
    };
    const read = (list) => list?.[i]?.[name];
    if (member.type === "boolean" || member.type === "string") {
      const options = member.type === "string" ? (ui.presets ?? member.enum ?? []) : undefined;
      bind("v", read, (m, k) => sub.add(m, k, options).name(label), param).onChange((v) => write((e) => (e[name] = v)));
    } else if (member.type === "number" || member.type === "integer") {
      bind("v", read, (m, k) => this.number(sub, m, k, member, ui).name(label), param)
        .onChange((v) => write((e) => (e[name] = v)));
      if (ui.presets)
        bind("p", read, (m, k) => sub.add(m, k, ui.presets).name(`${label} preset`), param)
          .onChange((v) => write((e) => (e[name] = v)));
    } else if (member.type === "array") {
      AXES.slice(0, member.maxItems ?? 3).forEach((axis, c) => {
        bind(`c${c}`, (list) => read(list)?.[c],
             (m, k) => this.number(sub, m, k, member.items ?? {}, ui).name(`${label} ${axis}`),
             `${param}[${c}]`)
          .onChange((v) => write((e) => (e[name][c] = v)));
      });
    }
  }
}
