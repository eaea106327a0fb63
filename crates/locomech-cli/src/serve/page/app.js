// locomech explorer: plain JavaScript and canvas, no dependencies. Every number shown comes
// from the server's JSON API (docs/api.md); the page only draws.
"use strict";

const $ = (id) => document.getElementById(id);
const TAU = 2 * Math.PI;
const FONT = '12px system-ui, -apple-system, "Segoe UI", Roboto, "DejaVu Sans", sans-serif';

// --- the API ---------------------------------------------------------------------------------

async function api(path, body, signal) {
  const res = await fetch(path, {
    method: body === undefined ? "GET" : "POST",
    headers: body === undefined ? {} : { "Content-Type": "application/json" },
    body: body === undefined ? undefined : JSON.stringify(body),
    signal,
  });
  const data = await res.json().catch(() => ({ error: `HTTP ${res.status}` }));
  return { ok: res.ok, status: res.status, data };
}

function setStatus(text) {
  $("status").textContent = text;
}

// a number as the page shows it (the browser test reads the same format)
function fmt(v) {
  if (v === null || v === undefined || !Number.isFinite(v)) return "—";
  if (v === 0) return "0";
  const a = Math.abs(v);
  if (a < 1e-12) return "≈ 0";
  return a >= 1e-3 && a < 1e5 ? v.toPrecision(6) : v.toExponential(4);
}

function showNumber(id, v) {
  const el = $(id);
  el.textContent = fmt(v);
  el.dataset.value = v === null || v === undefined ? "" : String(v);
}

// --- drawing helpers ---------------------------------------------------------------------------

// diverging colour map (blue – white – red) on t ∈ [−1, 1]
function diverging(t) {
  const c = Math.max(-1, Math.min(1, t));
  const lerp = (a, b, s) => Math.round(a + (b - a) * s);
  if (c < 0) {
    const s = -c;
    return [lerp(247, 33, s), lerp(247, 102, s), lerp(247, 172, s)];
  }
  return [lerp(247, 178, c), lerp(247, 24, c), lerp(247, 43, c)];
}

function niceTicks(lo, hi, count) {
  const span = hi - lo;
  if (!(span > 0)) return [lo];
  const raw = span / count;
  const mag = Math.pow(10, Math.floor(Math.log10(raw)));
  const step = [1, 2, 2.5, 5, 10].map((m) => m * mag).find((s) => s >= raw) || raw;
  const out = [];
  for (let v = Math.ceil(lo / step) * step; v <= hi + step * 1e-9; v += step) out.push(Math.abs(v) < step * 1e-9 ? 0 : v);
  return out;
}

function tickLabel(v) {
  return Math.abs(v) >= 1e4 || (Math.abs(v) < 1e-3 && v !== 0) ? v.toExponential(1) : String(+v.toPrecision(4));
}

// a plot frame: data → pixel transforms, axes with ticks and labels
function frame(ctx, box, xr, yr, labels, opts = {}) {
  const { x0, y0, w, h } = box;
  const X = (x) => x0 + ((x - xr[0]) / (xr[1] - xr[0])) * w;
  const Y = (y) => y0 + h - ((y - yr[0]) / (yr[1] - yr[0])) * h;
  ctx.save();
  ctx.font = FONT;
  ctx.fillStyle = "#1d232b";
  ctx.strokeStyle = "#1d232b";
  ctx.lineWidth = 1;
  ctx.strokeRect(x0, y0, w, h);
  const xt = opts.xticks || niceTicks(xr[0], xr[1], 5);
  const yt = opts.yticks || niceTicks(yr[0], yr[1], 5);
  ctx.textAlign = "center";
  ctx.textBaseline = "top";
  for (const t of xt) {
    const px = X(t.v ?? t);
    ctx.beginPath(); ctx.moveTo(px, y0 + h); ctx.lineTo(px, y0 + h + 4); ctx.stroke();
    ctx.fillText(t.label ?? tickLabel(t), px, y0 + h + 6);
  }
  ctx.textAlign = "right";
  ctx.textBaseline = "middle";
  for (const t of yt) {
    const py = Y(t.v ?? t);
    ctx.beginPath(); ctx.moveTo(x0, py); ctx.lineTo(x0 - 4, py); ctx.stroke();
    ctx.fillText(t.label ?? tickLabel(t), x0 - 6, py);
  }
  ctx.textAlign = "center";
  ctx.textBaseline = "bottom";
  ctx.fillText(labels[0], x0 + w / 2, y0 + h + 36);
  ctx.save();
  ctx.translate(x0 - 44, y0 + h / 2);
  ctx.rotate(-Math.PI / 2);
  ctx.textBaseline = "middle";
  ctx.fillText(labels[1], 0, 0);
  ctx.restore();
  ctx.restore();
  return { X, Y, box };
}

function clear(canvas) {
  const ctx = canvas.getContext("2d");
  ctx.clearRect(0, 0, canvas.width, canvas.height);
  ctx.fillStyle = "#fff";
  ctx.fillRect(0, 0, canvas.width, canvas.height);
  return ctx;
}

function polyline(ctx, pts, X, Y) {
  ctx.beginPath();
  pts.forEach((p, i) => (i ? ctx.lineTo(X(p[0]), Y(p[1])) : ctx.moveTo(X(p[0]), Y(p[1]))));
  ctx.stroke();
}

// sliders: [key, label, min, max, step, value]
function sliders(container, specs, onInput) {
  const values = {};
  for (const [key, label, min, max, step, value] of specs) {
    const id = `${container.id}-${key}`;
    const lab = document.createElement("label");
    lab.htmlFor = id;
    lab.innerHTML = label;
    const input = Object.assign(document.createElement("input"), { type: "range", id, min, max, step, value });
    const out = document.createElement("output");
    out.id = `${id}-value`;
    out.htmlFor = id;
    const digits = step >= 1 ? 0 : 2;
    const show = () => {
      values[key] = Number(input.value);
      out.textContent = Number(input.value).toFixed(digits);
    };
    show();
    input.addEventListener("input", () => {
      show();
      onInput();
    });
    container.append(lab, input, out);
  }
  return {
    values,
    set(key, v) {
      const input = $(`${container.id}-${key}`);
      input.value = String(v);
      values[key] = Number(input.value);
      $(`${input.id}-value`).textContent = Number(input.value).toFixed(Number(input.step) >= 1 ? 0 : 2);
    },
  };
}

// one request of a kind in flight: a newer one aborts the older
function latest() {
  let controller = null;
  return () => {
    if (controller) controller.abort();
    controller = new AbortController();
    return controller.signal;
  };
}

// --- the snake view ----------------------------------------------------------------------------

const snake = {
  map: null, // the curvature answer
  trajectory: null,
  anim: 0,
  drawing: null,
  plot: null,
};

const gaitSliders = sliders(
  $("gait-sliders"),
  [
    ["B1", "B<sub>1</sub>", 0, 1.5, 0.01, 1],
    ["B2", "B<sub>2</sub>", 0, 1.5, 0.01, 1],
    ["phase", "φ", -3.14, 3.14, 0.01, -1.57],
    ["c1", "c<sub>1</sub>", -1, 1, 0.01, 0],
    ["c2", "c<sub>2</sub>", -1, 1, 0.01, 0],
  ],
  () => scheduleGait(),
);

function gaitRequest() {
  const v = gaitSliders.values;
  return { amplitude: [v.B1, v.B2], phase: v.phase, center: [v.c1, v.c2], frame: $("frame").value || undefined };
}

function gaitCurve(n = 200) {
  const v = gaitSliders.values;
  const pts = [];
  for (let k = 0; k <= n; k++) {
    const s = (TAU * k) / n;
    pts.push([v.c1 + v.B1 * Math.cos(s), v.c2 + v.B2 * Math.cos(s - v.phase)]);
  }
  return pts;
}

const mapSignal = latest();
async function loadMap() {
  // only the component shown (a 201² map is 0.6 MB of numbers per component)
  const body = { grid: Number($("grid").value), frame: $("frame").value || undefined, components: [$("component").value] };
  setStatus("computing the curvature map…");
  const started = performance.now();
  try {
    const r = await api("/api/snake/curvature", body, mapSignal());
    if (!r.ok) {
      setStatus(r.data.error);
      return;
    }
    snake.map = r.data;
    setStatus(`map ${r.data.grid.n}² in ${Math.round(performance.now() - started)} ms`);
    drawMap();
  } catch (e) {
    if (e.name !== "AbortError") setStatus(String(e));
  }
}

// a heat map of one field of a grid answer on `canvas`, with its axes and colour bar; returns
// the plot frame (data → pixels) with the grid it shows
function heatmap(canvas, m, values, barLabel, log) {
  const ctx = clear(canvas);
  const n = m.grid.n;
  // the colour scale: symmetric, at the 98th percentile of |value| (the fields diverge at
  // singular sets), linear or symmetric-logarithmic about the median magnitude; the image is
  // made once per map, field and scale (a slider only redraws the gait on top)
  const sig = `${barLabel} ${log}`;
  if (!m.rendered || m.rendered.sig !== sig) {
    const mags = values.filter((v) => v !== null).map(Math.abs).sort((a, b) => a - b);
    const limit = mags.length ? mags[Math.min(mags.length - 1, Math.floor(0.98 * mags.length))] || 1 : 1;
    const v0 = Math.max(mags.length ? mags[Math.floor(0.5 * mags.length)] : 1, limit * 1e-6) / 4;
    const toUnit = (v) => (log ? (Math.sign(v) * Math.log1p(Math.abs(v) / v0)) / Math.log1p(limit / v0) : v / limit);
    const img = new ImageData(n, n);
    for (let i2 = 0; i2 < n; i2++) {
      for (let i1 = 0; i1 < n; i1++) {
        const v = values[i2 * n + i1];
        const [r, g, b] = v === null ? [120, 120, 120] : limit > 0 ? diverging(toUnit(v)) : [247, 247, 247];
        const p = 4 * ((n - 1 - i2) * n + i1); // α2 upwards
        img.data[p] = r; img.data[p + 1] = g; img.data[p + 2] = b; img.data[p + 3] = 255;
      }
    }
    const off = document.createElement("canvas");
    off.width = n; off.height = n;
    off.getContext("2d").putImageData(img, 0, 0);
    m.rendered = { sig, off, limit, v0, toUnit };
  }
  const { off, limit, v0, toUnit } = m.rendered;
  const fromUnit = (t) => (log ? Math.sign(t) * v0 * Math.expm1(Math.abs(t) * Math.log1p(limit / v0)) : t * limit);
  const box = { x0: 62, y0: 12, w: 400, h: 400 };
  ctx.imageSmoothingEnabled = false;
  ctx.drawImage(off, box.x0, box.y0, box.w, box.h);
  const { lo, hi } = m.grid;
  const piTicks = [-1, -0.5, 0, 0.5, 1]
    .map((f) => ({ v: (f * Math.PI) / 2, label: ["−π/2", "−π/4", "0", "π/4", "π/2"][[-1, -0.5, 0, 0.5, 1].indexOf(f)] }))
    .filter((t) => t.v >= lo - 1e-9 && t.v <= hi + 1e-9);
  const isHalfPi = Math.abs(lo + Math.PI / 2) < 1e-9 && Math.abs(hi - Math.PI / 2) < 1e-9;
  const f = frame(ctx, box, [lo, hi], [lo, hi], ["α1 (rad)", "α2 (rad)"], isHalfPi ? { xticks: piTicks, yticks: piTicks } : {});
  f.grid = m.grid;
  // the colour bar
  const bar = { x0: 482, y0: 12, w: 16, h: 400 };
  for (let k = 0; k < bar.h; k++) {
    const [r, g, b] = diverging(1 - (2 * k) / (bar.h - 1));
    ctx.fillStyle = `rgb(${r},${g},${b})`;
    ctx.fillRect(bar.x0, bar.y0 + k, bar.w, 1);
  }
  ctx.strokeStyle = "#1d232b";
  ctx.strokeRect(bar.x0, bar.y0, bar.w, bar.h);
  ctx.font = FONT;
  ctx.fillStyle = "#1d232b";
  ctx.textAlign = "left";
  ctx.textBaseline = "middle";
  const barTicks = log ? [-1, -0.5, 0, 0.5, 1].map((t) => +fromUnit(t).toPrecision(2)) : niceTicks(-limit, limit, 4);
  for (const t of barTicks) {
    const py = bar.y0 + bar.h / 2 - toUnit(t) * (bar.h / 2);
    ctx.fillText(tickLabel(t), bar.x0 + bar.w + 4, py);
  }
  ctx.textAlign = "center";
  ctx.textBaseline = "top";
  ctx.fillText(barLabel, bar.x0 + 8, bar.y0 + bar.h + 22);
  ctx.fillText("(clipped at 98th pct.)", bar.x0 + 8, bar.y0 + bar.h + 36);
  return f;
}

// the gait's curve (with its direction), its marked points and a curve being drawn, on a map
function gaitOverlay(canvas, f, marks, drawing) {
  const ctx = canvas.getContext("2d");
  const { box } = f;
  ctx.save();
  ctx.beginPath();
  ctx.rect(box.x0, box.y0, box.w, box.h);
  ctx.clip();
  ctx.lineWidth = 2.5;
  ctx.strokeStyle = "#111";
  polyline(ctx, gaitCurve(), f.X, f.Y);
  // direction: an arrowhead at s = 0
  const c = gaitCurve(200);
  const [a, b] = [c[0], c[3]];
  const ang = Math.atan2(f.Y(b[1]) - f.Y(a[1]), f.X(b[0]) - f.X(a[0]));
  ctx.fillStyle = "#111";
  ctx.beginPath();
  ctx.moveTo(f.X(a[0]) + 9 * Math.cos(ang), f.Y(a[1]) + 9 * Math.sin(ang));
  ctx.lineTo(f.X(a[0]) + 7 * Math.cos(ang + 2.5), f.Y(a[1]) + 7 * Math.sin(ang + 2.5));
  ctx.lineTo(f.X(a[0]) + 7 * Math.cos(ang - 2.5), f.Y(a[1]) + 7 * Math.sin(ang - 2.5));
  ctx.fill();
  ctx.strokeStyle = "#f2b705";
  ctx.lineWidth = 2;
  for (const p of marks || []) {
    ctx.beginPath();
    ctx.arc(f.X(p[0]), f.Y(p[1]), 6, 0, TAU);
    ctx.stroke();
  }
  if (drawing) {
    ctx.strokeStyle = "#1f5fa8";
    ctx.lineWidth = 2;
    polyline(ctx, drawing, f.X, f.Y);
  }
  ctx.restore();
}

function drawMap() {
  const m = snake.map;
  if (!m) return;
  const key = $("component").value;
  if (!m.values[key]) return; // its map is on the way
  const comp = { neg_dA_x: "x", neg_dA_y: "y", neg_dA_theta: "θ" }[key];
  snake.plot = heatmap($("map"), m, m.values[key], `d(−A)_${comp}`, $("scale").value === "log");
  gaitOverlay($("map"), snake.plot, (snake.crossings || []).map((c) => c.shape), snake.drawing);
}

function fitEllipse(pts) {
  // resample the closed polygon uniformly in arc length, then take the first harmonic
  const closed = pts.concat([pts[0]]);
  const cum = [0];
  for (let k = 1; k < closed.length; k++) cum.push(cum[k - 1] + Math.hypot(closed[k][0] - closed[k - 1][0], closed[k][1] - closed[k - 1][1]));
  const total = cum[cum.length - 1];
  if (!(total > 0)) return null;
  const N = 256;
  const sums = { m1: 0, m2: 0, a1: 0, b1: 0, a2: 0, b2: 0 };
  let j = 0;
  for (let k = 0; k < N; k++) {
    const target = (total * k) / N;
    while (j < cum.length - 2 && cum[j + 1] < target) j++;
    const seg = cum[j + 1] - cum[j] || 1;
    const t = (target - cum[j]) / seg;
    const x = closed[j][0] + t * (closed[j + 1][0] - closed[j][0]);
    const y = closed[j][1] + t * (closed[j + 1][1] - closed[j][1]);
    const s = (TAU * k) / N;
    sums.m1 += x / N; sums.m2 += y / N;
    sums.a1 += (2 * x * Math.cos(s)) / N; sums.b1 += (2 * x * Math.sin(s)) / N;
    sums.a2 += (2 * y * Math.cos(s)) / N; sums.b2 += (2 * y * Math.sin(s)) / N;
  }
  const B1 = Math.hypot(sums.a1, sums.b1);
  const B2 = Math.hypot(sums.a2, sums.b2);
  const s0 = Math.atan2(sums.b1, sums.a1);
  const psi = Math.atan2(sums.b2, sums.a2);
  let phase = psi - s0;
  phase = Math.atan2(Math.sin(phase), Math.cos(phase));
  return { B1, B2, phase, c1: sums.m1, c2: sums.m2 };
}

// drawing a gait with the mouse on a map (`st.plot` its frame, `st.drawing` the curve so far),
// fitted by an ellipse gait (the first Fourier harmonic) that every view then shows
function attachDrawing(canvas, st, redraw) {
  const point = (ev) => {
    const rect = canvas.getBoundingClientRect();
    const px = ((ev.clientX - rect.left) * canvas.width) / rect.width;
    const py = ((ev.clientY - rect.top) * canvas.height) / rect.height;
    const { box, grid } = st.plot;
    const { lo, hi } = grid;
    return [lo + ((px - box.x0) / box.w) * (hi - lo), lo + ((box.y0 + box.h - py) / box.h) * (hi - lo)];
  };
  canvas.addEventListener("pointerdown", (ev) => {
    if (!st.plot) return;
    st.drawing = [point(ev)];
    canvas.setPointerCapture(ev.pointerId);
  });
  canvas.addEventListener("pointermove", (ev) => {
    if (!st.drawing) return;
    st.drawing.push(point(ev));
    redraw();
  });
  canvas.addEventListener("pointerup", () => {
    const pts = st.drawing;
    st.drawing = null;
    if (!pts || pts.length < 8) {
      redraw();
      return;
    }
    const fit = fitEllipse(pts);
    if (fit) {
      for (const k of ["B1", "B2", "phase", "c1", "c2"]) gaitSliders.set(k, fit[k].toFixed(2));
      $("gait-sliders").dataset.drawn = String(Number($("gait-sliders").dataset.drawn || 0) + 1);
    }
    redraw();
    scheduleGait();
  });
}

attachDrawing($("map"), snake, drawMap);

let gaitQueued = false;
function scheduleGait() {
  // from the first change to the numbers on the page (data-latency-ms on the results table)
  if (snake.changedAt === undefined) snake.changedAt = performance.now();
  drawMap();
  schedulePlatform();
  if (gaitQueued) return;
  gaitQueued = true;
  requestAnimationFrame(() => {
    gaitQueued = false;
    updateGait();
  });
}

const gaitSignal = latest();
const trajSignal = latest();
let gaitSerial = 0;
async function updateGait() {
  const serial = ++gaitSerial;
  const req = gaitRequest();
  const started = performance.now();
  const warn = $("gait-warning");
  try {
    const [g, t] = await Promise.all([
      api("/api/snake/gait", req, gaitSignal()),
      api("/api/snake/trajectory", { ...req, cycles: 2, samples: 90 }, trajSignal()),
    ]);
    if (serial !== gaitSerial) return;
    const ids = [["disp", "displacement"], ["stokes", "stokes"], ["bracket", "stokes_bracket"]];
    if (!g.ok) {
      for (const [p] of ids) for (const c of ["x", "y", "theta"]) showNumber(`${p}-${c}`, null);
      warn.hidden = false;
      warn.textContent = g.data.error;
      $("gait-note").textContent = "";
      snake.crossings = null;
      $("gait-results").dataset.serial = String(serial);
      drawMap();
    } else {
      for (const [p, key] of ids) {
        const v = g.data[key];
        ["x", "y", "theta"].forEach((c, k) => showNumber(`${p}-${c}`, v ? v[k] : null));
      }
      $("gait-note").textContent = g.data.stokes_note;
      snake.crossings = g.data.crossings;
      if (g.data.crossings.length) {
        warn.hidden = false;
        warn.textContent = `The gait crosses the singular set ${g.data.crossings.length} time(s) where the crossing is removable (marked on the map): the motion is exact, the Stokes estimate is not available across it.`;
      } else {
        warn.hidden = true;
      }
      $("gait-results").dataset.serial = String(serial);
      drawMap();
    }
    // what the numbers shown belong to
    $("gait-results").dataset.request = JSON.stringify(req);
    if (snake.changedAt !== undefined) {
      $("gait-results").dataset.latencyMs = (performance.now() - snake.changedAt).toFixed(1);
      snake.changedAt = undefined;
    }
    setStatus(`gait in ${Math.round(performance.now() - started)} ms`);
    snake.trajectory = t.ok ? t.data : null;
    startMotion();
  } catch (e) {
    if (e.name !== "AbortError") setStatus(String(e));
  }
}

// the links, wheels and joints of a trajectory answer moving in the plane (with the platform,
// a square of side `side` whose grid moves with it, when `platform` holds its positions)
function animate(canvas, tr, holder, platform, side = 6) {
  cancelAnimationFrame(holder.anim);
  if (!tr) {
    clear(canvas);
    return;
  }
  // the view: every link end over the whole path, equal scales
  let [xmin, xmax, ymin, ymax] = [Infinity, -Infinity, Infinity, -Infinity];
  tr.links.forEach((links) =>
    links.forEach(([x, y, h], i) => {
      const r = tr.lengths[i] / 2;
      for (const s of [-1, 1]) {
        const px = x + s * r * Math.cos(h), py = y + s * r * Math.sin(h);
        xmin = Math.min(xmin, px); xmax = Math.max(xmax, px); ymin = Math.min(ymin, py); ymax = Math.max(ymax, py);
      }
    }),
  );
  const pad = 0.3;
  xmin -= pad; xmax += pad; ymin -= pad; ymax += pad;
  const box = { x0: 58, y0: 10, w: canvas.width - 70, h: canvas.height - 58 };
  const scale = Math.min(box.w / (xmax - xmin), box.h / (ymax - ymin));
  const cx = (xmin + xmax) / 2, cy = (ymin + ymax) / 2;
  const xr = [cx - box.w / scale / 2, cx + box.w / scale / 2];
  const yr = [cy - box.h / scale / 2, cy + box.h / scale / 2];
  const n = tr.t.length;
  const t0 = performance.now();
  const loop = 6000; // ms for the whole path
  const step = () => {
    const ctx = clear(canvas);
    const f = frame(ctx, box, xr, yr, ["x (link lengths)", "y"]);
    const k = Math.min(n - 1, Math.floor((((performance.now() - t0) % loop) / loop) * n));
    ctx.save();
    ctx.beginPath(); ctx.rect(box.x0, box.y0, box.w, box.h); ctx.clip();
    if (platform) {
      const [px, py] = platform[k];
      ctx.fillStyle = "rgba(214, 220, 228, 0.55)";
      ctx.fillRect(f.X(px - side / 2), f.Y(py + side / 2), side * scale, side * scale);
      ctx.strokeStyle = "#9aa5b1";
      ctx.lineWidth = 1;
      for (let g = -side / 2; g <= side / 2 + 1e-9; g += 0.5) {
        ctx.beginPath(); ctx.moveTo(f.X(px + g), f.Y(py - side / 2)); ctx.lineTo(f.X(px + g), f.Y(py + side / 2)); ctx.stroke();
        ctx.beginPath(); ctx.moveTo(f.X(px - side / 2), f.Y(py + g)); ctx.lineTo(f.X(px + side / 2), f.Y(py + g)); ctx.stroke();
      }
      ctx.strokeStyle = "#5b6673";
      ctx.lineWidth = 1.5;
      polyline(ctx, platform.slice(0, k + 1), f.X, f.Y);
    }
    ctx.strokeStyle = "rgba(31, 95, 168, 0.65)";
    ctx.lineWidth = 2;
    polyline(ctx, tr.links.slice(0, k + 1).map((l) => l[0]), f.X, f.Y);
    const links = tr.links[k];
    links.forEach(([x, y, h], i) => {
      const r = tr.lengths[i] / 2;
      ctx.strokeStyle = "#1d232b";
      ctx.lineWidth = 5;
      ctx.lineCap = "round";
      ctx.beginPath();
      ctx.moveTo(f.X(x - r * Math.cos(h)), f.Y(y - r * Math.sin(h)));
      ctx.lineTo(f.X(x + r * Math.cos(h)), f.Y(y + r * Math.sin(h)));
      ctx.stroke();
      const w = tr.wheels[i];
      if (w) {
        const wx = x + w[0] * Math.cos(h), wy = y + w[0] * Math.sin(h), wh = h + w[1];
        ctx.save();
        ctx.translate(f.X(wx), f.Y(wy));
        ctx.rotate(-wh);
        ctx.fillStyle = "#c0392b";
        ctx.fillRect(-0.15 * scale, -0.05 * scale, 0.3 * scale, 0.1 * scale);
        ctx.restore();
      }
    });
    ctx.fillStyle = "#7f8c8d";
    for (let i = 0; i + 1 < links.length; i++) {
      const [x, y, h] = links[i];
      const r = tr.lengths[i] / 2;
      ctx.beginPath();
      ctx.arc(f.X(x + r * Math.cos(h)), f.Y(y + r * Math.sin(h)), 4, 0, TAU);
      ctx.fill();
    }
    ctx.restore();
    ctx.font = FONT;
    ctx.fillStyle = "#5b6673";
    ctx.textAlign = "left";
    ctx.textBaseline = "top";
    ctx.fillText(`t = ${(tr.t[k] / tr.period).toFixed(2)} T`, box.x0 + 6, box.y0 + 4);
    holder.anim = requestAnimationFrame(step);
  };
  step();
}

function startMotion() {
  animate($("motion"), snake.trajectory, snake, null);
}

// --- the platform view -------------------------------------------------------------------------

const platform = { map: null, plot: null, drawing: null, anim: 0, inputs: null, motion: null };

const platformSliders = sliders(
  $("platform-sliders"),
  [
    ["Ml", "M<sup>l</sup> (link)", 0.1, 5, 0.05, 1],
    ["Mp", "M<sup>p</sup> (platform)", 0.1, 10, 0.1, 1],
    ["J", "J (link inertia)", 0, 1, 0.01, 0.1],
  ],
  () => {
    schedulePlatformMap();
    schedulePlatform();
  },
);

function platformParams() {
  const v = platformSliders.values;
  return { Ml: v.Ml, Mp: v.Mp, J: v.J };
}

function platformActive() {
  return $("view-platform").classList.contains("active");
}

const pmapSignal = latest();
let pmapQueued = false;
function schedulePlatformMap() {
  if (pmapQueued || !platformActive()) return;
  pmapQueued = true;
  requestAnimationFrame(async () => {
    pmapQueued = false;
    try {
      const components = [$("pcomponent").value, "det_normalised"];
      const r = await api("/api/platform/curvature", { grid: 201, params: platformParams(), components }, pmapSignal());
      if (!r.ok) {
        $("platform-warning").hidden = false;
        $("platform-warning").textContent = r.data.error;
        return;
      }
      platform.map = r.data;
      drawPlatformMap();
    } catch (e) {
      if (e.name !== "AbortError") setStatus(String(e));
    }
  });
}

function drawPlatformMap() {
  const m = platform.map;
  if (!m) return;
  const key = $("pcomponent").value;
  if (!m.values[key]) return; // its map is on the way
  const canvas = $("pmap");
  platform.plot = heatmap(canvas, m, m.values[key], `d(−A_ext)_${key.endsWith("u") ? "u" : "v"}`, $("pscale").value === "log");
  // det A_ext = 0: the cells where its sign changes
  const ctx = canvas.getContext("2d");
  const f = platform.plot;
  const n = m.grid.n, det = m.values.det_normalised, ax = m.axis;
  ctx.fillStyle = "#1d232b";
  for (let i2 = 0; i2 + 1 < n; i2++) {
    for (let i1 = 0; i1 + 1 < n; i1++) {
      const a = det[i2 * n + i1], b = det[i2 * n + i1 + 1], c = det[(i2 + 1) * n + i1];
      if (a === null || b === null || c === null) continue;
      if ((a > 0) !== (b > 0) || (a > 0) !== (c > 0)) {
        if (i1 % 3 === 0) ctx.fillRect(f.X(ax[i1]) - 1.25, f.Y(ax[i2]) - 1.25, 2.5, 2.5);
      }
    }
  }
  gaitOverlay(canvas, f, [], platform.drawing);
}

attachDrawing($("pmap"), platform, drawPlatformMap);

const pinSignal = latest();
const pmotSignal = latest();
let platformQueued = false;
function schedulePlatform() {
  if (platformQueued || !platformActive()) return;
  platformQueued = true;
  requestAnimationFrame(() => {
    platformQueued = false;
    updatePlatform();
  });
}

async function updatePlatform() {
  const v = gaitSliders.values;
  const req = { amplitude: [v.B1, v.B2], phase: v.phase, center: [v.c1, v.c2], params: platformParams() };
  drawPlatformMap();
  try {
    const [inp, mot] = await Promise.all([
      api("/api/platform/inputs", { ...req, samples: 200 }, pinSignal()),
      api("/api/platform/motion", { ...req, cycles: 2, samples: 90 }, pmotSignal()),
    ]);
    const warn = $("platform-warning");
    if (!inp.ok || !mot.ok) {
      warn.hidden = false;
      warn.textContent = (inp.ok ? mot : inp).data.error;
      platform.inputs = null;
      $("pinputs-mean").textContent = "";
      drawInputs();
      animate($("pmotion"), null, platform, null);
      return;
    }
    warn.hidden = true;
    platform.inputs = inp.data;
    const [mu, mv] = inp.data.mean_velocity;
    const eq = (v) => (fmt(v).startsWith("≈") ? ` ${fmt(v)}` : ` = ${fmt(v)}`);
    $("pinputs-mean").textContent = `mean over a period: u̇_p${eq(mu)}, v̇_p${eq(mv)} (a nonzero mean: the platform travels with the robot)`;
    $("pinputs-mean").dataset.mean = JSON.stringify(inp.data.mean_velocity);
    drawInputs();
    animate($("pmotion"), mot.data, platform, mot.data.platform);
  } catch (e) {
    if (e.name !== "AbortError") setStatus(String(e));
  }
}

function drawInputs() {
  const canvas = $("pinputs");
  const ctx = clear(canvas);
  const box = { x0: 62, y0: 10, w: canvas.width - 76, h: canvas.height - 58 };
  const d = platform.inputs;
  if (!d) return;
  const u = d.series.map((p) => [p.t, p.velocity[0]]);
  const w = d.series.map((p) => [p.t, p.velocity[1]]);
  const ys = u.concat(w).map((p) => p[1]);
  let [lo, hi] = [Math.min(...ys), Math.max(...ys)];
  if (!(hi > lo)) { lo -= 1; hi += 1; }
  const pad = 0.06 * (hi - lo);
  const T = d.series[d.series.length - 1].t;
  const ticks = [0, 0.25, 0.5, 0.75, 1].map((q) => ({ v: q * T, label: q === 0 ? "0" : q === 1 ? "T" : `${q}T` }));
  const f = frame(ctx, box, [0, T], [lo - pad, hi + pad], ["t", "platform velocity"], { xticks: ticks });
  ctx.lineWidth = 1.8;
  for (const [series, color, mean] of [[u, "#1f5fa8", d.mean_velocity[0]], [w, "#c0392b", d.mean_velocity[1]]]) {
    ctx.strokeStyle = color;
    ctx.setLineDash([]);
    polyline(ctx, series, f.X, f.Y);
    ctx.setLineDash([5, 4]);
    polyline(ctx, [[0, mean], [T, mean]], f.X, f.Y);
  }
  ctx.setLineDash([]);
  ctx.font = FONT;
  ctx.textAlign = "left";
  ctx.textBaseline = "top";
  ctx.fillStyle = "#1f5fa8"; ctx.fillText("— u̇_p (along link 1)", box.x0 + 8, box.y0 + 6);
  ctx.fillStyle = "#c0392b"; ctx.fillText("— v̇_p (across it)", box.x0 + 8, box.y0 + 22);
  ctx.fillStyle = "#5b6673"; ctx.fillText("- - means over the period", box.x0 + 8, box.y0 + 38);
}

// --- the beanie view ---------------------------------------------------------------------------

const beanie = { sim: null, sweep: null, job: null, source: null };

const beanieSliders = sliders(
  $("beanie-sliders"),
  [
    ["omega", "ω", 0.3, 2.5, 0.01, 1.2],
    ["A", "A", 0.05, 2, 0.05, 1],
    ["T", "T", 20, 400, 10, 100],
    ["m", "m", 0.2, 3, 0.05, 1],
    ["B", "B", 0.2, 3, 0.05, 1],
    ["C", "C", 0.2, 3, 0.05, 1],
    ["k", "k", 0.2, 3, 0.05, 1],
    ["a", "a", 0.2, 3, 0.05, 1],
  ],
  () => scheduleBeanie(),
);

function beanieParams() {
  const v = beanieSliders.values;
  return { m: v.m, B: v.B, C: v.C, k: v.k, a: v.a };
}

let beanieQueued = false;
function scheduleBeanie() {
  if (beanieQueued) return;
  beanieQueued = true;
  requestAnimationFrame(() => {
    beanieQueued = false;
    updateBeanie();
  });
}

const simSignal = latest();
async function updateBeanie() {
  const v = beanieSliders.values;
  const law = $("law").value;
  const req = { params: beanieParams(), platform: law, t_end: v.T, samples: 801 };
  if (law !== "passive") Object.assign(req, { amplitude: v.A, frequency: v.omega });
  else req.initial = { phi: 3.14159 };
  const started = performance.now();
  try {
    const r = await api("/api/beanie/simulate", req, simSignal());
    const warn = $("beanie-warning");
    if (!r.ok) {
      warn.hidden = false;
      warn.textContent = r.data.error;
      return;
    }
    warn.hidden = true;
    beanie.sim = r.data;
    const { omega_nat: lo, omega_mod: hi } = r.data;
    const inside = law !== "passive" && v.omega >= lo && v.omega <= hi;
    $("band").textContent =
      `ω_nat = √(k/B) = ${fmt(lo)}, ω_mod = √(k(B+C)/(BC)) = ${fmt(hi)}; ` +
      (law === "passive" ? "a free platform (the rotor starts wound by π)." : `ω = ${v.omega.toFixed(2)} is ${inside ? "inside" : "outside"} the band.`);
    setStatus(`simulation to T = ${v.T} in ${Math.round(performance.now() - started)} ms (${r.data.rhs_evals} evaluations)`);
    drawBeanie();
    drawSweep();
  } catch (e) {
    if (e.name !== "AbortError") setStatus(String(e));
  }
}

function drawBeanie() {
  const s = beanie.sim;
  if (!s) return;
  // the path of the beanie (x, y) and the platform (x_p, y_p), equal scales
  const canvas = $("beanie-path");
  let ctx = clear(canvas);
  const pts = s.samples.map((p) => [p.state[0], p.state[1]]);
  const plat = s.samples.map((p) => [p.state[4], p.state[5]]);
  const all = pts.concat(plat);
  let [xmin, xmax, ymin, ymax] = [Infinity, -Infinity, Infinity, -Infinity];
  for (const [x, y] of all) { xmin = Math.min(xmin, x); xmax = Math.max(xmax, x); ymin = Math.min(ymin, y); ymax = Math.max(ymax, y); }
  const pad = 0.05 * Math.max(xmax - xmin, ymax - ymin, 1);
  const box = { x0: 62, y0: 10, w: canvas.width - 76, h: canvas.height - 58 };
  const scale = Math.min(box.w / (xmax - xmin + 2 * pad), box.h / (ymax - ymin + 2 * pad));
  const cx = (xmin + xmax) / 2, cy = (ymin + ymax) / 2;
  let f = frame(ctx, box, [cx - box.w / scale / 2, cx + box.w / scale / 2], [cy - box.h / scale / 2, cy + box.h / scale / 2], ["x", "y"]);
  ctx.save();
  ctx.beginPath(); ctx.rect(box.x0, box.y0, box.w, box.h); ctx.clip();
  ctx.lineWidth = 1.5;
  ctx.strokeStyle = "#9aa5b1";
  polyline(ctx, plat, f.X, f.Y);
  ctx.strokeStyle = "#1f5fa8";
  ctx.lineWidth = 2;
  polyline(ctx, pts, f.X, f.Y);
  ctx.restore();
  ctx.font = FONT;
  ctx.textAlign = "left";
  ctx.textBaseline = "top";
  ctx.fillStyle = "rgba(255, 255, 255, 0.85)";
  ctx.fillRect(box.x0 + box.w - 152, box.y0 + box.h - 42, 148, 38);
  ctx.fillStyle = "#1f5fa8"; ctx.fillText("— beanie (x, y)", box.x0 + box.w - 146, box.y0 + box.h - 38);
  ctx.fillStyle = "#7b8794"; ctx.fillText("— platform (x_p, y_p)", box.x0 + box.w - 146, box.y0 + box.h - 22);
  // J_LT(t)
  const c2 = $("beanie-jlt");
  ctx = clear(c2);
  const series = s.samples.map((p) => [p.t, p.momenta.J_LT]);
  const ys = series.map((p) => p[1]);
  let [lo, hi] = [Math.min(...ys), Math.max(...ys)];
  if (!(hi > lo)) { lo -= 1; hi += 1; }
  const b2 = { x0: 62, y0: 10, w: c2.width - 76, h: c2.height - 58 };
  f = frame(ctx, b2, [0, s.samples[s.samples.length - 1].t], [lo - 0.05 * (hi - lo), hi + 0.05 * (hi - lo)], ["t", "J_LT"]);
  ctx.strokeStyle = "#c0392b";
  ctx.lineWidth = 1.5;
  polyline(ctx, series, f.X, f.Y);
}

function drawSweep() {
  const canvas = $("sweep");
  const ctx = clear(canvas);
  const box = { x0: 62, y0: 10, w: canvas.width - 76, h: canvas.height - 58 };
  const sw = beanie.sweep;
  const lo = Number($("sweep-lo").value), hi = Number($("sweep-hi").value);
  const xr = sw && sw.points.length > 1 ? [sw.points[0].omega, sw.points[sw.points.length - 1].omega] : [lo, hi > lo ? hi : lo + 1];
  const ys = sw ? sw.points.map((p) => p.mean_J_LT) : [0, 1];
  let [ylo, yhi] = [Math.min(0, ...ys), Math.max(1e-9, ...ys)];
  const padY = 0.05 * (yhi - ylo || 1);
  const f = frame(ctx, box, xr, [ylo - padY, yhi + padY], ["ω", "mean J_LT"]);
  const band = sw || beanie.sim;
  if (band && band.omega_nat) {
    ctx.fillStyle = "rgba(31, 95, 168, 0.12)";
    const a = Math.max(box.x0, f.X(band.omega_nat)), b = Math.min(box.x0 + box.w, f.X(band.omega_mod));
    if (b > a) ctx.fillRect(a, box.y0, b - a, box.h);
  }
  if (sw) {
    ctx.strokeStyle = "#1d232b";
    ctx.lineWidth = 1.5;
    polyline(ctx, sw.points.map((p) => [p.omega, p.mean_J_LT]), f.X, f.Y);
    ctx.fillStyle = "#1d232b";
    for (const p of sw.points) ctx.fillRect(f.X(p.omega) - 1.5, f.Y(p.mean_J_LT) - 1.5, 3, 3);
  }
  const w = beanieSliders.values.omega;
  if (w >= xr[0] && w <= xr[1]) {
    ctx.strokeStyle = "#c0392b";
    ctx.setLineDash([4, 3]);
    ctx.beginPath(); ctx.moveTo(f.X(w), box.y0); ctx.lineTo(f.X(w), box.y0 + box.h); ctx.stroke();
    ctx.setLineDash([]);
  }
}

function finishJob(text) {
  $("sweep-status").textContent = text;
  $("sweep-run").disabled = false;
  $("sweep-cancel").disabled = true;
  if (beanie.source) beanie.source.close();
  beanie.source = null;
  beanie.job = null;
}

async function runSweep() {
  const v = beanieSliders.values;
  const req = {
    params: beanieParams(),
    amplitude: v.A,
    frequencies: `${$("sweep-lo").value}:${$("sweep-hi").value}:${$("sweep-n").value}`,
    t_end: Number($("sweep-t").value),
  };
  const r = await api("/api/beanie/sweep", req);
  if (!r.ok) {
    $("sweep-status").textContent = r.data.error;
    return;
  }
  const started = performance.now();
  beanie.job = r.data.id;
  $("sweep-run").disabled = true;
  $("sweep-cancel").disabled = false;
  $("sweep-progress").max = r.data.total;
  $("sweep-progress").value = 0;
  $("sweep-status").textContent = "running…";
  const es = new EventSource(r.data.events);
  beanie.source = es;
  es.addEventListener("progress", (e) => {
    const s = JSON.parse(e.data);
    $("sweep-progress").value = s.done;
    $("sweep-status").textContent = `${s.done} / ${s.total}`;
  });
  es.addEventListener("done", (e) => {
    const s = JSON.parse(e.data);
    beanie.sweep = s.result;
    $("sweep-progress").value = s.total;
    finishJob(`done: ${s.total} frequencies in ${((performance.now() - started) / 1000).toFixed(2)} s`);
    drawSweep();
  });
  es.addEventListener("cancelled", (e) => {
    const s = JSON.parse(e.data);
    finishJob(`cancelled after ${s.done} of ${s.total}`);
  });
  es.addEventListener("failed", (e) => finishJob(JSON.parse(e.data).error));
  es.onerror = () => {
    if (beanie.source === es && es.readyState === EventSource.CLOSED) finishJob("the connection to the server was lost");
  };
}

$("sweep-run").addEventListener("click", runSweep);
$("sweep-cancel").addEventListener("click", async () => {
  if (beanie.job !== null) await fetch(`/api/jobs/${beanie.job}`, { method: "DELETE" });
});

// --- start -------------------------------------------------------------------------------------

for (const tab of document.querySelectorAll(".tab")) {
  tab.addEventListener("click", () => {
    document.querySelectorAll(".tab").forEach((t) => t.classList.toggle("active", t === tab));
    document.querySelectorAll(".view").forEach((v) => v.classList.toggle("active", v.id === `view-${tab.dataset.view}`));
    if (tab.dataset.view === "beanie" && !beanie.sim) updateBeanie();
    if (tab.dataset.view === "platform") {
      if (!platform.map) schedulePlatformMap();
      schedulePlatform();
    }
  });
}

(async function start() {
  const info = await api("/api/info");
  const frames = info.data.snake.frames;
  const sel = $("frame");
  if (frames.length) {
    for (const f of frames) sel.append(new Option(f, f));
  } else {
    sel.append(new Option("the robot file's", ""));
    sel.disabled = true;
  }
  for (const p of info.data.beanie.platforms) $("law").append(new Option(p, p, p === "rotated-sine", p === "rotated-sine"));
  document.title = `locomech explorer — ${info.data.snake.robot}`;
  $("component").addEventListener("change", loadMap);
  $("scale").addEventListener("change", drawMap);
  $("pcomponent").addEventListener("change", schedulePlatformMap);
  $("pscale").addEventListener("change", drawPlatformMap);
  $("grid").addEventListener("change", loadMap);
  sel.addEventListener("change", () => {
    loadMap();
    scheduleGait();
  });
  $("law").addEventListener("change", scheduleBeanie);
  for (const id of ["sweep-lo", "sweep-hi"]) $(id).addEventListener("change", drawSweep);
  await loadMap();
  updateGait();
})();
