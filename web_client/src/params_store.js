// The client's copy of the render state. The client, not the server, owns the desired state:
// the server's session dies with a restart, so on every (re)connect the whole state is sent
// again. Edits between two animation frames accumulate in one merge patch, which main.js
// sends at most once per frame (vtk.js RemoteView coalesces camera updates the same way).
//
// A patch leaf (compare.b, B's overrides) is held whole in the state, but the server merges
// what it receives into its own copy (RFC 7396), so it is sent as the difference from what the
// server has: changed members, and null for an override that was removed.
import { DetailEvent } from "./events.js";
import {
  clone,
  deleteIn,
  equalValues,
  getIn,
  isPatchNode,
  leaves,
  mergePatch,
  nodeAt,
  patchDiff,
  resolveRefs,
  sanitize,
  setIn,
} from "./schema.js";

export class ParamStore extends EventTarget {
  constructor(schema, defaults) {
    super();
    this.schema = resolveRefs(schema);
    this.defaults = clone(defaults);
    this.state = clone(defaults);
    this.pending = null; // merge patch not yet sent
    this.patchLeaves = leaves(this.schema).filter((l) => isPatchNode(l.node));
    // Each patch leaf as the server has it: a fresh session starts from the defaults.
    this.sentPatches = new Map(this.patchLeaves.map((l) => [l.key, clone(getIn(defaults, l.path)) ?? {}]));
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
    if (!p) return p;
    for (const leaf of this.patchLeaves) {
      if (getIn(p, leaf.path) === undefined) continue;
      const now = this.get(leaf.path) ?? {};
      const diff = patchDiff(this.sentPatches.get(leaf.key), now);
      this.sentPatches.set(leaf.key, clone(now));
      if (Object.keys(diff).length) setIn(p, leaf.path, diff);
      else deleteIn(p, leaf.path);
    }
    return Object.keys(p).length ? p : null;
  }

  /** The whole state as a patch: what a fresh server session needs to show our view. With
   *  `resync`, the caller sends it to a fresh session (after a (re)connect), which then holds
   *  the patch leaves exactly as we do. */
  fullPatch({ resync = false } = {}) {
    if (resync) for (const leaf of this.patchLeaves) this.sentPatches.set(leaf.key, clone(this.get(leaf.path)) ?? {});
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

