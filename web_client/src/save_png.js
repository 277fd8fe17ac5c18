// "Save PNG": the current state rendered once more through POST /api/render as a lossless PNG
// (the stream is JPEG), at the view's size and with the samples the resting view converges to
// (stream.still_samples), then handed to the browser as a download.
import { authHeaders } from "./auth.js";

/** Renders `params` at width x height with `samples` samples and downloads it; resolves to the
 * PNG's byte size. */
export async function savePng({ params, width, height, samples = 1, filename }) {
  const res = await fetch("api/render", {
    method: "POST",
    headers: { "Content-Type": "application/json", ...authHeaders() },
    body: JSON.stringify({ params, width, height, samples, format: "png" }),
  });
  if (!res.ok) {
    let message = `${res.status} ${res.statusText}`;
    try {
      const body = await res.json();
      if (body?.error?.message) message = body.error.message;
    } catch {
      /* not JSON: keep the status line */
    }
    throw new Error(`the server could not render the PNG: ${message}`);
  }
  const blob = await res.blob();
  const url = URL.createObjectURL(blob);
  try {
    const a = document.createElement("a");
    a.href = url;
    a.download = filename;
    document.body.append(a);
    a.click();
    a.remove();
  } finally {
    // Revoke once the download has surely read the blob (Chromium resolves the URL a little
    // later than click()), so its memory is released and nothing grows with each save.
    setTimeout(() => URL.revokeObjectURL(url), 10000);
  }
  return blob.size;
}

/** sss-2026-12-13T12-30-05.png: sortable, and valid on every file system. */
export function pngFileName(date = new Date()) {
  return `sss-${date.toISOString().slice(0, 19).replaceAll(":", "-")}.png`;
}
