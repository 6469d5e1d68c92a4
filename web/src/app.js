// The live page: connects to the run's WebSocket, draws the scene and the plots, sends the controls' commands.
// Messages: text JSON (hello, status, settings, reply, reset) and binary frames (Float64Array: n_rows,
// n_columns, rows..., n_bodies, 7 per body, n_grasps, 18 per grasp). The hello names the columns and says
// which signal each belongs to (signals: name, unit, index of its arm, grasp or member, columns).
import { Scene3D } from './scene3d.js';
import { Plots } from './plots.js';

const $ = (id) => document.getElementById(id);
// The access token coopmanip run printed in the page's address (?token=...): the WebSocket and the CSV need it.
const token = new URLSearchParams(location.search).get('token');
const withToken = (url) => (token ? `${url}?token=${encodeURIComponent(token)}` : url);
const state = { ws: null, hello: null, scene: null, plots: null, frames: 0, status: null, nextId: 1,
                pending: new Map(), settings: {}, replies: [] };
window.coopmanip = state;  // for the browser tests and for users poking at the console

function message(text, ok) {
  const m = $('message');
  m.textContent = text;
  m.className = ok ? 'ok' : 'error';
}

function send(command) {
  if (!state.ws || state.ws.readyState !== WebSocket.OPEN) { message('not connected', false); return; }
  const id = state.nextId++;
  state.pending.set(id, command);
  state.ws.send(JSON.stringify({ id, ...command }));
}

// The controls show the settings in force; one being edited keeps its text unless `force` (after a refusal).
function showSettings(settings, force = false) {
  state.settings = settings;
  for (const el of document.querySelectorAll('[data-path]')) {
    const v = settings[el.dataset.path];
    if (v !== undefined && (force || document.activeElement !== el)) el.value = v;
  }
}

function onHello(hello) {
  state.hello = hello;
  $('title').textContent = `coopmanip · ${hello.scenario} (${hello.grasp} grasp)`;
  if (!state.scene) {
    state.scene = new Scene3D($('view'), hello.scene);
    state.scene.enablePush((force) => send({ type: 'push', force }));
    const presets = $('camera-presets');
    presets.replaceChildren(document.createTextNode('camera: '));
    for (const c of hello.scene.cameras) {
      const b = document.createElement('button');
      b.type = 'button';
      b.textContent = c.name;
      b.addEventListener('click', () => state.scene.usePreset(c.name));
      presets.appendChild(b);
    }
  }
  state.plots = new Plots($('plots'), hello);
  state.plots.window = Number($('window').value) || 10;
  state.modes = hello.modes;
  // A pick and place logs its phase: the page shows the newest row's, by the column's name.
  state.phases = hello.phases;
  state.phaseColumn = hello.columns.indexOf('phase');
  $('phase').hidden = state.phaseColumn < 0;
  // The header's worst member and worst grasp, from the newest row (columns found by signal name).
  const column = (name, index) => hello.signals.find((g) => g.name === name && g.index === index).columns[0];
  const at = (name) => hello.columns.indexOf(name);
  state.tensionColumns = hello.members.map((_, k) =>
    [at(column('member.tension_measured', k)), at(column('member.tension_commanded', k))]);
  state.frictionColumns = hello.arms.map((_, i) => at(column('grasp.friction_use', i)));
  showSettings(hello.settings);
}

// The worst member's tension error and the worst grasp's friction use in the newest row, in the header.
function showWorst(row) {
  const { hello } = state;
  let tension = { error: -1, member: 0 }, friction = { use: -1, grasp: 0 };
  state.tensionColumns.forEach(([meas, cmd], k) => {
    const e = Math.abs(row[meas] - row[cmd]);
    if (e > tension.error) tension = { error: e, member: k };
  });
  state.frictionColumns.forEach((c, i) => { if (row[c] > friction.use) friction = { use: row[c], grasp: i }; });
  const [a, b] = hello.members[tension.member] ?? [1, 2];
  const t = $('tension-worst'), f = $('friction-worst');
  t.textContent = `tension error ${tension.error.toFixed(2)} N (${hello.arms[a - 1]}–${hello.arms[b - 1]})`;
  t.className = `figure ${tension.error > 5 ? 'bad' : tension.error > 1 ? 'warn' : ''}`;
  f.textContent = `friction use ${friction.use.toFixed(2)} (${hello.arms[friction.grasp]})`;
  f.className = `figure ${friction.use >= 1 ? 'bad' : friction.use > hello.friction_margin ? 'warn' : ''}`;
  state.worst = { tension, friction };
}

function onStatus(s) {
  state.status = s;
  $('sim-time').textContent = s.t.toFixed(2);
  $('rt').textContent = s.realtime_factor.toFixed(2);
  $('mode').textContent = s.mode;
  $('mode').className = `mode ${s.mode}`;
  $('run-state').textContent = s.finished ? 'finished' : s.paused ? 'paused' : '';
  $('pause').textContent = s.paused ? 'Resume' : 'Pause';
  $('dropped').textContent = s.dropped ? `${s.dropped} frames dropped ⓘ` : '';
  const banner = $('banner');
  banner.hidden = !s.safety;
  banner.textContent = s.safety ? `Safety monitor latched the safe controller: ${s.safety}` : '';
}

function onReply(r) {
  const command = state.pending.get(r.id);
  state.pending.delete(r.id);
  state.replies.push(r);
  if (r.ok) {
    if (command && command.type === 'set') message(`set ${command.path} = ${JSON.stringify(command.value)}`, true);
  } else {
    message(r.error, false);
    showSettings(state.settings, true);  // the controls show what is in force, not the refused value
  }
}

function onFrame(buffer) {
  const f = new Float64Array(buffer);
  const n = f[0], width = f[1];
  let k = 2;
  state.plots.add(f.subarray(k, k + n * width), n, width);
  if (n > 0) showWorst(f.subarray(k + (n - 1) * width, k + n * width));
  if (state.phaseColumn >= 0 && n > 0) {
    const phase = state.phases[f[k + (n - 1) * width + state.phaseColumn]] ?? '?';
    $('phase').textContent = `phase ${phase}`;
    $('phase').className = `phase ${phase}`;
  }
  k += n * width;
  const bodies = f[k++];
  const poses = f.subarray(k, k + 7 * bodies);
  k += 7 * bodies;
  const grasps = f[k++];
  state.scene.update(poses, f.subarray(k, k + 18 * grasps));
  state.frameBodies = bodies;
  state.frames++;
  state.plotsDirty = true;
}

function connect() {
  const ws = new WebSocket(withToken(`${location.protocol === 'https:' ? 'wss' : 'ws'}://${location.host}/ws`));
  ws.binaryType = 'arraybuffer';
  state.ws = ws;
  let opened = false;
  ws.onopen = () => { opened = true; $('conn').textContent = 'connected'; $('conn').className = 'conn'; };
  ws.onclose = (e) => {
    // A handshake refused (wrong or missing token, another origin) closes before it opens: browsers do not
    // tell why, so say what to check.
    $('conn').textContent = e.code === 1001 ? 'the run has ended'
      : opened ? `disconnected (${e.code})`
        : 'not connected: open the address coopmanip run printed, with its ?token=';
    $('conn').className = 'conn closed';
    setTimeout(connect, 2000);  // a new run on the same port picks the page up again
  };
  ws.onmessage = (e) => {
    if (typeof e.data !== 'string') { if (state.plots) onFrame(e.data); return; }
    const m = JSON.parse(e.data);
    if (m.type === 'hello') onHello(m);
    else if (m.type === 'status') onStatus(m);
    else if (m.type === 'settings') showSettings(m.settings);
    else if (m.type === 'reply') onReply(m);
    else if (m.type === 'reset' && state.plots) state.plots.clear();
  };
}

for (const el of document.querySelectorAll('[data-path]')) {
  el.addEventListener('change', () => {
    const path = el.dataset.path;
    const value = el.type === 'number' ? (el.value === '' ? el.value : Number(el.value)) : el.value;
    send({ type: 'set', path, value });
  });
}
$('pause').addEventListener('click', () => send({ type: state.status && state.status.paused ? 'resume' : 'pause' }));
$('reset').addEventListener('click', () => send({ type: 'reset' }));
$('window').addEventListener('change', () => {
  const w = Number($('window').value);
  if (!(w >= 1 && w <= 120)) { message('plot window: expected 1 to 120 s', false); return; }
  if (state.plots) { state.plots.window = w; state.plotsDirty = true; }
});
$('show-frames').addEventListener('change', (e) => { if (state.scene) state.scene.showFrames = e.target.checked; });
$('show-forces').addEventListener('change', (e) => { if (state.scene) state.scene.showForces = e.target.checked; });
$('show-moments').addEventListener('change', (e) => { if (state.scene) state.scene.showMoments = e.target.checked; });
$('show-cones').addEventListener('change', (e) => { if (state.scene) state.scene.showCones = e.target.checked; });
$('follow-object').addEventListener('change', (e) => { if (state.scene) state.scene.follow = e.target.checked; });

// Draw the 3D view at the display's rate; the plots at most 10 times a second (they follow sim time, not wall
// time), and less often when drawing them is slow, so that they take at most a fifth of the page's time and the
// 3D view keeps its rate on a slow machine.
let nextPlot = 0;
function animate(now) {
  if (state.scene) state.scene.render();
  if (state.plots && state.plotsDirty && now >= nextPlot) {
    const start = performance.now();
    state.plots.redraw();
    state.plotsDirty = false;
    nextPlot = now + Math.max(100, 4 * (performance.now() - start));
  }
  requestAnimationFrame(animate);
}
requestAnimationFrame(animate);
$('csv').href = withToken('api/log.csv');
connect();
