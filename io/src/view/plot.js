// The plots under the animation of `ballast view` (io/src/view): strips of series over the
// embedded frames' times, each chosen from a list, with a cursor at the time shown; a click or
// drag on them asks for the frame nearest that time. Loaded before viewer.js, which calls
// ballastPlot once.
'use strict';
// o: {doc, frames, num (a number in words), dpr () (device pixels per CSS pixel),
//     seek (k) (show frame k), redraw () (draw again)}; returns {draw (t)}
function ballastPlot(o) {
  const { doc, frames, num, seek, redraw } = o;
  const $ = (id) => document.getElementById(id);
  const canvas = $('plot');
  const g = canvas.getContext('2d');
  const span = doc.note.span_s;
  const t0 = span[0];
  const t1 = span[1] > span[0] ? span[1] : span[0] + 1;
  const firstFile = doc.series.findIndex((c) => c.from_file);
  const strips = Math.min(3, doc.series.length);
  const chosen = [0, 1, firstFile >= 0 ? firstFile : 2].slice(0, strips);
  const choice = $('plot-choice');
  chosen.forEach((c, k) => {
    const label = document.createElement('label');
    const sel = document.createElement('select');
    sel.id = 'plot-' + k;
    doc.series.forEach((curve, j) => {
      const opt = document.createElement('option');
      opt.value = String(j);
      opt.textContent = curve.name + (curve.from_file ? '  [' + doc.note.series_file[0] + ']' : '');
      sel.appendChild(opt);
    });
    sel.value = String(c);
    sel.addEventListener('change', () => {
      chosen[k] = Number(sel.value);
      redraw();
    });
    label.append('plot ' + (k + 1) + ' ', sel);
    choice.appendChild(label);
  });
  const L = 70;
  const R = 14;
  const X = (t, w) => L + ((t - t0) / (t1 - t0)) * (w - L - R);
  function at(c, t) {
    // the value of curve c at time t, linear between its points
    let lo = 0;
    let hi = c.t.length - 1;
    if (hi < 0 || t < c.t[0] || t > c.t[hi]) return null;
    while (hi - lo > 1) {
      const m = (lo + hi) >> 1;
      if (c.t[m] <= t) lo = m;
      else hi = m;
    }
    const [a, b] = [c.y[lo], c.y[hi]];
    if (a === null || b === null) return null;
    return c.t[hi] > c.t[lo] ? a + ((b - a) * (t - c.t[lo])) / (c.t[hi] - c.t[lo]) : a;
  }
  function draw(t) {
    const dpr = o.dpr();
    const r = canvas.getBoundingClientRect();
    const w = Math.max(r.width, 1);
    const h = Math.max(r.height, 1);
    if (canvas.width !== Math.round(w * dpr)) canvas.width = Math.round(w * dpr);
    if (canvas.height !== Math.round(h * dpr)) canvas.height = Math.round(h * dpr);
    g.setTransform(dpr, 0, 0, dpr, 0, 0);
    g.fillStyle = '#fff';
    g.fillRect(0, 0, w, h);
    g.font = '11px system-ui, sans-serif';
    const sh = h / Math.max(strips, 1);
    chosen.forEach((j, k) => {
      const c = doc.series[j];
      const top = k * sh + 16;
      const bottom = (k + 1) * sh - (k === strips - 1 ? 18 : 6);
      let lo = Infinity;
      let hi = -Infinity;
      c.t.forEach((x, m) => {
        if (x >= t0 && x <= t1 && c.y[m] !== null && isFinite(c.y[m])) {
          lo = Math.min(lo, c.y[m]);
          hi = Math.max(hi, c.y[m]);
        }
      });
      if (!(hi >= lo)) [lo, hi] = [0, 1];
      if (hi === lo) [lo, hi] = [lo - 0.5 * (Math.abs(lo) || 1), hi + 0.5 * (Math.abs(hi) || 1)];
      const Y = (y) => bottom - ((y - lo) / (hi - lo)) * (bottom - top);
      g.strokeStyle = '#d5d9e0';
      g.lineWidth = 1;
      g.strokeRect(L, top, w - L - R, bottom - top);
      g.fillStyle = '#1d2330';
      g.textAlign = 'left';
      g.fillText(c.name, L + 4, top - 4);
      g.fillStyle = '#5b6475';
      g.textAlign = 'right';
      g.fillText(num(hi), L - 4, top + 9);
      g.fillText(num(lo), L - 4, bottom);
      g.strokeStyle = '#2c5d9e';
      g.lineWidth = 1.3;
      g.beginPath();
      let pen = false;
      c.t.forEach((x, m) => {
        const y = c.y[m];
        if (x < t0 || x > t1 || y === null || !isFinite(y)) {
          pen = false;
          return;
        }
        if (pen) g.lineTo(X(x, w), Y(y));
        else g.moveTo(X(x, w), Y(y));
        pen = true;
      });
      g.stroke();
      const v = at(c, t);
      if (v !== null && isFinite(v)) {
        g.fillStyle = '#b8322a';
        g.beginPath();
        g.arc(X(t, w), Y(v), 3, 0, 2 * Math.PI);
        g.fill();
        g.textAlign = 'left';
        g.fillText(num(v), Math.min(X(t, w) + 6, w - 60), Math.max(Y(v) - 5, top + 10));
      }
    });
    // the cursor at the time shown, and the time axis
    g.strokeStyle = '#b8322a';
    g.lineWidth = 1.5;
    g.beginPath();
    g.moveTo(X(t, w), 4);
    g.lineTo(X(t, w), h - 16);
    g.stroke();
    g.fillStyle = '#5b6475';
    g.textAlign = 'left';
    g.fillText(num(t0) + ' s', L, h - 4);
    g.textAlign = 'right';
    g.fillText(num(t1) + ' s', w - R, h - 4);
  }
  // a click or drag on the plots shows the frame nearest that time
  let held = false;
  const pick = (e) => {
    const r = canvas.getBoundingClientRect();
    const t = t0 + ((e.clientX - r.left - L) / (r.width - L - R)) * (t1 - t0);
    let best = 0;
    frames.forEach((f, k) => {
      if (Math.abs(f.t - t) < Math.abs(frames[best].t - t)) best = k;
    });
    seek(best);
  };
  canvas.addEventListener('pointerdown', (e) => {
    held = true;
    canvas.setPointerCapture(e.pointerId);
    pick(e);
  });
  canvas.addEventListener('pointermove', (e) => held && pick(e));
  canvas.addEventListener('pointerup', () => (held = false));
  return { draw };
}
