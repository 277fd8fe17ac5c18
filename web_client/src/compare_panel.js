// The B side of a comparison in the panel (docs/review.md): a second section generated from
// the same schema by the same Panel builder, bound to BView (compare_b_view.js), B's view of
// the state.
import { B_PATH, BView } from "./compare_b_view.js";
import { nodeAt } from "./schema.js";
import { Panel } from "./panel.js";

/** Builds B's section into `folder` (a lil-gui folder of the main panel); returns its Panel. */
export function buildComparePanel({ schema, store, folder }) {
  const bNode = nodeAt(schema, B_PATH);
  const section = folder.addFolder(bNode?.["x-ui"]?.label ?? "B");
  section.domElement.dataset.folder = B_PATH.join(".");
  const panel = new Panel({
    schema: { type: "object", properties: bNode?.properties ?? {} },
    store: new BView(store),
    gui: section,
    prefix: `${B_PATH.join(".")}.`,
    actions: [{ id: "clearB", label: "B = A (clear overrides)", run: () => store.set(B_PATH, {}, { source: "reset" }) }],
  });
  // The section's own folders start closed: a comparison usually changes one or two things.
  for (const f of section.folders) f.close();
  // Folded until a comparison is switched on, so the panel stays as short as before.
  const follow = () => (store.get(["compare", "enabled"]) ? section.open() : section.close());
  follow();
  store.addEventListener("change", (e) => {
    if (e.detail.paths.some((p) => p[0] === "compare" && p[1] === "enabled")) follow();
  });
  return panel;
}
