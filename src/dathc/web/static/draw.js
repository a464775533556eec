// dathc web checker: the drawings (SVG): the annuli of a design, the cylinder and beam at a moment.
"use strict";

(function () {
  const NS = "http://www.w3.org/2000/svg";
  const STEEL = "#9aa4ae";
  const colour = (k) => window.dathcColours[k % window.dathcColours.length];

  function svg(tag, attrs = {}, text = "") {
    const node = document.createElementNS(NS, tag);
    for (const [k, v] of Object.entries(attrs)) node.setAttribute(k, String(v));
    if (text) node.textContent = text;
    return node;
  }

  // The cross-section at the barrel (left) and the annuli as bars (right).
  function annulus(root, r) {
    root.replaceChildren();
    if (!r) {
      root.append(svg("text", { x: 280, y: 125, "text-anchor": "middle", fill: "#59636e" }, "no design to draw"));
      return;
    }
    const cx = 120, cy = 125, R = 105;
    const d = r.diameters, n = r.stages;
    root.append(svg("circle", { cx, cy, r: R * 1.08, fill: "#59636e" })); // the barrel's wall
    d.forEach((di, i) => {
      const fill = i % 2 === 0 ? colour(i / 2) : STEEL; // bore d(2k-1): annulus C_k inside it; d(2k): steel
      root.append(svg("circle", { cx, cy, r: (R * di) / d[0], fill, stroke: "white", "stroke-width": 0.6 }));
    });
    const max = Math.max(...r.annuli);
    const x0 = 330, width = 170, h = Math.min(34, 200 / n);
    root.append(svg("text", { x: 260, y: 18, "font-size": 13, fill: "#1f2328" }, "stage annuli C_k [cm²]"));
    r.annuli.forEach((area, k) => {
      const y = 30 + k * (h + 8), mid = y + h / 2 + 5;
      const name = n === 2 ? `C${k + 1} = S${2 * k + 2}` : `C${k + 1}`;
      root.append(svg("text", { x: x0 - 6, y: mid, "font-size": 13, "text-anchor": "end", "font-weight": 600 }, name));
      root.append(svg("rect", { x: x0, y, width: Math.max(1, (width * area) / max), height: h, fill: colour(k) }));
      root.append(svg("text", { x: x0 + (width * area) / max + 6, y: mid, "font-size": 13 }, (area * 1e4).toFixed(1)));
    });
    const y = 30 + n * (h + 8) + 14;
    const good = r.meets_constraint;
    const text =
      n === 2
        ? `S2 ${good ? "<" : "≥"} S4: ${good ? "meets" : "violates"} lambda < −1`
        : `${r.terms.map((t) => `C${t.outer} ${t.meets ? "<" : "≥"} C${t.inner}`).join(", ")}: ${good ? "meets" : "violates"}`;
    root.append(
      svg("text", { x: 260, y, "font-size": n > 3 ? 11 : 14, "font-weight": 700, fill: good ? "#1a7f37" : "#c62828" }, text),
    );
  }

  const rot = (p, phi) => [p[0] * Math.cos(phi) - p[1] * Math.sin(phi), p[0] * Math.sin(phi) + p[1] * Math.cos(phi)];

  // The rig at one moment: beam angle phi [rad], absolute stage positions x [m].
  function rig(root, geometry, phi, x, label) {
    root.replaceChildren();
    const b = geometry.beam, d = geometry.diameters, n = x.length;
    const o1 = [b.x_o1, b.y_o1], o2h = [b.x_o2, b.y_o2], gh = [b.x_g, b.y_g];
    const beamLength = Math.max(1.15 * Math.hypot(gh[0], gh[1]), 1.3 * Math.hypot(o2h[0], o2h[1]));
    const L0 = Math.hypot(o2h[0] - o1[0], o2h[1] - o1[1]);
    const lo = [Math.min(o1[0], -0.3) - 0.3, Math.min(o1[1], -0.3) - 0.3];
    const hi = [beamLength + 0.4, beamLength + 0.4];
    const scale = Math.min(600 / (hi[0] - lo[0]), 420 / (hi[1] - lo[1]));
    const P = (p) => [(p[0] - lo[0]) * scale, 420 - (p[1] - lo[1]) * scale];
    const line = (a, c, attrs) => {
      const [x1, y1] = P(a), [x2, y2] = P(c);
      root.append(svg("line", { x1, y1, x2, y2, "stroke-linecap": "butt", ...attrs }));
    };
    const ground = Math.min(o1[1], 0) - 0.15;
    line([lo[0], ground], [hi[0], ground], { stroke: "#59636e", "stroke-width": 2 });
    // the beam and its load
    const tip = rot([beamLength, 0], phi), o2 = rot(o2h, phi), g = rot(gh, phi);
    line([0, 0], tip, { stroke: "#444c56", "stroke-width": Math.max(6, 0.12 * scale) });
    const [gx, gy] = P(g);
    root.append(svg("circle", { cx: gx, cy: gy, r: 6, fill: "#c62828" }));
    root.append(svg("text", { x: gx + 8, y: gy - 8, "font-size": 12 }, "load G"));
    // the cylinder: barrel from o1, stage k from x_k, the last stage's end at o2
    const L = Math.hypot(o2[0] - o1[0], o2[1] - o1[1]);
    const u = [(o2[0] - o1[0]) / L, (o2[1] - o1[1]) / L];
    const at = (s) => [o1[0] + u[0] * s, o1[1] + u[1] * s];
    const gap = 0.03 * L0;
    line(at(0), at(L0 - n * gap), { stroke: "#59636e", "stroke-width": Math.max(5, d[0] * 1.25 * scale) });
    for (let k = 0; k < n; k++) {
      const start = x[k] + (k + 1) * gap, end = x[k] + L0 - (n - 1 - k) * gap;
      line(at(start), at(end), { stroke: colour(k), "stroke-width": Math.max(3, d[2 * k + 1] * scale) });
    }
    for (const p of [[0, 0], o1, o2]) {
      const [hx, hy] = P(p);
      root.append(svg("circle", { cx: hx, cy: hy, r: 4, fill: "white", stroke: "#1f2328", "stroke-width": 1.5 }));
    }
    root.append(svg("text", { x: 10, y: 20, "font-size": 14, "font-weight": 600 }, label));
  }

  window.dathcDraw = { annulus, rig };
})();
