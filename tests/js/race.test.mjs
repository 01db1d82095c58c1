// Unit tests of the player's race parts (quad2d/widgets/player.js, section "a race"): `node --test tests/js/`.
import assert from "node:assert/strict";
import { test } from "node:test";

import { loadPlayer, recordingContext } from "./load_player.mjs";

const P = await loadPlayer();

function linspace(a, b, n) {
  return Array.from({ length: n }, (_, i) => a + ((b - a) * i) / (n - 1));
}

// Two vertical gates at y = 0 and y = 3 (1 m openings at z = 1.5, flown to +y), like racing.py sends them.
const TRACK = {
  name: "pair",
  post_radius: 0.05,
  arena: [-10, 10, 10],
  start: [-2, 1.5],
  gates: [
    { center: [0, 1.5], normal: [1, 0], width: 1, posts: [[0, 1], [0, 2]] },
    { center: [3, 1.5], normal: [1, 0], width: 1, posts: [[3, 1], [3, 2]] },
  ],
};

// A racer sliding level along z = 1.5 at speed (m/s) from y = -1, sampled n times over its own duration.
function slider(name, color, speed, n, extra = {}) {
  const t = linspace(0, 5 / speed, n);
  return {
    name, color, l: 0.25, t, y: t.map((v) => -1 + speed * v), z: t.map(() => 1.5), phi: t.map(() => 0),
    gate_times: [1 / speed, 4 / speed], lap_time: 4 / speed, crash_time: null, ...extra,
  };
}

const FAST = "#0072B2";
const SLOW = "#D55E00";
const race = () => P.loadRace({ track: TRACK, racers: [slider("fast", FAST, 5, 11), slider("slow", SLOW, 2.5, 26)] });

test("loadRace keeps each racer on its own times, and the whole race's time span", () => {
  const r = race();
  assert.equal(r.racers.length, 2);
  assert.equal(r.nGates, 2);
  assert.deepEqual(r.racers.map((x) => x.n), [11, 26]);
  assert.equal(r.t0, 0);
  assert.equal(r.t1, 2); // the slow racer's 5 m at 2.5 m/s
  assert.equal(r.clock.name, "slow", "the frames count the samples of the racer that flies longest");
  assert.deepEqual(r.racers.map((x) => x.lapTime), [0.8, 1.6]);
  assert.equal(r.racers[0].crashTime, null);
});

test("loadRace's box holds every post with its radius, every path with the arm, and the ground", () => {
  const b = race().bounds;
  assert.equal(b.zmin, 0, "the ground z = 0");
  assert.ok(b.zmax >= 2.05 - 1e-12, "the top posts with their radius");
  assert.ok(b.ymin <= -1 - 0.25 + 1e-12, "the start of the paths, with the arm");
  assert.ok(b.ymax >= 4 + 0.25 - 1e-12, "the end of the paths, with the arm");
});

test("loadRace gives null with no racer, or no racer with samples", () => {
  assert.equal(P.loadRace(null), null);
  assert.equal(P.loadRace({}), null);
  assert.equal(P.loadRace({ track: TRACK, racers: [] }), null);
  assert.equal(P.loadRace({ track: TRACK, racers: [{ name: "x", t: [] }] }), null);
});

test("racerAt interpolates each racer on its own grid and holds it at its ends", () => {
  const [fast, slow] = race().racers;
  // fast: samples every 0.1 s; slow: every 0.08 s; both are straight lines, so interpolation is exact
  for (const time of [0, 0.05, 0.33, 0.79, 0.999]) {
    assert.ok(Math.abs(P.racerAt(fast, time).y - (-1 + 5 * time)) < 1e-12, `fast at ${time}`);
    assert.ok(Math.abs(P.racerAt(slow, time).y - (-1 + 2.5 * time)) < 1e-12, `slow at ${time}`);
  }
  assert.equal(P.racerAt(fast, 0.33).i, 3);
  assert.equal(P.racerAt(slow, 0.33).i, 4);
  // the fast racer has stopped at t = 1 s: held at its last sample while the slow one flies on
  for (const time of [1, 1.5, 2, 9]) {
    const s = P.racerAt(fast, time);
    assert.deepEqual([s.i, s.y, s.held], [10, 4, true]);
  }
  assert.equal(P.racerAt(slow, 1.5).held, false);
  assert.ok(Math.abs(P.racerAt(slow, 1.5).y - 2.75) < 1e-12);
  // before its first sample a racer waits there
  const late = P.loadRace({ track: TRACK, racers: [slider("late", FAST, 5, 11, { t: linspace(0.5, 1.5, 11) })] }).racers[0];
  assert.deepEqual([P.racerAt(late, 0).y, P.racerAt(late, 0).held], [-1, false]);
});

test("passedGates lists the gates passed by a time in the lap being flown", () => {
  const times = [0.2, 0.8, 1.4, 2.0, 2.6]; // 2 gates: lap 1 ends at 0.8, lap 2 at 2.0
  assert.deepEqual(P.passedGates(times, 2, 0), []);
  assert.deepEqual(P.passedGates(times, 2, 0.19), []);
  assert.deepEqual(P.passedGates(times, 2, 0.2), [0], "a gate counts from its pass time on");
  assert.deepEqual(P.passedGates(times, 2, 0.5), [0]);
  assert.deepEqual(P.passedGates(times, 2, 0.8), [0, 1]);
  assert.deepEqual(P.passedGates(times, 2, 1.2), [0, 1], "a finished lap stays marked until the next gate");
  assert.deepEqual(P.passedGates(times, 2, 1.5), [0], "the next lap starts again");
  assert.deepEqual(P.passedGates(times, 2, 99), [0]);
  assert.deepEqual(P.passedGates([], 4, 5), []);
  assert.deepEqual(P.passedGates([0.1, 0.2, 0.3], 4, 0.25), [0, 1]);
});

test("racerStatus: gates so far, then the lap time; a crash or an early stop says so", () => {
  const [fast, slow] = race().racers;
  assert.deepEqual(P.racerStatus(fast, 2, 0), { state: "racing", text: "0/2 gates" });
  assert.deepEqual(P.racerStatus(fast, 2, 0.5), { state: "racing", text: "1/2 gates" });
  assert.deepEqual(P.racerStatus(fast, 2, 0.8), { state: "finished", text: "lap 0.80 s" });
  assert.deepEqual(P.racerStatus(fast, 2, 2), { state: "finished", text: "lap 0.80 s" });
  assert.deepEqual(P.racerStatus(slow, 2, 0.8), { state: "racing", text: "1/2 gates" });
  const crashed = P.loadRace({ track: TRACK, racers: [slider("c", FAST, 5, 11, { gate_times: [0.2], lap_time: null, crash_time: 0.55 })] }).racers[0];
  assert.equal(P.racerStatus(crashed, 2, 0.5).text, "1/2 gates");
  assert.deepEqual(P.racerStatus(crashed, 2, 0.55), { state: "crashed", text: "crashed at 0.55 s" });
  const short = P.loadRace({ track: TRACK, racers: [slider("s", FAST, 5, 11, { gate_times: [0.2], lap_time: null })] }).racers[0];
  assert.equal(P.racerStatus(short, 2, 0.9).state, "racing");
  assert.deepEqual(P.racerStatus(short, 2, 1), { state: "stopped", text: "stopped, 1/2 gates" });
});

test("raceCamera shows every post and every path in the scene, below the time band", () => {
  const r = race();
  for (const [W, H] of [[640, 440], [300, 600], [1200, 200]]) {
    const map = P.screenMap(P.raceCamera(r, W, H, 20), W, H);
    const points = r.gates.flatMap((g) => g.posts).concat(r.racers.flatMap((x) => x.y.map((y, i) => [y, x.z[i]])));
    for (const [y, z] of points.concat([[0, 0]])) {
      const [px, py] = [map.X(y), map.Y(z)];
      assert.ok(px > 0 && px < W && py > 20 && py < H, `(${y}, ${z}) at (${px}, ${py}) in ${W} x ${H}`);
    }
  }
});

// The calls that drew a gate's parts: post discs (arc + fill in the gate colour) and thick opening parts.
function discs(ctx) {
  return ctx.calls.filter((c) => c.name === "arc" && c.fillStyle === P.COLORS.gate);
}
function marks(ctx, color) {
  return ctx.calls.filter((c) => c.name === "stroke" && c.strokeStyle === color).length;
}

test("drawRaceScene draws both posts of every gate as discs of the posts' radius", () => {
  const r = race();
  const ctx = recordingContext();
  const drawn = P.drawRaceScene(ctx, { race: r, time: 0, W: 640, H: 440, trail: null });
  assert.deepEqual(drawn, { gates: 2, racers: 2 });
  const d = discs(ctx);
  assert.equal(d.length, 4);
  const k = P.raceCamera(r, 640, 440, 20).scale;
  for (const c of d) assert.ok(Math.abs(c.args[2] - Math.max(2.5, 0.05 * k)) < 1e-9);
  assert.ok(ctx.calls.some((c) => c.name === "fillText" && c.args[0] === "t = 0.00 s"));
  assert.ok(ctx.calls.some((c) => c.name === "fillText" && c.args[0] === "1") && ctx.calls.some((c) => c.name === "fillText" && c.args[0] === "2"));
});

test("drawRaceScene marks a gate in a racer's colour once that racer has passed it", () => {
  const r = race();
  // before any pass: each racer's colour strokes only its trail and its vehicle (2 strokes)
  const count = (time) => {
    const ctx = recordingContext();
    P.drawRaceScene(ctx, { race: r, time, W: 640, H: 440, trail: null });
    return [marks(ctx, FAST), marks(ctx, SLOW)];
  };
  const [fast0, slow0] = count(0.1);
  assert.deepEqual(count(0.3), [fast0 + 1, slow0], "fast passed gate 1 at 0.2 s; slow not yet (0.4 s)");
  assert.deepEqual(count(0.5), [fast0 + 1, slow0 + 1]);
  assert.deepEqual(count(1.0), [fast0 + 2, slow0 + 1], "fast has passed both gates");
  assert.deepEqual(count(2.0), [fast0 + 2, slow0 + 2]);
});

test("drawRaceScene draws a trail of the last seconds asked for", () => {
  const r = race();
  const trailPoints = (trail) => {
    const ctx = recordingContext();
    P.drawRaceScene(ctx, { race: r, time: 1, W: 640, H: 440, trail });
    // the slow racer's trail: its longest stroke, counted in points from its moveTo
    let longest = 0;
    ctx.calls.forEach((c, i) => {
      if (c.name !== "stroke" || c.strokeStyle !== SLOW) return;
      let j = i;
      while (ctx.calls[j].name !== "moveTo") j--;
      longest = Math.max(longest, i - j);
    });
    return longest;
  };
  assert.ok(trailPoints(null) >= 13, "all 13 samples up to t = 1 s");
  assert.ok(trailPoints(0.25) < trailPoints(null));
});
