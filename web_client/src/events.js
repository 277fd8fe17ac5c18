// DetailEvent: an Event carrying its data in `detail`, as the DOM's CustomEvent does. The
// client's modules dispatch these instead of CustomEvent because they also run under Node
// (tests/e2e/client_modules.test.mjs), and Node has Event and EventTarget as globals since 15
// but CustomEvent only since 19; Debian 12 ships Node 18.
export class DetailEvent extends Event {
  constructor(type, detail) {
    super(type);
    this.detail = detail;
  }
}
