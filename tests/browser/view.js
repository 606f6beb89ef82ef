// Drives the page of `ballast view` in headless Chromium for tests/view.rs, which checks what
// this prints: node view.js CHROMIUM PAGE OUT PARTICLE, PARTICLE the JSON {x, y} of a particle
// of the last frame (m). Prints one JSON object; screenshots go into OUT.
'use strict';
const { chromium } = require('playwright-core');
const path = require('path');

const [executablePath, pagePath, out, particleJson] = process.argv.slice(2);
const particle = JSON.parse(particleJson);
setTimeout(() => {
  console.error('the browser session took longer than 60 s');
  process.exit(2);
}, 60000).unref();

const frameDrawn = (page) =>
  page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));

(async () => {
  const browser = await chromium.launch({ executablePath, args: ['--no-sandbox'] });
  const page = await browser.newPage({ viewport: { width: 1200, height: 900 }, deviceScaleFactor: 1 });
  page.setDefaultTimeout(15000);
  const errors = [];
  const requests = [];
  page.on('console', (m) => m.type() === 'error' && errors.push('console: ' + m.text()));
  page.on('pageerror', (e) => errors.push('page: ' + e.message));
  page.on('request', (r) => requests.push(r.url()));
  await page.goto('file://' + path.resolve(pagePath));
  await page.waitForFunction(() => window.viewer !== undefined);
  const r = { errors, requests };
  r.frameCount = await page.evaluate(() => window.viewer.frameCount);
  const last = r.frameCount - 1;

  // the particles' screen box in the first and the last frame, then each frame's screenshot of it
  const box = await page.evaluate((last) => {
    const v = window.viewer;
    v.seek(last);
    const b = v.particleBox();
    v.seek(0);
    const a = v.particleBox();
    const x = Math.min(a.x, b.x);
    const y = Math.min(a.y, b.y);
    return {
      x, y,
      width: Math.max(a.x + a.width, b.x + b.width) - x,
      height: Math.max(a.y + a.height, b.y + b.height) - y,
    };
  }, last);
  r.box = box;
  await page.locator('#scrub').fill('0');
  await frameDrawn(page);
  r.firstShot = path.join(out, 'first.png');
  await page.screenshot({ path: r.firstShot, clip: box });
  await page.locator('#scrub').fill(String(last));
  await frameDrawn(page);
  r.frameAfterScrub = await page.evaluate(() => window.viewer.frame);
  r.lastShot = path.join(out, 'last.png');
  await page.screenshot({ path: r.lastShot, clip: box });

  // hover the particle where the page puts its recorded position
  const at = await page.evaluate((p) => window.viewer.worldToScreen(p.x, p.y), particle);
  r.hoverAt = at;
  await page.mouse.move(at.x, at.y);
  await frameDrawn(page);
  r.hover = await page.evaluate(() => {
    const el = document.getElementById('hover');
    return { text: el.textContent, hidden: el.hidden, visible: el.offsetWidth > 0 };
  });
  r.particleAt = await page.evaluate((p) => window.viewer.particleAt(p.x, p.y), at);
  r.screenshot = path.join(out, 'viewer.png');
  await page.screenshot({ path: r.screenshot, fullPage: true });
  // moved off the particles, the tooltip goes
  await page.mouse.move(5, 5);
  await frameDrawn(page);
  r.hoverOff = await page.evaluate(() => document.getElementById('hover').hidden);

  // zoom with the wheel at the particle, then pan by a drag of 60 px
  const before = await page.evaluate(() => window.viewer.view());
  await page.mouse.move(at.x, at.y);
  await page.mouse.wheel(0, -200);
  await frameDrawn(page);
  const zoomed = await page.evaluate(() => window.viewer.view());
  await page.mouse.down();
  await page.mouse.move(at.x + 60, at.y, { steps: 6 });
  await page.mouse.up();
  await frameDrawn(page);
  const panned = await page.evaluate(() => window.viewer.view());
  r.zoom = before.scale > 0 ? zoomed.scale / before.scale : 0;
  r.zoomKeptPoint = Math.abs(zoomed.ox + zoomed.scale * particle.x - (before.ox + before.scale * particle.x));
  r.pan = [panned.ox - zoomed.ox, panned.oy - zoomed.oy];

  // play from the start for a while at 10 frames/s, then pause
  await page.selectOption('#speed', '10');
  await page.evaluate(() => window.viewer.seek(0));
  await page.click('#play');
  await page.waitForTimeout(700);
  r.playedTo = await page.evaluate(() => window.viewer.frame);
  r.playing = await page.evaluate(() => window.viewer.playing);
  await page.click('#play');
  r.pausedPlaying = await page.evaluate(() => window.viewer.playing);

  // every colouring draws, and names itself in the legend
  r.legends = [];
  for (const c of ['speed', 'fraction', 'vertices', 'force']) {
    await page.selectOption('#colour', c);
    await frameDrawn(page);
    r.legends.push(await page.locator('#legend').textContent());
  }
  r.plotChoices = await page.locator('#plot-0 option').allTextContents();
  r.note = await page.locator('#note').textContent();
  await browser.close();
  console.log(JSON.stringify(r));
})().catch((e) => {
  console.error(e);
  process.exit(1);
});
