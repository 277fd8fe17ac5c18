// The view: shows streamed JPEG frames (and, through a VideoStream, decoded video frames) on a
// canvas and works out the frame size to ask for.
//
// Memory: each frame becomes an ImageBitmap that is drawn once and close()d at once, so no
// decoded image outlives its frame (trame's remote view grew without bound by keeping them).
// Only one decode runs at a time; frames arriving meanwhile replace each other ("latest wins",
// like the server), so a slow decoder skips frames instead of queueing them. Video frames are
// never skipped (a delta frame needs the one before it): they go to the VideoStream in order, and
// only their drawing follows the rule that a newer frame is never overdrawn by an older one.
import { DetailEvent } from "./events.js";

export class FrameView extends EventTarget {
  constructor(canvas) {
    super();
    this.canvas = canvas;
    this.ctx = canvas.getContext("2d", { alpha: false });
    this.decoding = false;
    this.next = null; // the newest frame waiting for the decoder
    this.lastDrawn = null; // header of the frame on screen
    this.framesDrawn = 0;
    this.interactiveDrawn = 0; // reduced frames drawn scaled up (the server's interactive mode)
    this.minSeq = 0; // frames older than this seq belong to a state we no longer show
    this.video = null; // a VideoStream, set by attachVideo
    this.drawnNumber = 0; // frame number on screen (numbers restart with each session)
  }

  /** Video frames go to `video` (video_stream.js), which calls draw() with their pictures. */
  attachVideo(video) {
    this.video = video;
  }

  /** Frames answering messages before `seq` are dropped (used after a reconnect, so the
   *  server's default first frame does not flash before the restored view). */
  acceptFromSeq(seq) {
    this.minSeq = seq;
    this.next = null;
    this.drawnNumber = 0; // a new session numbers its frames from 1 again
  }

  show(frame) {
    if (frame.codec !== "jpeg") {
      // Decoded even when not drawn: later delta frames refer to it.
      this.video?.decode(frame);
      return;
    }
    if (frame.seq < this.minSeq) return;
    this.next = frame;
    if (!this.decoding) this.#decodeLoop();
  }

  async #decodeLoop() {
    this.decoding = true;
    while (this.next) {
      const frame = this.next;
      this.next = null;
      let bitmap;
      try {
        bitmap = await createImageBitmap(frame.jpeg);
      } catch (e) {
        console.warn("sss: could not decode a frame:", e.message);
        continue;
      }
      try {
        this.draw(bitmap, frame);
      } finally {
        bitmap.close();
      }
      // The Blob is referenced by `frame` only; dropping `jpeg` lets it go with the next frame.
    }
    this.decoding = false;
  }

  /** Draws a decoded picture (ImageBitmap or VideoFrame) of `frame`, unless a newer frame is
   *  on screen already (JPEG and video decode concurrently) or it shows a dropped state. */
  draw(source, frame) {
    if (frame.seq < this.minSeq || frame.number <= this.drawnNumber) return;
    // The backing store keeps the view size; a reduced (interactive) frame is scaled up
    // into it, so the picture does not jump in size while the user drags.
    const w = frame.viewWidth || frame.width;
    const h = frame.viewHeight || frame.height;
    if (this.canvas.width !== w || this.canvas.height !== h) {
      this.canvas.width = w;
      this.canvas.height = h;
    }
    this.ctx.imageSmoothingEnabled = true;
    this.ctx.imageSmoothingQuality = "high";
    this.ctx.drawImage(source, 0, 0, w, h);
    this.drawnNumber = frame.number;
    this.lastDrawn = frame;
    this.framesDrawn += 1;
    if (frame.interactive) this.interactiveDrawn += 1;
    this.dispatchEvent(new DetailEvent("drawn", frame));
  }

  /** The frame size for the canvas's CSS box at this devicePixelRatio, scaled down (keeping
   *  the aspect ratio) to the server's limits from hello. */
  wantedSize(limits) {
    const rect = this.canvas.getBoundingClientRect();
    const dpr = window.devicePixelRatio || 1;
    let w = Math.max(1, rect.width * dpr);
    let h = Math.max(1, rect.height * dpr);
    if (limits) {
      // max_pixels (the server's pixel budget) is newer than the per-side limits.
      const budget = limits.max_pixels ? Math.sqrt(limits.max_pixels / (w * h)) : Infinity;
      const scale = Math.min(1, limits.max_width / w, limits.max_height / h, budget);
      w *= scale;
      h *= scale;
      w = Math.max(limits.min_width, Math.round(w));
      h = Math.max(limits.min_height, Math.round(h));
      while (limits.max_pixels && w * h > limits.max_pixels && w > limits.min_width) w -= 1;
    }
    return { width: Math.round(w), height: Math.round(h) };
  }
}

/** Calls `fn` at most once per `ms` (first call at once, the last one always delivered). */
export function throttle(fn, ms) {
  let last = 0;
  let timer = 0;
  return (...args) => {
    const wait = last + ms - performance.now();
    clearTimeout(timer);
    if (wait <= 0) {
      last = performance.now();
      fn(...args);
    } else {
      timer = setTimeout(() => {
        last = performance.now();
        fn(...args);
      }, wait);
    }
  };
}
