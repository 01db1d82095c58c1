// Player for a planar quadcopter trajectory: the front end of quad2d.widgets.QuadAnimation.
//
// An anywidget ESM module in plain JavaScript, without imports or network
// access, so it also plays in a static HTML page that has no kernel: every bit
// of playback state (time, playing, speed, view) lives here.  It is one file
// in sections with one job each; the pure parts are exported for the unit
// tests (tests/js/, `node --test`), anywidget uses the default export.
//
//   1. constants            6. layout (readout lines, chart axes, sizes)
//   2. numbers and text     7. scene drawing (canvas)
//   3. trajectory data      8. chart drawing (canvas)
//   4. playback clock       9. controls (DOM)
//   5. view and scale      10. a race (data, camera, gates, legend)
//                          11. the widget: state, events, model traits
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
// A race (the race trait, when it holds racers; then trajectory is ignored):
//   track       {name, post_radius, arena, start, gates: [{center, normal,
//               width, posts: [[y, z], [y, z]]}]} in m;
//   racers      [{name, color, l, t, y, z, phi, gate_times, lap_time,
//               crash_time}]: each racer's samples on its own times t (s),
//               the times it passed gates (in order, lap after lap), its first
//               lap's time and its crash time (s, or null).
// The race is drawn with a fixed camera on the whole track, and a legend
// ol.quad2d-legend (li.quad2d-racer, data-state "racing", "finished",
// "crashed" or "stopped", with span.quad2d-racer-name and
// span.quad2d-racer-status, the lap timer's text) replaces the strip chart;
// the root then has data-race="on", data-gates and data-racers (drawn), and
// data-frame counts the samples of the racer that flies longest.
//
// DOM contract (used by browser tests): the root element has class
// "quad2d-player" and attributes data-frame (index of the sample shown),
// data-nframes and data-ground ("shown" or "hidden"); the scene is
// canvas.quad2d-scene, the strip chart canvas.quad2d-chart, the time readout
// span.quad2d-time; the play button carries aria-label "Play" or "Pause".
// Every focusable control carries data-lm-suppress-shortcuts, so that
// JupyterLab's command-mode shortcuts leave its keys alone.
//
// Frames: world (y to the right, z up, metres); the body's +y axis is
// (cos phi, sin phi) and its +z axis, along which both rotors push, is
// (-sin phi, cos phi).  Rotor 1 sits at the end of the +y arm, rotor 2 at -y.
//
// The ground: the line z = 0 is drawn only if no drawn part of the vehicle
// (its centre of mass C and both arm ends, and those of every faded vehicle)
// ever goes below it, so a run simulated without a ground never flies through
// a drawn one.

// =================================================================== 1. constants

const SPEEDS = [0.25, 0.5, 1, 2, 4];
export const COLORS = {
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
  gate: "#5a6473",
};
const FONT = "system-ui, -apple-system, 'Segoe UI', Roboto, Helvetica, Arial, sans-serif";
const MIN_ARM_PX = 16; // below this the vehicle is drawn enlarged (and says so)
const MIN_CLOUD_ARM_PX = 6; // the same for the faded vehicles of a batch
const LEVELS = 65535; // codes of the 16-bit packing of a batch
const CHART_HEIGHT = 130; // px
const GROUND_TOLERANCE = 1e-3; // m: this far below z = 0 still counts as on the ground (the payload rounds to 0.1 mm)
const MAX_GRID_LINES = 400; // more lines than this on one axis: none (a huge or broken range)
const KEY_STEPS = { ArrowRight: 0.01, ArrowUp: 0.01, ArrowLeft: -0.01, ArrowDown: -0.01, PageUp: 0.1, PageDown: -0.1 };

const ICON_PLAY = '<svg viewBox="0 0 16 16" width="14" height="14" aria-hidden="true"><path d="M4 2.5v11l9-5.5z" fill="currentColor"/></svg>';
const ICON_PAUSE = '<svg viewBox="0 0 16 16" width="14" height="14" aria-hidden="true"><path d="M3.5 2.5h3v11h-3zM9.5 2.5h3v11h-3z" fill="currentColor"/></svg>';

// ============================================================ 2. numbers and text

// A "nice" grid step (1, 2 or 5 times a power of ten) near span / count.
export function niceStep(span, count) {
  const raw = Math.max(span, 1e-9) / Math.max(count, 1);
  if (!Number.isFinite(raw)) return NaN;
  const p = Math.pow(10, Math.floor(Math.log10(raw)));
  const f = raw / p;
  return (f < 1.5 ? 1 : f < 3.5 ? 2 : f < 7.5 ? 5 : 10) * p;
}

// The multiples of step within [lo, hi] (with a little slack at hi), at most
// MAX_GRID_LINES of them; none for a non-finite range or step.
export function gridValues(lo, hi, step) {
  if (!(Number.isFinite(lo) && Number.isFinite(hi) && Number.isFinite(step) && step > 0)) return [];
  const k0 = Math.ceil(lo / step - 1e-9);
  const k1 = Math.floor(hi / step + 1e-6);
  if (!(k1 - k0 < MAX_GRID_LINES)) return [];
  const out = [];
  for (let i = 0; i <= k1 - k0; i++) out.push((k0 + i) * step); // counted, as k0 + 1 may equal k0
  return out;
}

// A number with the given decimals and a real minus sign, never "-0.00".
export function signed(v, decimals) {
  if (!Number.isFinite(v)) return String(v);
  const s = v.toFixed(decimals);
  return /^-0\.?0*$/.test(s) ? s.slice(1) : s.replace("-", "\u2212");
}

// A tick label for value v on a grid of the given step.
export function tickLabel(v, step) {
  const decimals = Math.min(20, Math.max(0, Math.ceil(-Math.log10(step) - 1e-9)));
  return signed(Math.abs(v) < step * 1e-6 ? 0 : v, decimals);
}

export function formatTime(time) {
  return "t = " + signed(time, 2) + " s";
}

// =========================================================== 3. trajectory data

// Largest i with t[i] <= time, clamped to [0, n - 1].
export function lowerIndex(t, time) {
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

// Value per code of a packed path {lo, hi, data} (computed so that it cannot overflow).
function codeStep(packed) {
  return (Number(packed.hi) || 0) / LEVELS - (Number(packed.lo) || 0) / LEVELS;
}

// Decode one packed path array {lo, hi, data} of a batch into count floats (null if malformed).
export function unpack(packed, count) {
  if (!packed || typeof packed.data !== "string") return null;
  let bin;
  try {
    bin = atob(packed.data);
  } catch (e) {
    return null;
  }
  if (bin.length !== 2 * count) return null;
  const lo = Number(packed.lo) || 0;
  const hi = Number(packed.hi) || 0;
  const step = codeStep(packed);
  const out = new Float64Array(count);
  for (let i = 0; i < count; i++) {
    const q = bin.charCodeAt(2 * i) | (bin.charCodeAt(2 * i + 1) << 8);
    const v = lo + q * step;
    out[i] = Number.isFinite(v) ? v : lo * (1 - q / LEVELS) + hi * (q / LEVELS); // near the float limit
  }
  return out;
}

// The cloud of a batch payload p with n samples per vehicle, or null for a single run.
export function loadBatch(p, n) {
  const b = p.batch;
  if (!b || typeof b !== "object") return null;
  const m = Array.isArray(b.shown) ? b.shown.length : 0;
  const cloud = {
    m,
    total: Number(b.n_vehicles) || m,
    y: unpack(b.y, m * n),
    z: unpack(b.z, m * n),
    phi: unpack(b.phi, m * n),
    zStep: 0, // value per code of the packed z and phi: their rounding is half that
    phiStep: 0,
    band: null,
    percentiles: null,
  };
  if (!cloud.y || !cloud.z || !cloud.phi) {
    cloud.m = 0;
    cloud.y = cloud.z = cloud.phi = new Float64Array(0);
  } else {
    cloud.zStep = Math.abs(codeStep(b.z));
    cloud.phiStep = Math.abs(codeStep(b.phi));
  }
  const band = b.band || {};
  const ok = (k) => Array.isArray(band[k]) && band[k].length === 2 && band[k].every((a) => Array.isArray(a) && a.length === n);
  if (ok("y") && ok("z") && ok("phi")) {
    cloud.band = { y: band.y, z: band.z, phi: band.phi };
    cloud.percentiles = Array.isArray(band.percentiles) ? band.percentiles : [5, 95];
  }
  return cloud;
}

function emptyBounds() {
  return { ymin: Infinity, ymax: -Infinity, zmin: Infinity, zmax: -Infinity, pmin: Infinity, pmax: -Infinity };
}

function extendBounds(b, y, z, phi, from, to) {
  for (let i = from; i < to; i++) {
    b.ymin = Math.min(b.ymin, y[i]); b.ymax = Math.max(b.ymax, y[i]);
    b.zmin = Math.min(b.zmin, z[i]); b.zmax = Math.max(b.zmax, z[i]);
    if (phi) { b.pmin = Math.min(b.pmin, phi[i]); b.pmax = Math.max(b.pmax, phi[i]); }
  }
}

// The trajectory trait p as the player uses it, or null when it has no samples:
// the sample lists, the batch cloud, and the bounds of the chart (this run and
// the percentile bands) and of the scene (also every faded path).
export function loadTrajectory(p) {
  p = p || {};
  const t = Array.isArray(p.t) ? p.t : [];
  const n = t.length;
  if (n === 0) return null;
  const get = (k) => (Array.isArray(p[k]) && p[k].length === n ? p[k] : new Array(n).fill(0));
  const data = {
    t, y: get("y"), z: get("z"), phi: get("phi"), F1: get("F1"), F2: get("F2"),
    n, event: p.event || null, autoView: p.auto_view === "follow" ? "follow" : "fit",
  };
  data.cloud = loadBatch(p, n);
  const c = data.cloud;
  data.highlight = c ? (p.highlight === undefined ? 0 : p.highlight) : 0;
  // A vehicle is drawn in full for a single run, a highlighted one or the mean; else a marker.
  data.hasVehicle = !c || typeof data.highlight === "number" || data.highlight === "mean";
  const b = emptyBounds();
  extendBounds(b, data.y, data.z, data.phi, 0, n);
  if (c && c.band) {
    extendBounds(b, c.band.y[0], c.band.z[0], c.band.phi[0], 0, n);
    extendBounds(b, c.band.y[1], c.band.z[1], c.band.phi[1], 0, n);
  }
  data.chartBounds = { ...b };
  if (c) extendBounds(b, c.y, c.z, null, 0, c.m * n);
  data.bounds = b;
  data.groundMemo = new Map(); // groundVisible's answers for this data
  return data;
}

// Lowest height, m, of the points C and C +- arm (cos phi, sin phi) along the
// path z[offset ...], phi[offset ...] of n samples, linearly interpolated as the
// player draws it (an arm end is lowest where phi crosses pi/2 + k pi).
export function lowestPoint(z, phi, arm, offset, n) {
  let low = Infinity;
  for (let i = 0; i < n; i++) {
    const k = offset + i;
    low = Math.min(low, z[k] - arm * Math.abs(Math.sin(phi[k])));
    if (i + 1 < n && arm > 0) {
      const p0 = phi[k];
      const p1 = phi[k + 1];
      const a = Math.min(p0, p1);
      const b = Math.max(p0, p1);
      const first = Math.ceil((a - Math.PI / 2) / Math.PI);
      const last = Math.floor((b - Math.PI / 2) / Math.PI);
      for (const j of last >= first ? [first, last] : []) {
        const f = (Math.PI / 2 + j * Math.PI - p0) / (p1 - p0);
        low = Math.min(low, z[k] + f * (z[k + 1] - z[k]) - arm);
      }
    }
  }
  return low;
}

// Whether the ground line may be drawn: no drawn part of any vehicle of the
// run goes below z = 0, to within the payload's rounding.  l: the arm length
// the vehicle is drawn with, m; cloudArm: that of the faded vehicles (l by
// default; both are longer when the picture enlarges the vehicles).
export function groundVisible(data, l, cloudArm = l) {
  if (!data) return true;
  const key = l + "/" + cloudArm;
  if (data.groundMemo && data.groundMemo.has(key)) return data.groundMemo.get(key);
  let low = lowestPoint(data.z, data.phi, data.hasVehicle ? l : 0, 0, data.n);
  let tol = GROUND_TOLERANCE;
  const c = data.cloud;
  if (c && c.m > 0) {
    for (let j = 0; j < c.m; j++) low = Math.min(low, lowestPoint(c.z, c.phi, cloudArm, j * data.n, data.n));
    tol += 0.5 * c.zStep + 0.5 * cloudArm * c.phiStep;
  }
  const visible = low >= -tol;
  if (data.groundMemo) data.groundMemo.set(key, visible);
  return visible;
}

// ============================================================= 4. playback clock

// State at time (s), linearly interpolated between samples; F is held over a
// step (zero-order hold), so it is not.  i: sample shown, lo and a: the
// segment and the fraction of it.
export function stateAt(d, time) {
  const i = lowerIndex(d.t, time);
  if (i >= d.n - 1) {
    const k = d.n - 1;
    return { i: k, lo: k, a: 0, y: d.y[k], z: d.z[k], phi: d.phi[k], F1: d.F1[k], F2: d.F2[k] };
  }
  const span = d.t[i + 1] - d.t[i];
  const a = span > 0 ? Math.min(1, Math.max(0, (time - d.t[i]) / span)) : 0;
  const mix = (arr) => arr[i] + a * (arr[i + 1] - arr[i]);
  return { i: a >= 1 ? i + 1 : i, lo: i, a, y: mix(d.y), z: mix(d.z), phi: mix(d.phi), F1: d.F1[i], F2: d.F2[i] };
}

// One animation frame: simulated time after the real time from lastStamp to
// stamp (ms; at most 0.25 s counts, so a hidden tab does not jump) at the
// given speed, stopped at tEnd.
export function advanceClock(time, speed, lastStamp, stamp, tEnd) {
  const dt = lastStamp === null ? 0 : Math.min(0.25, Math.max(0, (stamp - lastStamp) / 1000));
  const next = time + dt * speed;
  return next >= tEnd ? { time: tEnd, ended: true } : { time: next, ended: false };
}

// The time a key pressed on the scrub bar moves to (1 % of the run per arrow,
// 10 % per page, Home and End to the ends), or null for other keys.
export function keyTime(key, time, t0, t1) {
  let next;
  if (key === "Home") next = t0;
  else if (key === "End") next = t1;
  else if (key in KEY_STEPS) next = time + KEY_STEPS[key] * (t1 - t0);
  else return null;
  return Math.min(t1, Math.max(t0, next));
}

// The speeds offered: the usual ones and the one asked for.
export function speedOptions(speed) {
  return SPEEDS.includes(speed) ? SPEEDS.slice() : [...SPEEDS, speed].sort((a, b) => a - b);
}

// ============================================================= 5. view and scale

// What view "auto" stands for with this data.
export function resolveView(view, data) {
  if (view === "fit" || view === "follow") return view;
  return data && data.autoView === "follow" ? "follow" : "fit";
}

// Camera: centre (cy, cz) in m and scale in px per m for the state s in a
// W x H px scene.  opts: view ("follow" or "fit"), l (m), ground (drawn?).
export function camera(data, s, { view, l, W, H, ground }) {
  if (view === "follow") {
    const widthM = Math.max(12 * l, 6);
    const scale = Math.min(W / widthM, H / (8 * l));
    // Centre on C, but never let a drawn ground rise above 80 % of the height.
    const cz = ground && s.z >= 0 ? Math.max(s.z, (0.3 * H) / scale) : s.z;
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
  const nearGround = ground && b.zmin >= 0 && b.zmin < span;
  if (nearGround) z0 = -0.1 * Math.max(z1, 2 * l);
  const minSpan = 5 * l;
  if (y1 - y0 < minSpan) { const c = 0.5 * (y0 + y1); y0 = c - minSpan / 2; y1 = c + minSpan / 2; }
  if (z1 - z0 < minSpan) { if (nearGround) z1 = z0 + minSpan; else { const c = 0.5 * (z0 + z1); z0 = c - minSpan / 2; z1 = c + minSpan / 2; } }
  let scale = Math.min(W / (y1 - y0), H / (z1 - z0));
  if (nearGround && z0 > -24 / scale) {
    z0 = -24 / scale; // room for the y labels
    scale = Math.min(W / (y1 - y0), H / (z1 - z0));
  }
  const halfZ = H / 2 / scale;
  // Extra height from the aspect ratio goes above the path when the ground is the floor.
  const cz = nearGround ? z0 + halfZ : 0.5 * (z0 + z1);
  return { cy: 0.5 * (y0 + y1), cz, scale };
}

// World (y, z) in m to scene px and back, for the camera cam in a W x H scene.
export function screenMap(cam, W, H) {
  const k = cam.scale;
  return {
    k,
    X: (y) => W / 2 + (y - cam.cy) * k,
    Y: (z) => H / 2 - (z - cam.cz) * k,
    yLeft: cam.cy - W / 2 / k,
    yRight: cam.cy + W / 2 / k,
    zBottom: cam.cz - H / 2 / k,
    zTop: cam.cz + H / 2 / k,
  };
}

// ===================================================================== 6. layout

// Scene and chart sizes, px, from the width and height traits and the width the page gives.
export function sceneSize(width, height, clientWidth) {
  const w = clientWidth || width;
  const sceneW = Math.max(120, w);
  return { sceneW, sceneH: Math.max(120, height), chartW: sceneW };
}

// The readout band of the scene: lines of [left text, right text], on one to
// three lines as the width W (px) allows; measure(text) gives a text's width.
export function readoutLines(s, data, { view, enlarge, ground, W }, measure) {
  const cloud = data.cloud;
  const one = typeof data.highlight === "number";
  const who = cloud ? (one ? "vehicle " + data.highlight + ":  " : "mean:  ") : "";
  const pos = who + "y = " + signed(s.y, 2) + " m   z = " + signed(s.z, 2) + " m   \u03c6 = " + signed(s.phi, 3) + " rad";
  const thrust = "F1 = " + signed(s.F1, 3) + " N   F2 = " + signed(s.F2, 3) + " N";
  let note;
  if (view === "follow") note = "following the " + (cloud && !one ? "mean" : "vehicle");
  else note = cloud ? "all paths" : "whole path";
  if (enlarge > 1.05 && data.hasVehicle) note += ", vehicle drawn \u00d7" + enlarge.toFixed(enlarge < 10 ? 1 : 0);
  if (!ground) note += ", no ground drawn (the run goes below z = 0)";
  if (cloud) note += "  \u00b7  " + cloud.total + " vehicles, " + (cloud.m + (one ? 1 : 0)) + " drawn";
  const oneLine = pos + "   " + thrust;
  if (measure(oneLine + "      " + note) < W - 8) return [[oneLine, note]];
  if (measure(thrust + "      " + note) < W - 8) return [[pos, ""], [thrust, note]];
  return [[pos, ""], [thrust, ""], ["", note]];
}

// The message shown at the end of a run stopped by the crash rule, or null.
export function endMessage(data, s) {
  if (data.event !== "ground" || s.i < data.n - 1) return null;
  return "Run stopped after t = " + signed(data.t[data.n - 1], 2) + " s: the centre of mass reached the ground";
}

// Axes of the strip chart of data in a W x H px canvas: plot box (L, T, pw,
// ph), ranges and grid steps of time, metres (left) and radians (right), and
// the maps tx, my, py from values to px.
export function chartAxes(data, W, H) {
  const L = 46, R = 46, T = 20, B = 20;
  const pw = W - L - R;
  const ph = H - T - B;
  const t0 = data.t[0];
  const t1 = data.t[data.n - 1] > t0 ? data.t[data.n - 1] : t0 + 1;
  const b = data.chartBounds;
  let mLo = Math.min(b.ymin, b.zmin), mHi = Math.max(b.ymax, b.zmax);
  if (mHi - mLo < 1e-9) { mLo -= 0.5; mHi += 0.5; }
  let pLo = b.pmin, pHi = b.pmax;
  if (pHi - pLo < 1e-9) { pLo -= 0.5; pHi += 0.5; }
  const nTicks = Math.max(2, Math.floor(ph / 26));
  const mStep = niceStep(mHi - mLo, nTicks);
  const pStep = niceStep(pHi - pLo, nTicks);
  mLo = Math.floor(mLo / mStep) * mStep; mHi = Math.ceil(mHi / mStep) * mStep;
  pLo = Math.floor(pLo / pStep) * pStep; pHi = Math.ceil(pHi / pStep) * pStep;
  const tStep = niceStep(t1 - t0, Math.max(2, Math.floor(pw / 70)));
  return {
    L, R, T, B, pw, ph, t0, t1, mLo, mHi, pLo, pHi, mStep, pStep, tStep,
    tx: (t) => L + ((t - t0) / (t1 - t0)) * pw,
    my: (v) => T + (1 - (v - mLo) / (mHi - mLo)) * ph,
    py: (v) => T + (1 - (v - pLo) / (pHi - pLo)) * ph,
  };
}

// The time under the chart's x px (from the canvas's left edge), within the run.
export function chartTimeAt(axes, x, tEnd) {
  const f = Math.min(1, Math.max(0, (x - axes.L) / axes.pw));
  return Math.min(tEnd, axes.t0 + f * (axes.t1 - axes.t0));
}

// ============================================================== 7. scene drawing

// Resize a canvas to css width x height at the device pixel ratio dpr; return its 2-D context.
function fitCanvas(canvas, width, height, dpr) {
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
  if (!(len >= 0.5)) return;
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

// Grid, one line per step metres, labelled along the bottom (y) and left (z).
function drawGrid(ctx, map, W, H, band) {
  const { X, Y } = map;
  const step = niceStep(W / map.k, W / 90);
  const ys = gridValues(map.yLeft, map.yRight, step);
  const zs = gridValues(map.zBottom, map.zTop, step);
  ctx.lineWidth = 1;
  ctx.strokeStyle = COLORS.grid;
  ctx.beginPath();
  for (const g of ys) { const x = Math.round(X(g)) + 0.5; ctx.moveTo(x, 0); ctx.lineTo(x, H); }
  for (const g of zs) { const yy = Math.round(Y(g)) + 0.5; ctx.moveTo(0, yy); ctx.lineTo(W, yy); }
  ctx.stroke();
  return () => {
    // the labels, drawn after the ground so they stay readable
    ctx.font = "10px " + FONT;
    ctx.fillStyle = COLORS.gridText;
    ctx.textBaseline = "bottom";
    ctx.textAlign = "center";
    for (const g of ys) { const x = X(g); if (x > 28 && x < W - 40) ctx.fillText(tickLabel(g, step), x, H - 3); }
    ctx.textAlign = "left";
    for (const g of zs) { const yy = Y(g); if (yy > band + 28 && yy < H - 16) ctx.fillText(tickLabel(g, step), 4, yy - 1); }
    ctx.textAlign = "right";
    ctx.fillText("y (m)", W - 4, H - 3);
    ctx.textAlign = "left";
    ctx.textBaseline = "top";
    ctx.fillText("z (m)", 4, band + 3);
  };
}

// Ground: the line z = 0, hatched, and a light fill below it.
function drawGround(ctx, map, W, H) {
  const yg = map.Y(0);
  if (!(yg < H)) return;
  const top = Math.max(0, yg);
  ctx.fillStyle = COLORS.groundFill;
  ctx.fillRect(0, top, W, H - top);
  if (yg < 0) return;
  ctx.strokeStyle = COLORS.ground;
  ctx.lineWidth = 1.5;
  ctx.beginPath();
  ctx.moveTo(0, yg);
  ctx.lineTo(W, yg);
  ctx.stroke();
  ctx.lineWidth = 1;
  ctx.beginPath();
  const off = ((map.X(0) % 12) + 12) % 12;
  if (Number.isFinite(off)) {
    for (let x = off - 12; x < W; x += 12) { ctx.moveTo(x, yg + 7); ctx.lineTo(x + 7, yg); }
  }
  ctx.stroke();
}

// The faded vehicles of a batch at the state s's time: their trails from
// sample i0 on, then each one as a thin arm with two rotor bars, ug px long.
function drawCloud(ctx, data, s, i0, map, ug) {
  const { X, Y } = map;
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

// The whole path of C, faint, and its trail from sample i0 up to the state s.
function drawPaths(ctx, data, s, i0, map, hasVehicle) {
  const { X, Y } = map;
  ctx.strokeStyle = COLORS.ghost;
  ctx.lineWidth = 1;
  ctx.setLineDash([3, 4]);
  ctx.beginPath();
  for (let i = 0; i < data.n; i++) {
    if (i === 0) ctx.moveTo(X(data.y[i]), Y(data.z[i]));
    else ctx.lineTo(X(data.y[i]), Y(data.z[i]));
  }
  ctx.stroke();
  ctx.setLineDash([]);
  ctx.strokeStyle = COLORS.trail;
  ctx.lineWidth = 2;
  if (!hasVehicle) ctx.setLineDash([5, 3]); // the mean of a batch, not a vehicle
  ctx.beginPath();
  ctx.moveTo(X(data.y[i0]), Y(data.z[i0]));
  for (let i = i0 + 1; i <= s.i && i < data.n; i++) ctx.lineTo(X(data.y[i]), Y(data.z[i]));
  ctx.lineTo(X(s.y), Y(s.z));
  ctx.stroke();
  ctx.setLineDash([]);
}

// The vehicle at the state s with arms u px long, and its thrust arrows of
// length u F / (m g / 2).  Nothing of it is drawn below the arm through C
// (the body sits on the arm, the rotors on masts above), so a vehicle whose
// C and arm ends are above the ground is drawn above it.
function drawVehicle(ctx, s, map, u, weight) {
  const cx = map.X(s.y);
  const cz = map.Y(s.z);
  // In its body frame: canvas x along body +y, canvas -y along body +z.
  ctx.save();
  ctx.translate(cx, cz);
  ctx.rotate(-s.phi); // phi > 0 is counter-clockwise on screen (z up)
  ctx.strokeStyle = COLORS.body;
  ctx.lineWidth = Math.max(2, 0.05 * u);
  ctx.beginPath();
  ctx.moveTo(-u, 0);
  ctx.lineTo(u, 0);
  ctx.stroke();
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
  const bw = 0.2 * u;
  const bh = Math.max(6, 0.16 * u);
  ctx.fillStyle = COLORS.body;
  ctx.beginPath();
  if (ctx.roundRect) ctx.roundRect(-bw, -bh, 2 * bw, bh, Math.min(bh / 2, 4));
  else ctx.rect(-bw, -bh, 2 * bw, bh);
  ctx.fill();
  ctx.restore();

  // Thrust arrows along the body's +z axis, from the top of each rotor.
  const ez = [-Math.sin(s.phi), Math.cos(s.phi)]; // world
  const ey = [Math.cos(s.phi), Math.sin(s.phi)];
  const labels = [];
  for (const [side, F, color, name] of [[1, s.F1, COLORS.F1, "F1"], [-1, s.F2, COLORS.F2, "F2"]]) {
    const up = mast + rotorThick;
    const rx = cx + side * u * ey[0] + up * ez[0]; // px, screen y grows downwards
    const ry = cz - side * u * ey[1] - up * ez[1];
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
  // the centre of mass C
  ctx.fillStyle = "#ffffff";
  ctx.beginPath();
  ctx.arc(cx, cz, Math.max(2, 0.04 * u), 0, 2 * Math.PI);
  ctx.fill();
}

// No vehicle drawn in full: a cross marks the mean position.
function drawMarker(ctx, s, map) {
  const mx = map.X(s.y);
  const my = map.Y(s.z);
  ctx.strokeStyle = COLORS.body;
  ctx.lineWidth = 2;
  ctx.beginPath();
  ctx.moveTo(mx - 6, my - 6); ctx.lineTo(mx + 6, my + 6);
  ctx.moveTo(mx - 6, my + 6); ctx.lineTo(mx + 6, my - 6);
  ctx.stroke();
}

function drawReadout(ctx, lines, W, band, message) {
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
  if (message) {
    ctx.font = "bold 12px " + FONT;
    ctx.fillStyle = COLORS.F1;
    ctx.textAlign = "center";
    ctx.fillText(message, W / 2, band + 4);
  }
}

// The scene of frame f = {data, s, time, W, H, l, weight, trail, view, ground}
// (view resolved; ground: groundVisible(data, l)) on the 2-D context ctx.
// A vehicle too small to see is drawn enlarged; if the enlarged vehicle would
// reach below the ground line, no ground is drawn either.  Returns {ground}:
// whether the ground was drawn.
export function drawScene(ctx, f) {
  const { data, s, W, H } = f;
  ctx.fillStyle = "#ffffff";
  ctx.fillRect(0, 0, W, H);
  if (!data) {
    ctx.fillStyle = COLORS.gridText;
    ctx.font = "13px " + FONT;
    ctx.textAlign = "center";
    ctx.fillText("no trajectory", W / 2, H / 2);
    return { ground: false };
  }
  let ground = f.ground;
  let map = screenMap(camera(data, s, { ...f, ground }), W, H);
  let enlarge = Math.max(1, MIN_ARM_PX / (f.l * map.k));
  const cloudArm = () => Math.max(MIN_CLOUD_ARM_PX / map.k, f.l); // m, as drawn
  if (ground && !groundVisible(data, f.l * enlarge, cloudArm())) {
    ground = false;
    map = screenMap(camera(data, s, { ...f, ground }), W, H);
    enlarge = Math.max(1, MIN_ARM_PX / (f.l * map.k));
  }
  ctx.font = "11px " + FONT;
  const lines = readoutLines(s, data, { view: f.view, enlarge, ground, W }, (text) => ctx.measureText(text).width);
  const band = 4 + 14 * lines.length; // height of the readout band, px
  const labels = drawGrid(ctx, map, W, H, band);
  if (ground) drawGround(ctx, map, W, H);
  labels();
  const tFrom = f.trail === null || f.trail === undefined ? -Infinity : f.time - f.trail;
  const i0 = tFrom === -Infinity ? 0 : lowerIndex(data.t, tFrom);
  ctx.lineJoin = "round";
  ctx.lineCap = "round";
  if (data.cloud && data.cloud.m > 0) drawCloud(ctx, data, s, i0, map, cloudArm() * map.k);
  drawPaths(ctx, data, s, i0, map, data.hasVehicle);
  if (data.hasVehicle) drawVehicle(ctx, s, map, f.l * map.k * enlarge, f.weight);
  else drawMarker(ctx, s, map);
  drawReadout(ctx, lines, W, band, endMessage(data, s));
  return { ground };
}

// ============================================================== 8. chart drawing

// The strip chart without its cursor: grid, labels, legend, bands and curves.
export function drawChartLayer(ctx, data, a, W, H) {
  ctx.fillStyle = "#ffffff";
  ctx.fillRect(0, 0, W, H);
  const { L, R, T, pw, ph, tx, my, py } = a;
  const mTicks = gridValues(a.mLo, a.mHi, a.mStep);
  const pTicks = gridValues(a.pLo, a.pHi, a.pStep);
  const tTicks = gridValues(a.t0, a.t1, a.tStep);
  ctx.lineWidth = 1;
  ctx.strokeStyle = COLORS.grid;
  ctx.beginPath();
  for (const v of mTicks) { const yy = Math.round(my(v)) + 0.5; ctx.moveTo(L, yy); ctx.lineTo(L + pw, yy); }
  for (const v of tTicks) { const xx = Math.round(tx(v)) + 0.5; ctx.moveTo(xx, T); ctx.lineTo(xx, T + ph); }
  ctx.stroke();
  ctx.strokeStyle = "#c9cdd4";
  ctx.strokeRect(L + 0.5, T + 0.5, pw, ph);

  ctx.font = "10px " + FONT;
  ctx.fillStyle = COLORS.gridText;
  ctx.textBaseline = "middle";
  ctx.textAlign = "right";
  for (const v of mTicks) ctx.fillText(tickLabel(v, a.mStep), L - 4, my(v));
  ctx.textAlign = "left";
  ctx.fillStyle = COLORS.phi;
  for (const v of pTicks) ctx.fillText(tickLabel(v, a.pStep), L + pw + 4, py(v));
  ctx.fillStyle = COLORS.gridText;
  ctx.textAlign = "center";
  ctx.textBaseline = "top";
  for (const v of tTicks) ctx.fillText(tickLabel(v, a.tStep), tx(v), T + ph + 3);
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
  const cloud = data.cloud;
  if (cloud && cloud.band) {
    // What the shading and the lines of a batch are, as far as it fits.
    const [qLo, qHi] = cloud.percentiles;
    const lines = typeof data.highlight === "number" ? "vehicle " + data.highlight : "mean";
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
    for (let i = 0; i < data.n; i++) {
      if (i === 0) ctx.moveTo(tx(data.t[i]), f(arr[i]));
      else ctx.lineTo(tx(data.t[i]), f(arr[i]));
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
      for (let i = 0; i < data.n; i++) {
        if (i === 0) ctx.moveTo(tx(data.t[i]), f(pair[1][i]));
        else ctx.lineTo(tx(data.t[i]), f(pair[1][i]));
      }
      for (let i = data.n - 1; i >= 0; i--) ctx.lineTo(tx(data.t[i]), f(pair[0][i]));
      ctx.closePath();
      ctx.fill();
    };
    shade(cloud.band.y, my, COLORS.band.y);
    shade(cloud.band.z, my, COLORS.band.z);
    shade(cloud.band.phi, py, COLORS.band.phi);
  }
  curve(data.y, my, COLORS.y, []);
  curve(data.z, my, COLORS.z, []);
  curve(data.phi, py, COLORS.phi, [4, 3]);
  ctx.restore();
}

// The time cursor at time and the dots of the state s on it.
export function drawChartCursor(ctx, a, time, s) {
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

// ================================================================= 9. controls

function el_(tag, className, parent) {
  const node = document.createElement(tag);
  if (className) node.className = className;
  if (parent) parent.appendChild(node);
  return node;
}

// A control that takes the keyboard: JupyterLab's command-mode shortcuts
// (arrows, j, k, ...) must not take its keys.  The attribute has to sit on
// the focused element itself.
function focusable(node) {
  node.setAttribute("data-lm-suppress-shortcuts", "true");
  return node;
}

// The player's elements under el: root, title, scene, the control bar
// (play button, scrub bar, time, speed menu, view buttons) and the chart.
function buildDom(el) {
  const root = el_("div", "quad2d-player", el);
  root.dataset.frame = "0";
  root.dataset.nframes = "0";
  const title = el_("div", "quad2d-title", root);
  const scene = el_("canvas", "quad2d-scene", root);
  scene.setAttribute("role", "img");
  const bar = el_("div", "quad2d-controls", root);
  const play = focusable(el_("button", "quad2d-play", bar));
  play.type = "button";
  const scrub = focusable(el_("input", "quad2d-scrub", bar));
  scrub.type = "range";
  scrub.min = "0";
  scrub.max = "1";
  scrub.step = "any";
  scrub.value = "0";
  scrub.setAttribute("aria-label", "Time");
  const time = el_("span", "quad2d-time", bar);
  time.setAttribute("aria-live", "off");
  const speed = focusable(el_("select", "quad2d-speed", bar));
  speed.setAttribute("aria-label", "Playback speed");
  const viewGroup = el_("div", "quad2d-view", bar);
  viewGroup.setAttribute("role", "group");
  viewGroup.setAttribute("aria-label", "View");
  const views = {};
  for (const v of ["follow", "fit"]) {
    const b = focusable(el_("button", "quad2d-view-" + v, viewGroup));
    b.type = "button";
    b.textContent = v === "follow" ? "Follow" : "Fit";
    b.title = v === "follow" ? "Camera follows the vehicle" : "Whole path in view";
    b.dataset.view = v;
    views[v] = b;
  }
  const chart = el_("canvas", "quad2d-chart", root);
  chart.setAttribute("role", "img");
  chart.setAttribute("aria-label", "y, z and phi against time");
  const legend = el_("ol", "quad2d-legend", root);
  legend.setAttribute("aria-label", "Racers and lap times");
  legend.hidden = true;
  return { root, title, scene, play, scrub, time, speed, views, viewGroup, chart, legend };
}

function showPlaying(dom, playing) {
  dom.play.setAttribute("aria-label", playing ? "Pause" : "Play");
  dom.play.title = playing ? "Pause" : "Play";
  dom.play.innerHTML = playing ? ICON_PAUSE : ICON_PLAY;
  dom.root.classList.toggle("quad2d-playing", playing);
}

function fillSpeeds(select, speed) {
  select.innerHTML = "";
  for (const v of speedOptions(speed)) {
    const o = el_("option", "", select);
    o.value = String(v);
    o.textContent = v + "\u00d7";
  }
  select.value = String(speed);
}

// =================================================================== 10. a race

// A race payload p (the race trait) as the player uses it, or null when it has
// no racer with samples: the gates, the racers (each on its own times t) and
// the box the fixed camera shows (every post and path, and the ground z = 0).
export function loadRace(p) {
  if (!p || !Array.isArray(p.racers)) return null;
  const track = p.track || {};
  const gates = (Array.isArray(track.gates) ? track.gates : []).filter(
    (g) => g && Array.isArray(g.center) && Array.isArray(g.normal) && Array.isArray(g.posts) && g.posts.length === 2);
  const postRadius = Math.max(0, Number(track.post_radius) || 0);
  const time = (v) => (typeof v === "number" && Number.isFinite(v) ? v : null);
  const racers = [];
  for (const r of p.racers) {
    const t = r && Array.isArray(r.t) ? r.t : [];
    const n = t.length;
    if (n === 0) continue;
    const get = (k) => (Array.isArray(r[k]) && r[k].length === n ? r[k] : new Array(n).fill(0));
    racers.push({
      name: String(r.name), color: typeof r.color === "string" ? r.color : COLORS.body, l: Number(r.l) || 0.25,
      t, y: get("y"), z: get("z"), phi: get("phi"), n,
      gateTimes: Array.isArray(r.gate_times) ? r.gate_times : [], lapTime: time(r.lap_time), crashTime: time(r.crash_time),
    });
  }
  if (racers.length === 0) return null;
  const b = emptyBounds();
  b.zmin = b.zmax = 0; // the ground is part of the arena
  for (const g of gates) {
    for (const [py, pz] of g.posts) {
      b.ymin = Math.min(b.ymin, py - postRadius); b.ymax = Math.max(b.ymax, py + postRadius);
      b.zmin = Math.min(b.zmin, pz - postRadius); b.zmax = Math.max(b.zmax, pz + postRadius);
    }
  }
  const path = emptyBounds();
  let clock = racers[0]; // the racer that flies longest: the player's frames are its samples
  for (const r of racers) {
    extendBounds(path, r.y, r.z, null, 0, r.n);
    if (r.t[r.n - 1] > clock.t[clock.n - 1]) clock = r;
  }
  const arm = Math.max(...racers.map((r) => r.l));
  b.ymin = Math.min(b.ymin, path.ymin - arm); b.ymax = Math.max(b.ymax, path.ymax + arm);
  b.zmin = Math.min(b.zmin, path.zmin - arm); b.zmax = Math.max(b.zmax, path.zmax + arm);
  return {
    gates, postRadius, racers, clock, bounds: b, nGates: gates.length, name: String(track.name || ""),
    t0: Math.min(...racers.map((r) => r.t[0])), t1: Math.max(...racers.map((r) => r.t[r.n - 1])),
  };
}

// Racer r at time (s), linearly interpolated on its own samples; held at its
// first sample before it and at its last after it (held: it has stopped).
export function racerAt(r, time) {
  const i = lowerIndex(r.t, time);
  if (i >= r.n - 1 || time >= r.t[r.n - 1]) {
    const k = r.n - 1;
    return { i: k, y: r.y[k], z: r.z[k], phi: r.phi[k], held: true };
  }
  const span = r.t[i + 1] - r.t[i];
  const a = span > 0 ? Math.min(1, Math.max(0, (time - r.t[i]) / span)) : 0;
  const mix = (arr) => arr[i] + a * (arr[i + 1] - arr[i]);
  return { i, y: mix(r.y), z: mix(r.z), phi: mix(r.phi), held: false };
}

// Gates passed by time in the lap being flown, given the pass times (s, in
// order; gates are passed 0, 1, ..., nGates - 1, then 0 again): the indices
// 0 ... k - 1, all of them from the end of a lap until the next lap's first gate.
export function passedGates(gateTimes, nGates, time) {
  let k = 0;
  while (k < gateTimes.length && gateTimes[k] <= time) k++;
  if (k === 0 || !(nGates > 0)) return [];
  return Array.from({ length: ((k - 1) % nGates) + 1 }, (_, j) => j);
}

// A racer's line of the lap timer at time: {state, text}, state "finished"
// (its lap time once it has flown it), "crashed", "stopped" (its run ended
// first) or "racing" (the gates passed so far in this lap).
export function racerStatus(r, nGates, time) {
  if (r.lapTime !== null && time >= r.lapTime) return { state: "finished", text: "lap " + signed(r.lapTime, 2) + " s" };
  if (r.crashTime !== null && time >= r.crashTime) return { state: "crashed", text: "crashed at " + signed(r.crashTime, 2) + " s" };
  const gates = passedGates(r.gateTimes, nGates, time).length + "/" + nGates + " gates";
  if (time >= r.t[r.n - 1] && time > r.t[0]) return { state: "stopped", text: "stopped, " + gates };
  return { state: "racing", text: gates };
}

// The fixed camera of a race in a W x H px scene: the whole box of loadRace,
// with a margin, below a band of band px for the time.
export function raceCamera(race, W, H, band = 20) {
  const b = race.bounds;
  const span = Math.max(b.ymax - b.ymin, b.zmax - b.zmin, 1);
  const pad = 0.04 * span;
  const y0 = b.ymin - pad, y1 = b.ymax + pad;
  const z0 = b.zmin - pad, z1 = b.zmax + pad;
  const scale = Math.min(W / (y1 - y0), (H - band) / (z1 - z0));
  return { cy: 0.5 * (y0 + y1), cz: 0.5 * (z0 + z1) + (0.5 * band) / scale, scale };
}

// One gate: the opening between the posts (a part of it per racer, thick in
// its colour once it has passed the gate in this lap: passedBy[j]), the posts
// as discs of the posts' radius, an arrow along the normal and the gate's number.
function drawGate(ctx, race, k, passedBy, map) {
  const g = race.gates[k];
  const { X, Y } = map;
  const [[ay, az], [by, bz]] = g.posts;
  ctx.strokeStyle = COLORS.gridText;
  ctx.lineWidth = 1.5;
  ctx.setLineDash([4, 3]);
  ctx.beginPath();
  ctx.moveTo(X(ay), Y(az));
  ctx.lineTo(X(by), Y(bz));
  ctx.stroke();
  ctx.setLineDash([]);
  const m = race.racers.length;
  ctx.lineWidth = 4;
  ctx.lineCap = "butt";
  race.racers.forEach((r, j) => {
    if (!passedBy[j]) return;
    const f0 = (j + 0.1) / m, f1 = (j + 0.9) / m;
    ctx.strokeStyle = r.color;
    ctx.beginPath();
    ctx.moveTo(X(ay + f0 * (by - ay)), Y(az + f0 * (bz - az)));
    ctx.lineTo(X(ay + f1 * (by - ay)), Y(az + f1 * (bz - az)));
    ctx.stroke();
  });
  ctx.lineCap = "round";
  const rad = Math.max(2.5, race.postRadius * map.k);
  ctx.fillStyle = COLORS.gate;
  for (const [py, pz] of g.posts) {
    ctx.beginPath();
    ctx.arc(X(py), Y(pz), rad, 0, 2 * Math.PI);
    ctx.fill();
  }
  const [cy, cz] = g.center;
  const [ny, nz] = g.normal;
  const len = Math.max(16, 0.3 * g.width * map.k);
  arrow(ctx, X(cy), Y(cz), X(cy) + len * ny, Y(cz) - len * nz, COLORS.gate, 7);
  ctx.lineWidth = 1;
  ctx.font = "bold 11px " + FONT;
  ctx.fillStyle = COLORS.gate;
  ctx.textAlign = "center";
  ctx.textBaseline = "middle";
  const [ty, tz] = [by - ay, bz - az].map((v) => v / (Math.hypot(by - ay, bz - az) || 1)); // along the opening
  ctx.fillText(String(k), X(by) + 11 * ty, Y(bz) - 11 * tz); // beyond the second post; numbered from 0 as in quad2d.race
}

// A racer at the state s, in its colour: the arm (u px from C to a tip),
// a rotor on a mast at each end, the body and C.
function drawRacer(ctx, s, map, u, color) {
  ctx.save();
  ctx.translate(map.X(s.y), map.Y(s.z));
  ctx.rotate(-s.phi);
  ctx.strokeStyle = color;
  ctx.fillStyle = color;
  ctx.lineWidth = 2.5;
  ctx.beginPath();
  ctx.moveTo(-u, 0);
  ctx.lineTo(u, 0);
  for (const side of [1, -1]) { ctx.moveTo(side * u, 0); ctx.lineTo(side * u, -0.2 * u); }
  ctx.stroke();
  for (const side of [1, -1]) {
    ctx.beginPath();
    ctx.ellipse(side * u, -0.2 * u, 0.35 * u, 2, 0, 0, 2 * Math.PI);
    ctx.fill();
  }
  ctx.fillRect(-0.25 * u, -0.25 * u, 0.5 * u, 0.25 * u);
  ctx.fillStyle = "#ffffff";
  ctx.beginPath();
  ctx.arc(0, 0, 2, 0, 2 * Math.PI);
  ctx.fill();
  ctx.restore();
}

// The scene of a race at time f.time (s) on ctx: grid, ground, gates (marked
// as each racer passed them), each racer's trail (the last f.trail seconds,
// or all so far) and vehicle, and the time.  Returns {gates, racers} drawn.
export function drawRaceScene(ctx, f) {
  const { race, time, W, H } = f;
  const band = 20;
  ctx.fillStyle = "#ffffff";
  ctx.fillRect(0, 0, W, H);
  const map = screenMap(raceCamera(race, W, H, band), W, H);
  const labels = drawGrid(ctx, map, W, H, band);
  drawGround(ctx, map, W, H);
  labels();
  ctx.lineJoin = "round";
  ctx.lineCap = "round";
  const passed = race.racers.map((r) => new Set(passedGates(r.gateTimes, race.nGates, time)));
  for (let k = 0; k < race.nGates; k++) drawGate(ctx, race, k, passed.map((p) => p.has(k)), map);
  const states = race.racers.map((r) => racerAt(r, time));
  race.racers.forEach((r, j) => {
    const s = states[j];
    const from = f.trail === null || f.trail === undefined ? 0 : lowerIndex(r.t, time - f.trail);
    ctx.strokeStyle = r.color;
    ctx.globalAlpha = 0.6;
    ctx.lineWidth = 2;
    ctx.beginPath();
    ctx.moveTo(map.X(r.y[from]), map.Y(r.z[from]));
    for (let i = from + 1; i <= s.i; i++) ctx.lineTo(map.X(r.y[i]), map.Y(r.z[i]));
    ctx.lineTo(map.X(s.y), map.Y(s.z));
    ctx.stroke();
    ctx.globalAlpha = 1;
  });
  race.racers.forEach((r, j) => drawRacer(ctx, states[j], map, Math.max(MIN_ARM_PX, r.l * map.k), r.color));
  ctx.fillStyle = "rgba(255, 255, 255, 0.85)";
  ctx.fillRect(0, 0, W, band);
  ctx.font = "bold 12px " + FONT;
  ctx.fillStyle = COLORS.text;
  ctx.textAlign = "left";
  ctx.textBaseline = "top";
  ctx.fillText(formatTime(time), 4, 3);
  ctx.font = "11px " + FONT;
  ctx.textAlign = "right";
  ctx.fillText((race.name ? "track " + race.name + ", " : "") + race.nGates + " gates", W - 4, 3);
  return { gates: race.nGates, racers: race.racers.length };
}

// The legend and lap timer under the scene: a line per racer (a swatch of its
// colour, its name, its status), each li.quad2d-racer with data-state.
function buildLegend(box, race) {
  box.innerHTML = "";
  return race.racers.map((r) => {
    const item = el_("li", "quad2d-racer", box);
    const swatch = el_("span", "quad2d-swatch", item);
    swatch.style.background = r.color;
    el_("span", "quad2d-racer-name", item).textContent = r.name;
    return { item, status: el_("span", "quad2d-racer-status", item) };
  });
}

function showStatus(lines, race, time) {
  race.racers.forEach((r, j) => {
    const st = racerStatus(r, race.nGates, time);
    if (lines[j].status.textContent !== st.text) lines[j].status.textContent = st.text;
    lines[j].item.dataset.state = st.state;
  });
}

// ================================================================= 11. the widget

function render({ model, el }) {
  const dom = buildDom(el);
  const st = {
    data: null, // see loadTrajectory
    race: null, // see loadRace; when set, data is null
    legend: [], // the legend's lines of a race (buildLegend)
    ground: true, // may the ground be drawn (see groundVisible)
    time: 0, // simulated time shown, s
    playing: false,
    lastStamp: null, // time stamp of the previous animation frame, ms
    raf: 0,
    speed: 1,
    view: "auto", // as requested; resolveView() resolves "auto"
    size: sceneSize(640, 360, 0),
    chartLayer: null, // pre-drawn chart without cursor
    axes: null,
  };
  const dpr = () => window.devicePixelRatio || 1;
  const arm = () => model.get("l") || 0.5;
  const loaded = () => Boolean(st.data || st.race);
  const tStart = () => (st.race ? st.race.t0 : st.data.t[0]);
  const tEnd = () => (st.race ? st.race.t1 : st.data.t[st.data.n - 1]);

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

  function drawChart(s) {
    const { chartW } = st.size;
    const ctx = fitCanvas(dom.chart, chartW, CHART_HEIGHT, dpr());
    if (!st.data) {
      ctx.fillStyle = "#ffffff";
      ctx.fillRect(0, 0, chartW, CHART_HEIGHT);
      return;
    }
    if (!st.chartLayer) {
      const layer = document.createElement("canvas");
      st.axes = chartAxes(st.data, chartW, CHART_HEIGHT);
      drawChartLayer(fitCanvas(layer, chartW, CHART_HEIGHT, dpr()), st.data, st.axes, chartW, CHART_HEIGHT);
      st.chartLayer = layer;
    }
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.drawImage(st.chartLayer, 0, 0);
    ctx.setTransform(dpr(), 0, 0, dpr(), 0, 0);
    drawChartCursor(ctx, st.axes, st.time, s);
  }

  function drawRace() {
    const { sceneW, sceneH } = st.size;
    const drawn = drawRaceScene(fitCanvas(dom.scene, sceneW, sceneH, dpr()), {
      race: st.race, time: st.time, W: sceneW, H: sceneH, trail: model.get("trail"),
    });
    dom.root.dataset.frame = String(racerAt(st.race.clock, st.time).i);
    dom.root.dataset.gates = String(drawn.gates);
    dom.root.dataset.racers = String(drawn.racers);
    showStatus(st.legend, st.race, st.time);
    dom.time.textContent = formatTime(st.time);
    if (document.activeElement !== dom.scrub) dom.scrub.value = String(st.time);
  }

  function draw() {
    if (st.race) return drawRace();
    const { sceneW, sceneH } = st.size;
    const view = resolveView(st.view, st.data);
    const s = st.data ? stateAt(st.data, st.time) : null;
    const drawn = drawScene(fitCanvas(dom.scene, sceneW, sceneH, dpr()), {
      data: st.data, s, time: st.time, W: sceneW, H: sceneH, l: arm(),
      weight: model.get("weight") || 1, trail: model.get("trail"), view, ground: st.ground,
    });
    drawChart(s);
    dom.root.dataset.frame = String(s ? s.i : 0);
    dom.root.dataset.ground = drawn.ground ? "shown" : "hidden";
    dom.time.textContent = st.data ? formatTime(st.time) : "t = \u2013 s";
    if (st.data && document.activeElement !== dom.scrub) dom.scrub.value = String(st.time);
    for (const v in dom.views) dom.views[v].setAttribute("aria-pressed", String(v === view));
  }

  function tick(stamp) {
    st.raf = 0;
    if (!st.playing || !loaded()) return;
    const step = advanceClock(st.time, st.speed, st.lastStamp, stamp, tEnd());
    st.time = step.time;
    st.lastStamp = stamp;
    if (step.ended) setPlaying(false);
    draw();
    if (st.playing) st.raf = requestAnimationFrame(tick);
  }

  function setPlaying(on) {
    st.playing = Boolean(on && loaded());
    showPlaying(dom, st.playing);
    st.lastStamp = null;
    if (st.playing && !st.raf) st.raf = requestAnimationFrame(tick);
    if (!st.playing && st.raf) {
      cancelAnimationFrame(st.raf);
      st.raf = 0;
    }
  }

  function seek(time) {
    if (!loaded()) return;
    setPlaying(false);
    st.time = time;
    draw();
  }

  function load() {
    st.race = loadRace(model.get("race"));
    st.data = st.race ? null : loadTrajectory(model.get("trajectory"));
    st.ground = groundVisible(st.data, arm());
    const d = loaded();
    const race = Boolean(st.race);
    dom.root.dataset.race = race ? "on" : "off";
    dom.chart.hidden = race;
    dom.viewGroup.hidden = race; // a race has one fixed view
    dom.legend.hidden = !race;
    st.legend = race ? buildLegend(dom.legend, st.race) : [];
    dom.root.dataset.nframes = String(race ? st.race.clock.n : d ? st.data.n : 0);
    dom.scrub.min = String(d ? tStart() : 0);
    dom.scrub.max = String(d ? tEnd() : 1);
    dom.scrub.disabled = !d;
    dom.play.disabled = !d;
    st.chartLayer = null;
    st.time = d ? tStart() : 0;
    setPlaying(false);
    if (d && model.get("autoplay")) setPlaying(true);
    draw();
  }

  function layout() {
    const width = model.get("width") || 640;
    dom.root.style.width = width + "px";
    st.size = sceneSize(width, model.get("height") || 360, dom.root.clientWidth);
    st.chartLayer = null;
    draw();
  }

  function setTitle() {
    const title = model.get("title") || "";
    dom.title.textContent = title;
    dom.title.style.display = title ? "" : "none";
    const what = st.race ? "Race" : "Animation";
    dom.scene.setAttribute("aria-label", title ? what + ": " + title : st.race ? "Race animation" : "Quadcopter animation");
  }

  function setSpeed() {
    st.speed = Number(model.get("speed")) || 1;
    fillSpeeds(dom.speed, st.speed);
  }

  dom.play.addEventListener("click", () => {
    if (!loaded()) return;
    if (!st.playing && st.time >= tEnd()) st.time = tStart(); // at the end: restart
    setPlaying(!st.playing);
    draw();
  });
  dom.scrub.addEventListener("input", () => seek(Number(dom.scrub.value)));
  dom.scrub.addEventListener("keydown", (ev) => {
    if (!loaded() || ev.altKey || ev.ctrlKey || ev.metaKey) return;
    const next = keyTime(ev.key, st.time, tStart(), tEnd());
    if (next === null) return;
    ev.preventDefault(); // the same steps on every browser, whatever step="any" means there
    seek(next);
    dom.scrub.value = String(st.time);
  });
  dom.speed.addEventListener("change", () => {
    st.speed = Number(dom.speed.value) || 1;
    trySave("speed", st.speed);
  });
  for (const v in dom.views) {
    dom.views[v].addEventListener("click", () => {
      st.view = v;
      trySave("view", v);
      draw();
    });
  }
  const seekChart = (ev) => {
    if (!st.data || !st.axes) return;
    seek(chartTimeAt(st.axes, ev.clientX - dom.chart.getBoundingClientRect().left, tEnd()));
  };
  let dragging = false;
  dom.chart.addEventListener("pointerdown", (ev) => {
    dragging = true;
    if (dom.chart.setPointerCapture) dom.chart.setPointerCapture(ev.pointerId);
    seekChart(ev);
  });
  dom.chart.addEventListener("pointermove", (ev) => { if (dragging) seekChart(ev); });
  dom.chart.addEventListener("pointerup", () => { dragging = false; });
  dom.chart.addEventListener("pointercancel", () => { dragging = false; });

  model.on("change:trajectory", load);
  model.on("change:race", () => { load(); setTitle(); });
  model.on("change:view", () => { st.view = model.get("view") || "auto"; draw(); });
  model.on("change:speed", setSpeed);
  model.on("change:trail", draw);
  model.on("change:l", () => { st.ground = groundVisible(st.data, arm()); draw(); });
  model.on("change:weight", draw);
  model.on("change:title", setTitle);
  model.on("change:height", layout);
  model.on("change:width", layout);

  let observer = null;
  if (typeof ResizeObserver !== "undefined") {
    let lastW = -1;
    observer = new ResizeObserver(() => {
      if (dom.root.clientWidth !== lastW) {
        lastW = dom.root.clientWidth;
        layout();
      }
    });
    observer.observe(dom.root);
  }

  st.view = model.get("view") || "auto";
  setSpeed();
  setPlaying(false);
  load();
  setTitle();
  layout();

  return () => {
    st.playing = false;
    if (st.raf) cancelAnimationFrame(st.raf);
    if (observer) observer.disconnect();
  };
}

export default { render };
