// The split line of a comparison over the view (docs/review.md): a vertical line at
// compare.split across the picture, "A" left of it and "B" right of it, shown while
// compare.enabled. Dragging the line (or the arrow keys on it) sets compare.split; any other
// change of the split (the panel, the URL) moves the line.
//
// The canvas letterboxes the frame (object-fit: contain), so the line is placed in the
// picture's own box, not the element's. Only the line's handle takes pointer events: a drag
// anywhere else still orbits the camera.
const KEY_STEP = 0.01;

export class CompareOverlay {
  /**
   * @param {HTMLElement} el      the overlay element (#compare, with .split and .handle inside)
   * @param {HTMLCanvasElement} canvas
   * @param {import('./params_store.js').ParamStore} store
   */
  constructor(el, canvas, store) {
    this.el = el;
    this.canvas = canvas;
    this.store = store;
    this.line = el.querySelector(".split");
    this.handle = el.querySelector(".handle");
    this.dragging = null; // pointerId while the line is being dragged
    store.addEventListener("change", (e) => {
      if (e.detail.paths.some((p) => p[0] === "compare")) this.update();
    });
    window.addEventListener("resize", () => this.update());
    this.handle.addEventListener("pointerdown", (e) => this.#down(e));
    this.handle.addEventListener("pointermove", (e) => this.#move(e));
    this.handle.addEventListener("pointerup", (e) => this.#up(e));
    this.handle.addEventListener("pointercancel", (e) => this.#up(e));
    this.handle.addEventListener("keydown", (e) => this.#key(e));
    this.update();
  }

  /** The picture's box in CSS pixels (the canvas element letterboxes it). */
  pictureBox() {
    const r = this.canvas.getBoundingClientRect();
    const aspect = this.canvas.width > 0 && this.canvas.height > 0 ? this.canvas.width / this.canvas.height : r.width / r.height;
    let w = r.width;
    let h = r.height;
    if (w / h > aspect) w = h * aspect;
    else h = w / aspect;
    return { left: r.left + (r.width - w) / 2, top: r.top + (r.height - h) / 2, width: w, height: h };
  }

  /** Moves the line to the state's split (also after a new frame changed the picture's box). */
  update() {
    const compare = this.store.get(["compare"]) ?? {};
    this.el.hidden = !compare.enabled;
    if (!compare.enabled) return;
    const box = this.pictureBox();
    const x = box.left + compare.split * box.width;
    this.el.style.left = `${box.left}px`;
    this.el.style.top = `${box.top}px`;
    this.el.style.width = `${box.width}px`;
    this.el.style.height = `${box.height}px`;
    this.line.style.left = `${x - box.left}px`;
    this.handle.setAttribute("aria-valuenow", String(compare.split));
  }

  #setFromPointer(clientX) {
    const box = this.pictureBox();
    if (box.width <= 0) return;
    this.store.set(["compare", "split"], (clientX - box.left) / box.width, { source: "compare" });
  }

  #down(e) {
    this.dragging = e.pointerId;
    try {
      this.handle.setPointerCapture(e.pointerId);
    } catch {
      /* a synthetic pointer: the drag still works over the handle */
    }
    e.preventDefault();
    e.stopPropagation();
  }

  #move(e) {
    if (this.dragging !== e.pointerId) return;
    this.#setFromPointer(e.clientX);
  }

  #up(e) {
    if (this.dragging !== e.pointerId) return;
    this.#setFromPointer(e.clientX);
    this.dragging = null;
  }

  #key(e) {
    const delta = { ArrowLeft: -KEY_STEP, ArrowRight: KEY_STEP }[e.key];
    if (delta === undefined) return;
    const split = this.store.get(["compare", "split"]);
    this.store.set(["compare", "split"], split + delta * (e.shiftKey ? 10 : 1), { source: "compare" });
    e.preventDefault();
    e.stopPropagation(); // the window's arrow keys orbit the camera
  }
}
