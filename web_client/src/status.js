// The connection state in plain words (Pixel Streaming's frontend does the same), and a toast
// for one-off messages (a server error, "link copied"). data-state on #status lets styles and
// tests read the state without parsing the text.

export class StatusLine {
  constructor(el, { onRetry }) {
    this.el = el;
    this.text = el.querySelector("#status-text");
    this.retry = el.querySelector("#status-retry");
    this.retry.addEventListener("click", () => onRetry());
    this.countdown = 0;
  }

  /** detail: the Connection's state event ({state, attempt, delayMs, reason, session}). */
  show(detail) {
    const { state, attempt, delayMs, reason, session, role } = detail;
    clearInterval(this.countdown);
    this.el.dataset.state = state;
    this.el.dataset.attempt = String(attempt ?? 0);
    this.retry.hidden = !(state === "disconnected" || state === "server-full" || state === "reconnecting");
    const because = reason ? ` — ${reason}` : "";
    const render = (left) => {
      const wait = left > 0 ? ` in ${(left / 1000).toFixed(left < 10000 ? 1 : 0)} s` : "…";
      switch (state) {
        case "connecting":
          return "Connecting…";
        case "connected":
          if (role === "viewer") return `Watching session ${session} · view only`;
          return session != null ? `Connected · session ${session}` : "Connected";
        case "reconnecting":
          return `Reconnecting (attempt ${attempt})${detail.connecting ? "…" : wait}${detail.connecting ? "" : because}`;
        case "server-full":
          return `Server full — no free session; retrying (attempt ${attempt})${wait}`;
        case "disconnected":
          return `Disconnected${because}`;
        case "ended":
          return `Ended${because}`;
        default:
          return state;
      }
    };
    if (delayMs > 0) {
      const until = performance.now() + delayMs;
      const tick = () => (this.text.textContent = render(until - performance.now()));
      tick();
      this.countdown = setInterval(tick, 100);
    } else {
      this.text.textContent = render(0);
    }
  }
}

export class Toast {
  constructor(el) {
    this.el = el;
    this.timer = 0;
  }

  show(message, ms = 4000) {
    this.el.textContent = message;
    this.el.hidden = false;
    clearTimeout(this.timer);
    this.timer = setTimeout(() => (this.el.hidden = true), ms);
  }
}
