// The view in the URL hash, so a copied link reopens the same picture: only the parameters
// that differ from the defaults, as readable dotted keys, e.g.
//   #camera.yaw=30&camera.target=0,0.02,0&sss.enabled=false&debug.view=depth
// Keys come from the schema, values are checked against it; unknown keys are ignored, so old
// links keep working after a parameter is renamed or removed.
import { leaves, sanitize } from "./schema.js";

/** Parses a hash into a nested patch of valid values: { camera: { yaw: 30 }, ... }. */
export function parseHash(hash, schema) {
  const text = hash.startsWith("#") ? hash.slice(1) : hash;
  const byKey = new Map(leaves(schema).map((l) => [l.key, l]));
  const patch = {};
  const ignored = [];
  for (const [key, raw] of new URLSearchParams(text)) {
    const leaf = byKey.get(key);
    const value = leaf && sanitize(leaf.node, raw);
    if (value === undefined) {
      ignored.push(key);
      continue;
    }
    let o = patch;
    for (const k of leaf.path.slice(0, -1)) o = o[k] ??= {};
    o[leaf.path[leaf.path.length - 1]] = value;
  }
  return { patch, ignored };
}

/** The hash for the state's non-default leaves ({ "camera.yaw": 30, ... }). */
export function formatHash(changed) {
  const q = new URLSearchParams();
  // Number arrays read well as "1,2,3"; lists of records (the lights) and empty lists travel
  // as JSON ("lights=" would read back as no value, and the link would show the default rig).
  const text = (v) =>
    Array.isArray(v) && v.length && v.every((x) => typeof x === "number") ? v.join(",")
    : typeof v === "object" ? JSON.stringify(v) : String(v);
  for (const [k, v] of Object.entries(changed)) q.set(k, text(v));
  // URLSearchParams escapes "," as %2C; the arrays read better unescaped and parse the same.
  const s = q.toString().replaceAll("%2C", ",");
  return s ? `#${s}` : "";
}

/** Keeps location.hash in step with the store (replaceState: dragging must not fill the
 *  history with hundreds of entries) and applies hashes pasted into the address bar. */
export class UrlState {
  constructor(store, schema) {
    this.store = store;
    this.schema = schema;
    this.timer = 0;
    this.written = location.hash;
    store.addEventListener("change", () => this.#schedule());
    window.addEventListener("hashchange", () => {
      if (location.hash === this.written) return;
      this.applyHash(location.hash);
    });
  }

  /** Applies a hash on top of the defaults (a link describes a whole view). */
  applyHash(hash) {
    const { patch, ignored } = parseHash(hash, this.schema);
    if (ignored.length) console.warn(`sss: ignored URL parameters: ${ignored.join(", ")}`);
    this.store.reset([], { source: "url" });
    this.store.update(patch, { source: "url" });
  }

  #schedule() {
    clearTimeout(this.timer);
    this.timer = setTimeout(() => this.writeNow(), 250);
  }

  writeNow() {
    clearTimeout(this.timer);
    const hash = formatHash(this.store.changedLeaves());
    this.written = hash;
    if (hash !== location.hash && !(hash === "" && location.hash === "")) {
      history.replaceState(null, "", `${location.pathname}${location.search}${hash}`);
    }
  }

  /** The shareable link for the current state. */
  link() {
    return `${location.origin}${location.pathname}${location.search}${formatHash(this.store.changedLeaves())}`;
  }
}
