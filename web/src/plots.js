// Live plots over a sliding window of sim time (uPlot). Samples are kept column-wise for the longest window
// (120 s); each redraw hands uPlot the columns' tail, for the plots on screen only (drawing the others costs
// the 3D view its frame rate); a plot scrolled into view is drawn at once.
import uPlot from './vendor/uplot/uPlot.esm.js';

const palette = ['#2b6cb0', '#c05621', '#2f855a', '#6b46c1', '#b83280', '#2c7a7b', '#975a16'];
const KEEP_S = 120;

// As many decimals as the tick spacing needs (0.4000, 0.4001, ... rather than 0.4, 0.4, ...).
function tickLabels(u, ticks) {
  if (ticks.length < 2) return ticks.map((v) => String(v));
  const step = Math.abs(ticks[1] - ticks[0]);
  const decimals = step > 0 ? Math.min(12, Math.max(0, -Math.floor(Math.log10(step) + 1e-9))) : 3;
  return ticks.map((v) => (Math.abs(v) < step / 1e6 ? 0 : v).toFixed(decimals));
}

// The least span a plot's y axis shows, by unit: a signal that holds still (an object y of a few micrometres)
// gets readable ticks around its value instead of one tick at 0 and noise.
const MIN_SPAN = { m: 2e-4, N: 0.02, 'N m': 2e-3, 'N m; slides: N': 2e-3 };
function yRange(unit) {
  const least = MIN_SPAN[unit] ?? 0.02;
  return (u, lo, hi) => {
    if (lo == null || hi == null || !Number.isFinite(lo) || !Number.isFinite(hi)) return [0, 1];
    if (hi - lo < least) { const mid = (lo + hi) / 2; lo = mid - least / 2; hi = mid + least / 2; }
    return uPlot.rangeNum(lo, hi, 0.1, true);
  };
}

// The groups the page folds the plots into, in order.
export const GROUPS = [['object', 'Object'], ['internal', 'Internal forces'], ['arms', 'Arms'], ['grasps', 'Grasps']];

// The plots of a cell, from the hello message's signals (consumers read signals by name, never by position):
// the object's x, y, z against the desired ones, every member's tension, the internal moments, one torque plot
// per arm, and friction use per grasp. Each: [name, title, unit, series, group], a series [column, label, dashed?].
export function layoutFor(hello) {
  const signal = (name, index = -1) => {
    const s = hello.signals.find((g) => g.name === name && g.index === index);
    if (!s) throw new Error(`the run has no signal ${name}${index >= 0 ? ` ${index}` : ''}`);
    return s;
  };
  const arms = hello.arms;
  const position = signal('object.position').columns, desired = signal('object.desired_position').columns;
  const layout = ['x', 'y', 'z'].map((axis, k) =>
    [axis, `Object ${axis}`, 'm', [[position[k], axis], [desired[k], `${axis} desired`, true]], 'object']);
  const members = hello.members.map(([a, b]) => `${arms[a - 1]}–${arms[b - 1]}`);
  const tension = [];
  hello.members.forEach((_, k) => {
    const label = members.length === 1 ? '' : `${members[k]} `;
    tension.push([signal('member.tension_measured', k).columns[0], `${label}measured`]);
    tension.push([signal('member.tension_commanded', k).columns[0], `${label}commanded`, true]);
  });
  layout.push(['tension', members.length === 1 ? 'Internal tension' : 'Internal tensions', 'N', tension, 'internal']);
  // Two grasps: the twist and the bending moments; more: each grasp's moment, x y z (the schema's labels).
  const moments = signal('internal_moments.measured');
  layout.push(['moments', 'Internal moments (measured)', 'N m',
    moments.columns.map((c, k) => [c, moments.labels[k]]), 'internal']);
  arms.forEach((arm, i) => {
    const torque = signal('arm.torque', i);
    // The schema's "N m or N": a hinge's torque, a slide's force.
    layout.push([`torques_${arm}`, `Joint torques, ${arm}`, torque.unit === 'N m or N' ? 'N m; slides: N' : torque.unit,
      torque.columns.map((c, j) => [c, `joint ${j + 1}`]), 'arms']);
  });
  // The friction margin (the optimal internal forces keep every grasp under it) as a dashed line.
  layout.push(['friction', `Friction use, margin ${hello.friction_margin.toFixed(2)}`, '|f_t| / (mu f_n)',
    arms.map((arm, i) => [signal('grasp.friction_use', i).columns[0], arm]), 'grasps']);
  layout.push(['grip', `Grip force (${hello.internal_forces} internal forces)`, 'N',
    arms.map((arm, i) => [signal('grasp.grip_force', i).columns[0], arm]), 'grasps']);
  return layout;
}

export class Plots {
  // hello: the run's hello message (columns, signals, arms, members).
  constructor(container, hello) {
    const columns = hello.columns;
    this.index = Object.fromEntries(columns.map((c, i) => [c, i]));
    this.columns = columns.map(() => []);
    this.window = 10;
    this.plots = {};
    this.onScreen = new Set();
    this.container = container;
    container.replaceChildren();
    const seen = new IntersectionObserver((entries) => {
      for (const e of entries) {
        const name = e.target.dataset.plot;
        if (e.isIntersecting && !this.onScreen.has(name)) {
          this.onScreen.add(name);
          this.draw(name);
        } else if (!e.isIntersecting) {
          this.onScreen.delete(name);
        }
      }
    }, { rootMargin: '100px' });
    const groups = {};
    for (const [key, title] of GROUPS) {
      const group = document.createElement('details');
      group.className = 'group';
      group.dataset.group = key;
      group.open = true;
      const summary = document.createElement('summary');
      summary.textContent = title;
      const cards = document.createElement('div');
      cards.className = 'cards';
      group.append(summary, cards);
      container.appendChild(group);
      groups[key] = cards;
    }
    for (const [name, title, unit, series, group] of layoutFor(hello)) {
      const card = document.createElement('div');
      card.className = 'plot';
      card.dataset.plot = name;
      const h = document.createElement('h3');
      h.textContent = `${title} (${unit})`;
      const save = document.createElement('button');
      save.textContent = 'Save PNG';
      save.type = 'button';
      save.addEventListener('click', () => this.savePng(name, `${title} (${unit})`));
      h.appendChild(save);
      card.appendChild(h);
      groups[group].appendChild(card);
      const opts = {
        width: 440, height: 200,
        scales: { x: { time: false }, y: { range: yRange(unit) } },
        axes: [{ label: 'sim time (s)' },
               { label: unit, size: 70, values: tickLabels }],
        series: [{ label: 't' }, ...series.map(([col, label, dashed], k) => ({
          label, stroke: palette[(name === 'tension' ? k >> 1 : k) % palette.length], width: 1.5,
          dash: dashed ? [6, 4] : undefined,
          value: (u, v) => (v == null ? '–' : v.toFixed(4)) }))],
        legend: { live: true },
        hooks: name === 'friction' ? { draw: [(u) => this.drawMargin(u, hello.friction_margin)] } : {},
      };
      const u = new uPlot(opts, [[], ...series.map(() => [])], card);
      u.columns = series.map(([col]) => this.index[col]);
      this.plots[name] = u;
      seen.observe(card);
    }
    new ResizeObserver(() => this.resize()).observe(container);
  }

  // A dashed horizontal line at the friction margin, across the plot area.
  drawMargin(u, margin) {
    const y = u.valToPos(margin, 'y', true);
    if (!Number.isFinite(y) || y < u.bbox.top || y > u.bbox.top + u.bbox.height) return;
    const ctx = u.ctx;
    ctx.save();
    ctx.strokeStyle = '#c53030';
    ctx.setLineDash([4, 4]);
    ctx.lineWidth = 1;
    ctx.beginPath();
    ctx.moveTo(u.bbox.left, y);
    ctx.lineTo(u.bbox.left + u.bbox.width, y);
    ctx.stroke();
    ctx.restore();
  }

  resize() {
    for (const u of Object.values(this.plots)) {
      const w = Math.max(300, u.root.parentElement.clientWidth - 12);
      if (Math.abs(w - u.width) > 2) u.setSize({ width: w, height: 200 });
    }
  }

  clear() { this.columns = this.columns.map(() => []); this.redraw(); }

  // rows: Float64Array of n rows of the hello message's columns.
  add(rows, n, width) {
    for (let r = 0; r < n; ++r)
      for (let c = 0; c < width; ++c) this.columns[c].push(rows[r * width + c]);
    const t = this.columns[0];
    if (t.length && t[0] < t[t.length - 1] - KEEP_S - 10) {  // trim in batches, not every frame
      let k = 0;
      while (t[k] < t[t.length - 1] - KEEP_S) ++k;
      this.columns = this.columns.map((col) => col.slice(k));
    }
  }

  // The plotted window ends at the latest sample (sim time). Plots off screen wait until they are on it.
  redraw() {
    for (const name of this.onScreen) this.draw(name);
  }

  draw(name) {
    const u = this.plots[name];
    const t = this.columns[0];
    const end = t.length ? t[t.length - 1] : 0;
    let lo = 0, hi = t.length;
    while (lo < hi) { const mid = (lo + hi) >> 1; if (t[mid] < end - this.window) lo = mid + 1; else hi = mid; }
    u.batch(() => {  // one redraw for both
      u.setData([t.slice(lo), ...u.columns.map((c) => this.columns[c].slice(lo))], false);
      u.setScale('x', { min: Math.max(0, end - this.window), max: Math.max(end, this.window) });
    });
  }

  // The plot's canvas with its title and legend, as a PNG download.
  savePng(name, title) {
    const u = this.plots[name];
    const src = u.ctx.canvas;
    const legend = u.series.slice(1).map((s, i) =>
      [s.label, typeof s.stroke === 'function' ? s.stroke(u, i + 1) : s.stroke]);
    const out = document.createElement('canvas');
    out.width = src.width;
    out.height = src.height + 70;
    const ctx = out.getContext('2d');
    ctx.fillStyle = 'white';
    ctx.fillRect(0, 0, out.width, out.height);
    ctx.fillStyle = '#222';
    ctx.font = 'bold 22px sans-serif';
    ctx.fillText(title, 10, 26);
    ctx.drawImage(src, 0, 36);
    ctx.font = '16px sans-serif';
    let x = 10;
    for (const [label, color] of legend) {
      ctx.fillStyle = color;
      ctx.fillRect(x, src.height + 48, 18, 4);
      ctx.fillStyle = '#222';
      ctx.fillText(label, x + 24, src.height + 56);
      x += 34 + ctx.measureText(label).width;
    }
    const a = document.createElement('a');
    a.download = `${name}.png`;
    a.href = out.toDataURL('image/png');
    a.click();
    return a.href;
  }
}
