// The viewer of a recording embedded in this page by `ballast view` (io/src/view): it decodes
// the frames on demand, draws one on the canvas, plays, scrubs, zooms and pans, names the
// particle under the pointer and has plot.js plot the series with a cursor at the time shown.
// Tests drive it through `window.viewer`. Plain JavaScript, no library.
'use strict';
(function () {
  const $ = (id) => document.getElementById(id);
  const failure = (message) => {
    const f = $('failure');
    f.textContent = message;
    f.hidden = false;
  };

  // ---- the embedded data --------------------------------------------------------------
  const framesText = $('frames').textContent;
  const docText = $('record').textContent;
  const frames = JSON.parse(framesText);
  const doc = JSON.parse(docText);
  if (!Array.isArray(frames) || frames.length === 0) {
    failure('the page holds no frame');
    return;
  }
  const shapes = doc.shapes.map((s) => ({
    id: s.id,
    r: s.r,
    v: Float32Array.from(s.v),
    fraction: s.fraction,
    vertices: s.vertices,
  }));

  // base64 to bytes, in a fresh buffer (so typed arrays over it are aligned)
  function bytes(text) {
    const s = atob(text);
    const u = new Uint8Array(s.length);
    for (let i = 0; i < s.length; i++) u[i] = s.charCodeAt(i);
    return u.buffer;
  }

  const keyCache = new Map();
  function keysOf(k) {
    const own = typeof frames[k].k === 'number' ? frames[k].k : k;
    let keys = keyCache.get(own);
    if (!keys) {
      keys = new Uint32Array(bytes(frames[own].k));
      keyCache.set(own, keys);
    }
    return keys;
  }

  // frame k decoded: the last few kept
  const cache = new Map();
  const CACHE_SIZE = 48;
  function frame(k) {
    let f = cache.get(k);
    if (f) return f;
    const raw = frames[k];
    const n = raw.n;
    const d = new Float32Array(bytes(raw.d));
    f = {
      t: raw.t,
      step: raw.s,
      stage: raw.g,
      n,
      keys: keysOf(k),
      pose: d.subarray(0, 3 * n),
      speed: d.subarray(3 * n, 4 * n),
      force: d.subarray(4 * n, 5 * n),
      bodies: d.subarray(5 * n),
    };
    cache.set(k, f);
    if (cache.size > CACHE_SIZE) cache.delete(cache.keys().next().value);
    return f;
  }

  // ---- numbers in words ----------------------------------------------------------------
  function num(x) {
    if (x === null || !isFinite(x)) return String(x);
    const a = Math.abs(x);
    if (a !== 0 && (a < 1e-3 || a >= 1e5)) return x.toExponential(2);
    return x.toPrecision(4).replace(/\.?0+$/, '');
  }
  const mb = (n) => (n / 1e6).toFixed(n < 1e7 ? 2 : 0) + ' MB';

  // ---- colours -------------------------------------------------------------------------
  const rgb = (c) => 'rgb(' + c[0] + ',' + c[1] + ',' + c[2] + ')';
  const RAMP_STEPS = 256;
  const rampColours = [];
  for (let q = 0; q < RAMP_STEPS; q++) {
    const x = (q / (RAMP_STEPS - 1)) * (doc.ramp.length - 1);
    const i = Math.min(Math.floor(x), doc.ramp.length - 2);
    const t = x - i;
    const a = doc.ramp[i];
    const b = doc.ramp[i + 1];
    rampColours.push(rgb([0, 1, 2].map((c) => Math.round(a[c] + t * (b[c] - a[c])))));
  }
  const ramp = (x) => {
    const u = isFinite(x) ? Math.min(Math.max(x, 0), 1) : 0;
    return rampColours[Math.round(u * (RAMP_STEPS - 1))];
  };
  const palette = doc.palette.map(rgb);
  const forceScale = Math.max(doc.scales[0], 1e-300);
  const speedScale = Math.max(doc.scales[1], 1e-300);
  // the presets of `ballast play` (force, speed, fraction) and the vertex count over 3..10
  const colourings = {
    force: { title: 'force factor', ends: ['0', num(doc.scales[0]) + ' N'],
      of: (f, i) => ramp(f.force[i] / forceScale) },
    speed: { title: 'speed', ends: ['0', num(doc.scales[1]) + ' m/s'],
      of: (f, i) => ramp(f.speed[i] / speedScale) },
    fraction: { title: 'fraction',
      of: (f, i) => palette[shapes[f.keys[i]].fraction % palette.length] },
    vertices: { title: 'vertex count (disks 0)', ends: ['3', '10'],
      of: (f, i) => ramp((shapes[f.keys[i]].vertices - 3) / 7) },
  };
  let colouring = colourings.force;

  function legend() {
    const el = $('legend');
    el.textContent = '';
    const title = document.createElement('div');
    title.textContent = colouring.title;
    el.appendChild(title);
    if (colouring.ends) {
      const bar = document.createElement('div');
      bar.className = 'bar';
      bar.style.background = 'linear-gradient(to right,' + doc.ramp.map(rgb).join(',') + ')';
      const ends = document.createElement('div');
      ends.className = 'ends';
      for (const e of colouring.ends) {
        const s = document.createElement('span');
        s.textContent = e;
        ends.appendChild(s);
      }
      el.append(bar, ends);
    } else {
      const present = [...new Set(shapes.map((s) => s.fraction))].sort((a, b) => a - b);
      const row = document.createElement('div');
      for (const fr of present) {
        const sw = document.createElement('span');
        sw.className = 'swatch';
        sw.style.background = palette[fr % palette.length];
        row.append(sw, String(fr));
      }
      el.appendChild(row);
    }
  }

  // ---- the view: world (m) to canvas pixels --------------------------------------------
  const scene = $('scene');
  const ctx = scene.getContext('2d');
  let W = 1;
  let H = 1;
  let dpr = 1;
  const view = { s: 1, ox: 0, oy: 0 };
  function resize() {
    dpr = window.devicePixelRatio || 1;
    const r = scene.getBoundingClientRect();
    W = Math.max(r.width, 1);
    H = Math.max(r.height, 1);
    scene.width = Math.round(W * dpr);
    scene.height = Math.round(H * dpr);
  }
  function fit() {
    const [x0, y0, x1, y1] = doc.window;
    view.s = Math.min(W / (x1 - x0), H / (y1 - y0));
    view.ox = W / 2 - (view.s * (x0 + x1)) / 2;
    view.oy = H / 2 + (view.s * (y0 + y1)) / 2;
  }
  const toCanvas = (x, y) => [view.ox + view.s * x, view.oy - view.s * y];
  const toWorld = (px, py) => [(px - view.ox) / view.s, (view.oy - py) / view.s];

  // ---- drawing a frame -----------------------------------------------------------------
  let cur = 0;
  let hovered = -1;
  function tracePolygon(v, x, y, c, s) {
    for (let j = 0; j < v.length; j += 2) {
      const px = view.ox + view.s * (x + c * v[j] - s * v[j + 1]);
      const py = view.oy - view.s * (y + s * v[j] + c * v[j + 1]);
      if (j === 0) ctx.moveTo(px, py);
      else ctx.lineTo(px, py);
    }
    ctx.closePath();
  }
  function traceParticle(f, i) {
    const sh = shapes[f.keys[i]];
    const x = f.pose[3 * i];
    const y = f.pose[3 * i + 1];
    const phi = f.pose[3 * i + 2];
    ctx.beginPath();
    if (sh.v.length < 6) {
      const [px, py] = toCanvas(x, y);
      ctx.arc(px, py, sh.r * view.s, 0, 2 * Math.PI);
    } else {
      tracePolygon(sh.v, x, y, Math.cos(phi), Math.sin(phi));
    }
  }
  function draw() {
    const f = frame(cur);
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    ctx.fillStyle = '#fff';
    ctx.fillRect(0, 0, W, H);
    ctx.lineJoin = 'round';
    // the main-system bodies where their poses put them
    for (let b = 0; b < doc.outlines.length && 3 * b + 2 < f.bodies.length; b++) {
      const o = doc.outlines[b];
      if (o.length < 6) continue;
      const phi = f.bodies[3 * b + 2];
      ctx.beginPath();
      tracePolygon(o, f.bodies[3 * b], f.bodies[3 * b + 1], Math.cos(phi), Math.sin(phi));
      ctx.fillStyle = '#8c8c8c';
      ctx.fill();
      ctx.strokeStyle = '#3c3c3c';
      ctx.lineWidth = 1;
      ctx.stroke();
    }
    ctx.strokeStyle = '#282828';
    ctx.lineWidth = 0.7;
    for (let i = 0; i < f.n; i++) {
      traceParticle(f, i);
      ctx.fillStyle = colouring.of(f, i);
      ctx.fill();
      if (shapes[f.keys[i]].r * view.s > 2) ctx.stroke();
      const sh = shapes[f.keys[i]];
      if (sh.v.length < 6 && sh.r * view.s > 4) {
        // a disk's radius at its angle shows it turn
        const [px, py] = toCanvas(f.pose[3 * i], f.pose[3 * i + 1]);
        const phi = f.pose[3 * i + 2];
        ctx.beginPath();
        ctx.moveTo(px, py);
        ctx.lineTo(px + sh.r * view.s * Math.cos(phi), py - sh.r * view.s * Math.sin(phi));
        ctx.stroke();
      }
    }
    if (hovered >= 0 && hovered < f.n) {
      traceParticle(f, hovered);
      ctx.strokeStyle = '#000';
      ctx.lineWidth = 2.5;
      ctx.stroke();
    }
    $('caption').textContent = ['t = ' + f.t.toFixed(4) + ' s', 'step ' + f.step,
      f.stage || '-', f.n + ' particles'].join(' · ');
    $('time').textContent = 'frame ' + (cur + 1) + ' of ' + frames.length + ' · t = ' +
      f.t.toFixed(4) + ' s';
    $('scrub').value = String(cur);
    plot.draw(f.t);
  }
  let pending = false;
  function redraw() {
    if (pending) return;
    pending = true;
    requestAnimationFrame(() => {
      pending = false;
      draw();
    });
  }

  // ---- the particle under the pointer ----------------------------------------------------
  function inside(v, u, w) {
    let yes = false;
    for (let a = 0, b = v.length - 2; a < v.length; b = a, a += 2) {
      const [xa, ya, xb, yb] = [v[a], v[a + 1], v[b], v[b + 1]];
      if ((ya > w) !== (yb > w) && u < ((xb - xa) * (w - ya)) / (yb - ya) + xa) yes = !yes;
    }
    return yes;
  }
  // the index of the particle at canvas pixel (px, py) in the frame shown, or -1
  function hit(px, py) {
    const f = frame(cur);
    const [wx, wy] = toWorld(px, py);
    for (let i = f.n - 1; i >= 0; i--) {
      const sh = shapes[f.keys[i]];
      const dx = wx - f.pose[3 * i];
      const dy = wy - f.pose[3 * i + 1];
      if (dx * dx + dy * dy > sh.r * sh.r) continue;
      if (sh.v.length < 6) return i;
      const c = Math.cos(f.pose[3 * i + 2]);
      const s = Math.sin(f.pose[3 * i + 2]);
      if (inside(sh.v, c * dx + s * dy, -s * dx + c * dy)) return i;
    }
    return -1;
  }
  function describe(i) {
    const f = frame(cur);
    const sh = shapes[f.keys[i]];
    return {
      index: i,
      id: sh.id,
      x: f.pose[3 * i],
      y: f.pose[3 * i + 1],
      phi: f.pose[3 * i + 2],
      speed: f.speed[i],
      force: f.force[i],
      fraction: sh.fraction,
      vertices: sh.vertices,
    };
  }
  const tip = $('hover');
  let pointer = null;
  function hover() {
    const before = hovered;
    hovered = pointer && !drag ? hit(pointer[0], pointer[1]) : -1;
    if (hovered < 0) {
      tip.hidden = true;
    } else {
      const p = describe(hovered);
      tip.textContent = ['id ' + p.id, 'speed ' + num(p.speed) + ' m/s',
        'force ' + num(p.force) + ' N', 'fraction ' + p.fraction,
        p.vertices ? p.vertices + ' vertices' : 'disk'].join(' · ');
      tip.hidden = false;
      const x = Math.min(pointer[0] + 14, W - tip.offsetWidth - 4);
      const y = pointer[1] + 18 + tip.offsetHeight > H ? pointer[1] - tip.offsetHeight - 10 : pointer[1] + 18;
      tip.style.left = Math.max(x, 2) + 'px';
      tip.style.top = Math.max(y, 2) + 'px';
    }
    if (before !== hovered) redraw();
  }

  // ---- zoom (wheel) and pan (drag) -----------------------------------------------------
  const local = (e) => {
    const r = scene.getBoundingClientRect();
    return [e.clientX - r.left, e.clientY - r.top];
  };
  let drag = null;
  scene.addEventListener('wheel', (e) => {
    e.preventDefault();
    const [px, py] = local(e);
    const k = Math.exp(-Math.max(-300, Math.min(300, e.deltaY)) * 0.002);
    view.ox = px - (px - view.ox) * k;
    view.oy = py - (py - view.oy) * k;
    view.s *= k;
    redraw();
    hover();
  }, { passive: false });
  scene.addEventListener('pointerdown', (e) => {
    drag = { x: e.clientX, y: e.clientY };
    scene.setPointerCapture(e.pointerId);
    scene.classList.add('dragging');
    hover();
  });
  scene.addEventListener('pointermove', (e) => {
    pointer = local(e);
    if (drag) {
      view.ox += e.clientX - drag.x;
      view.oy += e.clientY - drag.y;
      drag = { x: e.clientX, y: e.clientY };
      redraw();
    }
    hover();
  });
  const endDrag = () => {
    drag = null;
    scene.classList.remove('dragging');
    hover();
  };
  scene.addEventListener('pointerup', endDrag);
  scene.addEventListener('pointercancel', endDrag);
  scene.addEventListener('pointerleave', () => {
    if (!drag) {
      pointer = null;
      hover();
    }
  });

  // ---- the series under the animation (plot.js) ----------------------------------------
  const plot = ballastPlot({
    doc,
    frames,
    num,
    dpr: () => dpr,
    seek: (k) => seek(k),
    redraw: () => redraw(),
  });

  // ---- playback and the controls -------------------------------------------------------
  const last = frames.length - 1;
  let playing = false;
  let clock = 0;
  let owed = 0;
  const increment = () => Math.max(1, Math.floor(Number($('increment').value) || 1));
  function seek(k) {
    cur = Math.max(0, Math.min(last, Math.round(Number(k)) || 0));
    draw();
    hover();
  }
  function tick(now) {
    if (!playing) return;
    owed += (now - clock) / 1000;
    clock = now;
    const dt = 1 / Number($('speed').value);
    if (owed >= dt) {
      const steps = Math.min(Math.floor(owed / dt), 4);
      owed = Math.min(owed - steps * dt, dt);
      const next = cur + steps * increment();
      seek(next > last ? (cur === last ? 0 : last) : next);
    }
    requestAnimationFrame(tick);
  }
  function play() {
    if (playing) return;
    if (cur === last) seek(0);
    playing = true;
    $('play').textContent = 'Pause';
    clock = performance.now();
    owed = 0;
    requestAnimationFrame(tick);
  }
  function pause() {
    playing = false;
    $('play').textContent = 'Play';
  }
  $('play').addEventListener('click', () => (playing ? pause() : play()));
  $('scrub').max = String(last);
  $('scrub').addEventListener('input', (e) => seek(e.target.value));
  $('colour').addEventListener('change', (e) => setColour(e.target.value));
  $('fit').addEventListener('click', () => {
    fit();
    draw();
  });
  function setColour(name) {
    if (!colourings[name]) throw new Error('no colouring ' + name);
    colouring = colourings[name];
    $('colour').value = name;
    legend();
    draw();
  }
  document.addEventListener('keydown', (e) => {
    if (e.target instanceof HTMLSelectElement || e.target instanceof HTMLInputElement) return;
    if (e.key === ' ') playing ? pause() : play();
    else if (e.key === 'ArrowRight') seek(cur + increment());
    else if (e.key === 'ArrowLeft') seek(cur - increment());
    else if (e.key === 'Home') seek(0);
    else if (e.key === 'End') seek(last);
    else if (e.key === 'f') {
      fit();
      draw();
    } else return;
    e.preventDefault();
  });
  window.addEventListener('resize', () => {
    resize();
    fit();
    draw();
  });

  // ---- the page's words ----------------------------------------------------------------
  const n = doc.note;
  document.title = doc.model + ' — ballast view';
  $('title').textContent = doc.model;
  $('subtitle').textContent = doc.record + '   bodies: ' + (doc.bodies.join(', ') || 'none');
  $('note').textContent = n.frames + ' of the recording\'s ' + n.frames_in_record +
    ' frames embedded (every ' + (n.increment === 1 ? '' : n.increment + '-th ') + 'frame from t = ' +
    num(n.span_s[0]) + ' to ' + num(n.span_s[1]) + ' s); their data ' + mb(n.frame_bytes) +
    ', the page about ' + mb(framesText.length + docText.length) + '. ' +
    (n.series_file ? 'Series: ' + n.series_file[0] + ' (' + n.series_file[1] +
      ' rows, at most 2000 points a column plotted). ' : '') +
    'Drag to pan, wheel to zoom, f to fit, space to play, arrows to step.';

  resize();
  fit();
  legend();
  draw();

  // ---- for tests and the console ---------------------------------------------------------
  const client = (px, py) => {
    const r = scene.getBoundingClientRect();
    return { x: r.left + px, y: r.top + py };
  };
  window.viewer = {
    get frameCount() { return frames.length; },
    get frame() { return cur; },
    get playing() { return playing; },
    seek,
    play,
    pause,
    fit: () => { fit(); draw(); },
    setColour,
    time: (k) => frames[k].t,
    particles: () => frame(cur).n,
    particle: (i) => describe(i),
    worldToScreen: (x, y) => client(...toCanvas(x, y)),
    screenOf: (i) => client(...toCanvas(frame(cur).pose[3 * i], frame(cur).pose[3 * i + 1])),
    particleAt: (x, y) => {
      const r = scene.getBoundingClientRect();
      const i = hit(x - r.left, y - r.top);
      return i < 0 ? null : describe(i);
    },
    particleBox: () => {
      const f = frame(cur);
      let [x0, y0, x1, y1] = [Infinity, Infinity, -Infinity, -Infinity];
      for (let i = 0; i < f.n; i++) {
        const r = shapes[f.keys[i]].r * view.s;
        const [px, py] = toCanvas(f.pose[3 * i], f.pose[3 * i + 1]);
        [x0, y0, x1, y1] = [Math.min(x0, px - r), Math.min(y0, py - r), Math.max(x1, px + r), Math.max(y1, py + r)];
      }
      [x0, y0, x1, y1] = [Math.max(x0, 0), Math.max(y0, 0), Math.min(x1, W), Math.min(y1, H)];
      const a = client(x0, y0);
      return { x: a.x, y: a.y, width: Math.max(x1 - x0, 0), height: Math.max(y1 - y0, 0) };
    },
    view: () => ({ scale: view.s, ox: view.ox, oy: view.oy }),
  };
})();
