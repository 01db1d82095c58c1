// What the player makes of a payload: `node tests/js/read_payload.mjs < payload.json`,
// where the JSON is {payload, l, times, source}, or {race, times} for a race payload;
// prints the player's reading as JSON.
// source (optional) is the module's text as the widget ships it, else player.js is read.
// Used by tests/test_widgets.py to check the front end against the Python side.
import { readFileSync } from "node:fs";

import { loadPlayer } from "./load_player.mjs";

const { payload, l, times, source, race } = JSON.parse(readFileSync(0, "utf8"));
const P = await loadPlayer(source);
if (race) {
  // a race payload: per racer, its state, gates passed and timer line at each time
  const r = P.loadRace(race);
  const racers = r.racers.map((x) => ({
    n: x.n, color: x.color, lapTime: x.lapTime, crashTime: x.crashTime,
    states: times.map((time) => P.racerAt(x, time)),
    passed: times.map((time) => P.passedGates(x.gateTimes, r.nGates, time)),
    status: times.map((time) => P.racerStatus(x, r.nGates, time)),
  }));
  process.stdout.write(JSON.stringify({ nGates: r.nGates, t0: r.t0, t1: r.t1, bounds: r.bounds, racers }));
  process.exit(0);
}
const data = P.loadTrajectory(payload);
const c = data.cloud;
const out = {
  n: data.n,
  bounds: data.bounds,
  ground: P.groundVisible(data, l),
  view: P.resolveView("auto", data),
  states: times.map((time) => P.stateAt(data, time)),
  cloud: c ? { m: c.m, total: c.total, y: Array.from(c.y), z: Array.from(c.z), phi: Array.from(c.phi) } : null,
};
process.stdout.write(JSON.stringify(out));
