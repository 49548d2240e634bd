// Open MCT plugin: the session points as objects, their history and live samples, the band.
import { getJson } from './console-api.js';
import { toSession, toUtc } from './session-time.js';
import { eulerDeg } from './quaternion.js';
import { AXES, errorHistory, errorKey, subscribeError } from './attitude-error.js';

export const NS = 'hilstation';
export const POINT_TYPE = 'hilstation.point';
export const id = (key) => ({ namespace: NS, key });
const SETTLE_BAND_DEG = 0.5; // [session] settle_band_deg of the shipped RWA files
const EULER = /^attitude\.euler_([xyz])_deg$/;
const ERROR = /^attitude\.error_([xyz])_deg$/;
export const hasAttitude = (dictionary) => dictionary.points.some((p) => p.key === 'attitude.target_q4');
// The page's own points, not the server's: the attitude error to the target (RWA).
export const derivedPoints = (dictionary) => (hasAttitude(dictionary)
  ? AXES.map((a) => ({ key: errorKey(a), name: `Attitude error ${a} (3-2-1)`, unit: 'deg', format: 'float' }))
  : []);

function pointObject(point) {
  const value = { key: 'value', name: point.name, hints: { range: 1 } };
  if (point.unit) value.unit = point.unit;
  if (point.format === 'string') value.format = 'string';
  return {
    identifier: id(point.key),
    name: point.name, // Open MCT adds the unit where it shows the name
    type: POINT_TYPE,
    location: `${NS}:points`,
    telemetry: {
      values: [
        { key: 'utc', source: 'utc', name: 'Time', format: 'utc', hints: { domain: 1 } },
        { key: 't', name: 'Session time', unit: 's', hints: {} },
        value,
      ],
    },
  };
}

const datum = (t, value) => ({ utc: toUtc(t), t, value });

// The band follows the target: the Euler angles of the newest target quaternion +- 0.5 deg.
class SettleBand {
  constructor(stream) {
    this.center = [0, 0, 0];
    this.listeners = new Set();
    const q = [0, 0, 0, 1];
    [1, 2, 3, 4].forEach((i) =>
      stream.subscribe(`attitude.target_q${i}`, (s) => {
        q[i - 1] = s.value;
        if (i === 4) this.update(eulerDeg(q));
      }),
    );
  }
  update(center) {
    if (center.every((c, i) => Math.abs(c - this.center[i]) < 0.01)) return;
    this.center = center;
    for (const listener of this.listeners) listener();
  }
  limits(axis, centered) {
    const c = centered ? 0 : this.center['xyz'.indexOf(axis)];
    const line = (v) => ({ color: 'yellow', value: v });
    return { WARNING: { low: line(c - SETTLE_BAND_DEG), high: line(c + SETTLE_BAND_DEG) } };
  }
}

// objects: extra domain objects (plots, views, layouts) by key, shown in the tree as `folders`.
export function HilstationPlugin({ dictionary, stream, objects, folders }) {
  return function install(openmct) {
    const all = new Map();
    const derived = derivedPoints(dictionary);
    const points = [...dictionary.points, ...derived];
    for (const point of points) all.set(point.key, pointObject(point));
    for (const [key, object] of Object.entries(objects)) all.set(key, { identifier: id(key), ...object });
    all.set('points', {
      identifier: id('points'), name: 'Telemetry points', type: 'folder', location: `${NS}:root`,
      composition: points.map((p) => id(p.key)),
    });
    all.set('root', {
      identifier: id('root'), name: 'hilstation session', type: 'folder', location: 'ROOT',
      composition: [...folders.map(id), id('points')],
    });

    openmct.types.addType(POINT_TYPE, {
      name: 'hilstation telemetry point', cssClass: 'icon-telemetry', creatable: false,
    });
    openmct.objects.addRoot(id('root'));
    openmct.objects.addProvider(NS, {
      get: (identifier) => Promise.resolve(structuredClone(all.get(identifier.key))),
    });

    const band = hasAttitude(dictionary) ? new SettleBand(stream) : null;
    const isPoint = (d) => d.type === POINT_TYPE;
    const errorAxis = (d) => ERROR.exec(d.identifier.key)?.[1];
    const bandAxis = (d) => (EULER.exec(d.identifier.key) || ERROR.exec(d.identifier.key))?.[1];
    openmct.telemetry.addProvider({
      supportsRequest: isPoint,
      async request(domainObject, options) {
        const key = domainObject.identifier.key;
        const latest = options.strategy === 'latest'; // e.g. size 1: the newest, not a thinned one
        const end = toSession(options.end);
        const start = Math.max(0, latest ? end - 5 : toSession(options.start));
        if (end < 0) return [];
        const range = [start.toFixed(3), end.toFixed(3), latest ? 5000 : options.size || 5000];
        const samples = errorAxis(domainObject)
          ? await errorHistory(errorAxis(domainObject), ...range)
          : ((await getJson('/api/history', { keys: key, start: range[0], end: range[1], max: range[2] }))
            .samples[key] || []);
        const data = samples.map(([t, v]) => datum(t, v));
        return latest ? data.slice(-1) : data;
      },
      supportsSubscribe: isPoint,
      subscribe: (domainObject, callback) => (errorAxis(domainObject)
        ? subscribeError(stream, errorAxis(domainObject), (t, v) => callback(datum(t, v)))
        : stream.subscribe(domainObject.identifier.key, (s) => callback(datum(s.t, s.value)))),
      supportsLimits: (d) => band !== null && isPoint(d) && bandAxis(d) !== undefined,
      getLimits: (domainObject) => ({
        limits: async () => band.limits(bandAxis(domainObject), errorAxis(domainObject) !== undefined),
      }),
      subscribeToLimits(domainObject, callback) {
        const listener = () => callback(band.limits(bandAxis(domainObject), errorAxis(domainObject) !== undefined));
        band.listeners.add(listener);
        return () => band.listeners.delete(listener);
      },
      // The band is drawn as limit lines; a sample outside it is not an alarm (the slew starts
      // outside by design), so no sample is marked.
      getLimitEvaluator: () => ({ evaluate: () => undefined }),
    });
  };
}
