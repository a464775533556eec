// dathc web checker: the design check, the rig, the page's state in its URL.
// The server does every check (POST /api/check, /api/rig); this script only shows the answers.
"use strict";

const STAGE_COLOURS = ["#e8710a", "#1a73e8", "#188038", "#9334e6", "#d01884", "#007b83"];

const state = {
  n: 2,
  d: ["220", "180", "140", "125"],
  rig: "paper",
  load: "F1",
  system: "",
  requirements: "",
  tEnd: "",
  run: false,
};

const $ = (id) => document.getElementById(id);

function el(tag, attrs = {}, text = "") {
  const node = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) node.setAttribute(k, v);
  if (text) node.textContent = text;
  return node;
}

function debounce(fn, ms) {
  let timer = null;
  return (...args) => {
    clearTimeout(timer);
    timer = setTimeout(() => fn(...args), ms);
  };
}

async function postJSON(url, body) {
  const response = await fetch(url, {
    method: "POST",
    headers: { "Content-Type": "application/json" },
    body: JSON.stringify(body),
  });
  let data = null;
  try {
    data = await response.json();
  } catch (e) {
    data = { detail: `the server answered ${response.status} without JSON` };
  }
  return { status: response.status, data, headers: response.headers };
}

// ------------------------------------------------------------------ the diameters

function stageHint(i, n) {
  if (i === 0) return "barrel bore";
  if (i === 2 * n - 1) return `stage ${n} rod`;
  const k = Math.floor(i / 2) + (i % 2 ? 1 : 0);
  return i % 2 ? `stage ${k} outer` : `stage ${k} bore`;
}

function renderFields() {
  const box = $("fields");
  box.replaceChildren();
  while (state.d.length < 2 * state.n) state.d.push("");
  state.d.length = 2 * state.n;
  state.d.forEach((value, i) => {
    const field = el("div", { class: "field" });
    const name = `d${i + 1}`;
    field.append(el("label", { for: name, title: stageHint(i, state.n) }, `${name} [mm] · ${stageHint(i, state.n)}`));
    const input = el("input", { id: name, name, inputmode: "decimal", autocomplete: "off" });
    input.value = value;
    input.addEventListener("input", () => {
      state.d[i] = input.value;
      changed({ check: true, rig: true });
    });
    field.append(input, el("div", { class: "field-error", id: `${name}-error` }));
    box.append(field);
  });
  $("stages").value = String(state.n);
}

function clearFieldErrors() {
  document.querySelectorAll(".field input").forEach((input) => input.classList.remove("invalid"));
  document.querySelectorAll(".field-error").forEach((node) => (node.textContent = ""));
}

function markField(field, message) {
  const m = /^diameters\[(\d+)\]$/.exec(field || "");
  const input = m ? $(`d${Number(m[1]) + 1}`) : null;
  if (input) {
    input.classList.add("invalid");
    $(`${input.id}-error`).textContent = message;
  } else {
    document.querySelectorAll(".field input").forEach((node) => node.classList.add("invalid"));
    $("d1-error").textContent = message;
  }
}

let checkSeq = 0;

async function runCheck() {
  const seq = ++checkSeq;
  const { status, data } = await postJSON("/api/check", { diameters: state.d });
  if (seq !== checkSeq) return; // a newer answer is on its way
  clearFieldErrors();
  const verdict = $("verdict");
  if (status !== 200) {
    markField(data.field, data.detail);
    verdict.className = "verdict none";
    verdict.textContent = "no verdict: fix the marked field";
    $("lambda").textContent = "";
    $("terms").replaceChildren();
    $("reason").textContent = data.detail;
    $("warnings").replaceChildren();
    window.dathcDraw.annulus($("annulus"), null);
    return;
  }
  showCheck(data);
}

const fmt = (x, digits = 2) => (x === null || x === undefined ? "" : Number(x).toFixed(digits));
const cm2 = (area) => fmt(area * 1e4, 1);

function showCheck(r) {
  const verdict = $("verdict");
  verdict.className = `verdict ${r.meets_constraint ? "good" : "bad"}`;
  verdict.textContent = r.verdict;
  const terms = $("terms");
  terms.replaceChildren();
  if (r.stages === 2) {
    $("lambda").textContent =
      `lambda = ${fmt(r.lambda)} (Eq. 9);  S2 = ${cm2(r.areas.S2)} cm², S4 = ${cm2(r.areas.S4)} cm², ` +
      `S4 − S2 = ${r.annulus_margin >= 0 ? "+" : ""}${cm2(r.annulus_margin)} cm²`;
  } else {
    $("lambda").textContent = `${r.stages} stages: one term per pair of neighbouring stages`;
    const head = el("tr");
    ["term", "C(k+1) − C(k) [cm²]", "lambda", ""].forEach((t) => head.append(el("th", {}, t)));
    terms.append(head);
    for (const t of r.terms) {
      const row = el("tr");
      row.append(el("td", {}, t.label), el("td", {}, `${t.margin >= 0 ? "+" : ""}${cm2(t.margin)}`));
      row.append(el("td", {}, fmt(t.lambda)));
      row.append(el("td", { class: t.meets ? "good" : "bad" }, t.meets ? "meets" : `FAILS (${t.fails_under})`));
      terms.append(row);
    }
  }
  $("reason").textContent = `reason: ${r.reason}`;
  const warnings = $("warnings");
  warnings.replaceChildren(...r.warnings.map((w) => el("li", {}, `warning: ${w}`)));
  window.dathcDraw.annulus($("annulus"), r);
}

async function loadCases() {
  const response = await fetch("/api/cases");
  const rows = await response.json();
  const box = $("cases");
  for (const c of rows) {
    const button = el("button", {
      type: "button",
      class: c.meets_constraint ? "meets" : "violates",
      title: `Table 3 case ${c.case}: ${c.diameters.map((d) => +(d * 1e3).toFixed(3)).join("/")} mm, ` +
        `lambda = ${fmt(c.lambda)} (printed ${fmt(c.lambda_printed)})`,
      "data-case": String(c.case),
    }, `case ${c.case}`);
    button.addEventListener("click", () => {
      state.n = 2;
      state.d = c.diameters.map((d) => String(+(d * 1e3).toFixed(3)));
      renderFields();
      changed({ check: true, rig: true });
    });
    box.append(button);
  }
}

// ------------------------------------------------------------------ the rig

// The text of each file the rig may come from: the state's key, its textarea, its upload, its hint.
const RIG_FILES = {
  file: { key: "system", text: "system-text", upload: "system-upload", hint: "paste or upload a system file" },
  requirements: {
    key: "requirements", text: "requirements-text", upload: "requirements-upload",
    hint: "paste or upload a requirements file (dathc init --design req.toml writes one)",
  },
};

function rigBody() {
  let body = { load: state.load, diameters: state.d };
  if (state.rig === "file") body = { system: state.system };
  if (state.rig === "requirements") body = { requirements: state.requirements, diameters: state.d };
  const tEnd = state.tEnd.trim();
  if (tEnd) body.t_end = Number(tEnd);
  return body;
}

let rigSeq = 0;

function rigInfo(data) {
  const run = `${data.load_holding.replace("_", " ")} valves, ${data.t_end} s simulated (${data.samples} samples)`;
  if (state.rig === "requirements") return `${data.source}; ${run}`; // the source names the stages
  const verdict = `; its cylinder ${data.check.verdict.split(" the ")[0].toLowerCase()} the constraint`;
  return `${data.source}: ${data.stages} stages, ${run}${state.rig === "file" ? verdict : ""}`;
}

async function runRig() {
  const seq = ++rigSeq;
  const file = RIG_FILES[state.rig];
  if (file && !state[file.key].trim()) {
    $("rig-error").textContent = "";
    $("rig-info").textContent = file.hint;
    return;
  }
  const { status, data } = await postJSON("/api/rig", rigBody());
  if (seq !== rigSeq) return;
  for (const f of Object.values(RIG_FILES)) {
    $(f.text).classList.toggle("invalid", status !== 200 && data.field === f.key);
  }
  if (status !== 200) {
    $("rig-error").textContent = data.detail;
    $("rig-info").textContent = "";
    Plotly.purge($("load-plot")); // no curve of a rig that does not read
    return;
  }
  $("rig-error").textContent = "";
  $("rig-info").textContent = rigInfo(data);
  window.dathcSim.loadCurve($("load-plot"), data);
}

// ------------------------------------------------------------------ state in the URL

function toBase64Url(text) {
  const bytes = new TextEncoder().encode(text);
  let binary = "";
  for (let i = 0; i < bytes.length; i += 4096) binary += String.fromCharCode(...bytes.subarray(i, i + 4096));
  return btoa(binary).replace(/\+/g, "-").replace(/\//g, "_").replace(/=+$/, "");
}

function fromBase64Url(text) {
  const binary = atob(text.replace(/-/g, "+").replace(/_/g, "/"));
  return new TextDecoder().decode(Uint8Array.from(binary, (c) => c.charCodeAt(0)));
}

function stateUrl() {
  const q = new URLSearchParams();
  q.set("n", String(state.n));
  if (state.rig !== "paper") q.set("rig", state.rig);
  if (state.rig !== "file") q.set("d", state.d.join(","));
  if (state.rig === "paper") q.set("load", state.load);
  if (state.tEnd.trim()) q.set("t_end", state.tEnd.trim());
  if (state.run) q.set("run", "1");
  const file = RIG_FILES[state.rig];
  const text = file ? state[file.key] : "";
  const hash = text ? `#${file.key}=${toBase64Url(text)}` : ""; // never sent to the server
  return `${location.origin}${location.pathname}?${q.toString()}${hash}`;
}

function readUrl() {
  const q = new URLSearchParams(location.search);
  const n = Number(q.get("n"));
  if (n >= 2 && n <= 6) state.n = n;
  if (q.get("d") !== null) state.d = q.get("d").split(",");
  if (q.get("load")) state.load = q.get("load");
  if (q.get("t_end")) state.tEnd = q.get("t_end");
  if (Object.hasOwn(RIG_FILES, q.get("rig") || "")) state.rig = q.get("rig");
  for (const { key } of Object.values(RIG_FILES)) {
    const m = new RegExp(`(?:^#|&)${key}=([^&]*)`).exec(location.hash);
    if (!m) continue;
    try {
      state[key] = fromBase64Url(m[1]);
    } catch (e) {
      state[key] = "";
    }
  }
  state.run = q.get("run") === "1";
}

function showUrl() {
  const url = stateUrl();
  history.replaceState(null, "", url);
  $("share-url").value = url;
  $("share").href = url;
}

// ------------------------------------------------------------------ wiring

const checkSoon = debounce(runCheck, 120);
const rigSoon = debounce(runRig, 300);

function changed({ check = false, rig = false } = {}) {
  state.run = false; // the shown simulation no longer matches the inputs
  showUrl();
  if (check) checkSoon();
  if (rig) rigSoon();
}

function showRigChoice() {
  $("rig-paper").checked = state.rig === "paper";
  $("rig-file").checked = state.rig === "file";
  $("rig-req").checked = state.rig === "requirements";
  $("file-box").hidden = state.rig !== "file";
  $("req-box").hidden = state.rig !== "requirements";
  $("load").disabled = state.rig !== "paper";
  $("load").value = state.load;
  $("system-text").value = state.system;
  $("requirements-text").value = state.requirements;
  $("t-end").value = state.tEnd;
}

function wireFile({ key, text, upload }) {
  $(text).addEventListener("input", () => {
    state[key] = $(text).value;
    changed({ rig: true });
  });
  $(upload).addEventListener("change", async () => {
    const file = $(upload).files[0];
    if (!file) return;
    state[key] = await file.text();
    $(text).value = state[key];
    changed({ rig: true });
  });
}

function wire() {
  const stages = $("stages");
  for (let n = 2; n <= 6; n++) stages.append(el("option", { value: String(n) }, String(n)));
  stages.addEventListener("change", () => {
    state.n = Number(stages.value);
    renderFields();
    changed({ check: true, rig: true });
  });
  document.querySelectorAll("input[name=rig]").forEach((radio) =>
    radio.addEventListener("change", () => {
      state.rig = radio.value;
      showRigChoice();
      changed({ rig: true });
    }),
  );
  $("load").addEventListener("change", () => {
    state.load = $("load").value;
    changed({ rig: true });
  });
  for (const f of Object.values(RIG_FILES)) wireFile(f);
  $("t-end").addEventListener("input", () => {
    state.tEnd = $("t-end").value;
    changed({ rig: true });
  });
  $("simulate").addEventListener("click", () => window.dathcSim.simulate(rigBody(), simulated));
  $("copy").addEventListener("click", () => navigator.clipboard && navigator.clipboard.writeText(stateUrl()));
}

function simulated() {
  state.run = true;
  showUrl();
}

async function start() {
  readUrl();
  wire();
  renderFields();
  showRigChoice();
  showUrl();
  window.dathcSim.setup();
  await Promise.all([loadCases(), runCheck(), runRig()]);
  if (state.run) window.dathcSim.simulate(rigBody(), simulated);
}

window.dathcState = state;
window.dathcColours = STAGE_COLOURS;
document.addEventListener("DOMContentLoaded", start);
