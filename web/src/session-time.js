// Session time (s, the daemon's t) <-> Open MCT's UTC time system (ms): one offset, fixed at start.

let epochMs = null;

// Sets the offset from a status answer: the session started t_s seconds before it was received.
export function anchorSessionTime(status) {
  if (epochMs === null) epochMs = Date.now() - status.t_s * 1000;
}

export const toUtc = (t_s) => epochMs + t_s * 1000;
export const toSession = (utc_ms) => (utc_ms - epochMs) / 1000;
