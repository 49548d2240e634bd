// The daemon's console API (docs/console.md): token, JSON requests, commands and one shared WebSocket.

const token = new URLSearchParams(window.location.search).get('token');

// A path of the API with the page's token (if any) added as ?token=.
export function apiUrl(path, params = {}) {
  const url = new URL(path, window.location.href);
  for (const [k, v] of Object.entries(params)) url.searchParams.set(k, String(v));
  if (token) url.searchParams.set('token', token);
  return url.toString();
}

export async function getJson(path, params) {
  const answer = await fetch(apiUrl(path, params), { cache: 'no-store' });
  if (!answer.ok) throw new Error(`${path}: HTTP ${answer.status}`);
  return answer.json();
}

// POST /api/command: resolves to the server's answer ({ok, t_s} or {ok: false, error}).
export async function sendCommand(text) {
  let answer;
  try {
    answer = await fetch(apiUrl('/api/command'), {
      method: 'POST',
      headers: { 'Content-Type': 'application/json' },
      body: JSON.stringify({ command: text }),
    });
  } catch (e) {
    return { ok: false, error: `console unreachable (${e.message})` };
  }
  try {
    return await answer.json();
  } catch {
    return { ok: false, error: `HTTP ${answer.status}` };
  }
}

// One WebSocket for every subscriber: counts subscriptions per key, resubscribes after a
// reconnect, hands each sample {key, t, value} to the listeners of its key. Only the keys of the
// dictionary are asked for (the server refuses a whole subscribe message with an unknown key).
export class SampleStream {
  constructor(dictionary) {
    this.known = new Set(dictionary.points.map((p) => p.key));
    this.listeners = new Map(); // key -> Set of callbacks
    this.socket = null;
    this.dropped = 0;
    this.connected = false;
    this.onStateChange = () => {};
    this.connect();
  }

  connect() {
    const url = new URL(apiUrl('/ws'));
    url.protocol = url.protocol === 'https:' ? 'wss:' : 'ws:';
    const socket = new WebSocket(url);
    this.socket = socket;
    socket.onopen = () => {
      this.connected = true;
      this.onStateChange();
      const keys = [...this.listeners.keys()];
      if (keys.length) socket.send(JSON.stringify({ subscribe: keys }));
    };
    socket.onmessage = (message) => this.receive(JSON.parse(message.data));
    socket.onclose = () => {
      this.connected = false;
      this.onStateChange();
      setTimeout(() => this.connect(), 2000);
    };
  }

  receive(message) {
    if (Array.isArray(message)) {
      for (const sample of message) {
        const callbacks = this.listeners.get(sample.key);
        if (callbacks) for (const callback of callbacks) callback(sample);
      }
    } else if (message.dropped !== undefined) {
      this.dropped = message.dropped;
      this.onStateChange();
    } else if (message.error) {
      console.warn('console WebSocket:', message.error);
    }
  }

  send(message) {
    if (this.socket.readyState === WebSocket.OPEN) this.socket.send(JSON.stringify(message));
  }

  // Returns the function that ends this subscription.
  subscribe(key, callback) {
    if (!this.known.has(key)) {
      console.warn(`console: no point ${key} in this session`);
      return () => {};
    }
    let callbacks = this.listeners.get(key);
    if (!callbacks) {
      callbacks = new Set();
      this.listeners.set(key, callbacks);
      this.send({ subscribe: [key] });
    }
    callbacks.add(callback);
    return () => {
      callbacks.delete(callback);
      if (callbacks.size === 0 && this.listeners.get(key) === callbacks) {
        this.listeners.delete(key);
        this.send({ unsubscribe: [key] });
      }
    };
  }
}
