// The default console of each session kind: overlay plots and views in one flexible layout.
import { id, NS } from './telemetry-plugin.js';

const has = (dictionary, key) => dictionary.points.some((p) => p.key === key);
const matching = (dictionary, regex) => dictionary.points.map((p) => p.key).filter((k) => regex.test(k));

function plot(name, yLabel, keys, { band = false, range = null } = {}) {
  return {
    name,
    type: 'telemetry.plot.overlay',
    location: `${NS}:plots`,
    composition: keys.map(id),
    configuration: {
      series: keys.map((key) => ({ identifier: id(key), limitLines: band, markers: false })),
      yAxis: range ? { label: yLabel, autoscale: false, range } : { label: yLabel },
      legend: { position: 'top', valueToShowWhenCollapsed: 'nearestValue' },
    },
  };
}

const view = (name, type) => ({ name, type, location: `${NS}:root` });

// columns: [[percent, [[key, percent], ...]], ...]
function flexible(name, columns) {
  let n = 0;
  const containers = columns.map(([size, frames]) => ({
    id: `column-${++n}`,
    size,
    frames: frames.map(([key, frameSize]) => ({
      id: `frame-${key}`, domainObjectIdentifier: id(key), size: frameSize, noFrame: false,
    })),
  }));
  return {
    name,
    type: 'flexible-layout',
    location: `${NS}:root`,
    composition: columns.flatMap(([, frames]) => frames.map(([key]) => id(key))),
    configuration: { containers, rowsLayout: false },
  };
}

function rwa(dictionary) {
  const objects = {
    'plot.euler': plot('Euler angles (3-2-1), ±0.5° settle band', 'deg',
      matching(dictionary, /^attitude\.euler_/), { band: true }),
    'plot.error': plot('Attitude error to the target (3-2-1), ±0.5° band', 'deg',
      ['x', 'y', 'z'].map((a) => `attitude.error_${a}_deg`), { band: true, range: { min: -2, max: 2 } }),
    'plot.rate_error': plot('Rate error', 'rad/s', matching(dictionary, /^attitude\.rate_error_/)),
    'plot.rho': plot('Adaptive gain rho', 'rho', ['attitude.rho']),
    'plot.wheel_speed': plot('Wheel speeds', 'rad/s', matching(dictionary, /^wheel\d+\.speed_rad_s$/)),
    'plot.wheel_voltage': plot('Wheel voltages', 'V', matching(dictionary, /^wheel\d+\.voltage_V$/)),
    'plot.rtt': plot('Link round trip, p50', 'ms', ['link.rtt_ms']),
    'plot.wake': plot('Loop wake latency', 'µs', ['loop.wake_latency_us']),
    'view.attitude': view('Attitude 3-D', 'hilstation.attitude'),
    'view.events': view('Events', 'hilstation.events'),
  };
  objects.layout = flexible('RWA console', [
    [38, [['plot.euler', 28], ['plot.error', 28], ['plot.rate_error', 22], ['plot.rho', 22]]],
    [34, [['plot.wheel_speed', 28], ['plot.wheel_voltage', 28], ['plot.rtt', 22], ['plot.wake', 22]]],
    [28, [['view.attitude', 55], ['view.events', 45]]],
  ]);
  return objects;
}

function safe(dictionary) {
  const objects = {
    'plot.error': plot('Position error on the table', 'm', ['safe.error_x_m', 'safe.error_y_m']),
    'plot.position': plot('Pose x, y', 'm', ['safe.x_m', 'safe.y_m']),
    'plot.heading': plot('Heading', 'deg', ['safe.theta_deg']),
    'plot.rtt': plot('Link round trip, p50', 'ms', ['link.rtt_ms']),
    'plot.wake': plot('Loop wake latency', 'µs', ['loop.wake_latency_us']),
    'view.table': view('SAFE table', 'hilstation.table'),
    'view.events': view('Events', 'hilstation.events'),
  };
  if (has(dictionary, 'safe.force_x_N')) {
    objects['plot.force'] = plot('Body force command', 'N', ['safe.force_x_N', 'safe.force_y_N']);
  }
  objects.layout = flexible('SAFE console', [
    [56, [['view.table', 64], ['view.events', 36]]],
    [44, [['plot.error', 24], ['plot.position', 19], ['plot.heading', 19], ['plot.rtt', 19], ['plot.wake', 19]]],
  ]);
  return objects;
}

// The objects of the session's console and the keys listed under the root folder.
export function consoleObjects(dictionary) {
  const objects = dictionary.kind === 'safe' ? safe(dictionary) : rwa(dictionary);
  const plots = Object.keys(objects).filter((k) => k.startsWith('plot.'));
  objects.plots = { name: 'Plots', type: 'folder', location: `${NS}:root`, composition: plots.map(id) };
  const views = Object.keys(objects).filter((k) => k.startsWith('view.'));
  return { objects, folders: ['layout', ...views, 'plots'] };
}
