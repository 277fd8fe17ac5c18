// Screenshot of the client for the README: node tests/e2e/screenshot.mjs [out.png] [WxH]
// Starts its own sssd (same environment as the tests, see harness.mjs), opens the client with
// the stats overlay on, waits for the view to settle and saves the page.
import { Sssd, launchBrowser, openPage, settled } from "./harness.mjs";

const out = process.argv[2] ?? "/tmp/client-screenshot.png";
const [width, height] = (process.argv[3] ?? "1280x720").split("x").map(Number);
// The tests cap frames at 800x450; a README picture wants the full size.
const server = await Sssd.start({ args: ["--max-resolution", "1920x1080"] });
const browser = await launchBrowser();
try {
  const page = await openPage(browser.context);
  await page.setViewportSize({ width, height });
  await page.goto(`${server.url}#camera.yaw=-25&camera.pitch=4&light.temperature=4000`);
  await settled(page, 60000);
  await page.click('[data-action="toggleStats"] button');
  await page.waitForFunction(() => window.sss.stats.snapshot().renderMs > 0);
  await page.evaluate(() => window.sss.stats.render());
  await page.screenshot({ path: out });
  console.log(`saved ${out}`);
} finally {
  await browser.close();
  await server.stop();
}
