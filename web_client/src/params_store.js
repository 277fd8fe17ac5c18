// The client's copy of the render state. The client, not the server, owns the desired state:
// the server's session dies with a restart, so on every (re)connect the whole state is sent
// again. Edits between two animation frames accumulate in one merge patch, which main.js
// sends at most once per frame (vtk.js RemoteView coalesces camera updates the same way).
import { DetailEvent } from "./events.js";
import { clone, equalValues, getIn, leaves, mergePatch, nodeAt, sanitize, setIn } from "./schema.js";

export class ParamStore extends EventTarget {
  constructor(schema, defaults) {
    super();
    this.schema = schema;
    this.defaults = clone(defaults);
    this.state = clone(defaults);
    this.pending = null; // merge patch not yet sent
  }

  get(path) {
    return getIn(this.state, path);
  }

  /** Sets one leaf (clamped to the schema); returns the value stored. Arrays and the camera
   *  go into the patch whole: a merge patch replaces arrays anyway, and the camera is one
   *  consistent pose, never half an old one. */
  set(path, value, { source = "api" } = {}) {
    const node = nodeAt(this.schema, path);
    if (!node) throw new Error(`unknown parameter ${path.join(".")}`);
    const v = sanitize(node, value);
    if (v === undefined) return this.get(path);
    if (equalValues(v, this.get(path))) return v;
    setIn(this.state, path, v);
    this.#addPending(path);
    this.dispatchEvent(new DetailEvent("change", { paths: [path], source }));
    return v;
  }

  /** Applies several leaves at once: { "camera.yaw": 10, ... } or a nested patch. */
  update(patch, { source = "api" } = {}) {
    const paths = [];
    for (const leaf of leaves(this.schema)) {
      const v = getIn(patch, leaf.path);
      if (v === undefined) continue;
      const s = sanitize(leaf.node, v);
      if (s === undefined || equalValues(s, this.get(leaf.path))) continue;
      setIn(this.state, leaf.path, s);
      this.#addPending(leaf.path);
      paths.push(leaf.path);
    }
    if (paths.length)
      this.dispatchEvent(new DetailEvent("change", { paths, source }));
    return paths.length;
  }

  /** Back to the defaults (optionally only below a prefix such as ["camera"]). */
  reset(prefix = [], opts) {
    const patch = {};
    for (const leaf of leaves(this.schema)) {
      if (prefix.every((k, i) => leaf.path[i] === k))
        setIn(patch, leaf.path, clone(getIn(this.defaults, leaf.path)));
    }
    return this.update(patch, opts);
  }

  #addPending(path) {
    this.pending ??= {};
    const group = path[0] === "camera" ? ["camera"] : path;
    setIn(this.pending, group, clone(getIn(this.state, group)));
  }

  /** The patch to send now (null if nothing changed); clears it. */
  takePending() {
    const p = this.pending;
    this.pending = null;
    return p;
  }

  /** The whole state as a patch: what a fresh server session needs to show our view. */
  fullPatch() {
    return clone(this.state);
  }

  /** Leaves that differ from the defaults, as { "camera.yaw": 30, ... } (for the URL). */
  changedLeaves() {
    const out = {};
    for (const leaf of leaves(this.schema)) {
      const v = this.get(leaf.path);
      if (v !== undefined && !equalValues(v, getIn(this.defaults, leaf.path))) out[leaf.key] = v;
    }
    return out;
  }

  /** Replaces the defaults (the server's /api/params), keeping values already set. */
  static withDefaults(schema, serverDefaults, schemaDefs) {
    return new ParamStore(schema, mergePatch(clone(schemaDefs), serverDefaults ?? {}));
  }
}
