// The view in the URL hash, so a copied link reopens the same picture: only the parameters
// that differ from the defaults, as readable dotted keys, e.g.
//   #camera.yaw=30&camera.target=0,0.02,0&sss.enabled=false&debug.view=depth
// Keys come from the schema, values are checked against it; unknown keys are ignored, so old
// links keep working after a parameter is renamed or removed. A comparison's B overrides (the
// patch leaf compare.b) travel leaf by leaf below its key: #compare.b.sss.enabled=false.
import { isPatchNode, leaves, nodeAt, resolveRefs, sanitize, setIn } from "./schema.js";

/** The leaf a hash key names: a leaf of the schema, or one below a patch leaf (compare.b.x.y). */
function leafFor(key, byKey, patchLeaves) {
  const leaf = byKey.get(key);
  if (leaf && !isPatchNode(leaf.node)) return leaf;
  for (const p of patchLeaves) {
    if (!key.startsWith(`${p.key}.`)) continue;
    const rest = key.slice(p.key.length + 1).split(".");
    const node = nodeAt(p.node, rest);
    if (node && !(node.type === "object" && node.properties)) return { path: [...p.path, ...rest], node };
  }
  return undefined;
}

/** Parses a hash into a nested patch of valid values: { camera: { yaw: 30 }, ... }. */
export function parseHash(hash, schema) {
  const text = hash.startsWith("#") ? hash.slice(1) : hash;
  const all = leaves(resolveRefs(schema));
  const byKey = new Map(all.map((l) => [l.key, l]));
  const patchLeaves = all.filter((l) => isPatchNode(l.node));
  const patch = {};
  const ignored = [];
  for (const [key, raw] of new URLSearchParams(text)) {
    const leaf = leafFor(key, byKey, patchLeaves);
    const value = leaf && sanitize(leaf.node, raw);
    if (value === undefined) {
      ignored.push(key);
      continue;
    }
    setIn(patch, leaf.path, value);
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
  // A patch leaf's value is an object: its own leaves get dotted keys below the patch's key.
  const add = (k, v) => {
    if (typeof v === "object" && v !== null && !Array.isArray(v))
      for (const [sub, w] of Object.entries(v)) add(`${k}.${sub}`, w);
    else q.set(k, text(v));
  };
  for (const [k, v] of Object.entries(changed)) add(k, v);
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
