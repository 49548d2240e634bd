// Open MCT view: the SAFE table from above: platform, target, valves firing, detail, camera.
import { apiUrl } from './console-api.js';

// docs/thesis-deviations.md "Thruster layout": bit i = valve i+1, position [m] and push direction.
const H = 0.2, L = 0.15;
const VALVES = [
  ['Lt', [-H, L], [1, 0]], ['Lb', [-H, -L], [1, 0]], ['Rt', [H, L], [-1, 0]], ['Rb', [H, -L], [-1, 0]],
  ['Bl', [-L, -H], [0, 1]], ['Br', [L, -H], [0, 1]], ['Tl', [-L, H], [0, -1]], ['Tr', [L, H], [0, -1]],
];
const KEYS = ['safe.x_m', 'safe.y_m', 'safe.theta_deg', 'safe.target_x_m', 'safe.target_y_m',
  'safe.valves_commanded', 'safe.valves_applied', 'safe.leds', 'safe.pose_age_ms'];
const TRAIL_S = 30;

// table_m of /api/status: [x, y] sizes, {x_m, y_m} or {width_m, height_m}; 3 m x 2 m if absent.
function tableSize(table) {
  if (Array.isArray(table) && table.length === 2 && table.every(Number.isFinite)) return table;
  if (table && typeof table === 'object') {
    const x = table.x_m ?? table.width_m ?? table.x, y = table.y_m ?? table.height_m ?? table.y;
    if (Number.isFinite(x) && Number.isFinite(y)) return [x, y];
  }
  return [3, 2];
}

// The whole table on the left, its detail around the target on the right.
function draw(ctx, width, height, [tw, th], s, trail, withCamera) {
  const detail = Math.min((withCamera ? height / 2 : height) - 12, width * 0.34);
  const tableWidth = width - detail - 12;
  const scale = Math.min((tableWidth - 30) / tw, (height - 40) / th);
  const px = (x, y) => [tableWidth / 2 + x * scale, height / 2 - y * scale];
  ctx.clearRect(0, 0, width, height);
  ctx.fillStyle = '#15191e';
  ctx.fillRect(0, 0, width, height);
  // Table, 0.5 m grid, origin (the virtual leader)
  const [x0, y0] = px(-tw / 2, th / 2);
  ctx.fillStyle = '#1d2a33';
  ctx.fillRect(x0, y0, tw * scale, th * scale);
  ctx.strokeStyle = '#2c3c47';
  ctx.lineWidth = 1;
  for (let x = -Math.floor(tw) / 2; x <= tw / 2; x += 0.5) line(ctx, px(x, -th / 2), px(x, th / 2));
  for (let y = -Math.floor(th) / 2; y <= th / 2; y += 0.5) line(ctx, px(-tw / 2, y), px(tw / 2, y));
  ctx.strokeStyle = '#9fb3c8';
  ctx.lineWidth = 2;
  ctx.strokeRect(x0, y0, tw * scale, th * scale);
  ctx.fillStyle = '#9fb3c8';
  ctx.font = '12px sans-serif';
  ctx.fillText(`${tw} m × ${th} m table   X →   Y ↑`, x0 + 4, y0 - 6);
  paintScene(ctx, px, scale, s, trail);
  drawDetail(ctx, width, detail, s, trail);
  return detail;
}

// Trail of the last 30 s, platform, target; px maps table metres to canvas pixels.
function paintScene(ctx, px, scale, s, trail) {
  if (Number.isFinite(s['safe.x_m'])) drawPlatform(ctx, px, scale, s);
  ctx.strokeStyle = 'rgba(120, 200, 255, 0.9)';
  ctx.lineWidth = 1.5;
  ctx.beginPath();
  trail.forEach(([x, y], i) => (i ? ctx.lineTo(...px(x, y)) : ctx.moveTo(...px(x, y))));
  ctx.stroke();
  // Target, over the platform
  if (Number.isFinite(s['safe.target_x_m'])) {
    const [tx, ty] = px(s['safe.target_x_m'], s['safe.target_y_m'] ?? 0);
    ctx.strokeStyle = '#3fb950';
    ctx.lineWidth = 2;
    line(ctx, [tx - 10, ty], [tx + 10, ty]);
    line(ctx, [tx, ty - 10], [tx, ty + 10]);
    ctx.beginPath();
    ctx.arc(tx, ty, 6, 0, 2 * Math.PI);
    ctx.stroke();
  }
}

// The platform moves centimetres on a 3 m table: a detail of +-DETAIL_M around the target.
const DETAIL_M = 0.5;
const GRID_M = 0.1;
function drawDetail(ctx, width, size, s, trail) {
  const x0 = width - size - 6, y0 = 6;
  const cx = s['safe.target_x_m'] ?? 0, cy = s['safe.target_y_m'] ?? 0;
  const scale = size / (2 * DETAIL_M);
  const px = (x, y) => [x0 + size / 2 + (x - cx) * scale, y0 + size / 2 - (y - cy) * scale];
  ctx.save();
  ctx.beginPath();
  ctx.rect(x0, y0, size, size);
  ctx.clip();
  ctx.fillStyle = '#111820';
  ctx.fillRect(x0, y0, size, size);
  ctx.strokeStyle = '#25323c';
  ctx.lineWidth = 1;
  for (let x = Math.ceil((cx - DETAIL_M) / GRID_M) * GRID_M; x <= cx + DETAIL_M; x += GRID_M) {
    line(ctx, px(x, cy - DETAIL_M), px(x, cy + DETAIL_M));
  }
  for (let y = Math.ceil((cy - DETAIL_M) / GRID_M) * GRID_M; y <= cy + DETAIL_M; y += GRID_M) {
    line(ctx, px(cx - DETAIL_M, y), px(cx + DETAIL_M, y));
  }
  paintScene(ctx, px, scale, s, trail);
  ctx.restore();
  ctx.strokeStyle = '#9fb3c8';
  ctx.lineWidth = 1;
  ctx.strokeRect(x0, y0, size, size);
  ctx.fillStyle = '#9fb3c8';
  ctx.font = '11px sans-serif';
  ctx.fillText(`±${DETAIL_M * 100} cm around the target, ${GRID_M * 100} cm grid`, x0 + 4, y0 + size - 6);
}

// Platform, heading (body x) and valves, drawn in the body frame
function drawPlatform(ctx, px, scale, s) {
  ctx.save();
  ctx.translate(...px(s['safe.x_m'], s['safe.y_m']));
  ctx.rotate((-(s['safe.theta_deg'] ?? 0) * Math.PI) / 180);
  ctx.scale(scale, -scale);
  ctx.lineWidth = 2 / scale;
  ctx.fillStyle = 'rgba(200, 210, 220, 0.25)';
  ctx.strokeStyle = '#e6edf3';
  ctx.fillRect(-H, -H, 2 * H, 2 * H);
  ctx.strokeRect(-H, -H, 2 * H, 2 * H);
  ctx.strokeStyle = '#e5534b';
  line(ctx, [0, 0], [H * 1.6, 0]);
  const commanded = s['safe.valves_commanded'] ?? 0, applied = s['safe.valves_applied'] ?? commanded;
  VALVES.forEach(([, [vx, vy], [dx, dy]], i) => {
    const on = (applied >> i) & 1, asked = (commanded >> i) & 1;
    if (on) { // the plume leaves opposite to the push
      ctx.fillStyle = 'rgba(255, 166, 0, 0.85)';
      ctx.beginPath();
      ctx.moveTo(vx, vy);
      ctx.lineTo(vx - dx * 0.18 - dy * 0.05, vy - dy * 0.18 - dx * 0.05);
      ctx.lineTo(vx - dx * 0.18 + dy * 0.05, vy - dy * 0.18 + dx * 0.05);
      ctx.fill();
    }
    ctx.fillStyle = on ? '#ffa600' : asked ? '#d29922' : '#57606a';
    ctx.fillRect(vx - 0.02, vy - 0.02, 0.04, 0.04);
  });
  ctx.restore();
}

function line(ctx, [ax, ay], [bx, by]) {
  ctx.beginPath();
  ctx.moveTo(ax, ay);
  ctx.lineTo(bx, by);
  ctx.stroke();
}

function valveText(mask) {
  return VALVES.map(([name], i) => ((mask >> i) & 1 ? name : '··')).join(' ');
}

// The camera as the daemon's tracker saw it (GET /api/camera.jpg: grey rings every blob, green the
// LEDs it matched), refreshed while the view is open; the reason instead when there is no frame.
function cameraFigure(cleanup) {
  const figure = document.createElement('figure');
  figure.className = 'hs-table__camera';
  const image = document.createElement('img');
  image.alt = 'overhead camera';
  const caption = document.createElement('figcaption');
  caption.textContent = 'overhead camera: waiting for a frame';
  figure.append(image, caption);
  let shown = null;
  let stopped = false;
  const refresh = async () => {
    try {
      const answer = await fetch(apiUrl('/api/camera.jpg'), { cache: 'no-store' });
      if (answer.ok) {
        const url = URL.createObjectURL(await answer.blob());
        image.src = url;
        if (shown) URL.revokeObjectURL(shown);
        shown = url;
        caption.textContent = 'overhead camera, as tracked: green the matched LEDs, grey other blobs';
        figure.classList.remove('hs-table__camera--none');
      } else {
        const why = (await answer.json().catch(() => ({}))).error || `HTTP ${answer.status}`;
        caption.textContent = `overhead camera: ${why}`;
        figure.classList.toggle('hs-table__camera--none', !shown);
      }
    } catch {
      caption.textContent = 'overhead camera: the console does not answer';
    }
    if (!stopped) timer = setTimeout(refresh, 250);
  };
  let timer = setTimeout(refresh, 0);
  cleanup.push(() => {
    stopped = true;
    clearTimeout(timer);
    if (shown) URL.revokeObjectURL(shown);
  });
  return figure;
}

function tableView(stream, status) {
  const cleanup = [];
  return {
    show(container) {
      // Open MCT owns the element's classes: the view lives in a root of its own.
      const root = document.createElement('div');
      root.className = 'hs-table';
      container.append(root);
      const canvas = document.createElement('canvas');
      const readout = document.createElement('div');
      readout.className = 'hs-table__readout';
      const main = document.createElement('div');
      main.className = 'hs-table__main';
      main.append(canvas);
      root.append(main, readout);
      const camera = status.kind === 'safe' ? cameraFigure(cleanup) : null;
      if (camera) main.append(camera);
      const size = tableSize(status.table_m);
      const s = {};
      const trail = [];
      let pending = false;
      const render = () => {
        pending = false;
        const width = canvas.clientWidth, height = canvas.clientHeight;
        if (!width || !height) return;
        const dpr = window.devicePixelRatio || 1;
        canvas.width = width * dpr;
        canvas.height = height * dpr;
        const ctx = canvas.getContext('2d');
        ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
        const detail = draw(ctx, width, height, size, s, trail, camera !== null);
        if (camera) { // under the detail, as wide
          Object.assign(camera.style, { left: `${width - detail - 6}px`, top: `${detail + 12}px`,
            width: `${detail}px`, height: `${height - detail - 18}px` });
        }
        const f = (k, d) => (Number.isFinite(s[k]) ? s[k].toFixed(d) : '–');
        const ex = s['safe.x_m'] - s['safe.target_x_m'], ey = s['safe.y_m'] - s['safe.target_y_m'];
        readout.textContent =
          `x ${f('safe.x_m', 3)} m  y ${f('safe.y_m', 3)} m  θ ${f('safe.theta_deg', 1)}°` +
          `   target ${f('safe.target_x_m', 2)}, ${f('safe.target_y_m', 2)} m` +
          `   |error| ${Number.isFinite(ex) ? (Math.hypot(ex, ey) * 1000).toFixed(0) : '–'} mm\n` +
          `valves ${valveText(s['safe.valves_applied'] ?? s['safe.valves_commanded'] ?? 0)}` +
          `   LEDs ${f('safe.leds', 0)}   pose age ${f('safe.pose_age_ms', 0)} ms`;
      };
      const schedule = () => {
        if (!pending) { pending = true; requestAnimationFrame(render); }
      };
      for (const key of KEYS) {
        cleanup.push(stream.subscribe(key, (sample) => {
          s[key] = sample.value;
          if (key === 'safe.y_m' && Number.isFinite(s['safe.x_m'])) {
            trail.push([s['safe.x_m'], sample.value, sample.t]);
            while (trail.length && trail[0][2] < sample.t - TRAIL_S) trail.shift();
          }
          schedule();
        }));
      }
      const resize = new ResizeObserver(schedule);
      resize.observe(main);
      cleanup.push(() => resize.disconnect());
      schedule();
    },
    destroy() { cleanup.forEach((f) => f()); },
  };
}

export function tableViewProvider(stream, status) {
  return {
    key: 'hilstation.table', name: 'SAFE table', cssClass: 'icon-object',
    canView: (d) => d.type === 'hilstation.table',
    view: () => tableView(stream, status),
  };
}
