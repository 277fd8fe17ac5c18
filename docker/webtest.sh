#!/bin/sh
# Entry point of the Dockerfile's webtest target: the web client's module and browser tests
# under the Node.js this bookworm image has, which must be Debian 12's 18.x (what a fresh Debian
# 12 machine gets from `apt-get install nodejs`). Node's test runner prints "# pass N" / "# fail N".
set -eu
version="$(node --version)"
case "$version" in
  v18.*) echo "webtest: Node.js $version (Debian $(cat /etc/debian_version)), $(chromium --version 2>/dev/null || echo 'no chromium')" ;;
  *) echo "webtest: FAIL: node is $version, not Debian 12's 18.x" >&2; exit 1 ;;
esac
cd /src
exec node --test tests/e2e/client_modules.test.mjs tests/e2e/client.test.mjs
