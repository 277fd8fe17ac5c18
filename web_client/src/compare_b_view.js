// B's view of the state, for the B section of a comparison (compare_panel.js,
// docs/review.md). B is A with the overrides in compare.b: get() is B's effective value (the
// override, else A's); set() writes an override, or removes it when the value equals A's, so
// a B value equal to A's is never sent and B follows A there again.
import { DetailEvent } from "./events.js";
import { clone, deleteIn, equalValues, getIn, nodeAt, sanitize, setIn } from "./schema.js";

export const B_PATH = ["compare", "b"];
// Changes made through the B section: the B panel itself skips redrawing them (mid-drag).
const SOURCE_B = "panel-b";

export class BView extends EventTarget {
  /** @param {import('./params_store.js').ParamStore} store  the state (A, with compare.b) */
  constructor(store) {
    super();
    this.store = store;
    this.members = new Set(Object.keys(nodeAt(store.schema, B_PATH)?.properties ?? {}));
    store.addEventListener("change", (e) => {
      const { paths, source } = e.detail;
      const touchesB = paths.some((p) => B_PATH.every((k, i) => p[i] === k));
      // A's changes show through wherever B does not override them.
      const shown = touchesB ? undefined : paths.filter((p) => this.members.has(p[0]));
      if (shown && shown.length === 0) return;
      this.dispatchEvent(new DetailEvent("change", { paths: shown, source: source === SOURCE_B ? "panel" : "store" }));
    });
  }

  get overrides() {
    return this.store.get(B_PATH) ?? {};
  }

  get(path) {
    const own = getIn(this.overrides, path);
    return own !== undefined ? own : this.store.get(path);
  }

  set(path, value) {
    const v = sanitize(nodeAt(this.store.schema, path), value);
    if (v === undefined) return this.get(path);
    const next = clone(this.overrides);
    if (equalValues(v, this.store.get(path))) deleteIn(next, path);
    else setIn(next, path, v);
    this.store.set(B_PATH, next, { source: SOURCE_B });
    return v;
  }
}
