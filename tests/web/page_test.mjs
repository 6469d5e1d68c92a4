// The live page in a real browser against a real `coopmanip run --port 0`: Playwright (playwright-core) driving
// Debian's Chromium headless. Run by ctest: node page_test.mjs BIN MODULES_DIR ARTIFACTS_DIR
import { spawn } from 'node:child_process';
import fs from 'node:fs';
import http from 'node:http';
import os from 'node:os';
import path from 'node:path';
import assert from 'node:assert/strict';
import { pathToFileURL } from 'node:url';

const [bin, modules, artifacts] = process.argv.slice(2);
const { chromium } = await import(pathToFileURL(path.resolve(modules, 'playwright-core', 'index.mjs')).href);
fs.mkdirSync(artifacts, { recursive: true });

let failures = 0;
async function check(name, fn) {
  const start = Date.now();
  try {
    await fn();
    console.log(`ok   ${name} (${Date.now() - start} ms)`);
  } catch (e) {
    ++failures;
    console.log(`FAIL ${name}: ${e.stack || e}`);
  }
}

// Starts a run and resolves with its URL once it prints "Serving on ...".
function startRun(args, out) {
  const child = spawn(bin, ['run', '--port', '0', '--out', out, ...args], { stdio: ['ignore', 'pipe', 'pipe'] });
  child.output = '';
  child.exited = new Promise((resolve) => child.on('exit', (code, signal) => resolve({ code, signal })));
  const url = new Promise((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error(`no "Serving on" line:\n${child.output}`)), 30000);
    const onData = (d) => {
      child.output += d;
      const m = /Serving on (http:\/\/127\.0\.0\.1:(\d+)\/\?token=[0-9a-f]{32})\n/.exec(child.output);
      if (m) { clearTimeout(timer); resolve(m[1]); }
    };
    child.stdout.on('data', onData);
    child.stderr.on('data', onData);
    child.on('exit', () => reject(new Error(`the run exited before serving:\n${child.output}`)));
  });
  return { child, url };
}

// Chromium's profile, a fresh folder per run, removed when the test ends (each run left 12 MB in /tmp).
const profile = fs.mkdtempSync(path.join(os.tmpdir(), 'coopmanip-chromium-'));
async function launch() {
  return chromium.launchPersistentContext(profile, {
    executablePath: '/usr/bin/chromium', headless: true, viewport: { width: 1600, height: 1100 },
    acceptDownloads: true,
    // As root here: no sandbox; no GPU; and no background connections (this machine's network is closed).
    args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
           '--disable-component-update', '--disable-sync'],
  });
}

const simTime = (page) => page.evaluate(() => window.coopmanip.status ? window.coopmanip.status.t : -1);
async function waitSimTime(page, t, timeoutMs = 30000) {
  const end = Date.now() + timeoutMs;
  while ((await simTime(page)) < t) {
    if (Date.now() > end) throw new Error(`sim time did not reach ${t} s`);
    await page.waitForTimeout(100);
  }
}
// A plot's data as uPlot has it: [t, series...]. Plots off screen are not redrawn: scroll it into view first
// (it is drawn at once), as a user would.
async function plotData(page, name) {
  await page.locator(`.plot[data-plot="${name}"]`).scrollIntoViewIfNeeded();
  await page.waitForFunction((n) => window.coopmanip.plots.onScreen.has(n), name, { timeout: 5000 });
  await page.waitForTimeout(300);  // the next redraw has the latest samples
  return page.evaluate((n) => window.coopmanip.plots.plots[n].data.map((a) => Array.from(a)), name);
}

// A whole cell on the page: the frames carry and place every body of every arm, the header names the worst
// member and grasp, the plots fold in their four groups, and every plot (seven for the object, the internal
// forces and the grasps, one per arm) draws when scrolled to with both axes labelled while the 3D view stays on
// screen; screenshots `<shots>.png` (top) and `<shots>_bottom.png` are kept.
async function checkWholeCell(page, { scenario, arms: count, shots }) {
  const file = path.resolve(path.dirname(new URL(import.meta.url).pathname), `../../scenarios/${scenario}.yaml`);
  const cell = startRun(['--duration', '300', file], path.join(artifacts, `web-run-${scenario}`));
  try {
    await page.goto(await cell.url);
    await page.waitForFunction((n) => window.coopmanip.hello && window.coopmanip.hello.arms.length === n
      && window.coopmanip.plots.columns[0].length > 200, count, { timeout: 30000 });
    const { arms, bodies, frameBodies } = await page.evaluate(() => ({
      arms: window.coopmanip.hello.arms, bodies: window.coopmanip.hello.scene.bodies,
      frameBodies: window.coopmanip.frameBodies }));
    assert.equal(frameBodies, bodies.length, 'the frames carry every body of the scene');
    for (const arm of arms) {
      const own = bodies.filter((b) => b.startsWith(`${arm}_`));
      assert.ok(own.length >= 7, `${own.length} bodies of ${arm}`);
      const placed = await page.evaluate((names) => names.filter((n) => {
        const g = window.coopmanip.scene.bodies[window.coopmanip.hello.scene.bodies.indexOf(n)];
        return g.position.length() > 1e-6;
      }).length, own);
      assert.equal(placed, own.length, `${arm}: ${own.length - placed} bodies never placed by a frame`);
    }
    const tension = /^tension error \d+\.\d\d N \((\w+)–(\w+)\)$/.exec(await page.textContent('#tension-worst'));
    assert.ok(tension && arms.includes(tension[1]) && arms.includes(tension[2]), `tension: ${tension}`);
    const friction = /^friction use \d+\.\d\d \((\w+)\)$/.exec(await page.textContent('#friction-worst'));
    assert.ok(friction && arms.includes(friction[1]), `friction: ${friction}`);
    const groups = await page.$$eval('details.group > summary', (s) => s.map((x) => x.textContent));
    assert.deepEqual(groups, ['Object', 'Internal forces', 'Arms', 'Grasps']);
    await page.screenshot({ path: path.join(artifacts, `${shots}.png`) });
    // Every plot, scrolled to as a reader would: it draws, and the 3D view is still on screen beside it.
    const names = await page.evaluate(() => Object.keys(window.coopmanip.plots.plots));
    const lastArm = `torques_${arms[arms.length - 1]}`;
    assert.ok(names.includes(lastArm) && names.length === 7 + count, names.join(' '));
    for (const name of names) {
      const [t, ...series] = await plotData(page, name);
      assert.ok(t.length > 100 && series.every((v) => v.length === t.length), `${name}: ${t.length} samples`);
      const box = await page.evaluate(() => {
        const r = document.getElementById('view').getBoundingClientRect();
        return { top: r.top, bottom: r.bottom, height: r.height, inner: window.innerHeight };
      });
      assert.ok(box.top >= 0 && box.bottom <= box.inner && box.height > 400,
                `${name}: the 3D view is at ${box.top}..${box.bottom} of ${box.inner}`);
      // Both axes labelled with at least two distinct values (uPlot draws them on the canvas; these are its).
      const labels = await page.evaluate((n) => window.coopmanip.plots.plots[n].axes.map((a) => a._values || []), name);
      assert.ok(labels.length === 2 && labels.every((v) => new Set(v.filter((x) => x != null)).size >= 2),
                `${name}: axis values ${JSON.stringify(labels)}`);
    }
    await page.evaluate(() => window.scrollTo(0, document.body.scrollHeight));
    await page.waitForTimeout(300);
    await page.screenshot({ path: path.join(artifacts, `${shots}_bottom.png`) });
    const atBottom = await page.evaluate(() => {
      const r = document.getElementById('view').getBoundingClientRect();
      return r.top >= 0 && r.bottom <= window.innerHeight;
    });
    assert.ok(atBottom, 'the 3D view scrolled away at the bottom of the page');
    // A group folds: its plots leave the page, and come back drawn.
    await page.click('details[data-group="arms"] > summary');
    assert.equal(await page.isVisible(`.plot[data-plot="${lastArm}"]`), false);
    await page.click('details[data-group="arms"] > summary');
    await plotData(page, lastArm);
  } finally {
    cell.child.kill('SIGINT');
    await cell.child.exited;
  }
}

const outDir = path.join(artifacts, 'web-run');
fs.rmSync(outDir, { recursive: true, force: true });
const run = startRun(['--duration', '300'], outDir);
const context = await launch();
const page = await context.newPage();
const pageErrors = [];
page.on('pageerror', (e) => pageErrors.push(e.message));

try {
  const url = await run.url;

  await check('the page loads and WebSocket frames arrive', async () => {
    const response = await page.goto(url);
    assert.equal(response.status(), 200);
    await page.waitForFunction(() => window.coopmanip.frames > 5, null, { timeout: 15000 });
    assert.match(await page.textContent('#conn'), /connected/);
    assert.match(await page.textContent('#title'), /two_puma_box \(friction grasp\)/);
  });

  await check('without its token the page is refused and says what to open', async () => {
    const other = await context.newPage();
    try {
      const bare = url.replace(/\?token=.*/, '');
      assert.equal((await other.goto(bare)).status(), 200, 'the page itself is public');
      await other.waitForFunction(() => /not connected: open the address/.test(document.getElementById('conn').textContent),
                                  null, { timeout: 10000 });
      assert.equal(await other.evaluate(() => window.coopmanip.frames), 0);
      const csv = await other.evaluate(async () => (await fetch('api/log.csv')).status);
      assert.equal(csv, 401);
    } finally {
      await other.close();
    }
  });

  await check('a page of another origin cannot open the WebSocket, even with the token', async () => {
    // Cross-site WebSocket hijacking, as a web site open in the same browser would try it.
    const wsUrl = url.replace('http://', 'ws://').replace('/?token=', '/ws?token=');
    const evil = http.createServer((req, res) => {
      res.writeHead(200, { 'content-type': 'text/html' });
      res.end('<!doctype html><title>elsewhere</title>');
    });
    await new Promise((resolve) => evil.listen(0, '127.0.0.1', resolve));
    const other = await context.newPage();
    try {
      await other.goto(`http://localhost:${evil.address().port}/`);
      const outcome = await other.evaluate((target) => new Promise((resolve) => {
        const ws = new WebSocket(target);
        ws.onopen = () => { ws.close(); resolve('opened'); };
        ws.onclose = () => resolve('refused');
        setTimeout(() => resolve('timeout'), 5000);
      }), wsUrl);
      assert.equal(outcome, 'refused');
    } finally {
      await other.close();
      evil.close();
    }
  });

  await check('the 3D canvas is drawn, with the scene and at >= 30 Hz', async () => {
    const stats = await page.evaluate(() => {
      const s = window.coopmanip.scene;
      s.render();  // read back in the same task as the draw
      const src = s.renderer.domElement;
      const c = document.createElement('canvas');
      c.width = src.width; c.height = src.height;
      const ctx = c.getContext('2d');
      ctx.drawImage(src, 0, 0);
      const px = ctx.getImageData(0, 0, c.width, c.height).data;
      let sum = 0, sum2 = 0, box = 0;
      for (let i = 0; i < px.length; i += 4) {
        const v = (px[i] + px[i + 1] + px[i + 2]) / 3;
        sum += v; sum2 += v * v;
        if (px[i] > 150 && px[i + 1] > 100 && px[i + 1] < 200 && px[i + 2] < 120) ++box;  // the box's tan
      }
      const n = px.length / 4;
      return { width: c.width, std: Math.sqrt(sum2 / n - (sum / n) ** 2), box: box / n,
               meshes: s.scene.children.reduce((k, g) => k + g.children.length, 0) };
    });
    assert.ok(stats.width > 300, `canvas ${stats.width} px wide`);
    assert.ok(stats.std > 20, `blank canvas (pixel std ${stats.std})`);
    assert.ok(stats.box > 0.002, `the box is not in view (${stats.box})`);
    assert.ok(stats.meshes >= 10, `${stats.meshes} geoms drawn`);
    // The rate of the settled view: once the resolution has not changed for 1.5 s (it adapts once a second from
    // full resolution), the median of three one-second counts, so that one stall of a shared machine is not it.
    await page.waitForFunction(() => performance.now() - window.coopmanip.scene.resolutionChangedAt > 1500,
                               null, { timeout: 10000 });
    const rates = [];
    for (let k = 0; k < 3; ++k) {
      const r0 = await page.evaluate(() => [window.coopmanip.scene.renders, performance.now()]);
      await page.waitForTimeout(1000);
      const r1 = await page.evaluate(() => [window.coopmanip.scene.renders, performance.now()]);
      rates.push((r1[0] - r0[0]) / ((r1[1] - r0[1]) / 1000));
    }
    const hz = rates.sort((a, b) => a - b)[1];
    const ratio = await page.evaluate(() => window.coopmanip.scene.pixelRatio / window.devicePixelRatio);
    console.log(`     3D view: ${hz.toFixed(1)} frames/s of wall time (median of ${rates.map((r) => r.toFixed(1)).join(', ')}) at ${ratio} of full resolution`);
    assert.ok(ratio >= 0.5, `resolution ${ratio}`);
    assert.ok(hz >= 30, `the 3D view draws at ${hz.toFixed(1)} Hz`);
  });

  await check('the status bar shows sim time, real-time factor and mode', async () => {
    await waitSimTime(page, 1.0);
    assert.equal(await page.textContent('#mode'), 'cooperative');
    const t = Number(await page.textContent('#sim-time'));
    assert.ok(t >= 1.0, `sim time ${t}`);
    const rt = Number(await page.textContent('#rt'));
    assert.ok(rt > 0.8 && rt < 1.2, `real-time factor ${rt}`);
    assert.ok(await page.isHidden('#banner'));
  });

  await check('the y plot shows the commanded sine with the scenario period', async () => {
    await waitSimTime(page, 7.5);
    const [t, y, yd] = await plotData(page, 'y');
    assert.ok(t.length > 500, `${t.length} samples`);
    // Upward zero crossings of the commanded y (the sine runs about y = 0).
    const ups = [];
    for (let k = 1; k < t.length; ++k)
      if (yd[k - 1] < 0 && yd[k] >= 0) ups.push(t[k - 1] + (t[k] - t[k - 1]) * (-yd[k - 1]) / (yd[k] - yd[k - 1]));
    assert.ok(ups.length >= 2, `${ups.length} upward crossings`);
    const period = (ups[ups.length - 1] - ups[0]) / (ups.length - 1);
    assert.ok(Math.abs(period - 3.0) < 0.02, `period ${period} s`);
    const amplitude = Math.max(...yd.filter((_, k) => t[k] > 1.5));
    assert.ok(Math.abs(amplitude - 0.15) < 0.002, `amplitude ${amplitude}`);
    const err = Math.max(...y.map((v, k) => (t[k] > 1.5 ? Math.abs(v - yd[k]) : 0)));
    assert.ok(err < 0.005, `the measured y is ${err} m off the commanded`);
  });

  let tChange = 0;
  await check('a new tension setpoint from the page is reached within 2 s of sim time', async () => {
    await page.fill('#tension', '-10');
    await page.press('#tension', 'Enter');
    await page.waitForFunction(() => window.coopmanip.replies.some((r) => r.ok), null, { timeout: 5000 });
    assert.match(await page.textContent('#message'), /set controller\.internal_tension = -10/);
    await page.locator('.plot[data-plot="tension"]').scrollIntoViewIfNeeded();
    await page.waitForFunction(() => {
      const d = window.coopmanip.plots.plots.tension.data;
      return d[2].length && d[2][d[2].length - 1] === -10;
    }, null, { timeout: 5000 });
    const [t0, , cmd0] = await plotData(page, 'tension');
    tChange = t0[cmd0.findIndex((c) => c === -10)];
    await waitSimTime(page, tChange + 2.5);
    const [t, meas, cmd] = await plotData(page, 'tension');
    const after = meas.filter((_, k) => t[k] >= tChange + 2.0 && t[k] <= tChange + 2.5);
    assert.ok(after.length > 20, `${after.length} samples after the change`);
    const mean = after.reduce((a, b) => a + b, 0) / after.length;
    assert.ok(Math.abs(mean + 10) < 0.5, `measured tension ${mean} N, 2 s after asking for -10 N`);
    assert.ok(cmd.filter((_, k) => t[k] >= tChange).every((c) => c === -10));
  });

  await check('a bad setpoint shows an error and changes nothing', async () => {
    await page.fill('#tension', '5000');
    await page.press('#tension', 'Enter');
    await page.waitForFunction(() => document.getElementById('message').className === 'error', null,
                               { timeout: 5000 });
    const text = await page.textContent('#message');
    assert.match(text, /controller\.internal_tension: expected a number from -1000 to 1000/);
    assert.equal(await page.inputValue('#tension'), '-10', 'the input shows the setpoint in force');
    const t0 = await simTime(page);
    await waitSimTime(page, t0 + 1.0);
    const [t, , cmd] = await plotData(page, 'tension');
    assert.ok(cmd.filter((_, k) => t[k] >= tChange).every((c) => c === -10), 'the commanded tension changed');
  });

  await check('malformed and oversized messages are answered; the run goes on', async () => {
    const replies = await page.evaluate(() => new Promise((resolve) => {
      const ws = new WebSocket(`ws://${location.host}/ws${location.search}`);
      const got = [];
      ws.onopen = () => { ws.send('{not json'); ws.send(JSON.stringify({ type: 'set', path: 'x'.repeat(6000) })); };
      ws.onmessage = (e) => {
        if (typeof e.data !== 'string') return;  // frames
        const m = JSON.parse(e.data);
        if (m.type === 'reply') got.push(m.error);
        if (got.length === 2) { ws.close(); resolve(got); }
      };
    }));
    assert.match(replies[0], /not JSON/);
    assert.match(replies[1], /message too big/);
    const t0 = await simTime(page);
    await page.waitForTimeout(600);
    assert.ok((await simTime(page)) > t0 + 0.3, 'the simulation stalled');
  });

  await check('pause stops sim time, resume goes on', async () => {
    await page.click('#pause');
    await page.waitForFunction(() => window.coopmanip.status.paused, null, { timeout: 5000 });
    const t0 = await simTime(page);
    await page.waitForTimeout(700);
    assert.equal(await simTime(page), t0);
    assert.equal(await page.textContent('#pause'), 'Resume');
    await page.click('#pause');
    await page.waitForFunction((t) => window.coopmanip.status.t > t + 0.2, t0, { timeout: 5000 });
  });

  await check('slowdown and trajectory controls reach the run', async () => {
    await page.fill('#slowdown', '2');
    await page.press('#slowdown', 'Enter');
    await page.waitForFunction(() => window.coopmanip.status.slowdown === 2, null, { timeout: 5000 });
    await page.waitForTimeout(2300);  // the factor is over a second of wall time
    const rt = await page.evaluate(() => window.coopmanip.status.realtime_factor);
    assert.ok(rt > 0.4 && rt < 0.6, `real-time factor ${rt} at slowdown 2`);
    await page.fill('#slowdown', '1');
    await page.press('#slowdown', 'Enter');
    await page.fill('#amplitude', '0.1');
    await page.press('#amplitude', 'Enter');
    await page.waitForFunction(() => window.coopmanip.settings['trajectory.amplitude'] === 0.1, null,
                               { timeout: 5000 });
    const t0 = await simTime(page);
    await waitSimTime(page, t0 + 4.5);  // the blend (1 s) and a whole period
    const [t, , yd] = await plotData(page, 'y');
    const late = yd.filter((_, k) => t[k] > t0 + 1.2);
    assert.ok(Math.abs(Math.max(...late) - 0.1) < 0.003, `amplitude ${Math.max(...late)} after asking for 0.1`);
    assert.equal(await page.inputValue('#trajectory-type'), 'sine');
  });

  await check('camera presets and the force arrows', async () => {
    await page.click('#camera-presets button:text("top")');
    // The scene's camera, or farther back along its line of sight when the view is narrower than it was framed for.
    const [z, want, along] = await page.evaluate(() => {
      const s = window.coopmanip.scene;
      const c = window.coopmanip.hello.scene.cameras.find((x) => x.name === 'top');
      const [w, x, y, zz] = c.quat;  // the preset's -z, world
      const forward = [-(2 * (x * zz + w * y)), -(2 * (y * zz - w * x)), -(1 - 2 * (x * x + y * y))];
      const p = s.camera.position, d = [p.x - c.pos[0], p.y - c.pos[1], p.z - c.pos[2]];
      const n = Math.hypot(...d);
      return [p.z, c.pos[2], n < 1e-9 ? 1 : -(d[0] * forward[0] + d[1] * forward[1] + d[2] * forward[2]) / n];
    });
    assert.ok(want > 1.0 && z >= want - 1e-6, `camera at z = ${z} after "top", the scene's is at ${want}`);
    assert.ok(along > 1 - 1e-6, `the camera left the preset's line of sight (cos ${along})`);
    await page.check('#show-forces');
    await page.waitForTimeout(200);
    const arrows = await page.evaluate(() => window.coopmanip.scene.grasps.map((g) => g.arrow.visible));
    assert.deepEqual(arrows, [true, true]);
    // The pads' friction cones: about each gripper's closing axis, which squeezes the box vertically here, with
    // the half-angle of the controller's mu.
    await page.check('#show-cones');
    await page.waitForTimeout(200);
    const cones = await page.evaluate(() => window.coopmanip.scene.grasps.map((g, i) => {
      const c = g.cones;
      if (!c || !c.group.visible) return null;
      const cone = c.group.children[0];
      cone.geometry.computeBoundingBox();
      const axis = new cone.up.constructor(0, -1, 0).applyQuaternion(cone.getWorldQuaternion(cone.quaternion.clone()));
      const box = cone.geometry.boundingBox;
      return { z: Math.abs(axis.z), tan: (box.max.x - box.min.x) / 2 / (box.max.y - box.min.y), mu: c.mu,
               mu_hello: window.coopmanip.hello.scene.grasps[i].mu };
    }));
    for (const c of cones) {
      assert.ok(c, 'a grasp without its cones');
      assert.ok(c.z > 0.99, `the cone's axis is not vertical (|z| ${c.z})`);
      assert.ok(Math.abs(c.tan - c.mu_hello) < 1e-6 && c.mu === c.mu_hello, `half-angle tan ${c.tan}, mu ${c.mu_hello}`);
    }
    await page.uncheck('#show-cones');
    // The grasp moments: each arrow along its grasp's moment on the object (the frame's last six numbers per grasp).
    await page.check('#show-moments');
    await page.waitForTimeout(200);
    const moments = await page.evaluate(() => {
      const s = window.coopmanip.scene;
      return s.grasps.map((g, i) => {
        const m = Array.from(s.lastGrasps.subarray(18 * i + 15, 18 * i + 18));
        const d = new g.moment.up.constructor(0, 1, 0).applyQuaternion(g.moment.quaternion);
        return { m, visible: g.moment.visible, d: [d.x, d.y, d.z] };
      });
    });
    assert.ok(moments.some((x) => x.visible), `no grasp moment drawn: ${JSON.stringify(moments)}`);
    for (const { m, visible, d } of moments) {
      const norm = Math.hypot(...m);
      assert.equal(visible, 0.5 * norm > 1e-4, `moment ${m}: drawn ${visible}`);
      if (visible) {
        const cos = (m[0] * d[0] + m[1] * d[1] + m[2] * d[2]) / norm;
        assert.ok(cos > 0.999, `the moment arrow points ${d}, the moment is ${m}`);
      }
    }
    await page.uncheck('#show-moments');
    await page.click('#camera-presets button:text("front")');
  });

  await check('Shift-drag pushes the object, and the log says how hard', async () => {
    // The object's centre on screen, and how many pixels 2 cm across the view is there.
    const at = await page.evaluate(() => {
      const s = window.coopmanip.scene;
      const r = s.renderer.domElement.getBoundingClientRect();
      const screen = (v) => {
        const p = v.clone().project(s.camera);
        return [r.left + ((p.x + 1) / 2) * r.width, r.top + ((1 - p.y) / 2) * r.height];
      };
      const right = new s.objectAt.constructor().setFromMatrixColumn(s.camera.matrixWorld, 0);
      const [x, y] = screen(s.objectAt), [x2] = screen(s.objectAt.clone().addScaledVector(right, 0.02));
      return { x, y, step: (x2 - x) / 10 };
    });
    const t0 = await simTime(page);
    await page.keyboard.down('Shift');
    await page.mouse.move(at.x, at.y);
    await page.mouse.down();
    for (let k = 1; k <= 10; ++k) {  // a gentle push, 2 cm of pointer: about 4 N (the grasp rides it out)
      await page.mouse.move(at.x + at.step * k, at.y);
      await page.waitForTimeout(50);
    }
    await page.waitForTimeout(500);
    const during = await page.evaluate(() => {
      const s = window.coopmanip.scene;
      return { active: s.push.active, force: s.push.force, sent: s.push.sent, arrow: s.pushArrow.visible,
               orbit: s.controls.enabled };
    });
    await page.mouse.up();
    await page.keyboard.up('Shift');
    assert.ok(during.active && during.arrow && !during.orbit, `not pushing: ${JSON.stringify(during)}`);
    const norm = Math.hypot(...during.force);
    assert.ok(norm > 2 && norm < 10, `push of ${norm} N for 2 cm of pointer`);
    assert.ok(during.sent >= 5, `${during.sent} pushes sent in 1 s of dragging`);
    assert.equal(await page.evaluate(() => window.coopmanip.scene.push.active), false);
    const released = await simTime(page);
    // The log as the run has written it (it flushes every 1024 rows): wait for 0.5 s past the release.
    let pushes = [];
    for (let tries = 0; tries < 50; ++tries) {
      const csv = await page.evaluate(async () => {
        const token = new URLSearchParams(location.search).get('token');
        return (await fetch(`/api/log.csv?token=${token}`)).text();
      });
      const lines = csv.trim().split('\n');
      const names = lines[0].split(',');
      const [fx, fy, fz] = ['push_f_x', 'push_f_y', 'push_f_z'].map((n) => names.indexOf(n));
      assert.ok(fx > 0 && fy > 0 && fz > 0, `no push columns in ${lines[0]}`);
      pushes = lines.slice(1).map((l) => l.split(',').map(Number)).map((c) => [c[0], Math.hypot(c[fx], c[fy], c[fz])]);
      if (pushes.length && pushes[pushes.length - 1][0] > released + 0.5) break;
      await page.waitForTimeout(200);
    }
    const pushed = pushes.filter(([, f]) => f > 0);
    assert.ok(pushed.length > 50, `${pushed.length} rows pushed`);
    assert.ok(pushed.every(([, f]) => f <= 30 + 1e-6), 'a push past the page\'s 30 N');
    assert.ok(pushed[0][0] >= t0 - 0.1, `pushed at t = ${pushed[0][0]}, before the drag (t = ${t0})`);
    assert.ok(pushed[pushed.length - 1][0] < released + 0.35, `pushed until t = ${pushed[pushed.length - 1][0]}, released at ${released}`);
    assert.ok(pushes[pushes.length - 1][0] > released + 0.5, 'the log never went past the release');
    const safety = await page.evaluate(() => window.coopmanip.status.safety ?? '');
    assert.equal(safety, '', `the gentle push (at most ${Math.max(...pushed.map(([, f]) => f)).toFixed(1)} N) latched a safety event`);
  });

  await check('Download CSV gives the run so far', async () => {
    const [download] = await Promise.all([page.waitForEvent('download'), page.click('#csv')]);
    const file = path.join(artifacts, 'live_page_log.csv');
    await download.saveAs(file);
    const lines = fs.readFileSync(file, 'utf8').trim().split('\n');
    assert.match(lines[0], /^t,/);
    const lastT = Number(lines[lines.length - 1].split(',')[0]);
    assert.ok(lines.length > 5000 && lastT > 10, `${lines.length} rows up to t = ${lastT}`);
  });

  await check('Save PNG of a plot', async () => {
    const [download] = await Promise.all([
      page.waitForEvent('download'), page.click('.plot[data-plot="y"] h3 button')]);
    assert.equal(download.suggestedFilename(), 'y.png');
    const file = path.join(artifacts, 'live_page_y.png');
    await download.saveAs(file);
    const bytes = fs.readFileSync(file);
    assert.deepEqual([...bytes.subarray(0, 8)], [0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a]);
    assert.ok(bytes.length > 5000, `${bytes.length} bytes`);
  });

  await check('a screenshot of the page is kept as a test artifact', async () => {
    await page.screenshot({ path: path.join(artifacts, 'live_page.png'), fullPage: true });
  });

  await check('reset starts over and keeps the run so far', async () => {
    const before = await simTime(page);
    await page.click('#reset');
    await page.waitForFunction((t) => window.coopmanip.status.t < t - 1, before, { timeout: 10000 });
    await page.waitForFunction(() => window.coopmanip.plots.columns[0].length > 10, null, { timeout: 10000 });
    const t0 = await page.evaluate(() => window.coopmanip.plots.columns[0][0]);
    assert.ok(t0 < 0.5, `the plots start at t = ${t0} after the reset`);
    assert.ok(fs.existsSync(path.join(outDir, 'log.1.csv')));
    assert.ok(fs.existsSync(path.join(outDir, 'summary.1.json')));
    assert.equal(await page.inputValue('#tension'), '-10', 'a reset keeps the settings');
  });

  await check('Ctrl-C closes the page, flushes the log and writes the summary', async () => {
    await waitSimTime(page, 1.5);
    run.child.kill('SIGINT');
    const { code } = await run.child.exited;
    assert.equal(code, 0, run.child.output);
    await page.waitForFunction(() => /ended/.test(document.getElementById('conn').textContent), null,
                               { timeout: 5000 });
    const summary = JSON.parse(fs.readFileSync(path.join(outDir, 'summary.json'), 'utf8'));
    const rows = fs.readFileSync(path.join(outDir, 'log.csv'), 'utf8').trim().split('\n').length - 1;
    assert.ok(Math.abs(summary.duration_s - rows * 0.001) < 1e-6, `${rows} rows, summary ${summary.duration_s} s`);
    assert.match(run.child.output, /stopped at t = /);
  });

  // A second run that latches the safe controller: the red banner.
  await check('the safety banner shows when the monitor latches', async () => {
    const tripOut = path.join(artifacts, 'web-run-trip');
    const trip = startRun(['--duration', '300', '--set', 'controller.kp=1e6'], tripOut);
    try {
      await page.goto(await trip.url);
      await page.waitForFunction(() => !document.getElementById('banner').hidden, null, { timeout: 15000 });
      assert.match(await page.textContent('#banner'), /latched the safe controller: torque_limit/);
      assert.equal(await page.textContent('#mode'), 'safe');
    } finally {
      trip.child.kill('SIGINT');
      await trip.child.exited;
    }
  });

  // The optimal internal forces: the page plots the grip force the optimiser chose and the friction margin.
  await check('with optimal internal forces the page shows the chosen grip and the friction margin', async () => {
    const optimal = startRun(['--duration', '300', '--set', 'controller.internal_forces=optimal',
      '--set', 'controller.friction_margin=0.6'], path.join(artifacts, 'web-run-optimal'));
    try {
      await page.goto(await optimal.url);
      await page.waitForFunction(() => window.coopmanip.hello && window.coopmanip.hello.internal_forces === 'optimal'
        && window.coopmanip.plots.columns[0].length > 100, null, { timeout: 20000 });
      const titles = await page.$$eval('.plot h3', (hs) => hs.map((h) => h.firstChild.textContent));
      assert.ok(titles.includes('Friction use, margin 0.60 (|f_t| / (mu f_n))'), titles.join(' | '));
      assert.ok(titles.includes('Grip force (optimal internal forces) (N)'), titles.join(' | '));
      await waitSimTime(page, 1.5);
      const [t, ...grip] = await plotData(page, 'grip');
      const last = t.length - 1;
      for (const g of grip)
        assert.ok(g[last] >= 5 && g[last] < 15, `grip ${g[last]} N: the optimiser's, not the constant 15 N`);
      const [, measured, commanded] = await plotData(page, 'tension');
      assert.ok(Math.abs(commanded[last]) < 0.5, `commanded tension ${commanded[last]} N, chosen by the optimiser`);
      assert.ok(Math.abs(measured[last]) < 1.0, `measured tension ${measured[last]} N`);
    } finally {
      optimal.child.kill('SIGINT');
      await optimal.child.exited;
    }
  });

  // A cell of three arms: the page draws what the hello's signals say, a torque plot per arm and a series per
  // member and per grasp.
  await check('a three-arm cell gets a torque plot per arm and every member and grasp plotted', async () => {
    const scenario = path.resolve(path.dirname(new URL(import.meta.url).pathname), '../../scenarios/three_puma_table.yaml');
    const three = startRun(['--duration', '300', scenario], path.join(artifacts, 'web-run-three'));
    try {
      await page.goto(await three.url);
      await page.waitForFunction(() => window.coopmanip.hello && window.coopmanip.hello.arms.length === 3
        && window.coopmanip.plots.columns[0].length > 100, null, { timeout: 20000 });
      assert.match(await page.textContent('#title'), /three_puma_table \(friction grasp\)/);
      const plots = await page.evaluate(() => Object.keys(window.coopmanip.plots.plots));
      for (const name of ['torques_left', 'torques_right', 'torques_far'])
        assert.ok(plots.includes(name), `no plot ${name} in ${plots}`);
      assert.ok(!plots.includes('torques_robot1'));
      const titles = await page.$$eval('.plot h3', (hs) => hs.map((h) => h.firstChild.textContent));
      assert.ok(titles.includes('Joint torques, far (N m; slides: N)'), titles.join(' | '));
      const legend = (name) => page.evaluate((n) => window.coopmanip.plots.plots[n].series.slice(1).map((x) => x.label), name);
      assert.deepEqual(await legend('tension'), ['left–right measured', 'left–right commanded', 'left–far measured',
        'left–far commanded', 'right–far measured', 'right–far commanded']);
      assert.deepEqual(await legend('friction'), ['left', 'right', 'far']);
      assert.equal((await legend('torques_far')).length, 7);
      await waitSimTime(page, 2.0);
      const [t, ...tension] = await plotData(page, 'tension');
      const last = t.length - 1;
      for (let k = 0; k < 3; ++k) {
        assert.equal(tension[2 * k + 1][last], -5, `member ${k + 1} commanded`);
        assert.ok(Math.abs(tension[2 * k][last] + 5) < 0.5, `member ${k + 1} measured ${tension[2 * k][last]} N`);
      }
      const [, ...torques] = await plotData(page, 'torques_far');
      assert.ok(torques.some((series) => series.some((v) => Math.abs(v) > 0.1)), 'the far arm sends no torque');
      assert.equal(await page.evaluate(() => window.coopmanip.scene.grasps.length), 3);
      await page.screenshot({ path: path.join(artifacts, 'live_page_three_arms.png'), fullPage: true });
    } finally {
      three.child.kill('SIGINT');
      await three.child.exited;
    }
  });

  // A cell of four arms of two kinds and one of eight Pandas, as a new user opens them: the figures at a glance,
  // every plot drawn when it is scrolled to, the 3D view in view wherever the page is scrolled, every body of
  // every arm in the frames.
  await check('a four-arm cell: every plot draws in view, the 3D view stays in view, every body moves',
              () => checkWholeCell(page, { scenario: 'four_arm_panel', arms: 4, shots: 'live_page_four_arms' }));
  await check('an eight-Panda cell: every plot draws in view, the 3D view stays in view, every body moves',
              () => checkWholeCell(page, { scenario: 'eight_panda_table', arms: 8, shots: 'live_page_eight_arms' }));

  // A pick and place: the page draws its tables as world geoms and shows the phase as it changes.
  await check('a pick and place shows its supports and its phase', async () => {
    const scenario = path.resolve(path.dirname(new URL(import.meta.url).pathname), '../../scenarios/pick_place_box.yaml');
    const pp = startRun(['--duration', '300', scenario], path.join(artifacts, 'web-run-pick-place'));
    try {
      await page.goto(await pp.url);
      await page.waitForFunction(() => window.coopmanip.hello && window.coopmanip.hello.scenario === 'pick_place_box',
        null, { timeout: 20000 });
      const supports = await page.evaluate(() => ['pick_table', 'place_table'].map(
        (n) => !!window.coopmanip.scene.scene.getObjectByName(n)));
      assert.deepEqual(supports, [true, true], 'both tables drawn');
      await page.waitForFunction(() => /^phase (lift|carry)$/.test(document.getElementById('phase').textContent), null,
        { timeout: 30000 }).catch(async (e) => {
        const seen = await page.evaluate(() => [document.getElementById('phase').textContent,
          window.coopmanip.phaseColumn, window.coopmanip.status && window.coopmanip.status.t]);
        throw new Error(`the phase shown: ${JSON.stringify(seen)} (text, column, sim time): ${e.message}`);
      });
      assert.equal(await page.isVisible('#phase'), true);
      assert.equal(await page.textContent('#mode'), 'cooperative');
      await page.screenshot({ path: path.join(artifacts, 'live_page_pick_place.png'), fullPage: true });
    } finally {
      pp.child.kill('SIGINT');
      await pp.child.exited;
    }
  });

  assert.deepEqual(pageErrors, [], 'errors in the page');
} catch (e) {
  ++failures;
  console.log(`FAIL ${e.stack || e}\n${run.child.output}`);
} finally {
  await context.close();
  run.child.kill('SIGKILL');
  fs.rmSync(profile, { recursive: true, force: true });
}
if (pageErrors.length) { console.log('page errors:', pageErrors); ++failures; }
console.log(failures ? `${failures} failed` : 'all passed');
process.exit(failures ? 1 : 0);
