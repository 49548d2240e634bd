// Quaternion helpers for the console views: scalar last [q1, q2, q3, q4], as on the wire.

// 3-2-1 Euler angles [x, y, z] in degrees of the attitude q (the rotation about z, then y, then x).
export function eulerDeg([q1, q2, q3, q4]) {
  const deg = 180 / Math.PI;
  const x = Math.atan2(2 * (q4 * q1 + q2 * q3), 1 - 2 * (q1 * q1 + q2 * q2));
  const y = Math.asin(Math.max(-1, Math.min(1, 2 * (q4 * q2 - q3 * q1))));
  const z = Math.atan2(2 * (q4 * q3 + q1 * q2), 1 - 2 * (q2 * q2 + q3 * q3));
  return [x * deg, y * deg, z * deg];
}

// The angle in degrees of the rotation between the attitudes a and b.
export function angleBetweenDeg(a, b) {
  const dot = Math.abs(a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]);
  return (2 * Math.acos(Math.min(1, dot)) * 180) / Math.PI;
}
