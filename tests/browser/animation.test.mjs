// animation.html in headless Chromium (Debian's /usr/bin/chromium driven by playwright-core; no
// browser is downloaded): it loads offline with no request and no console error, plays, follows
// the speed setting, is scrubbed with the slider and the keyboard, draws the vehicle where the
// data puts it, and is screenshotted.
//
//   NTRAILER_ANIMATIONS=a/animation.html:b/animation.html [NTRAILER_SCREENSHOTS=dir] node --test
import assert from "node:assert/strict";
import fs from "node:fs";
import path from "node:path";
import { after, before, describe, test } from "node:test";
import { fileURLToPath, pathToFileURL } from "node:url";
import { createRequire } from "node:module";

const require = createRequire(import.meta.url);
const here = path.dirname(fileURLToPath(import.meta.url));
const { chromium } = require(path.join(here, "node_modules", "playwright-core"));

const CHROMIUM = process.env.NTRAILER_CHROMIUM || "/usr/bin/chromium";
const pages = (process.env.NTRAILER_ANIMATIONS || "").split(":").filter(Boolean);
const shots = process.env.NTRAILER_SCREENSHOTS || "";
if (!pages.length) throw new Error("NTRAILER_ANIMATIONS must list animation.html files");
if (shots) fs.mkdirSync(shots, { recursive: true });

let browser;
before(async () => {
  browser = await chromium.launch({
    executablePath: CHROMIUM,
    args: ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
           "--no-first-run", "--disable-component-update", "--disable-sync"],
  });
});
after(async () => {
  if (browser) await browser.close();
});

// The page's data block, read in Node to know where things must be.
function pageData(file) {
  const html = fs.readFileSync(file, "utf8");
  const m = html.match(/<script type="application\/json" id="ntrailer-data">([\s\S]*?)<\/script>/);
  assert.ok(m, `${file}: no data block`);
  return JSON.parse(m[1]);
}

for (const file of pages) {
  const name = path.basename(path.dirname(file));
  describe(`animation.html of ${name}`, () => {
    let page;
    const problems = [];
    const requests = [];
    const data = pageData(file);
    const info = data.info;
    const S = info.trailers + 1;

    before(async () => {
      page = await browser.newPage({ viewport: { width: 1400, height: 860 } });
      page.on("console", (msg) => {
        if (msg.type() === "error" || msg.type() === "warning") problems.push(`${msg.type()}: ${msg.text()}`);
      });
      page.on("pageerror", (err) => problems.push(`pageerror: ${err.message}`));
      page.on("request", (req) => {
        if (!req.url().startsWith("file:") && !req.url().startsWith("data:")) requests.push(req.url());
      });
      await page.goto(pathToFileURL(file).href);
      await page.waitForFunction(() => window.ntrailerPlayer && window.ntrailerPlayer.renders > 0);
    });
    after(async () => {
      if (page) await page.close();
    });

    // pixels of the scene canvas around a world point: how many are dark (the vehicle's black)
    async function darkPixelsAround(x, y, radiusCss) {
      return page.evaluate(([x, y, r]) => {
        const cv = document.getElementById("scene");
        const k = cv.width / cv.getBoundingClientRect().width;
        const [cx, cy] = window.ntrailerPlayer.toScreen(x, y);
        const px = Math.round(cx * k), py = Math.round(cy * k), R = Math.round(r * k);
        // read a copy, so that the page's own canvas is not switched to CPU readback
        const copy = document.createElement("canvas");
        copy.width = 2 * R + 1;
        copy.height = 2 * R + 1;
        const cc = copy.getContext("2d", { willReadFrequently: true });
        cc.drawImage(cv, px - R, py - R, 2 * R + 1, 2 * R + 1, 0, 0, 2 * R + 1, 2 * R + 1);
        const img = cc.getImageData(0, 0, 2 * R + 1, 2 * R + 1).data;
        let dark = 0;
        for (let i = 0; i < img.length; i += 4) if (img[i] + img[i + 1] + img[i + 2] < 200) dark += 1;
        return dark;
      }, [x, y, radiusCss]);
    }
    const frameAt = (t) => {
      let i = 0;
      while (i + 1 < data.t.length && data.t[i + 1] <= t) i += 1;
      return i;
    };
    const pose = (f, seg) => data.pose.slice((f * S + seg) * 3, (f * S + seg) * 3 + 3);

    test("opens offline: no request, no console error, header filled", async () => {
      assert.deepEqual(requests, []);
      assert.equal(await page.textContent("#title"), `${info.name}: ${info.description}`);
      const summary = await page.textContent("#summary");
      assert.match(summary, new RegExp(`${info.trailers} trailers?`));
      assert.equal(await page.evaluate(() => window.ntrailerPlayer.time), data.t[0]);
      assert.equal(await page.locator("#plots canvas").count(), data.plots.length);
      if (shots) await page.screenshot({ path: path.join(shots, `${name}-start.png`) });
    });

    test("plays: time advances, pause stops it", async () => {
      await page.click("#play");
      await page.waitForFunction(() => window.ntrailerPlayer.time > 0.3);
      assert.equal(await page.evaluate(() => window.ntrailerPlayer.playing), true);
      const r0 = await page.evaluate(() => window.ntrailerPlayer.renders);
      const w0 = Date.now();
      await page.waitForTimeout(1000);
      const r1 = await page.evaluate(() => window.ntrailerPlayer.renders);
      const fps = (r1 - r0) / ((Date.now() - w0) / 1000);
      console.log(`# ${name}: ${fps.toFixed(0)} frames/s while playing (${info.frames} frames, N = ${info.trailers})`);
      assert.ok(r1 > r0 + 5, `only ${r1 - r0} frames drawn in a second of playing`);
      await page.keyboard.press("Space");
      const t0 = await page.evaluate(() => window.ntrailerPlayer.time);
      assert.equal(await page.evaluate(() => window.ntrailerPlayer.playing), false);
      await page.waitForTimeout(300);
      assert.equal(await page.evaluate(() => window.ntrailerPlayer.time), t0);
    });

    test("speed: 8x runs several times faster than 1x", async () => {
      await page.selectOption("#speed", "8");
      const t0 = await page.evaluate(() => window.ntrailerPlayer.time);
      const w0 = Date.now();
      await page.click("#play");
      await page.waitForTimeout(700);
      await page.click("#play");
      const t1 = await page.evaluate(() => window.ntrailerPlayer.time);
      const wall = (Date.now() - w0) / 1000;
      assert.ok(t1 - t0 > 2.5 * wall || t1 === info.duration, `advanced ${t1 - t0} s in ${wall} s at 8x`);
      assert.ok(t1 - t0 <= 8 * wall + 0.2);
      await page.selectOption("#speed", "1");
    });

    test("slider scrubs: the vehicle and the plot cursor move to that instant", async () => {
      const box = await page.locator("#slider").boundingBox();
      await page.mouse.click(box.x + box.width * 0.5, box.y + box.height / 2);
      const t = await page.evaluate(() => window.ntrailerPlayer.time);
      assert.ok(Math.abs(t - info.duration / 2) < 0.04 * info.duration, `slider at half gave t = ${t}`);
      // The label follows on the next drawn frame; a loaded machine may take a while to draw it.
      const label = `t = ${t.toFixed(2)} s`;
      await page.waitForFunction((l) => document.querySelector("#time").textContent.includes(l),
                                 label, { timeout: 10000 });
      assert.match(await page.textContent("#time"), new RegExp(label));
      // the tractor is drawn where the data has it at that instant, and not where it started
      const f = frameAt(t);
      const [, x0, y0] = pose(f, 0);
      await page.waitForFunction(() => true);
      await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => r())));
      const here = await darkPixelsAround(x0, y0, 6);
      assert.ok(here > 10, `no vehicle drawn at the tractor's position (${here} dark pixels)`);
      const [, xs, ys] = pose(0, 0);
      const moved = Math.hypot(xs - x0, ys - y0);
      if (moved > 3 * info.wheel_base) {
        const there = await darkPixelsAround(xs, ys, 6);
        assert.ok(there < here, `the start position is as dark as the current one (${there} vs ${here})`);
      }
      if (shots) await page.screenshot({ path: path.join(shots, `${name}-middle.png`) });
    });

    test("a folded joint's hitch turns red", async (t) => {
      const fold = info.folding_angle;
      let hit = null;
      for (let f = 0; f < data.t.length && !hit; ++f)
        for (let i = 1; i <= info.trailers; ++i)
          if (Math.abs(pose(f, i - 1)[0] - pose(f, i)[0]) > fold + 0.05) { hit = { f, i }; break; }
      if (!hit) {
        t.skip("this run never folds");
        return;
      }
      await page.evaluate((tt) => window.ntrailerPlayer.seek(tt), data.t[hit.f]);
      await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => r())));
      const [th, x, y] = pose(hit.f, hit.i);
      const L = data.shapes[hit.i].find((sh) => sh.role === "hitch").points[0][0];
      const red = await page.evaluate(([hx, hy]) => {
        const cv = document.getElementById("scene");
        const k = cv.width / cv.getBoundingClientRect().width;
        const [cx, cy] = window.ntrailerPlayer.toScreen(hx, hy);
        const R = Math.round(3 * k);
        const copy = document.createElement("canvas");
        copy.width = copy.height = 2 * R + 1;
        const cc = copy.getContext("2d", { willReadFrequently: true });
        cc.drawImage(cv, Math.round(cx * k) - R, Math.round(cy * k) - R, 2 * R + 1, 2 * R + 1,
                     0, 0, 2 * R + 1, 2 * R + 1);
        const img = cc.getImageData(0, 0, 2 * R + 1, 2 * R + 1).data;
        let n = 0;
        for (let j = 0; j < img.length; j += 4) if (img[j] > 180 && img[j + 1] < 90 && img[j + 2] < 90) n += 1;
        return n;
      }, [x + L * Math.cos(th), y + L * Math.sin(th)]);
      assert.ok(red > 3, `joint ${hit.i} folded at t = ${data.t[hit.f]} but its hitch is not red`);
      assert.match(await page.textContent("#readout"), /FOLDED/);
    });

    test("keyboard: End and Home, arrows step", async () => {
      await page.click("#scene"); // focus leaves the form controls
      await page.keyboard.press("End");
      assert.equal(await page.evaluate(() => window.ntrailerPlayer.time), info.duration);
      await page.keyboard.press("ArrowLeft");
      const t = await page.evaluate(() => window.ntrailerPlayer.time);
      assert.ok(t < info.duration && t > info.duration - 1);
      await page.keyboard.press("Home");
      assert.equal(await page.evaluate(() => window.ntrailerPlayer.time), data.t[0]);
    });

    test("a click on a time plot seeks there", async () => {
      const cv = page.locator("#plots canvas").first();
      const b = await cv.boundingBox();
      // the plot area starts 54 px in and ends 8 px before the edge
      await page.mouse.click(b.x + 54 + 0.25 * (b.width - 62), b.y + b.height / 2);
      const t = await page.evaluate(() => window.ntrailerPlayer.time);
      assert.ok(Math.abs(t - 0.25 * info.duration) < 0.02 * info.duration, `seek gave ${t}`);
    });

    test("plays to the end and stops there; no console errors all along", async () => {
      await page.evaluate(() => { window.ntrailerPlayer.seek(window.ntrailerPlayer.info.duration - 0.5); });
      await page.selectOption("#speed", "4");
      await page.click("#play");
      await page.waitForFunction(() => !window.ntrailerPlayer.playing, null, { timeout: 5000 });
      assert.equal(await page.evaluate(() => window.ntrailerPlayer.time), info.duration);
      if (shots) await page.screenshot({ path: path.join(shots, `${name}-end.png`) });
      assert.deepEqual(problems, []);
      assert.deepEqual(requests, []);
    });
  });
}
