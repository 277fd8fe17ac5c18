// The viewer page (viewer.html, docs/review.md): watches a shared session over
// /ws?watch=TOKEN. It shows the driver's frames and the stats overlay and has no controls:
// the server refuses a viewer's state messages (read_only) anyway. It needs no API access
// (no schema, no server token): the watch token is its only credential.
//
// A revoked or unknown link, or the driver leaving, ends the page's connection for good (close
// codes 4000, 4001, 4004); too many viewers (4029) or a restarting server are retried.
import { Connection } from "./connection.js";
import { FrameView } from "./frame_view.js";
import { Stats } from "./stats.js";
import { StatusLine } from "./status.js";

const FINAL_CLOSE_CODES = [4000, 4001, 4004];
const $ = (id) => document.getElementById(id);

function watchUrl(token) {
  const u = new URL("ws", location.href); // relative: works behind a path prefix too
  u.protocol = u.protocol === "https:" ? "wss:" : "ws:";
  u.hash = "";
  u.search = `?watch=${encodeURIComponent(token)}`;
  return u.href;
}

function boot() {
  const token = new URLSearchParams(location.hash.slice(1)).get("watch") ?? "";
  let conn = null;
  const status = new StatusLine($("status"), { onRetry: () => conn?.retryNow() });
  if (!token) {
    status.show({ state: "ended", reason: "this link has no watch token (#watch=…)" });
    return;
  }
  const view = new FrameView($("frame"));
  const stats = new Stats($("stats"));
  stats.setVisible(true);
  conn = new Connection(watchUrl(token), { healthUrl: "healthz", finalCloseCodes: FINAL_CLOSE_CODES });
  let lastError = null;

  conn.addEventListener("state", (e) => status.show(e.detail));
  conn.addEventListener("hello", (e) => {
    stats.session = e.detail.session;
    stats.quality = e.detail.quality;
  });
  conn.addEventListener("frame", (e) => {
    stats.onFrame(e.detail);
    view.show(e.detail);
  });
  conn.addEventListener("pong", (e) => (stats.rttMs = e.detail.rttMs));
  conn.addEventListener("error", (e) => {
    lastError = e.detail;
    console.warn("sss: the server refused a message:", e.detail.error?.message);
  });
  window.addEventListener("keydown", (e) => {
    if ((e.key === "s" || e.key === "S") && !e.ctrlKey && !e.metaKey && !e.altKey) stats.toggle();
  });
  window.addEventListener("online", () => conn.state !== "connected" && conn.state !== "ended" && conn.retryNow());
  window.addEventListener("pagehide", () => conn.close("page closed"));

  // For people debugging in the console, and for the browser tests.
  window.sss = {
    role: "viewer",
    conn,
    view,
    stats,
    get lastFrame() {
      return view.lastDrawn && { ...view.lastDrawn, jpeg: undefined };
    },
    get lastError() {
      return lastError;
    },
  };
  conn.connect();
}

try {
  boot();
} catch (e) {
  console.error("sss: the viewer failed to start:", e);
  const s = document.getElementById("status-text");
  if (s) s.textContent = `The viewer failed to start: ${e.message}`;
}
