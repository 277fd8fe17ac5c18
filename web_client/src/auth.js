// The access token of a server started with --token (docs/reliability-and-security.md).
// Open the client as http://host:8080/?token=T once: the token moves to sessionStorage and
// out of the address bar (so it is not in the history, bookmarks or shared links), then goes
// to the server as `Authorization: Bearer T` on API requests and as the WebSocket subprotocol
// `sss.bearer.T` (offered beside `sss.v1`, which the server picks, so it is never echoed).
const KEY = "sss.token";

function readToken() {
  let token = "";
  try {
    const url = new URL(location.href);
    token = url.searchParams.get("token") ?? "";
    if (token) {
      sessionStorage.setItem(KEY, token);
      url.searchParams.delete("token");
      history.replaceState(history.state, "", url.href);
    } else {
      token = sessionStorage.getItem(KEY) ?? "";
    }
  } catch {
    /* no location or storage (not a browser page): no token */
  }
  return token;
}

const token = typeof location === "undefined" ? "" : readToken();

/** Headers to add to fetches of the API (empty without a token). */
export function authHeaders() {
  return token ? { Authorization: `Bearer ${token}` } : {};
}

/** Subprotocols for `new WebSocket(url, protocols)` (empty without a token). */
export function wsProtocols() {
  return token ? ["sss.v1", `sss.bearer.${token}`] : [];
}
