// Helpers over render_params.schema.json (served at /api/params/schema). The schema is the one
// list of parameters: the panel, the URL hash and the client-side clamping all walk it, so a
// parameter added on the server shows up here without a second list to edit.
//
// A patch node ("x-patch-of", compare.b) is a merge patch of the render parameters: its members
// refer to A's ("$ref"), are all optional, and count as ONE leaf whose value is the patch
// object. resolveRefs() replaces the references by the nodes they name.

/** Whether `node` is a patch of the document (compare.b): one leaf, a partial object. */
export const isPatchNode = (node) => node?.["x-patch-of"] !== undefined;

/** A copy of the schema with every local "$ref" ("#/properties/sss") replaced by the very node
 *  it names, so B's members and A's are the same objects. Idempotent. */
export function resolveRefs(schema) {
  const copy = structuredClone(schema); // keeps shared nodes shared
  const target = (ref) =>
    ref.startsWith("#/")
      ? ref
          .slice(2)
          .split("/")
          .reduce((n, k) => (n == null ? undefined : n[k.replaceAll("~1", "/").replaceAll("~0", "~")]), copy)
      : undefined;
  const walk = (node) => {
    for (const [k, v] of Object.entries(node)) {
      if (typeof v !== "object" || v === null) continue;
      if (typeof v.$ref === "string") {
        const t = target(v.$ref);
        if (!t) throw new Error(`schema: $ref ${v.$ref} names no node`);
        node[k] = t; // the schema's references point at top-level members: no cycles
      } else walk(v);
    }
  };
  walk(copy);
  return copy;
}

/** Every leaf parameter (number, integer, boolean, string, fixed-size number array, patch), in
 *  schema order: { path: ["light", "position"], key: "light.position", node, ui }. */
export function leaves(schema) {
  const out = [];
  const walk = (node, path) => {
    if (node.type === "object" && node.properties && !isPatchNode(node)) {
      for (const [name, child] of Object.entries(node.properties)) walk(child, [...path, name]);
      return;
    }
    out.push({ path, key: path.join("."), node, ui: node["x-ui"] ?? {} });
  };
  walk(schema, []);
  return out;
}

/** The schema node at a dotted path, or undefined. */
export function nodeAt(schema, path) {
  let node = schema;
  for (const name of path) {
    node = node?.properties?.[name];
    if (!node) return undefined;
  }
  return node;
}

export function getIn(obj, path) {
  return path.reduce((o, k) => (o == null ? undefined : o[k]), obj);
}

export function setIn(obj, path, value) {
  let o = obj;
  for (const k of path.slice(0, -1)) {
    if (typeof o[k] !== "object" || o[k] === null || Array.isArray(o[k])) o[k] = {};
    o = o[k];
  }
  o[path[path.length - 1]] = value;
}

/** Removes the member at `path` and every object left empty above it. */
export function deleteIn(obj, path) {
  const parents = [];
  let o = obj;
  for (const k of path.slice(0, -1)) {
    if (typeof o?.[k] !== "object") return;
    parents.push([o, k]);
    o = o[k];
  }
  delete o[path[path.length - 1]];
  for (let i = parents.length - 1; i >= 0; i--) {
    const [parent, k] = parents[i];
    if (Object.keys(parent[k]).length === 0) delete parent[k];
  }
}

export const clone = (v) => (v === undefined ? undefined : structuredClone(v));

const isPlainObject = (v) => typeof v === "object" && v !== null && !Array.isArray(v);

/** RFC 7396 merge patch, in place on `target` (which must be an object); returns target.
 *  `null` members delete (the caller fills defaults back in where needed). */
export function mergePatch(target, patch) {
  for (const [k, v] of Object.entries(patch)) {
    if (v === null) delete target[k];
    else if (isPlainObject(v)) {
      if (!isPlainObject(target[k])) target[k] = {};
      mergePatch(target[k], v);
    } else target[k] = clone(v);
  }
  return target;
}

// Numbers are kept to 6 decimals: a drag produces values like 12.300000000000002, and rounding
// them where they enter the state makes the URL hash reproduce the state exactly.
const round6 = (v) => Math.round(v * 1e6) / 1e6;

function clampNumber(node, v, integer) {
  if (typeof v !== "number" || !Number.isFinite(v)) return undefined;
  if (node.enum) return node.enum.includes(v) ? v : undefined;  // no clamping into a gap
  if (node.minimum !== undefined) v = Math.max(node.minimum, v);
  if (node.maximum !== undefined) v = Math.min(node.maximum, v);
  return integer ? Math.round(v) : round6(v);
}

/** A valid partial object for the object node `node` (members optional, each sanitized; empty
 *  sub-objects dropped), or undefined when a member is unknown or cannot be made valid. */
function sanitizePartial(node, value) {
  if (!isPlainObject(value)) return undefined;
  const props = node.properties ?? {};
  const out = {};
  for (const [k, v] of Object.entries(value)) {
    const child = props[k];
    if (!child) return undefined;
    const nested = child.type === "object" && child.properties;
    const s = nested ? sanitizePartial(child, v) : sanitize(child, v);
    if (s === undefined) return undefined;
    if (!(nested && Object.keys(s).length === 0)) out[k] = s;
  }
  return out;
}

/** The RFC 7396 merge patch that turns `before` into `after` (both plain objects): changed
 *  members, null for removed ones, nested objects as patches of their own; {} when equal. */
export function patchDiff(before, after) {
  const out = {};
  for (const k of Object.keys(before ?? {})) if (!(k in (after ?? {}))) out[k] = null;
  for (const [k, v] of Object.entries(after ?? {})) {
    const old = before?.[k];
    if (isPlainObject(v) && isPlainObject(old)) {
      const d = patchDiff(old, v);
      if (Object.keys(d).length) out[k] = d;
    } else if (!equalValues(old, v)) out[k] = clone(v);
  }
  return out;
}

/** `value` made valid for `node` (clamped, rounded, coerced), or undefined if it cannot be.
 *  The server rejects a whole patch when one member is out of range, so the client never sends
 *  one: a slider dragged past the end or a hand-edited URL just sticks at the limit. */
export function sanitize(node, value) {
  if (isPatchNode(node)) return sanitizePartial(node, value);
  switch (node.type) {
    case "number":
      return clampNumber(node, typeof value === "string" ? Number(value) : value, false);
    case "integer":
      return clampNumber(node, typeof value === "string" ? Number(value) : value, true);
    case "boolean":
      if (typeof value === "boolean") return value;
      if (value === "true" || value === "1") return true;
      if (value === "false" || value === "0") return false;
      return undefined;
    case "string":
      if (typeof value !== "string") return undefined;
      if (node.enum && !node.enum.includes(value)) return undefined;
      if (node.maxLength !== undefined && [...value].length > node.maxLength) return undefined;
      if (node.minLength !== undefined && [...value].length < node.minLength) return undefined;
      return value;
    case "array": {
      let items = value;
      if (typeof value === "string") {
        try {
          items = value.trim().startsWith("[") ? JSON.parse(value) : value.split(",").map(Number);
        } catch {
          return undefined;
        }
      }
      if (!Array.isArray(items)) return undefined;
      if (node.minItems !== undefined && items.length < node.minItems) return undefined;
      if (node.maxItems !== undefined && items.length > node.maxItems) return undefined;
      const item = node.items ?? {};
      const out = items.map((x) => sanitize(item, x));
      return out.some((x) => x === undefined) ? undefined : out;
    }
    case "object": {
      // A record inside a list (a light): every member known and valid, the required ones present.
      if (typeof value !== "object" || value === null || Array.isArray(value)) return undefined;
      const props = node.properties ?? {};
      const out = {};
      for (const [k, v] of Object.entries(value)) {
        if (!props[k]) return undefined;
        const s = sanitize(props[k], v);
        if (s === undefined) return undefined;
        out[k] = s;
      }
      if ((node.required ?? []).some((k) => !(k in out))) return undefined;
      return out;
    }
    default:
      return undefined;
  }
}

/** The defaults the schema itself declares (used when /api/params is unreachable). */
export function schemaDefaults(schema) {
  const out = {};
  for (const leaf of leaves(schema)) {
    if (leaf.node.default !== undefined) setIn(out, leaf.path, clone(leaf.node.default));
  }
  return out;
}

/** A title for an object node: its x-ui label or title, else the key ("sss" -> "SSS",
 *  "camera" -> "Camera"). */
export function titleFor(node, key) {
  const label = node["x-ui"]?.label ?? node.title;
  if (label) return label;
  return key.length <= 3 ? key.toUpperCase() : key[0].toUpperCase() + key.slice(1);
}

export const equalValues = (a, b) => JSON.stringify(a) === JSON.stringify(b);
