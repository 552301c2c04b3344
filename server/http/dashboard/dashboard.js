// hevsize dashboard (served by hevsize-server --http-listen; docs/how-to/dashboard.md).
// Plain JS, no library, nothing loaded from elsewhere. The charts are SVG
// drawn by the server (hevsize_figures) and inserted into the page; live
// updates come from the study's server-sent events, read with fetch
// streaming so that the bearer token can be sent as a header (EventSource
// cannot send headers).
//
// For tests and curious users the page's live state is window.hevsizeDashboard:
//   startSequence    the study's last event sequence when the page opened it;
//                    the stream starts after it (the charts come drawn from
//                    the server, so older events are not needed)
//   sequences        every event sequence the page accepted, in order
//   duplicates       events seen again with a sequence <= the last accepted (ignored)
//   gaps             events whose sequence skipped one (should stay 0)
//   reconnects       times the event stream was opened again after it broke
//   lastSequence     the last accepted sequence
//   progressDone     StudyProgress.done of the last event or study read
//   finished         the study's stream said "end"
//   figureLoads      figure name -> times drawn
//   firstDrawnMs     performance.now() when every chart, Table 3 and the
//                    design had its first answer after the study was opened
"use strict";

(function () {
  const VARIABLES = ["mot_tor", "mot_spd", "motorp", "vdscale", "sscale", "bat_num", "bat_ah", "i0"];
  const STUDY_FIGURES = ["history", "iterations", "scatter", "parallel", "effects", "contour", "contour-doh",
                         "pareto-front", "pareto-tco", "near-optimal"];
  const LIVE_FIGURES = new Set(["history", "iterations", "scatter", "parallel"]);
  const REFRESH_MS = 1000;  // live figures are redrawn at most once a second
  // Data elements per chart at most: a 100 000-evaluation study's charts stay
  // a few hundred kB of SVG (the server keeps every best-so-far point and a
  // stride sample of the rest, and says "N of M shown").
  const MAX_POINTS = { parallel: 600, scatter: 1500, history: 1500, contour: 1000 };

  const state = {
    token: sessionStorage.getItem("hevsize-token") || "",
    studyId: "",
    generation: 0,        // bumped when another study is opened: old loops stop
    study: null,
    designWhich: "baseline",
    pointIndex: -1,
  };
  const live = window.hevsizeDashboard = {
    startSequence: 0, sequences: [], duplicates: 0, gaps: 0, reconnects: 0, lastSequence: 0, progressDone: 0,
    finished: false, figureLoads: {}, errors: [], firstDrawnMs: 0,
  };

  const $ = (sel, root) => (root || document).querySelector(sel);
  const $$ = (sel, root) => Array.from((root || document).querySelectorAll(sel));
  const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
  const enc = encodeURIComponent;

  // ---- HTTP with the token ----

  let tokenWaiters = [];
  function headers() {
    const h = {};
    if (state.token) h["Authorization"] = "Bearer " + state.token;
    return h;
  }
  function askToken(message) {
    $("#token-dialog").hidden = false;
    $("#token-button").hidden = false;
    $("#token-error").textContent = message || "";
    $("#token-input").focus();
    return new Promise((resolve) => tokenWaiters.push(resolve));
  }
  $("#token-form").addEventListener("submit", (ev) => {
    ev.preventDefault();
    state.token = $("#token-input").value.trim();
    sessionStorage.setItem("hevsize-token", state.token);
    $("#token-dialog").hidden = true;
    const waiters = tokenWaiters;
    tokenWaiters = [];
    waiters.forEach((w) => w());
  });
  $("#token-button").addEventListener("click", () => askToken(""));

  class ApiError extends Error {
    constructor(status, code, message) { super(message); this.status = status; this.code = code; }
  }
  async function request(url, kind) {
    for (;;) {
      const res = await fetch(url, { headers: headers(), cache: "no-store" });
      if (res.status === 401) {
        let msg = "";
        try { msg = (await res.json()).error.message; } catch (e) { /* not JSON */ }
        await askToken(state.token ? "The server refused the token: " + msg : "");
        continue;
      }
      if (!res.ok) {
        let code = "HTTP " + res.status, msg = res.statusText;
        try { const e = (await res.json()).error; code = e.status; msg = e.message; } catch (e) { /* keep */ }
        throw new ApiError(res.status, code, msg);
      }
      return kind === "json" ? res.json() : res.text();
    }
  }
  const getJson = (url) => request(url, "json");
  const getText = (url) => request(url, "text");

  // ---- formatting ----

  const fmt = (x, digits) => (typeof x === "number" && isFinite(x) ? x.toFixed(digits) : "–");
  function duration(s) {
    if (!(s > 0)) return "–";
    if (s < 90) return Math.round(s) + " s";
    if (s < 5400) return Math.round(s / 60) + " min";
    return (s / 3600).toFixed(1) + " h";
  }
  const shortState = (s) => (s || "STUDY_STATE_UNSPECIFIED").replace("STUDY_STATE_", "");
  const isFinished = (s) => ["STUDY_STATE_SUCCEEDED", "STUDY_STATE_FAILED", "STUDY_STATE_CANCELLED"].includes(s);
  function setConnection(text) {
    const el = $("#connection");
    el.dataset.state = text;
    el.textContent = text;
  }

  // ---- the study list ----

  // The study's objective at its best design: "TCO 86780 $" or "fuel 17.938
  // L/100 km" (StudyProgress.best_objective and objective_unit; a server
  // without them reports the fuel only).
  function bestText(p) {
    if (!p.hasBest) return null;
    if (p.objective === "STUDY_OBJECTIVE_TCO") {
      return p.bestObjective > 0 ? "TCO " + fmt(p.bestObjective, 0) + " $" : "TCO – $";
    }
    return "fuel " + fmt(p.objectiveUnit ? p.bestObjective : p.bestLPer100km, 3) + " L/100 km";
  }

  async function loadStudies() {
    try {
      const r = await getJson("/api/v1/studies?page_size=100");
      const tbody = $("#study-list tbody");
      tbody.textContent = "";
      for (const s of r.studies || []) {
        const p = s.progress || {};
        const tr = document.createElement("tr");
        tr.dataset.id = s.id;
        if (s.id === state.studyId) tr.classList.add("selected");
        const pct = isFinished(s.state) ? 100 : p.planned > 0 ? Math.min(100, (100 * (p.done || 0)) / p.planned) : 0;
        const cells = [
          (s.spec && s.spec.name ? s.spec.name + " " : "") + "(" + s.id + ")",
          null, s.owner || "–", null, bestText(p) || "–",
          s.createdUnixS ? new Date(s.createdUnixS * 1000).toLocaleString() : "–",
        ];
        cells.forEach((c, i) => {
          const td = document.createElement("td");
          if (i === 1) {
            const b = document.createElement("span");
            b.className = "state " + s.state;
            b.textContent = shortState(s.state);
            td.appendChild(b);
          } else if (i === 3) {
            const bar = document.createElement("span");
            bar.className = "minibar";
            const fill = document.createElement("span");
            fill.style.width = pct.toFixed(0) + "%";
            bar.appendChild(fill);
            td.appendChild(bar);
            td.appendChild(document.createTextNode((p.done || 0) + " / " + (p.planned || 0)));
          } else {
            td.textContent = c;
          }
          tr.appendChild(td);
        });
        tr.addEventListener("click", () => { location.hash = "study=" + enc(s.id); });
        tbody.appendChild(tr);
      }
      $("#studies-error").textContent = "";
    } catch (e) {
      $("#studies-error").textContent = "Cannot list studies: " + e.message;
    }
  }

  async function loadInfo() {
    try {
      const i = await getJson("/api/v1/info");
      $("#server-info").textContent = "hevsize-server " + (i.version || "") + " · model " + (i.modelProfile || "") +
        " · " + (i.workers || 0) + " workers";
    } catch (e) { /* the list shows the error */ }
  }

  // ---- one study ----

  function showProgress(study, progress) {
    const p = progress || {};
    live.progressDone = p.done || 0;
    const pct = p.planned > 0 ? Math.min(100, (100 * (p.done || 0)) / p.planned) : 0;
    $("#progress-fill").style.width = (isFinished(study.state) ? 100 : pct).toFixed(1) + "%";
    const phase = (p.phase || "").replace("STUDY_PHASE_", "").toLowerCase();
    $("#progress-text").textContent = (p.done || 0) + " / " + (p.planned || 0) + " designs" +
      (phase ? " · " + phase : "") + (p.iteration ? " · iteration " + p.iteration : "");
    $("#progress-text").dataset.done = String(p.done || 0);
    $("#progress-eta").textContent = isFinished(study.state)
      ? shortState(study.state).toLowerCase() + " after " + duration(p.elapsedS)
      : "elapsed " + duration(p.elapsedS) + " · ETA " + duration(p.remainingS);
    $("#progress-best").textContent = p.hasBest
      ? "best " + bestText(p) + (p.objective === "STUDY_OBJECTIVE_TCO" ? " (fuel " + fmt(p.bestLPer100km, 3) + " L/100 km)" : "")
      : "no feasible design yet";
  }

  function figureUrl(name, fig) {
    const id = enc(state.studyId);
    if (name === "design" || name === "engine-map") {
      const which = state.designWhich === "point" ? "point-" + state.pointIndex : state.designWhich;
      return "/api/v1/studies/" + id + "/designs/" + which + "/figures/" + name + ".svg";
    }
    const params = $$("select.var", fig).map((s) => s.dataset.param + "=" + enc(s.value));
    if (MAX_POINTS[name]) params.push("max_points=" + MAX_POINTS[name]);
    return "/api/v1/studies/" + id + "/figures/" + name + ".svg" + (params.length ? "?" + params.join("&") : "");
  }

  // Draws figure `name`, at most one request in flight per figure (a
  // request asked for meanwhile runs after it).
  const inFlight = {}, again = {};
  async function drawFigure(name) {
    const fig = $('figure[data-figure="' + name + '"]');
    if (!fig || fig.hidden) return;
    if (inFlight[name]) { again[name] = true; return; }
    inFlight[name] = true;
    const generation = state.generation;
    try {
      const svg = await getText(figureUrl(name, fig));
      if (generation !== state.generation) return;
      $(".svg", fig).innerHTML = svg;
      const root = $("svg", fig);
      fig.dataset.points = root ? root.getAttribute("data-points") || "0" : "0";
      live.figureLoads[name] = (live.figureLoads[name] || 0) + 1;
    } catch (e) {
      if (generation === state.generation) {
        $(".svg", fig).innerHTML = "";
        const p = document.createElement("p");
        p.className = "error";
        p.textContent = name + ": " + e.message;
        $(".svg", fig).appendChild(p);
        live.errors.push(name + ": " + e.message);
      }
    } finally {
      inFlight[name] = false;
      if (again[name]) { again[name] = false; drawFigure(name); }
    }
  }

  async function drawTable3() {
    const generation = state.generation;
    try {
      const html = await getText("/api/v1/studies/" + enc(state.studyId) + "/figures/table3.html");
      if (generation === state.generation) $("#table3").innerHTML = html;
    } catch (e) {
      $("#table3").textContent = "Table 3: " + e.message;
    }
    try {
      const html = await getText("/api/v1/studies/" + enc(state.studyId) + "/figures/robustness.html");
      if (generation === state.generation) $("#robustness").innerHTML = html;
    } catch (e) {
      $("#robustness").textContent = "robustness: " + e.message;
    }
  }

  // The evaluations table as the server writes it (GET .../evaluations.csv,
  // the columns of docs/reference/tables.md): its header is the table's,
  // never a column list of this page. An empty cell is "no value".
  const EVALUATION_ROWS = 200;
  function parseCsv(text) {
    const rows = [];
    let row = [], cell = "", quoted = false;
    for (let i = 0; i < text.length; ++i) {
      const c = text[i];
      if (quoted) {
        if (c === '"' && text[i + 1] === '"') { cell += '"'; ++i; }
        else if (c === '"') quoted = false;
        else cell += c;
      } else if (c === '"') quoted = true;
      else if (c === ",") { row.push(cell); cell = ""; }
      else if (c === "\n") { row.push(cell); rows.push(row); row = []; cell = ""; }
      else cell += c;
    }
    if (cell !== "" || row.length) { row.push(cell); rows.push(row); }
    return rows;
  }
  async function drawEvaluations() {
    const generation = state.generation;
    const table = $("#evaluation-table");
    try {
      const csv = await getText("/api/v1/studies/" + enc(state.studyId) + "/evaluations.csv?page_size=" +
                                EVALUATION_ROWS);
      if (generation !== state.generation) return;
      const rows = parseCsv(csv);
      const head = document.createElement("tr");
      (rows[0] || []).forEach((name) => {
        const th = document.createElement("th");
        th.textContent = name;
        head.appendChild(th);
      });
      $("thead", table).replaceChildren(head);
      const body = rows.slice(1).map((cells) => {
        const tr = document.createElement("tr");
        cells.forEach((v) => {
          const td = document.createElement("td");
          td.textContent = v;
          tr.appendChild(td);
        });
        return tr;
      });
      $("tbody", table).replaceChildren(...body);
      table.dataset.columns = (rows[0] || []).join(",");
    } catch (e) {
      if (generation === state.generation) $("tbody", table).textContent = "evaluations: " + e.message;
    }
  }

  function drawDesignStatus() {
    const label = state.designWhich === "point" ? "point " + state.pointIndex : state.designWhich;
    $("#design-status").textContent = "solving the DP trajectory of the " + label + "…";
  }
  function drawDesign() {
    drawDesignStatus();
    Promise.all([drawFigure("design"), drawFigure("engine-map")]).then(() => {
      $("#design-status").textContent = "";
    });
  }

  let dirty = false;
  async function refreshLoop(generation) {
    while (generation === state.generation) {
      await sleep(REFRESH_MS);
      if (dirty && generation === state.generation) {
        dirty = false;
        LIVE_FIGURES.forEach((n) => drawFigure(n));
      }
    }
  }

  function drawAll() {
    const generation = state.generation;
    const all = STUDY_FIGURES.map((n) => drawFigure(n));
    all.push(drawTable3(), drawEvaluations(), drawFigure("design"), drawFigure("engine-map"));
    drawDesignStatus();
    Promise.all(all).then(() => {
      if (generation !== state.generation) return;
      $("#design-status").textContent = "";
      if (!live.firstDrawnMs) live.firstDrawnMs = performance.now();
    });
  }

  // Reads the study's events from after live.lastSequence, forever: a broken
  // stream (server restart, network) is opened again after a second with
  // Last-Event-ID, so no event is missed and none is applied twice.
  async function streamEvents(generation) {
    let first = true;
    while (generation === state.generation && !live.finished) {
      if (!first) {
        live.reconnects++;
        setConnection("reconnecting");
        await sleep(1000);
        if (generation !== state.generation) return;
      }
      first = false;
      let ended = false;
      try {
        const h = headers();
        if (live.lastSequence > 0) h["Last-Event-ID"] = String(live.lastSequence);
        const res = await fetch("/api/v1/studies/" + enc(state.studyId) + "/events?after=" + live.lastSequence,
                                { headers: h, cache: "no-store" });
        if (res.status === 401) { await askToken(""); continue; }
        if (!res.ok || !res.body) throw new Error("HTTP " + res.status);
        setConnection("live");
        const reader = res.body.getReader();
        const decoder = new TextDecoder();
        let buffer = "";
        for (;;) {
          const { value, done } = await reader.read();
          if (done || generation !== state.generation) break;
          buffer += decoder.decode(value, { stream: true });
          let cut;
          while ((cut = buffer.indexOf("\n\n")) >= 0) {
            const block = buffer.slice(0, cut);
            buffer = buffer.slice(cut + 2);
            if (handleBlock(block) === "end") ended = true;
          }
        }
        try { reader.cancel(); } catch (e) { /* closed */ }
      } catch (e) {
        live.errors.push("events: " + e.message);
      }
      if (ended) {
        const wasFinished = state.study && isFinished(state.study.state) && live.sequences.length === 0;
        live.finished = true;
        setConnection("finished");
        if (!wasFinished) {  // it finished while shown: the result's charts now
          await reloadStudy();
          drawAll();
        }
        return;
      }
    }
  }

  // One SSE block: "id: N", "event: X", "data: ..." lines.
  function handleBlock(block) {
    let event = "message", id = null;
    const data = [];
    for (const line of block.split("\n")) {
      if (line.startsWith(":")) continue;  // heartbeat
      const colon = line.indexOf(":");
      const field = colon < 0 ? line : line.slice(0, colon);
      let value = colon < 0 ? "" : line.slice(colon + 1);
      if (value.startsWith(" ")) value = value.slice(1);
      if (field === "event") event = value;
      else if (field === "id") id = value;
      else if (field === "data") data.push(value);
    }
    if (event === "end") return "end";
    if (event === "error") {
      live.errors.push("events: " + data.join("\n"));
      return "";
    }
    if (!data.length) return "";
    const e = JSON.parse(data.join("\n"));
    const seq = Number(e.sequence || id);
    if (seq <= live.lastSequence) { live.duplicates++; return ""; }
    if (seq !== live.lastSequence + 1) live.gaps++;
    live.lastSequence = seq;
    live.sequences.push(seq);
    if (state.study) {
      if (e.type === "TYPE_FINISHED" && e.state) state.study.state = e.state;
      showProgress(state.study, e.progress);
    }
    dirty = true;
    return "";
  }

  async function reloadStudy() {
    // view=summary: the Study without the per-evaluation lists of its
    // result (the figures draw those server-side).
    const s = await getJson("/api/v1/studies/" + enc(state.studyId) + "?view=summary");
    state.study = s;
    $("#study-title").textContent = (s.spec && s.spec.name ? s.spec.name + " " : "") + "study " + s.id +
      " · " + shortState(s.state).toLowerCase() + (s.owner ? " · owner " + s.owner : "");
    $("#study-title").dataset.state = s.state;
    $("#study-message").textContent = s.message || "";
    const pareto = !!(s.spec && s.spec.kind === "STUDY_KIND_PARETO");
    $('figure[data-figure="pareto-front"]').hidden = !pareto;
    $('figure[data-figure="pareto-tco"]').hidden = !pareto;
    showProgress(s, s.progress);
    return s;
  }

  function fillSelectors(study) {
    const free = VARIABLES.filter((v) => !((study.spec && study.spec.variables) || []).some((x) => x.name === v && x.fixed));
    const vars = free.length >= 2 ? free : VARIABLES;
    for (const fig of $$("figure.chart")) {
      const selects = $$("select.var", fig);
      selects.forEach((sel, i) => {
        sel.textContent = "";
        for (const v of vars) {
          const o = document.createElement("option");
          o.value = o.textContent = v;
          sel.appendChild(o);
        }
        // Paper Figure 6: motor power x engine size, when both are free.
        const want = i === 0 ? "motorp" : "vdscale";
        sel.value = vars.includes(want) ? want : vars[Math.min(i, vars.length - 1)];
        sel.onchange = () => drawFigure(fig.dataset.figure);
      });
    }
  }

  async function openStudy(id) {
    state.generation++;
    const generation = state.generation;
    state.studyId = id;
    state.study = null;
    state.designWhich = "baseline";
    state.pointIndex = -1;
    $('input[name="design"][value="baseline"]').checked = true;
    $('input[name="design"][value="point"]').disabled = true;
    Object.assign(live, { startSequence: 0, sequences: [], duplicates: 0, gaps: 0, reconnects: 0, lastSequence: 0,
                          progressDone: 0, finished: false, figureLoads: {}, errors: [], firstDrawnMs: 0 });
    $$("figure.chart .svg").forEach((d) => { d.textContent = ""; });
    $("#table3").textContent = "";
    $("#robustness").textContent = "";
    $("#studies").hidden = false;
    $("#study").hidden = false;
    $$("#study-list tbody tr").forEach((tr) => tr.classList.toggle("selected", tr.dataset.id === id));
    try {
      const s = await reloadStudy();
      if (generation !== state.generation) return;
      live.startSequence = live.lastSequence = Number((s.progress && s.progress.lastSequence) || 0);
      $("#study-error").textContent = "";
      fillSelectors(s);
      drawAll();
      refreshLoop(generation);
      streamEvents(generation);
    } catch (e) {
      $("#study-error").textContent = "Cannot open study " + id + ": " + e.message;
    }
  }

  // Design selection: the radio buttons and a click on a scatter point.
  $$('input[name="design"]').forEach((r) => r.addEventListener("change", () => {
    if (!r.checked) return;
    state.designWhich = r.value;
    drawDesign();
  }));
  $('figure[data-figure="scatter"]').addEventListener("click", (ev) => {
    const pt = ev.target.closest ? ev.target.closest("circle.pt[data-index]") : null;
    if (!pt) return;
    state.pointIndex = Number(pt.getAttribute("data-index"));
    state.designWhich = "point";
    const radio = $('input[name="design"][value="point"]');
    radio.disabled = false;
    radio.checked = true;
    $("#design-point-label").textContent = "clicked point " + state.pointIndex;
    drawDesign();
  });

  function route() {
    const m = /^#study=(.+)$/.exec(location.hash);
    if (m) {
      const id = decodeURIComponent(m[1]);
      if (id !== state.studyId) openStudy(id);
    } else {
      state.generation++;
      state.studyId = "";
      $("#study").hidden = true;
      setConnection("idle");
    }
  }

  window.addEventListener("hashchange", route);
  (async function main() {
    await loadInfo();
    await loadStudies();
    route();
    for (;;) {  // the list is polled (it is one cheap paged read)
      await sleep(3000);
      loadStudies();
    }
  })();
})();
