// The attitude error to the target: q_e = conj(q_target) ⊗ q as 3-2-1 Euler angles [deg].
import { getJson } from './console-api.js';
import { eulerDeg } from './quaternion.js';

export const AXES = ['x', 'y', 'z'];
export const errorKey = (axis) => `attitude.error_${axis}_deg`;
const Q = [1, 2, 3, 4].map((i) => `attitude.q${i}`);
const T = [1, 2, 3, 4].map((i) => `attitude.target_q${i}`);

// Hamilton product a ⊗ b of scalar-last quaternions.
function multiply([a1, a2, a3, a4], [b1, b2, b3, b4]) {
  return [
    a4 * b1 + b4 * a1 + a2 * b3 - a3 * b2,
    a4 * b2 + b4 * a2 + a3 * b1 - a1 * b3,
    a4 * b3 + b4 * a3 + a1 * b2 - a2 * b1,
    a4 * b4 - a1 * b1 - a2 * b2 - a3 * b3,
  ];
}

export function errorEulerDeg(q, target) {
  const e = multiply([-target[0], -target[1], -target[2], target[3]], q);
  return eulerDeg(e[3] < 0 ? e.map((v) => -v) : e); // the short way round
}

// [[t, value], ...] of one error axis from the recorded quaternions between start and end [s].
export async function errorHistory(axis, start, end, max) {
  const { samples } = await getJson('/api/history', { keys: [...Q, ...T].join(','), start, end, max });
  const targets = new Map();
  const at = (keys, i) => keys.map((k) => samples[k]?.[i]?.[1]);
  (samples[T[0]] || []).forEach(([t], i) => targets.set(t, at(T, i)));
  const k = AXES.indexOf(axis);
  const out = [];
  (samples[Q[0]] || []).forEach(([t], i) => {
    const q = at(Q, i), target = targets.get(t);
    if (target && q.every(Number.isFinite) && target.every(Number.isFinite)) out.push([t, errorEulerDeg(q, target)[k]]);
  });
  return out;
}

// Calls back (t, value) of one error axis for every cycle whose eight components have arrived.
export function subscribeError(stream, axis, callback) {
  const k = AXES.indexOf(axis);
  const latest = new Map(); // key -> [t, value]
  const keys = [...Q, ...T];
  const onSample = (s) => {
    latest.set(s.key, [s.t, s.value]);
    if (keys.every((key) => latest.get(key)?.[0] === s.t)) {
      const values = keys.map((key) => latest.get(key)[1]);
      callback(s.t, errorEulerDeg(values.slice(0, 4), values.slice(4))[k]);
      latest.clear();
    }
  };
  const ends = keys.map((key) => stream.subscribe(key, onSample));
  return () => ends.forEach((end) => end());
}
