// Sharing this session view-only (docs/review.md): asks the server for a watch link
// ({"type":"share"} -> {"type":"shared", token, url}), revokes it, and keeps the number of
// viewers the server reports ({"type":"viewers"}). A (re)connect starts a new session, whose
// share is a new link: the old one ended with the old session.
import { DetailEvent } from "./events.js";

export class ShareControl extends EventTarget {
  /** @param {import('./connection.js').Connection} conn */
  constructor(conn, baseUrl = () => location.href) {
    super();
    this.conn = conn;
    this.baseUrl = baseUrl;
    this.link = null; // the viewer page's absolute URL while shared
    this.viewers = 0;
    this.maxViewers = 0;
    this.waiting = new Map(); // seq -> resolve of share()
    conn.addEventListener("hello", () => this.#set(null, 0));
    conn.addEventListener("shared", (e) => {
      const m = e.detail;
      // Relative to the page: works behind a proxy's path prefix as the client itself does.
      this.maxViewers = m.max_viewers;
      this.#set(new URL(m.url, this.baseUrl()).href, m.viewers);
      this.waiting.get(m.seq)?.(this.link);
      this.waiting.delete(m.seq);
    });
    conn.addEventListener("revoked", () => this.#set(null, 0));
    conn.addEventListener("viewers", (e) => {
      this.maxViewers = e.detail.max_viewers;
      this.#set(this.link, e.detail.viewers);
    });
  }

  /** Resolves to the viewer link (the same one while it lives), or rejects when offline. */
  share() {
    const seq = this.conn.send({ type: "share" });
    if (seq < 0) return Promise.reject(new Error("not connected: no link to share"));
    return new Promise((resolve, reject) => {
      this.waiting.set(seq, resolve);
      setTimeout(() => {
        if (this.waiting.delete(seq)) reject(new Error("the server did not answer the share request"));
      }, 10000);
    });
  }

  revoke() {
    return this.conn.send({ type: "revoke" }) >= 0;
  }

  #set(link, viewers) {
    this.link = link;
    this.viewers = viewers;
    this.dispatchEvent(new DetailEvent("change", { link, viewers, maxViewers: this.maxViewers }));
  }
}
