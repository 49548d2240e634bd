// Open MCT view: the body, its wheel axes and the target frame in 3-D (three), live from the quaternions.
import * as THREE from 'three';
import { getJson } from './console-api.js';
import { toSession } from './session-time.js';
import { angleBetweenDeg, eulerDeg } from './quaternion.js';

const AXIS_COLORS = [0xe5534b, 0x57ab5a, 0x539bf5]; // x red, y green, z blue
const Q_KEYS = [1, 2, 3, 4].map((i) => `attitude.q${i}`);
const TARGET_KEYS = [1, 2, 3, 4].map((i) => `attitude.target_q${i}`);

function axisLines(length, dashed) {
  const group = new THREE.Group();
  AXIS_COLORS.forEach((color, i) => {
    const end = new THREE.Vector3().setComponent(i, length);
    const geometry = new THREE.BufferGeometry().setFromPoints([new THREE.Vector3(), end]);
    const material = dashed
      ? new THREE.LineDashedMaterial({ color, dashSize: 0.08, gapSize: 0.06 })
      : new THREE.LineBasicMaterial({ color });
    const line = new THREE.Line(geometry, material);
    if (dashed) line.computeLineDistances();
    group.add(line);
    if (!dashed) {
      const cone = new THREE.Mesh(new THREE.ConeGeometry(0.035, 0.12, 12), new THREE.MeshBasicMaterial({ color }));
      cone.position.copy(end);
      cone.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), end.clone().normalize());
      group.add(cone);
    }
  });
  return group;
}

// The body: a box, its axes and one disc per wheel, on its spin axis (wheel_axes_B).
function body(wheelAxes) {
  const group = new THREE.Group();
  const box = new THREE.Mesh(
    new THREE.BoxGeometry(0.7, 0.7, 0.7),
    new THREE.MeshLambertMaterial({ color: 0x8b949e, transparent: true, opacity: 0.35 }),
  );
  const edges = new THREE.EdgesGeometry(box.geometry);
  group.add(box, new THREE.LineSegments(edges, new THREE.LineBasicMaterial({ color: 0xc9d1d9 })));
  group.add(axisLines(1.0, false));
  for (const axis of wheelAxes) {
    const a = new THREE.Vector3(...axis).normalize();
    const wheel = new THREE.Mesh(
      new THREE.CylinderGeometry(0.12, 0.12, 0.04, 32),
      new THREE.MeshLambertMaterial({ color: 0xd29922 }),
    );
    wheel.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), a);
    wheel.position.copy(a.clone().multiplyScalar(0.3)); // inside the box, on its spin axis
    const spin = new THREE.Line(
      new THREE.BufferGeometry().setFromPoints([a.clone().multiplyScalar(-0.5), a.clone().multiplyScalar(0.5)]),
      new THREE.LineBasicMaterial({ color: 0xd29922 }),
    );
    group.add(wheel, spin);
  }
  return group;
}

function attitudeView(stream, status) {
  const cleanup = [];
  return {
    show(container) {
      // Open MCT owns the element's classes: the view lives in a root of its own.
      const root = document.createElement('div');
      root.className = 'hs-attitude';
      container.append(root);
      const readout = document.createElement('div');
      readout.className = 'hs-attitude__readout';
      let renderer;
      try {
        renderer = new THREE.WebGLRenderer({ antialias: true });
      } catch (e) {
        readout.textContent = `no WebGL in this browser: ${e.message}`;
        root.append(readout);
        return;
      }
      const legend = document.createElement('div');
      legend.className = 'hs-attitude__legend';
      legend.innerHTML = '<span>— body</span><span>- - target</span>' +
        '<span class="hs-wheel">● wheels</span><span class="hs-dim">grey: inertial</span>';
      root.append(renderer.domElement, readout, legend);

      const scene = new THREE.Scene();
      scene.background = new THREE.Color(0x1b1f24);
      scene.add(new THREE.AmbientLight(0xffffff, 1.2));
      const light = new THREE.DirectionalLight(0xffffff, 1.5);
      light.position.set(2, 1, 3);
      scene.add(light);
      const inertial = new THREE.AxesHelper(1.4);
      inertial.material.transparent = true;
      inertial.material.opacity = 0.25;
      scene.add(inertial);
      const bodyFrame = body(status.wheel_axes_B || []);
      const targetFrame = axisLines(1.25, true);
      scene.add(bodyFrame, targetFrame);

      const camera = new THREE.PerspectiveCamera(40, 1, 0.1, 50);
      camera.up.set(0, 0, 1);
      camera.position.set(3.2, 2.2, 2.0);
      camera.lookAt(0, 0, 0);

      const q = [0, 0, 0, 1];
      const target = [0, 0, 0, 1];
      let pending = false;
      const render = () => {
        pending = false;
        const width = root.clientWidth, height = root.clientHeight;
        if (width === 0 || height === 0) return;
        renderer.setSize(width, height, false);
        camera.aspect = width / height;
        camera.updateProjectionMatrix();
        // three's quaternion (x, y, z, w) rotates body axes into the inertial frame.
        bodyFrame.quaternion.set(q[0], q[1], q[2], q[3]).normalize();
        targetFrame.quaternion.set(target[0], target[1], target[2], target[3]).normalize();
        renderer.render(scene, camera);
        const e = eulerDeg(q).map((v) => v.toFixed(2).padStart(7));
        readout.textContent =
          `to target ${angleBetweenDeg(q, target).toFixed(2)}°\n` +
          `euler x ${e[0]}° y ${e[1]}° z ${e[2]}°\n` +
          `q ${q.map((v) => v.toFixed(4)).join(' ')}`;
      };
      const schedule = () => {
        if (!pending) { pending = true; requestAnimationFrame(render); }
      };
      Q_KEYS.forEach((key, i) => cleanup.push(stream.subscribe(key, (s) => { q[i] = s.value; schedule(); })));
      TARGET_KEYS.forEach((key, i) => cleanup.push(stream.subscribe(key, (s) => { target[i] = s.value; schedule(); })));
      const resize = new ResizeObserver(schedule);
      resize.observe(root);
      cleanup.push(() => resize.disconnect(), () => renderer.dispose());
      // A finished session sends nothing more: start from the newest recorded attitude.
      const now = toSession(Date.now());
      getJson('/api/history', { keys: [...Q_KEYS, ...TARGET_KEYS].join(','), start: Math.max(0, now - 2), end: now + 1 })
        .then(({ samples }) => {
          Q_KEYS.forEach((k, i) => { const s = samples[k]; if (s?.length) q[i] = s[s.length - 1][1]; });
          TARGET_KEYS.forEach((k, i) => { const s = samples[k]; if (s?.length) target[i] = s[s.length - 1][1]; });
          schedule();
        })
        .catch(() => schedule());
    },
    destroy() { cleanup.forEach((f) => f()); },
  };
}

export function attitudeViewProvider(stream, status) {
  return {
    key: 'hilstation.attitude', name: 'Attitude 3-D', cssClass: 'icon-object',
    canView: (d) => d.type === 'hilstation.attitude',
    view: () => attitudeView(stream, status),
  };
}
