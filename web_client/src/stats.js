// The stats overlay (Pixel Streaming's stats panel, trimmed to what this service has): frames
// per second shown, update-to-frame latency (time from sending a message with seq N to drawing
// the first frame whose header carries seq >= N), frame size, bandwidth, the server's render /
// encode / queue times from the frame header, round-trip time of our pings, session id, and the
// codec of the moving view (VP8 through WebCodecs, or JPEG) with the video bitrate and keyframes,
// and the samples the still on screen holds out of the stream.still_samples it refines to.

const WINDOW_MS = 2000; // rates are averaged over the last two seconds

export class Stats {
  constructor(el) {
    this.el = el;
    this.samples = []; // {t, bytes, video}
    this.codec = null; // what the page asked for: "vp8" or "jpeg"
    this.keyframes = 0;
    this.latencies = []; // recent update-to-frame latencies, ms
    this.last = null; // header of the last drawn frame
    this.stillSamples = null; // the session's stream.still_samples: what a resting view refines to
    this.session = null;
    this.rttMs = NaN;
    this.quality = null;
    this.viewers = null; // view-only viewers of this session while it is shared (share.js)
    this.timer = 0;
  }

  get visible() {
    return !this.el.hidden;
  }

  setVisible(on) {
    this.el.hidden = !on;
    clearInterval(this.timer);
    if (on) {
      this.render();
      this.timer = setInterval(() => this.render(), 500);
    }
  }

  toggle() {
    this.setVisible(!this.visible);
  }

  onFrame(frame) {
    const t = performance.now();
    const video = frame.codec !== undefined && frame.codec !== "jpeg";
    this.samples.push({ t, bytes: frame.bytes, video });
    if (frame.keyframe) this.keyframes += 1;
    this.#trim(t);
    if (frame.latencyMs !== undefined) {
      this.latencies.push(frame.latencyMs);
      if (this.latencies.length > 30) this.latencies.shift();
    }
    this.last = frame;
  }

  #trim(now) {
    while (this.samples.length && now - this.samples[0].t > WINDOW_MS) this.samples.shift();
  }

  /** The numbers shown (also read by the browser tests). */
  snapshot() {
    const now = performance.now();
    this.#trim(now);
    const n = this.samples.length;
    // Frames over the window; with fewer than two frames there is no rate yet.
    const span = n >= 2 ? (now - this.samples[0].t) / 1000 : WINDOW_MS / 1000;
    const fps = n >= 2 ? (n - 1) / Math.max(span, 1e-3) : n / span;
    const bytes = this.samples.reduce((s, x) => s + x.bytes, 0);
    const videoBytes = this.samples.reduce((s, x) => s + (x.video ? x.bytes : 0), 0);
    const lat = [...this.latencies].sort((a, b) => a - b);
    const f = this.last;
    return {
      fps,
      kbps: (bytes * 8) / 1000 / (WINDOW_MS / 1000),
      videoKbps: (videoBytes * 8) / 1000 / (WINDOW_MS / 1000),
      codec: this.codec ?? "jpeg",
      frameCodec: f?.codec ?? "jpeg",
      keyframes: this.keyframes,
      latencyMs: lat.length ? this.latencies[this.latencies.length - 1] : NaN,
      latencyP50Ms: lat.length ? lat[Math.floor(lat.length / 2)] : NaN,
      frameBytes: f?.bytes ?? 0,
      frameSamples: f?.samples ?? 0,
      stillSamples: this.stillSamples,
      width: f?.width ?? 0,
      height: f?.height ?? 0,
      interactive: f?.interactive ?? false,
      renderMs: f?.renderMs ?? NaN,
      encodeMs: f?.encodeMs ?? NaN,
      queueMs: f?.queueMs ?? NaN,
      frame: f?.number ?? 0,
      seq: f?.seq ?? 0,
      rttMs: this.rttMs,
      session: this.session,
      quality: this.quality,
      viewers: this.viewers,
    };
  }

  render() {
    const s = this.snapshot();
    const ms = (v) => (Number.isFinite(v) ? `${v.toFixed(1)} ms` : "–");
    const rows = [
      ["fps", s.fps.toFixed(1)],
      ["latency", `${ms(s.latencyMs)} (p50 ${ms(s.latencyP50Ms)})`],
      ["frame", `${s.width}×${s.height}${s.interactive ? " (interactive)" : ""}, ${(s.frameBytes / 1024).toFixed(1)} KiB`],
      ["samples", `${s.frameSamples}/${s.stillSamples ?? "–"}`],
      ["bandwidth", `${(s.kbps / 1000).toFixed(2)} Mbit/s`],
      ["codec", s.codec === "jpeg" ? "jpeg" : `${s.codec} ${(s.videoKbps / 1000).toFixed(2)} Mbit/s, ${s.keyframes} keyframes (stills: jpeg)`],
      ["render", ms(s.renderMs)],
      ["encode", ms(s.encodeMs)],
      ["queue", ms(s.queueMs)],
      ["rtt", ms(s.rttMs)],
      ["jpeg q", s.quality ?? "–"],
      ["frame #", `${s.frame} (seq ${s.seq})`],
      ["session", s.session ?? "–"],
    ];
    if (s.viewers !== null) rows.push(["viewers", s.viewers]);
    // textContent only: nothing from the network becomes markup.
    const frag = document.createDocumentFragment();
    for (const [k, v] of rows) {
      const dt = document.createElement("dt");
      dt.textContent = k;
      const dd = document.createElement("dd");
      dd.textContent = String(v);
      dd.dataset.stat = k.replace(/\W+/g, "");
      frag.append(dt, dd);
    }
    this.el.querySelector("dl").replaceChildren(frag);
  }
}
