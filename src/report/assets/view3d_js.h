#pragma once
// The 3D view of report.html (a tiny canvas renderer), inlined into the page.
namespace rolypoly::report::assets {
inline constexpr const char* kView3dJs = R"JS(
// A tiny canvas renderer: orthographic, painter's algorithm with back faces culled, flat
// shading. Drag to turn.
(function () {
  const D = JSON.parse(document.getElementById('toy-data').textContent);
  const canvas = document.getElementById('view3d');
  const ctx = canvas.getContext('2d');
  let yaw = 0.6, pitch = 0.35, dragging = false, lx = 0, ly = 0;
  const colour = (f) => {
    const t = Math.max(0, Math.min(1, (f - D.fmin) / Math.max(1e-9, D.fmax - D.fmin)));
    return [Math.round(40 + 200 * t), Math.round(110 + 40 * Math.sin(Math.PI * t)), Math.round(230 - 190 * t)];
  };
  const parts = D.parts.map((p) => ({ v: p.v, t: p.t, f: p.f, alpha: p.alpha }));
  let painted = 0;
  function draw() {
    const w = canvas.width, h = canvas.height;
    ctx.fillStyle = '#f7f7f4';
    ctx.fillRect(0, 0, w, h);
    const cy = Math.cos(yaw), sy = Math.sin(yaw), cp = Math.cos(pitch), sp = Math.sin(pitch);
    const c = D.center, s = 0.8 * Math.min(w, h) / D.size;
    const view = (x, y, z) => {
      x -= c[0]; y -= c[1]; z -= c[2];
      const x1 = cy * x - sy * y, y1 = sy * x + cy * y;
      return [x1, cp * z - sp * y1, sp * z + cp * y1];  // screen x, screen y (up), depth (away)
    };
    const tris = [];
    for (const p of parts) {
      const q = [];
      for (let i = 0; i < p.v.length; i += 3) q.push(view(p.v[i], p.v[i + 1], p.v[i + 2]));
      for (let i = 0; i < p.t.length; i += 3) {
        const a = q[p.t[i]], b = q[p.t[i + 1]], d = q[p.t[i + 2]];
        const ux = b[0] - a[0], uy = b[1] - a[1], uz = b[2] - a[2];
        const vx = d[0] - a[0], vy = d[1] - a[1], vz = d[2] - a[2];
        const nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
        const len = Math.hypot(nx, ny, nz) || 1;
        // Back faces of opaque parts are hidden by their front: drawing them only lets the
        // painter's sort get the rim wrong.
        if (p.alpha >= 1 && nz >= 0) continue;
        const shade = 0.35 + 0.65 * Math.abs(0.3 * nx / len + 0.5 * ny / len - 0.8 * nz / len);
        tris.push({ a, b, d, depth: a[2] + b[2] + d[2], shade, f: p.f[i / 3], alpha: p.alpha });
      }
    }
    tris.sort((x, y) => y.depth - x.depth);
    painted = tris.length;
    const X = (p) => w / 2 + s * p[0], Y = (p) => h / 2 - s * p[1];
    for (const t of tris) {
      const [r, g, b] = colour(t.f);
      ctx.fillStyle = `rgba(${Math.round(r * t.shade)},${Math.round(g * t.shade)},${Math.round(b * t.shade)},${t.alpha})`;
      ctx.beginPath();
      ctx.moveTo(X(t.a), Y(t.a));
      ctx.lineTo(X(t.b), Y(t.b));
      ctx.lineTo(X(t.d), Y(t.d));
      ctx.closePath();
      ctx.fill();
    }
    // The axis and the centre of mass, always in front.
    const a0 = view(0, 0, 0), a1 = view(0, 0, D.top);
    ctx.strokeStyle = 'rgba(0,0,0,0.5)';
    ctx.setLineDash([4, 4]);
    ctx.beginPath(); ctx.moveTo(X(a0), Y(a0)); ctx.lineTo(X(a1), Y(a1)); ctx.stroke();
    ctx.setLineDash([]);
    const m = view(D.cm[0], D.cm[1], D.cm[2]);
    ctx.fillStyle = '#d00'; ctx.strokeStyle = '#fff'; ctx.lineWidth = 2;
    ctx.beginPath(); ctx.arc(X(m), Y(m), 6, 0, 2 * Math.PI); ctx.fill(); ctx.stroke();
    ctx.fillStyle = '#000'; ctx.font = '13px sans-serif';
    ctx.fillText('centre of mass', X(m) + 10, Y(m) + 4);
    const r = view(0, 0, D.righting);
    ctx.strokeStyle = '#080'; ctx.beginPath(); ctx.moveTo(X(r) - 8, Y(r)); ctx.lineTo(X(r) + 8, Y(r)); ctx.stroke();
    ctx.fillStyle = '#080'; ctx.fillText('1/(2a)', X(r) + 10, Y(r) + 4);
    ctx.lineWidth = 1;
  }
  canvas.addEventListener('mousedown', (e) => { dragging = true; lx = e.clientX; ly = e.clientY; });
  window.addEventListener('mouseup', () => { dragging = false; });
  window.addEventListener('mousemove', (e) => {
    if (!dragging) return;
    yaw += 0.01 * (e.clientX - lx); pitch += 0.01 * (e.clientY - ly);
    pitch = Math.max(-1.5, Math.min(1.5, pitch));
    lx = e.clientX; ly = e.clientY;
    draw();
  });
  draw();
  document.body.setAttribute('data-view3d', 'drawn');
  document.getElementById('view3d-status').textContent =
    painted + ' of ' + D.parts.reduce((n, p) => n + p.t.length / 3, 0) +
    ' triangles drawn (back faces of the opaque base hidden)';
})();
)JS";
}  // namespace rolypoly::report::assets
