// dathc web checker: the simulation (POST /api/simulate, GET /api/jobs/{id}), its curves and the moving rig.
"use strict";

(function () {
  const $ = (id) => document.getElementById(id);
  const deg = (rad) => (rad * 180) / Math.PI;
  const scaleOf = (name) => {
    if (name === "phi") return 180 / Math.PI;
    if (/^[xv]\d$/.test(name)) return 1e3; // mm, mm/s
    if (/^p/.test(name)) return 1e-6; // MPa
    return name === "margin4" || name === "F" ? 1e-3 : 1; // kN
  };
  let shown = null; // {result, index}
  let playing = null;
  let lastCursor = 0;
  let clickWired = false;

  function series(result, name) {
    const s = scaleOf(name);
    return result.series[name].map((v) => (v === null ? null : v * s));
  }

  // F against the beam angle for the chosen rig (cf. Fig. 4).
  function loadCurve(div, rig) {
    const c = rig.load_curve;
    const trace = { x: c.phi.map(deg), y: c.F.map((f) => f / 1e3), mode: "lines", name: "F", line: { width: 2 } };
    const layout = {
      margin: { l: 60, r: 20, t: 30, b: 45 },
      title: { text: "cylinder load F against the beam angle (quasi-static, cf. Fig. 4)", font: { size: 13 } },
      xaxis: { title: { text: "beam angle phi [deg]" } },
      yaxis: { title: { text: "F [kN]" } },
    };
    Plotly.react(div, [trace], layout, { displaylogo: false, responsive: true });
  }

  function panels(result) {
    const n = result.stages;
    const out = [
      { title: "stage position [mm]", names: [...Array(n).keys()].map((k) => `x${k + 1}`) },
      { title: "stage speed [mm/s]", names: [...Array(n).keys()].map((k) => `v${k + 1}`) },
      { title: "pressure [MPa]", names: ["p_supply", "p1", "p2"] },
      { title: "beam angle [deg]", names: ["phi"] },
    ];
    if (result.series.margin4) out.push({ title: "margin of (4) [kN]", names: ["margin4"] });
    return out;
  }

  function curves(result) {
    const t = result.series.t;
    const list = panels(result);
    const gap = 0.03, h = (1 - gap * (list.length - 1)) / list.length;
    const traces = [], layout = {
      margin: { l: 70, r: 20, t: 20, b: 45 },
      showlegend: true,
      legend: { orientation: "h", y: 1.03 },
      hovermode: "x unified",
      xaxis: { title: { text: "time t [s]" }, anchor: `y${list.length}` },
      shapes: [],
      annotations: [],
    };
    list.forEach((panel, i) => {
      const axis = i === 0 ? "y" : `y${i + 1}`;
      const key = i === 0 ? "yaxis" : `yaxis${i + 1}`;
      const top = 1 - i * (h + gap);
      layout[key] = { title: { text: panel.title, font: { size: 12 } }, domain: [top - h, top], zeroline: true };
      for (const name of panel.names) {
        if (!result.series[name]) continue;
        const colour = /^[xv]\d$/.test(name) ? window.dathcColours[Number(name.slice(1)) - 1] : undefined;
        traces.push({ x: t, y: series(result, name), name, yaxis: axis, mode: "lines", line: { width: 1.5, color: colour } });
      }
    });
    const retract = result.summary.retract_start;
    if (retract !== null && retract !== undefined) {
      layout.shapes.push({
        type: "rect", xref: "x", yref: "paper", x0: retract, x1: t[t.length - 1], y0: 0, y1: 1,
        fillcolor: "#8c959f", opacity: 0.13, line: { width: 0 }, layer: "below",
      });
      layout.annotations.push({ x: retract, y: 1, xref: "x", yref: "paper", text: "retract command", showarrow: false, xanchor: "left", yanchor: "top", font: { size: 11 } });
    }
    const phiAxis = list.findIndex((p) => p.names[0] === "phi");
    const ev = result.events;
    ev.forEach((e) => {
      layout.shapes.push({ type: "line", xref: "x", yref: "paper", x0: e.t, x1: e.t, y0: 0, y1: 1, line: { width: 1, dash: "dot", color: e.kind === "overspeed_onset" ? "#c62828" : "#57606a" } });
    });
    const phiAt = (time) => {
      let j = 0;
      while (j < t.length - 1 && t[j] < time) j++;
      return deg(result.series.phi[j]);
    };
    traces.push({
      x: ev.map((e) => e.t), y: ev.map((e) => phiAt(e.t)), yaxis: phiAxis === 0 ? "y" : `y${phiAxis + 1}`,
      mode: "markers+text", name: "events", text: ev.map((_, i) => String(i + 1)), textposition: "top center",
      hovertext: ev.map((e) => `${e.t.toFixed(2)} s: ${e.text}`), hoverinfo: "text",
      marker: { size: 9, color: ev.map((e) => (e.kind === "overspeed_onset" || e.kind === "stage_reversal" ? "#c62828" : "#24292f")) },
    });
    layout.shapes.push(cursor(0));
    return { traces, layout };
  }

  function cursor(time) {
    return { type: "line", xref: "x", yref: "paper", x0: time, x1: time, y0: 0, y1: 1, line: { width: 1.5, color: "#0969da" }, name: "cursor" };
  }

  function showMoment(index) {
    if (!shown) return;
    const r = shown.result, s = r.series;
    index = Math.max(0, Math.min(index, s.t.length - 1));
    shown.index = index;
    $("time").value = String(index);
    const x = [...Array(r.stages).keys()].map((k) => s[`x${k + 1}`][index] || 0);
    const v = s[`v${r.stages}`][index] || 0;
    const label = `t = ${s.t[index].toFixed(2)} s   phi = ${deg(s.phi[index] || 0).toFixed(1)} deg   v${r.stages} = ${(v * 1e3).toFixed(0)} mm/s`;
    $("time-label").textContent = label;
    window.dathcDraw.rig($("rig-drawing"), r.geometry, s.phi[index] || 0, x, label);
    const plot = $("plot"), now = performance.now();
    if (plot.layout && plot.layout.shapes && (!playing || now - lastCursor > 150)) {
      lastCursor = now;
      const shapes = plot.layout.shapes.slice(0, -1).concat([cursor(s.t[index])]);
      Plotly.relayout(plot, { shapes });
    }
  }

  function play() {
    if (playing) {
      cancelAnimationFrame(playing);
      playing = null;
      $("play").textContent = "Play";
      return;
    }
    const t = shown.result.series.t, span = t[t.length - 1] - t[0];
    let start = null, from = shown.index >= t.length - 1 ? 0 : shown.index;
    const t0 = t[from];
    $("play").textContent = "Pause";
    const step = (now) => {
      if (start === null) start = now;
      const simTime = t0 + ((now - start) / 1000) * (span / 12); // the whole run in about 12 s
      while (from < t.length - 1 && t[from] < simTime) from++;
      showMoment(from);
      if (from >= t.length - 1) {
        playing = null;
        $("play").textContent = "Play";
        return;
      }
      playing = requestAnimationFrame(step);
    };
    playing = requestAnimationFrame(step);
  }

  // The least-damped mode's damping ratio against the beam angle, raising and lowering (the run's
  // linearisation, dathc.simulation.stability), and the run's stability lines in the CLI's words.
  function stability(r) {
    const points = r.summary.stability || [];
    const traces = ["raising", "lowering"].map((phase) => {
      const mine = points.filter((p) => p.phase === phase);
      return {
        x: mine.map((p) => deg(p.phi)),
        y: mine.map((p) => p.damping),
        text: mine.map((p) => `${p.frequency.toFixed(1)} Hz`),
        mode: "lines+markers",
        name: phase,
      };
    });
    const layout = {
      margin: { l: 70, r: 20, t: 30, b: 45 },
      title: { text: "least-damped mode (0.3-50 Hz): below 0 it grows", font: { size: 13 } },
      xaxis: { title: { text: "beam angle phi [deg]" } },
      yaxis: { title: { text: "damping ratio [-]" }, zeroline: true },
      shapes: [{ type: "line", xref: "paper", x0: 0, x1: 1, y0: 0, y1: 0, line: { dash: "dot", width: 1 } }],
    };
    Plotly.react($("stability-plot"), traces, layout, { displaylogo: false, responsive: true });
    const lines = r.explain.split("\n").filter((l) => l.startsWith("Stability: "));
    $("stability-words").replaceChildren(
      ...lines.map((l) => {
        const li = document.createElement("li");
        li.textContent = l.slice("Stability: ".length);
        if (/self-excited/.test(l)) li.className = "overspeed";
        return li;
      }),
    );
  }

  function showResult(job) {
    const r = job.result;
    $("sim-result").hidden = false;
    const bad = r.summary.overspeed_descent === true;
    const headline = $("headline");
    headline.className = `headline ${bad ? "bad" : r.summary.erected === false ? "" : "good"}`;
    headline.textContent = r.headline;
    const level = $("level");
    level.className = `level ${r.level.safe ? "good" : "bad"}`;
    level.textContent = r.level.headline; // the words of `dathc assess` (dathc.assess.words)
    level.title = r.level.meaning;
    $("level-evidence").replaceChildren(
      ...r.level.evidence.map((e) => {
        const row = document.createElement("tr");
        const label = document.createElement("th");
        label.textContent = e.label;
        const line = document.createElement("td");
        line.textContent = e.line;
        row.append(label, line);
        return row;
      }),
    );
    $("events").replaceChildren(
      ...r.events.map((e) => {
        const li = document.createElement("li");
        li.textContent = `at ${e.t.toFixed(2)} s: ${e.text}`;
        if (e.kind === "overspeed_onset" || e.kind === "stage_reversal") li.className = "overspeed";
        return li;
      }),
    );
    $("explain").textContent = r.explain;
    stability(r);
    const { traces, layout } = curves(r);
    const plot = $("plot");
    Plotly.react(plot, traces, layout, { displaylogo: false, responsive: true });
    if (!clickWired) {
      clickWired = true; // a click on any curve moves the drawing to that moment
      plot.on("plotly_click", (ev) => {
        if (!shown || !ev.points.length) return;
        const t = shown.result.series.t, at = ev.points[0].x;
        let j = 0;
        while (j < t.length - 1 && t[j] < at) j++;
        showMoment(j);
      });
    }
    const links = $("downloads");
    links.replaceChildren(document.createTextNode("downloads: "));
    for (const [name, url] of Object.entries(job.downloads)) {
      const a = document.createElement("a");
      a.href = url;
      a.textContent = name;
      a.setAttribute("download", name);
      links.append(a);
    }
    shown = { result: r, index: 0 };
    $("time").max = String(r.series.t.length - 1);
    const onset = r.summary.onset_time;
    showMoment(onset ? r.series.t.findIndex((x) => x >= onset) : 0);
  }

  const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));

  async function simulate(body, onDone) {
    const button = $("simulate"), status = $("sim-status"), bar = $("progress");
    button.disabled = true;
    bar.hidden = false;
    bar.value = 0;
    try {
      let answer = null;
      for (let attempt = 0; attempt < 6; attempt++) {
        const response = await fetch("/api/simulate", { method: "POST", headers: { "Content-Type": "application/json" }, body: JSON.stringify(body) });
        answer = { status: response.status, data: await response.json(), retry: Number(response.headers.get("Retry-After") || 2) };
        if (answer.status !== 503) break;
        status.textContent = `the server is busy; trying again in ${answer.retry} s`;
        await sleep(answer.retry * 1000);
      }
      if (answer.status !== 202) {
        status.textContent = answer.data.detail;
        $("rig-error").textContent = answer.data.detail;
        return;
      }
      const url = `/api/jobs/${answer.data.id}`;
      for (;;) {
        const job = await (await fetch(url)).json();
        if (job.status === "done") {
          status.textContent = `done: ${job.result.samples} samples, ${job.t_end} s simulated`;
          showResult(job);
          onDone();
          return;
        }
        if (job.status === "failed" || job.detail) {
          status.textContent = `the simulation failed: ${job.error || job.detail}`;
          return;
        }
        bar.value = job.fraction;
        status.textContent = job.status === "queued" ? "waiting for a worker" : `simulating: t = ${job.t.toFixed(1)} of ${job.t_end} s`;
        await sleep(250);
      }
    } finally {
      button.disabled = false;
      bar.hidden = true;
    }
  }

  function setup() {
    $("time").addEventListener("input", () => showMoment(Number($("time").value)));
    $("play").addEventListener("click", play);
  }

  window.dathcSim = { simulate, loadCurve, setup };
})();
