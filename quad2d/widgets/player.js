// Player for a planar quadcopter trajectory: the front end of quad2d.widgets.QuadAnimation.
//
// An anywidget ESM module in plain JavaScript, without imports or network
// access, so it also plays in a static HTML page that has no kernel: every bit
// of playback state (time, playing, speed, view) lives here.
//
// Synced traits read from the model:
//   trajectory  {t, y, z, phi, F1, F2, event, auto_view}: samples in s, m, m,
//               rad, N, N; event is "ground" or null; auto_view is "fit" or
//               "follow", what view "auto" means for this path.
//   l, weight   arm length (m) and weight m g (N): a rotor thrust of m g / 2
//               is drawn as an arrow of length l.
//   view        "follow", "fit" or "auto";  speed  playback rate;
//   trail       seconds of trail behind the vehicle, or null for the whole path;
//   title, height (scene, px), width (px), autoplay.
//
// A batch (several vehicles) adds to the trajectory:
//   highlight   index of the vehicle whose samples t, y, z, phi, F1, F2 are,
//               "mean" when they are the mean of all vehicles, or null for none
//               drawn in full (then they are the mean, shown as a marker);
//   batch       {n_vehicles, shown, y, z, phi, band}: the faded vehicles' paths,
//               each {lo, hi, data} with data the base64 of little-endian
//               uint16 codes q (value = lo + q (hi - lo) / 65535), vehicle
//               after vehicle on the same times t; band {percentiles: [lo, hi],
//               y, z, phi: [lower list, upper list]} over all n_vehicles.
//
// DOM contract (used by browser tests): the root element has class
// "quad2d-player" and attributes data-frame (index of the sample shown) and
// data-nframes; the scene is canvas.quad2d-scene, the strip chart
// canvas.quad2d-chart; the play button carries aria-label "Play" or "Pause".
//
// Frames: world (y to the right, z up, metres); the body's +y axis is
// (cos phi, sin phi) and its +z axis, along which both rotors push, is
// (-sin phi, cos phi).  Rotor 1 sits at the end of the +y arm, rotor 2 at -y.

const SPEEDS = [0.25, 0.5, 1, 2, 4];
const COLORS = {
  y: "#1f6fb4",
  z: "#2a9d3f",
  phi: "#8a4fbf",
  F1: "#d1495b",
  F2: "#2f80c8",
  body: "#2d3138",
  trail: "rgba(31, 111, 180, 0.75)",
  ghost: "rgba(90, 100, 115, 0.28)",
  cloudTrail: "rgba(31, 111, 180, 0.16)",
  cloudBody: "rgba(45, 49, 56, 0.38)",
  band: { y: "rgba(31, 111, 180, 0.16)", z: "rgba(42, 157, 63, 0.16)", phi: "rgba(138, 79, 191, 0.13)" },
  grid: "#e7e9ee",
  gridText: "#8a919c",
  ground: "#7a6a55",
  groundFill: "#f3efe7",
  cursor: "#d1495b",
  text: "#2d3138",
};
const FONT = "system-ui, -apple-system, 'Segoe UI', Roboto, Helvetica, Arial, sans-serif";
const MIN_ARM_PX = 16; // below this the vehicle is drawn enlarged (and says so)
const MIN_CLOUD_ARM_PX = 6; // the same for the faded vehicles of a batch
const LEVELS = 65535; // codes of the 16-bit packing of a batch
const CHART_HEIGHT = 130; // px

const ICON_PLAY = '<svg viewBox="0 0 16 16" width="14" height="14" aria-hidden="true"><path d="M4 2.5v11l9-5.5z" fill="currentColor"/></svg>';
const ICON_PAUSE = '<svg viewBox="0 0 16 16" width="14" height="14" aria-hidden="true"><path d="M3.5 2.5h3v11h-3zM9.5 2.5h3v11h-3z" fill="currentColor"/></svg>';

// A "nice" grid step (1, 2 or 5 times a power of ten) near span / count.
function niceStep(span, count) {
  const raw = Math.max(span, 1e-9) / Math.max(count, 1);
  const p = Math.pow(10, Math.floor(Math.log10(raw)));
  const f = raw / p;
  return (f < 1.5 ? 1 : f < 3.5 ? 2 : f < 7.5 ? 5 : 10) * p;
}

// A tick label for value v on a grid of the given step, with a real minus sign.
function tickLabel(v, step) {
  const decimals = Math.max(0, Math.ceil(-Math.log10(step) - 1e-9));
  const s = (Math.abs(v) < step * 1e-6 ? 0 : v).toFixed(decimals);
  return s.replace("-", "\u2212");
}

function signed(v, decimals) {
  const s = v.toFixed(decimals);
  return /^-0\.?0*$/.test(s) ? s.slice(1) : s.replace("-", "\u2212");
}

// Largest i with t[i] <= time, clamped to [0, n - 1].
function lowerIndex(t, time) {
  let lo = 0;
  let hi = t.length - 1;
  if (hi <= 0 || time <= t[0]) return 0;
  if (time >= t[hi]) return hi;
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (t[mid] <= time) lo = mid;
    else hi = mid;
  }
  return lo;
}

// Decode one packed path array {lo, hi, data} of a batch into count floats (null if malformed).
function unpack(packed, count) {
  if (!packed || typeof packed.data !== "string") return null;
  let bin;
  try {
    bin = atob(packed.data);
  } catch (e) {
    return null;
  }
  if (bin.length !== 2 * count) return null;
  const lo = Number(packed.lo) || 0;
  const step = ((Number(packed.hi) || 0) - lo) / LEVELS;
  const out = new Float64Array(count);
  for (let i = 0; i < count; i++) {
    out[i] = lo + (bin.charCodeAt(2 * i) | (bin.charCodeAt(2 * i + 1) << 8)) * step;
  }
  return out;
}

// The cloud of a batch payload p with n samples per vehicle, or null for a single run.
function loadBatch(p, n) {
  const b = p.batch;
  if (!b || typeof b !== "object") return null;
  const m = Array.isArray(b.shown) ? b.shown.length : 0;
  const cloud = {
    m,
    total: Number(b.n_vehicles) || m,
    y: unpack(b.y, m * n),
    z: unpack(b.z, m * n),
    phi: unpack(b.phi, m * n),
    band: null,
    percentiles: null,
  };
  if (!cloud.y || !cloud.z || !cloud.phi) {
    cloud.m = 0;
    cloud.y = cloud.z = cloud.phi = new Float64Array(0);
  }
  const band = b.band || {};
  const ok = (k) => Array.isArray(band[k]) && band[k].length === 2 && band[k].every((a) => Array.isArray(a) && a.length === n);
  if (ok("y") && ok("z") && ok("phi")) {
    cloud.band = { y: band.y, z: band.z, phi: band.phi };
    cloud.percentiles = Array.isArray(band.percentiles) ? band.percentiles : [5, 95];
  }
  return cloud;
}

function el_(tag, className, parent) {
  const node = document.createElement(tag);
  if (className) node.className = className;
  if (parent) parent.appendChild(node);
  return node;
}

// Resize a canvas to css width x height at the device pixel ratio; return its 2-D context.
function fitCanvas(canvas, width, height) {
  const dpr = window.devicePixelRatio || 1;
  const w = Math.max(1, Math.round(width * dpr));
  const h = Math.max(1, Math.round(height * dpr));
  if (canvas.width !== w) canvas.width = w;
  if (canvas.height !== h) canvas.height = h;
  canvas.style.height = height + "px";
  const ctx = canvas.getContext("2d");
  ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  return ctx;
}

function arrow(ctx, x0, y0, x1, y1, color, head) {
  const dx = x1 - x0;
  const dy = y1 - y0;
  const len = Math.hypot(dx, dy);
  ctx.strokeStyle = color;
  ctx.fillStyle = color;
  ctx.lineWidth = 2.5;
  if (len < 0.5) return;
  const ux = dx / len;
  const uy = dy / len;
  const h = Math.min(head, 0.6 * len);
  ctx.beginPath();
  ctx.moveTo(x0, y0);
  ctx.lineTo(x1 - ux * h * 0.8, y1 - uy * h * 0.8);
  ctx.stroke();
  ctx.beginPath();
  ctx.moveTo(x1, y1);
  ctx.lineTo(x1 - ux * h - uy * h * 0.45, y1 - uy * h + ux * h * 0.45);
  ctx.lineTo(x1 - ux * h + uy * h * 0.45, y1 - uy * h - ux * h * 0.45);
  ctx.closePath();
  ctx.fill();
}

function render({ model, el }) {
  // ---------------------------------------------------------------- DOM
  const root = el_("div", "quad2d-player", el);
  root.dataset.frame = "0";
  root.dataset.nframes = "0";
  const titleEl = el_("div", "quad2d-title", root);
  const scene = el_("canvas", "quad2d-scene", root);
  scene.setAttribute("role", "img");
  const bar = el_("div", "quad2d-controls", root);
  const playBtn = el_("button", "quad2d-play", bar);
  playBtn.type = "button";
  const scrub = el_("input", "quad2d-scrub", bar);
  scrub.type = "range";
  scrub.min = "0";
  scrub.max = "1";
  scrub.step = "any";
  scrub.value = "0";
  scrub.setAttribute("aria-label", "Time");
  const timeEl = el_("span", "quad2d-time", bar);
  timeEl.setAttribute("aria-live", "off");
  const speedSel = el_("select", "quad2d-speed", bar);
  speedSel.setAttribute("aria-label", "Playback speed");
  const viewGroup = el_("div", "quad2d-view", bar);
  viewGroup.setAttribute("role", "group");
  viewGroup.setAttribute("aria-label", "View");
  const viewBtns = {};
  for (const v of ["follow", "fit"]) {
    const b = el_("button", "quad2d-view-" + v, viewGroup);
    b.type = "button";
    b.textContent = v === "follow" ? "Follow" : "Fit";
    b.title = v === "follow" ? "Camera follows the vehicle" : "Whole path in view";
    b.dataset.view = v;
    viewBtns[v] = b;
  }
  const chart = el_("canvas", "quad2d-chart", root);
  chart.setAttribute("role", "img");
  chart.setAttribute("aria-label", "y, z and phi against time");

  // ------------------------------------------------------------- state
  let data = null; // the trajectory, see load()
  let time = 0; // simulated time shown, s
  let playing = false;
  let lastStamp = null; // time stamp of the previous animation frame, ms
  let raf = 0;
  let speed = 1;
  let view = "auto"; // as requested; effectiveView() resolves "auto"
  let sceneW = 640;
  let sceneH = 360;
  let chartW = 640;
  let chartLayer = null; // pre-drawn chart without cursor
  let chartAxes = null;

  function trySave(name, value) {
    // In a live kernel the choice goes back to Python; a static page has no
    // comm, so saving throws there, and the local state is all that matters.
    try {
      model.set(name, value);
      model.save_changes();
    } catch (e) {
      /* no kernel: keep the local value */
    }
  }

  function effectiveView() {
    if (view === "fit" || view === "follow") return view;
    return data && data.autoView === "follow" ? "follow" : "fit";
  }

  function load() {
    const p = model.get("trajectory") || {};
    const t = Array.isArray(p.t) ? p.t : [];
    const n = t.length;
    const get = (k) => (Array.isArray(p[k]) && p[k].length === n ? p[k] : new Array(n).fill(0));
    if (n === 0) {
      data = null;
    } else {
      data = {
        t, y: get("y"), z: get("z"), phi: get("phi"), F1: get("F1"), F2: get("F2"),
        n, event: p.event || null, autoView: p.auto_view === "follow" ? "follow" : "fit",
      };
      let ymin = Infinity, ymax = -Infinity, zmin = Infinity, zmax = -Infinity;
      let pmin = Infinity, pmax = -Infinity;
      for (let i = 0; i < n; i++) {
        ymin = Math.min(ymin, data.y[i]); ymax = Math.max(ymax, data.y[i]);
        zmin = Math.min(zmin, data.z[i]); zmax = Math.max(zmax, data.z[i]);
        pmin = Math.min(pmin, data.phi[i]); pmax = Math.max(pmax, data.phi[i]);
      }
      // The chart spans this run and the percentile bands; the scene also every faded path.
      data.cloud = loadBatch(p, n);
      data.highlight = data.cloud ? (p.highlight === undefined ? 0 : p.highlight) : 0;
      const c = data.cloud;
      if (c && c.band) {
        for (let i = 0; i < n; i++) {
          ymin = Math.min(ymin, c.band.y[0][i]); ymax = Math.max(ymax, c.band.y[1][i]);
          zmin = Math.min(zmin, c.band.z[0][i]); zmax = Math.max(zmax, c.band.z[1][i]);
          pmin = Math.min(pmin, c.band.phi[0][i]); pmax = Math.max(pmax, c.band.phi[1][i]);
        }
      }
      data.chartBounds = { ymin, ymax, zmin, zmax, pmin, pmax };
      if (c) {
        for (let k = 0; k < c.m * n; k++) {
          ymin = Math.min(ymin, c.y[k]); ymax = Math.max(ymax, c.y[k]);
          zmin = Math.min(zmin, c.z[k]); zmax = Math.max(zmax, c.z[k]);
        }
      }
      data.bounds = { ymin, ymax, zmin, zmax, pmin, pmax };
    }
    root.dataset.nframes = String(data ? data.n : 0);
    scrub.min = String(data ? data.t[0] : 0);
    scrub.max = String(data ? data.t[data.n - 1] : 1);
    scrub.disabled = !data;
    playBtn.disabled = !data;
    chartLayer = null;
    time = data ? data.t[0] : 0;
    setPlaying(false);
    if (data && model.get("autoplay")) setPlaying(true);
    draw();
  }

  // State at the current time, linearly interpolated between samples.
  function current() {
    const d = data;
    const i = lowerIndex(d.t, time);
    if (i >= d.n - 1) {
      const k = d.n - 1;
      return { i: k, lo: k, a: 0, y: d.y[k], z: d.z[k], phi: d.phi[k], F1: d.F1[k], F2: d.F2[k] };
    }
    const span = d.t[i + 1] - d.t[i];
    const a = span > 0 ? Math.min(1, Math.max(0, (time - d.t[i]) / span)) : 0;
    const mix = (arr) => arr[i] + a * (arr[i + 1] - arr[i]);
    // F is held over a step (zero-order hold), so it is not interpolated.
    return { i: a >= 1 ? i + 1 : i, lo: i, a, y: mix(d.y), z: mix(d.z), phi: mix(d.phi), F1: d.F1[i], F2: d.F2[i] };
  }

  // Camera: centre (cy, cz) in m and scale in px per m.
  function camera(s) {
    const l = model.get("l") || 0.5;
    if (effectiveView() === "follow") {
      const widthM = Math.max(12 * l, 6);
      const scale = Math.min(sceneW / widthM, sceneH / (8 * l));
      // Centre on C, but never let the ground rise above 80 % of the height.
      const cz = s.z >= 0 ? Math.max(s.z, (0.3 * sceneH) / scale) : s.z;
      return { cy: s.y, cz, scale };
    }
    // Fit: the box around the path, widened for the arms and the arrows,
    // then grown to the canvas's aspect ratio (equal scales on y and z).
    const b = data.bounds;
    const span = Math.max(b.ymax - b.ymin, b.zmax - b.zmin, 4 * l);
    const pad = 1.4 * l + 0.04 * span;
    let y0 = b.ymin - pad, y1 = b.ymax + pad;
    let z0 = b.zmin - pad, z1 = b.zmax + pad + 1.2 * l; // arrows point up at hover
    // Keep the ground in the picture when the path comes near it, with a thin
    // strip of ground below the line rather than half a picture of it.
    const nearGround = b.zmin >= 0 && b.zmin < span;
    if (nearGround) z0 = -0.1 * Math.max(z1, 2 * l);
    const minSpan = 5 * l;
    if (y1 - y0 < minSpan) { const c = 0.5 * (y0 + y1); y0 = c - minSpan / 2; y1 = c + minSpan / 2; }
    if (z1 - z0 < minSpan) { if (nearGround) z1 = z0 + minSpan; else { const c = 0.5 * (z0 + z1); z0 = c - minSpan / 2; z1 = c + minSpan / 2; } }
    let scale = Math.min(sceneW / (y1 - y0), sceneH / (z1 - z0));
    if (nearGround && z0 > -24 / scale) {
      z0 = -24 / scale; // room for the y labels
      scale = Math.min(sceneW / (y1 - y0), sceneH / (z1 - z0));
    }
    const halfZ = sceneH / 2 / scale;
    // Extra height from the aspect ratio goes above the path when the ground is the floor.
    const cz = nearGround ? z0 + halfZ : 0.5 * (z0 + z1);
    return { cy: 0.5 * (y0 + y1), cz, scale };
  }

  // ------------------------------------------------------------- scene
  // The faded vehicles of a batch at the state s's time: their trails from
  // sample i0 on, then each one as a thin arm with two rotor bars, ug px long.
  function drawCloud(ctx, s, i0, X, Y, ug) {
    const c = data.cloud;
    const n = data.n;
    const lo = s.lo;
    const hi = Math.min(lo + 1, n - 1);
    const a = s.a;
    const at = (arr, o) => arr[o + lo] + a * (arr[o + hi] - arr[o + lo]);
    ctx.strokeStyle = COLORS.cloudTrail;
    ctx.lineWidth = 1;
    ctx.beginPath();
    for (let j = 0; j < c.m; j++) {
      const o = j * n;
      ctx.moveTo(X(c.y[o + i0]), Y(c.z[o + i0]));
      for (let i = i0 + 1; i <= lo; i++) ctx.lineTo(X(c.y[o + i]), Y(c.z[o + i]));
      ctx.lineTo(X(at(c.y, o)), Y(at(c.z, o)));
    }
    ctx.stroke();
    const mast = Math.max(1.5, 0.15 * ug);
    ctx.strokeStyle = COLORS.cloudBody;
    ctx.lineWidth = 1.25;
    ctx.beginPath();
    for (let j = 0; j < c.m; j++) {
      const o = j * n;
      const cx = X(at(c.y, o));
      const cz = Y(at(c.z, o));
      const phi = at(c.phi, o);
      // On screen (y down) the body's +y axis is (cos phi, -sin phi), its +z axis (-sin phi, -cos phi).
      const ax = Math.cos(phi) * ug;
      const ay = -Math.sin(phi) * ug;
      const nx = -Math.sin(phi) * mast;
      const ny = -Math.cos(phi) * mast;
      ctx.moveTo(cx - ax, cz - ay);
      ctx.lineTo(cx + ax, cz + ay);
      for (const side of [1, -1]) {
        const rx = cx + side * ax + nx;
        const ry = cz + side * ay + ny;
        ctx.moveTo(rx - 0.3 * ax, ry - 0.3 * ay);
        ctx.lineTo(rx + 0.3 * ax, ry + 0.3 * ay);
      }
    }
    ctx.stroke();
  }

  function drawScene(s) {
    const ctx = fitCanvas(scene, sceneW, sceneH);
    const W = sceneW;
    const H = sceneH;
    ctx.fillStyle = "#ffffff";
    ctx.fillRect(0, 0, W, H);
    if (!data) {
      ctx.fillStyle = COLORS.gridText;
      ctx.font = "13px " + FONT;
      ctx.textAlign = "center";
      ctx.fillText("no trajectory", W / 2, H / 2);
      return;
    }
    const cam = camera(s);
    const k = cam.scale;
    const X = (y) => W / 2 + (y - cam.cy) * k;
    const Y = (z) => H / 2 - (z - cam.cz) * k;
    const yLeft = cam.cy - W / 2 / k;
    const yRight = cam.cy + W / 2 / k;
    const zBottom = cam.cz - H / 2 / k;
    const zTop = cam.cz + H / 2 / k;
    const l = model.get("l") || 0.5;
    const weight = model.get("weight") || 1;
    const enlarge = Math.max(1, MIN_ARM_PX / (l * k));
    const d = data;
    const cloud = d.cloud; // null for a single run
    const one = typeof d.highlight === "number"; // a batch vehicle drawn in full
    const hasVehicle = !cloud || one || d.highlight === "mean";
    // Texts of the readout band, top left (two lines when the scene is narrow).
    ctx.font = "11px " + FONT;
    const who = cloud ? (one ? "vehicle " + d.highlight + ":  " : "mean:  ") : "";
    const pos = who + "y = " + signed(s.y, 2) + " m   z = " + signed(s.z, 2) + " m   \u03c6 = " + signed(s.phi, 3) + " rad";
    const thrust = "F1 = " + signed(s.F1, 3) + " N   F2 = " + signed(s.F2, 3) + " N";
    let note;
    if (effectiveView() === "follow") note = "following the " + (cloud && !one ? "mean" : "vehicle");
    else note = cloud ? "all paths" : "whole path";
    if (enlarge > 1.05 && hasVehicle) note += ", vehicle drawn \u00d7" + enlarge.toFixed(enlarge < 10 ? 1 : 0);
    if (cloud) note += "  \u00b7  " + cloud.total + " vehicles, " + (cloud.m + (one ? 1 : 0)) + " drawn";
    const oneLine = pos + "   " + thrust;
    const wide = ctx.measureText(oneLine + "      " + note).width < W - 8;
    // Each line: [left text, right text]; the note goes where it fits.
    let lines;
    if (wide) lines = [[oneLine, note]];
    else if (ctx.measureText(thrust + "      " + note).width < W - 8) lines = [[pos, ""], [thrust, note]];
    else lines = [[pos, ""], [thrust, ""], ["", note]];
    const band = 4 + 14 * lines.length; // height of the readout band, px

    // Grid, one line per step metres, labelled along the bottom (y) and left (z).
    const step = niceStep(W / k, W / 90);
    ctx.lineWidth = 1;
    ctx.strokeStyle = COLORS.grid;
    ctx.beginPath();
    for (let g = Math.ceil(yLeft / step) * step; g <= yRight; g += step) {
      const x = Math.round(X(g)) + 0.5;
      ctx.moveTo(x, 0);
      ctx.lineTo(x, H);
    }
    for (let g = Math.ceil(zBottom / step) * step; g <= zTop; g += step) {
      const yy = Math.round(Y(g)) + 0.5;
      ctx.moveTo(0, yy);
      ctx.lineTo(W, yy);
    }
    ctx.stroke();

    // Ground: the line z = 0 and a light fill below it.
    const yg = Y(0);
    if (yg < H) {
      const top = Math.max(0, yg);
      ctx.fillStyle = COLORS.groundFill;
      ctx.fillRect(0, top, W, H - top);
      if (yg >= 0) {
        ctx.strokeStyle = COLORS.ground;
        ctx.lineWidth = 1.5;
        ctx.beginPath();
        ctx.moveTo(0, yg);
        ctx.lineTo(W, yg);
        ctx.stroke();
        ctx.lineWidth = 1;
        ctx.beginPath();
        const off = ((X(0) % 12) + 12) % 12;
        for (let x = off - 12; x < W; x += 12) {
          ctx.moveTo(x, yg + 7);
          ctx.lineTo(x + 7, yg);
        }
        ctx.stroke();
      }
    }

    ctx.font = "10px " + FONT;
    ctx.fillStyle = COLORS.gridText;
    ctx.textBaseline = "bottom";
    ctx.textAlign = "center";
    for (let g = Math.ceil(yLeft / step) * step; g <= yRight; g += step) {
      const x = X(g);
      if (x > 28 && x < W - 40) ctx.fillText(tickLabel(g, step), x, H - 3);
    }
    ctx.textAlign = "left";
    ctx.textBaseline = "bottom";
    for (let g = Math.ceil(zBottom / step) * step; g <= zTop; g += step) {
      const yy = Y(g);
      if (yy > band + 28 && yy < H - 16) ctx.fillText(tickLabel(g, step), 4, yy - 1);
    }
    ctx.textAlign = "right";
    ctx.textBaseline = "bottom";
    ctx.fillText("y (m)", W - 4, H - 3);
    ctx.textAlign = "left";
    ctx.textBaseline = "top";
    ctx.fillText("z (m)", 4, band + 3);

    // The faded vehicles of a batch with their trails, under the highlighted one.
    const trail = model.get("trail");
    const tFrom = trail === null || trail === undefined ? -Infinity : time - trail;
    const i0 = tFrom === -Infinity ? 0 : lowerIndex(d.t, tFrom);
    ctx.lineJoin = "round";
    ctx.lineCap = "round";
    if (cloud && cloud.m > 0) drawCloud(ctx, s, i0, X, Y, Math.max(MIN_CLOUD_ARM_PX, l * k));

    // The whole path, faint, and the trail of C up to now.
    ctx.strokeStyle = COLORS.ghost;
    ctx.lineWidth = 1;
    ctx.setLineDash([3, 4]);
    ctx.beginPath();
    for (let i = 0; i < d.n; i++) {
      if (i === 0) ctx.moveTo(X(d.y[i]), Y(d.z[i]));
      else ctx.lineTo(X(d.y[i]), Y(d.z[i]));
    }
    ctx.stroke();
    ctx.setLineDash([]);
    ctx.strokeStyle = COLORS.trail;
    ctx.lineWidth = 2;
    if (!hasVehicle) ctx.setLineDash([5, 3]); // the mean of a batch, not a vehicle
    ctx.beginPath();
    ctx.moveTo(X(d.y[i0]), Y(d.z[i0]));
    for (let i = i0 + 1; i <= s.i && i < d.n; i++) ctx.lineTo(X(d.y[i]), Y(d.z[i]));
    ctx.lineTo(X(s.y), Y(s.z));
    ctx.stroke();
    ctx.setLineDash([]);

    if (hasVehicle) {
      // The vehicle, drawn in its body frame: canvas x along body +y, canvas -y along body +z.
      const u = l * k * enlarge; // arm length, px
      const cx = X(s.y);
      const cz = Y(s.z);
      ctx.save();
      ctx.translate(cx, cz);
      ctx.rotate(-s.phi); // phi > 0 is counter-clockwise on screen (z up)
      // arms
      ctx.strokeStyle = COLORS.body;
      ctx.lineWidth = Math.max(2, 0.05 * u);
      ctx.beginPath();
      ctx.moveTo(-u, 0);
      ctx.lineTo(u, 0);
      ctx.stroke();
      // masts and rotors
      const mast = 0.12 * u;
      const rotorHalf = 0.26 * u;
      const rotorThick = Math.max(2, 0.06 * u);
      for (const [side, color] of [[1, COLORS.F1], [-1, COLORS.F2]]) {
        ctx.lineWidth = Math.max(1.5, 0.035 * u);
        ctx.strokeStyle = COLORS.body;
        ctx.beginPath();
        ctx.moveTo(side * u, 0);
        ctx.lineTo(side * u, -mast);
        ctx.stroke();
        ctx.fillStyle = color;
        ctx.beginPath();
        ctx.ellipse(side * u, -mast, rotorHalf, rotorThick, 0, 0, 2 * Math.PI);
        ctx.fill();
      }
      // body
      const bw = 0.2 * u;
      const bh = Math.max(4, 0.1 * u);
      ctx.fillStyle = COLORS.body;
      ctx.beginPath();
      if (ctx.roundRect) ctx.roundRect(-bw, -bh, 2 * bw, 2 * bh, Math.min(bh, 4));
      else ctx.rect(-bw, -bh, 2 * bw, 2 * bh);
      ctx.fill();
      ctx.restore();

      // Thrust arrows along the body's +z axis, of length l * F / (m g / 2).
      const ez = [-Math.sin(s.phi), Math.cos(s.phi)]; // world
      const ey = [Math.cos(s.phi), Math.sin(s.phi)];
      const labels = [];
      for (const [side, F, color, name] of [[1, s.F1, COLORS.F1, "F1"], [-1, s.F2, COLORS.F2, "F2"]]) {
        // top of the rotor, px (screen y grows downwards)
        const rx = cx + side * u * ey[0] + (mast + rotorThick) * ez[0];
        const ry = cz - side * u * ey[1] - (mast + rotorThick) * ez[1];
        const len = u * (F / (weight / 2));
        const tx = rx + len * ez[0];
        const ty = ry - len * ez[1];
        arrow(ctx, rx, ry, tx, ty, color, 9);
        labels.push([name, tx + 8 * ez[0], ty - 8 * ez[1], color]);
      }
      ctx.font = "bold 11px " + FONT;
      ctx.textAlign = "center";
      ctx.textBaseline = "middle";
      for (const [name, x, y, color] of labels) {
        ctx.fillStyle = color;
        ctx.fillText(name, x, y);
      }
      // centre of mass
      ctx.fillStyle = "#ffffff";
      ctx.beginPath();
      ctx.arc(cx, cz, Math.max(2, 0.04 * u), 0, 2 * Math.PI);
      ctx.fill();
    } else {
      // No vehicle drawn in full: a cross marks the mean position.
      const mx = X(s.y);
      const my = Y(s.z);
      ctx.strokeStyle = COLORS.body;
      ctx.lineWidth = 2;
      ctx.beginPath();
      ctx.moveTo(mx - 6, my - 6); ctx.lineTo(mx + 6, my + 6);
      ctx.moveTo(mx - 6, my + 6); ctx.lineTo(mx + 6, my - 6);
      ctx.stroke();
    }

    // Readout of the state, top left (on two lines when the scene is narrow).
    ctx.fillStyle = "rgba(255, 255, 255, 0.85)";
    ctx.fillRect(0, 0, W, band);
    ctx.font = "11px " + FONT;
    ctx.fillStyle = COLORS.text;
    ctx.textBaseline = "top";
    lines.forEach(([left, right], j) => {
      ctx.textAlign = "left";
      ctx.fillText(left, 4, 2 + 14 * j);
      ctx.textAlign = "right";
      ctx.fillText(right, W - 4, 2 + 14 * j);
    });
    if (d.event === "ground" && s.i >= d.n - 1) {
      ctx.font = "bold 12px " + FONT;
      ctx.fillStyle = COLORS.F1;
      ctx.textAlign = "center";
      ctx.fillText("C goes below ground after t = " + d.t[d.n - 1].toFixed(2) + " s: run stopped", W / 2, band + 4);
    }
  }

  // ------------------------------------------------------------- chart
  function buildChart() {
    const layer = document.createElement("canvas");
    const W = chartW;
    const H = CHART_HEIGHT;
    const ctx = fitCanvas(layer, W, H);
    ctx.fillStyle = "#ffffff";
    ctx.fillRect(0, 0, W, H);
    const d = data;
    const L = 46, R = 46, T = 20, B = 20;
    const pw = W - L - R;
    const ph = H - T - B;
    const t0 = d.t[0];
    const t1 = d.t[d.n - 1] > t0 ? d.t[d.n - 1] : t0 + 1;
    const b = d.chartBounds;
    let mLo = Math.min(b.ymin, b.zmin), mHi = Math.max(b.ymax, b.zmax);
    if (mHi - mLo < 1e-9) { mLo -= 0.5; mHi += 0.5; }
    let pLo = b.pmin, pHi = b.pmax;
    if (pHi - pLo < 1e-9) { pLo -= 0.5; pHi += 0.5; }
    const nTicks = Math.max(2, Math.floor(ph / 26));
    const mStep = niceStep(mHi - mLo, nTicks);
    const pStep = niceStep(pHi - pLo, nTicks);
    mLo = Math.floor(mLo / mStep) * mStep; mHi = Math.ceil(mHi / mStep) * mStep;
    pLo = Math.floor(pLo / pStep) * pStep; pHi = Math.ceil(pHi / pStep) * pStep;
    const tx = (t) => L + ((t - t0) / (t1 - t0)) * pw;
    const my = (v) => T + (1 - (v - mLo) / (mHi - mLo)) * ph;
    const py = (v) => T + (1 - (v - pLo) / (pHi - pLo)) * ph;

    ctx.lineWidth = 1;
    ctx.strokeStyle = COLORS.grid;
    ctx.beginPath();
    for (let v = mLo; v <= mHi + mStep * 1e-6; v += mStep) {
      const yy = Math.round(my(v)) + 0.5;
      ctx.moveTo(L, yy);
      ctx.lineTo(L + pw, yy);
    }
    const tStep = niceStep(t1 - t0, Math.max(2, Math.floor(pw / 70)));
    for (let v = Math.ceil(t0 / tStep) * tStep; v <= t1 + tStep * 1e-6; v += tStep) {
      const xx = Math.round(tx(v)) + 0.5;
      ctx.moveTo(xx, T);
      ctx.lineTo(xx, T + ph);
    }
    ctx.stroke();
    ctx.strokeStyle = "#c9cdd4";
    ctx.strokeRect(L + 0.5, T + 0.5, pw, ph);

    ctx.font = "10px " + FONT;
    ctx.fillStyle = COLORS.gridText;
    ctx.textBaseline = "middle";
    ctx.textAlign = "right";
    for (let v = mLo; v <= mHi + mStep * 1e-6; v += mStep) ctx.fillText(tickLabel(v, mStep), L - 4, my(v));
    ctx.textAlign = "left";
    ctx.fillStyle = COLORS.phi;
    for (let v = pLo; v <= pHi + pStep * 1e-6; v += pStep) ctx.fillText(tickLabel(v, pStep), L + pw + 4, py(v));
    ctx.fillStyle = COLORS.gridText;
    ctx.textAlign = "center";
    ctx.textBaseline = "top";
    for (let v = Math.ceil(t0 / tStep) * tStep; v <= t1 + tStep * 1e-6; v += tStep) {
      ctx.fillText(tickLabel(v, tStep), tx(v), T + ph + 3);
    }
    ctx.textAlign = "right";
    ctx.fillText("t (s)", W - 4, T + ph + 3);
    ctx.textAlign = "left";
    ctx.fillText("m", 4, 4);
    ctx.textAlign = "right";
    ctx.fillStyle = COLORS.phi;
    ctx.fillText("rad", W - 4, 4);

    // legend
    let lx = L + 6;
    ctx.textBaseline = "middle";
    ctx.textAlign = "left";
    for (const [name, color, dash] of [["y (m)", COLORS.y, []], ["z (m)", COLORS.z, []], ["\u03c6 (rad, right axis)", COLORS.phi, [4, 3]]]) {
      ctx.strokeStyle = color;
      ctx.lineWidth = 2;
      ctx.setLineDash(dash);
      ctx.beginPath();
      ctx.moveTo(lx, 10);
      ctx.lineTo(lx + 16, 10);
      ctx.stroke();
      ctx.setLineDash([]);
      ctx.fillStyle = COLORS.text;
      ctx.fillText(name, lx + 20, 10);
      lx += 28 + ctx.measureText(name).width;
    }
    const cloud = d.cloud;
    if (cloud && cloud.band) {
      // What the shading and the lines of a batch are, as far as it fits.
      const [qLo, qHi] = cloud.percentiles;
      const lines = typeof d.highlight === "number" ? "vehicle " + d.highlight : "mean";
      const room = W - R - 8 - (lx + 16);
      let text = null;
      for (const c of ["shaded " + qLo + "\u2013" + qHi + " % of " + cloud.total + ", lines: " + lines,
                       "shaded " + qLo + "\u2013" + qHi + " %"]) {
        if (ctx.measureText(c).width <= room) { text = c; break; }
      }
      if (text) {
        ctx.fillStyle = "rgba(90, 100, 115, 0.25)";
        ctx.fillRect(lx, 5, 12, 10);
        ctx.fillStyle = COLORS.text;
        ctx.fillText(text, lx + 16, 10);
      }
    }

    const curve = (arr, f, color, dash) => {
      ctx.strokeStyle = color;
      ctx.lineWidth = 1.6;
      ctx.setLineDash(dash);
      ctx.beginPath();
      for (let i = 0; i < d.n; i++) {
        if (i === 0) ctx.moveTo(tx(d.t[i]), f(arr[i]));
        else ctx.lineTo(tx(d.t[i]), f(arr[i]));
      }
      ctx.stroke();
      ctx.setLineDash([]);
    };
    ctx.save();
    ctx.beginPath();
    ctx.rect(L, T - 1, pw, ph + 2);
    ctx.clip();
    if (cloud && cloud.band) {
      // Percentile bands of the batch: the upper edge forwards, the lower one back.
      const shade = (pair, f, color) => {
        ctx.fillStyle = color;
        ctx.beginPath();
        for (let i = 0; i < d.n; i++) {
          if (i === 0) ctx.moveTo(tx(d.t[i]), f(pair[1][i]));
          else ctx.lineTo(tx(d.t[i]), f(pair[1][i]));
        }
        for (let i = d.n - 1; i >= 0; i--) ctx.lineTo(tx(d.t[i]), f(pair[0][i]));
        ctx.closePath();
        ctx.fill();
      };
      shade(cloud.band.y, my, COLORS.band.y);
      shade(cloud.band.z, my, COLORS.band.z);
      shade(cloud.band.phi, py, COLORS.band.phi);
    }
    curve(d.y, my, COLORS.y, []);
    curve(d.z, my, COLORS.z, []);
    curve(d.phi, py, COLORS.phi, [4, 3]);
    ctx.restore();
    chartLayer = layer;
    chartAxes = { L, T, pw, ph, tx, my, py, t0, t1 };
  }

  function drawChart(s) {
    const ctx = fitCanvas(chart, chartW, CHART_HEIGHT);
    if (!data) {
      ctx.fillStyle = "#ffffff";
      ctx.fillRect(0, 0, chartW, CHART_HEIGHT);
      return;
    }
    if (!chartLayer) buildChart();
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.drawImage(chartLayer, 0, 0);
    const dpr = window.devicePixelRatio || 1;
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    const a = chartAxes;
    const x = a.tx(time);
    ctx.strokeStyle = COLORS.cursor;
    ctx.lineWidth = 1.25;
    ctx.beginPath();
    ctx.moveTo(x, a.T);
    ctx.lineTo(x, a.T + a.ph);
    ctx.stroke();
    for (const [v, f, color] of [[s.y, a.my, COLORS.y], [s.z, a.my, COLORS.z], [s.phi, a.py, COLORS.phi]]) {
      ctx.fillStyle = color;
      ctx.beginPath();
      ctx.arc(x, f(v), 3, 0, 2 * Math.PI);
      ctx.fill();
    }
  }

  // ------------------------------------------------------------- frame
  function draw() {
    if (!data) {
      drawScene(null);
      drawChart(null);
      root.dataset.frame = "0";
      timeEl.textContent = "t = \u2013 s";
      return;
    }
    const s = current();
    drawScene(s);
    drawChart(s);
    root.dataset.frame = String(s.i);
    timeEl.textContent = "t = " + time.toFixed(2) + " s";
    if (document.activeElement !== scrub) scrub.value = String(time);
    const ev = effectiveView();
    for (const v in viewBtns) viewBtns[v].setAttribute("aria-pressed", String(v === ev));
  }

  function tick(stamp) {
    raf = 0;
    if (!playing || !data) return;
    if (lastStamp !== null) {
      const dt = Math.min(0.25, Math.max(0, (stamp - lastStamp) / 1000)); // s of real time
      time += dt * speed;
    }
    lastStamp = stamp;
    const tEnd = data.t[data.n - 1];
    if (time >= tEnd) {
      time = tEnd;
      setPlaying(false);
    }
    draw();
    if (playing) raf = requestAnimationFrame(tick);
  }

  function setPlaying(on) {
    playing = Boolean(on && data);
    playBtn.setAttribute("aria-label", playing ? "Pause" : "Play");
    playBtn.title = playing ? "Pause" : "Play";
    playBtn.innerHTML = playing ? ICON_PAUSE : ICON_PLAY;
    root.classList.toggle("quad2d-playing", playing);
    lastStamp = null;
    if (playing && !raf) raf = requestAnimationFrame(tick);
    if (!playing && raf) {
      cancelAnimationFrame(raf);
      raf = 0;
    }
  }

  // ------------------------------------------------------------- layout
  function layout() {
    const width = model.get("width") || 640;
    const height = model.get("height") || 360;
    root.style.width = width + "px";
    const w = root.clientWidth || width;
    sceneW = Math.max(120, w);
    sceneH = Math.max(120, height);
    chartW = sceneW;
    chartLayer = null;
    draw();
  }

  function setTitle() {
    const title = model.get("title") || "";
    titleEl.textContent = title;
    titleEl.style.display = title ? "" : "none";
    scene.setAttribute("aria-label", title ? "Animation: " + title : "Quadcopter animation");
  }

  function setSpeedOptions() {
    speed = Number(model.get("speed")) || 1;
    const values = SPEEDS.includes(speed) ? SPEEDS : [...SPEEDS, speed].sort((a, b) => a - b);
    speedSel.innerHTML = "";
    for (const v of values) {
      const o = el_("option", "", speedSel);
      o.value = String(v);
      o.textContent = v + "\u00d7";
    }
    speedSel.value = String(speed);
  }

  // ------------------------------------------------------------- events
  playBtn.addEventListener("click", () => {
    if (!data) return;
    if (!playing && time >= data.t[data.n - 1]) time = data.t[0]; // at the end: restart
    setPlaying(!playing);
    draw();
  });
  scrub.addEventListener("input", () => {
    if (!data) return;
    setPlaying(false);
    time = Number(scrub.value);
    draw();
  });
  speedSel.addEventListener("change", () => {
    speed = Number(speedSel.value) || 1;
    trySave("speed", speed);
  });
  for (const v in viewBtns) {
    viewBtns[v].addEventListener("click", () => {
      view = v;
      trySave("view", v);
      draw();
    });
  }
  const seek = (ev) => {
    if (!data || !chartAxes) return;
    const r = chart.getBoundingClientRect();
    const a = chartAxes;
    const f = Math.min(1, Math.max(0, (ev.clientX - r.left - a.L) / a.pw));
    setPlaying(false);
    time = Math.min(data.t[data.n - 1], a.t0 + f * (a.t1 - a.t0));
    draw();
  };
  let dragging = false;
  chart.addEventListener("pointerdown", (ev) => {
    dragging = true;
    if (chart.setPointerCapture) chart.setPointerCapture(ev.pointerId);
    seek(ev);
  });
  chart.addEventListener("pointermove", (ev) => { if (dragging) seek(ev); });
  chart.addEventListener("pointerup", () => { dragging = false; });
  chart.addEventListener("pointercancel", () => { dragging = false; });

  model.on("change:trajectory", load);
  model.on("change:view", () => { view = model.get("view") || "auto"; draw(); });
  model.on("change:speed", () => { setSpeedOptions(); });
  model.on("change:trail", draw);
  model.on("change:l", draw);
  model.on("change:weight", draw);
  model.on("change:title", setTitle);
  model.on("change:height", layout);
  model.on("change:width", layout);

  let observer = null;
  if (typeof ResizeObserver !== "undefined") {
    let lastW = -1;
    observer = new ResizeObserver(() => {
      if (root.clientWidth !== lastW) {
        lastW = root.clientWidth;
        layout();
      }
    });
    observer.observe(root);
  }

  view = model.get("view") || "auto";
  setTitle();
  setSpeedOptions();
  setPlaying(false);
  load();
  layout();

  return () => {
    playing = false;
    if (raf) cancelAnimationFrame(raf);
    if (observer) observer.disconnect();
  };
}

export default { render };
