/* beltsync view: the page's own script. It needs uPlot (inlined before it) and the
   page's data (the JSON in #beltsync-data, written by beltsync.view.page). Nothing is
   fetched from outside; a served page (data.live) asks its own server for newer runs. */
(function () {
  "use strict";
  const data = JSON.parse(document.getElementById("beltsync-data").textContent);
  const $ = (id) => document.getElementById(id);
  const COLORS = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf",
                  "#8c564b", "#e377c2"];

  // -- the run's logged data (float64, bit for bit the run's) ------------------------
  function decode(text) {
    const bytes = Uint8Array.from(atob(text), (c) => c.charCodeAt(0));
    return new Float64Array(bytes.buffer);
  }
  const time = Array.from(decode(data.time));
  const decoded = {};
  function column(label, k) {               // one element of a logged signal
    const s = data.series[label];
    if (!decoded[label]) decoded[label] = decode(s.data);
    const values = decoded[label], out = new Array(time.length);
    for (let i = 0; i < time.length; i++) {
      const v = values[i * s.size + k];
      out[i] = Number.isFinite(v) ? v : null;       // uPlot draws null as a gap
    }
    return out;
  }

  // -- messages --------------------------------------------------------------------
  function banner(text) {
    const el = $("banner");
    el.textContent = text;
    el.hidden = !text;
  }

  // -- states: which composites are open; the breadcrumb ---------------------------
  const stateElements = {};
  document.querySelectorAll(".state").forEach((el) => { stateElements[el.dataset.state] = el; });
  let current = "";

  function parentOf(key) {
    if (key === "" || key === "*") return "";
    const i = key.lastIndexOf(".");
    return i < 0 ? "" : key.slice(0, i);
  }

  function show(key) {
    if (!(key in stateElements)) key = "";
    for (const k in stateElements) stateElements[k].hidden = k !== key;
    current = key;
    drawCrumbs();
    markPlotted();
    saveAddress();
  }

  function crumb(text, key, here) {
    const b = document.createElement("button");
    b.type = "button";
    b.textContent = text;
    b.className = "crumb" + (here ? " here" : "");
    if (here) b.setAttribute("aria-current", "location");
    b.addEventListener("click", () => show(key));
    return b;
  }

  function drawCrumbs() {
    const nav = $("crumbs");
    nav.textContent = "";
    nav.appendChild(crumb(data.name, "", current === ""));
    if (current === "*") {
      nav.appendChild(document.createTextNode(" \u203a "));
      nav.appendChild(crumb("all open", "*", true));
      return;
    }
    if (!current) return;
    const parts = current.split(".");
    parts.forEach((part, i) => {
      nav.appendChild(document.createTextNode(" \u203a "));
      const key = parts.slice(0, i + 1).join(".");
      nav.appendChild(crumb(part, key, i === parts.length - 1));
    });
  }

  // -- the tooltip of a wire ---------------------------------------------------------
  const tip = $("tip");
  function wireInfo(g) {
    const s = data.signals[g.dataset.signal];
    const rows = [[g.dataset.name, g.dataset.label !== g.dataset.name.split(".").pop() ?
                   g.dataset.label : ""]];
    if (s.pieces.length !== 1 || s.pieces[0] !== g.dataset.name) rows.push(["signal", s.pieces.join(" + ")]);
    rows.push(["size", s.size + (s.size === 1 ? " element" : " elements")]);
    rows.push(["units", s.units.join(", ")]);
    rows.push(["sample time", s.sample]);
    const labels = [...new Set(s.columns.filter((c) => c).map((c) => c[0]))];
    rows.push(["logged", s.logged ? "as " + labels.join(", ") + " (click to plot)" :
               "no: not under log: in " + data.file]);
    return rows;
  }
  function showTip(g, x, y) {
    tip.textContent = "";
    wireInfo(g).forEach(([k, v], i) => {
      const line = document.createElement("div");
      const key = document.createElement(i === 0 ? "strong" : "span");
      key.textContent = i === 0 ? k : k + ": ";
      line.appendChild(key);
      line.appendChild(document.createTextNode(i === 0 && v ? "  " + v : i === 0 ? "" : v));
      tip.appendChild(line);
    });
    tip.hidden = false;
    tip.style.left = Math.min(x + 14, window.innerWidth - tip.offsetWidth - 8) + "px";
    tip.style.top = (y + 14 + window.scrollY) + "px";
  }
  function hideTip() { tip.hidden = true; }

  // -- the block panel -----------------------------------------------------------------
  function showBlock(key) {
    const b = data.blocks[key], el = $("block-info");
    if (!b) { el.hidden = true; return; }
    el.textContent = "";
    const h = document.createElement("h2");
    h.textContent = key;
    const p = document.createElement("p");
    p.textContent = b.type + (b.composite ? " (composite)" : "") + ", " + b.where;
    const table = document.createElement("table");
    for (const [name, value] of Object.entries(b.params)) {
      const tr = table.insertRow();
      const th = document.createElement("th");
      th.textContent = name;
      tr.appendChild(th);
      tr.insertCell().textContent = value;
    }
    el.append(h, p, table);
    el.hidden = false;
  }

  // -- the plot --------------------------------------------------------------------------
  let selected = [];          // entries {name, columns: [[label, k]], units}
  let plot = null;

  function entryOfSignal(key, name) {
    const s = data.signals[key];
    return s && {name: name || key, key: key, logged: s.logged, columns: s.columns,
                 units: s.units};
  }
  function entryOfLog(label) {
    const s = data.series[label], log = data.log[label];
    const columns = [];
    for (let k = 0; k < s.size; k++) columns.push([label, k]);
    return {name: label, key: label, logged: true, columns: columns, units: log.units};
  }

  // a name from the address: a logged label, a signal, or a wire's block.port
  function resolve(name) {
    if (name in data.series) return entryOfLog(name);
    if (name in data.signals) return entryOfSignal(name);
    const g = document.querySelector('g.wire[data-name="' + CSS.escape(name) + '"]');
    return g ? entryOfSignal(g.dataset.signal, name) : null;
  }

  function toggle(entry) {
    const i = selected.findIndex((e) => e.key === entry.key);
    if (i >= 0) selected.splice(i, 1);
    else if (!entry.logged) {
      $("plot-note").textContent = entry.name + " is not logged: add it under log: in " +
        data.file + " to plot it";
      return;
    } else selected.push(entry);
    drawPlot();
  }

  function elementName(entry, j) {
    return entry.columns.length === 1 ? entry.name : entry.name + "[" + j + "]";
  }

  function drawPlot() {
    const box = $("plot");
    if (plot) { plot.destroy(); plot = null; }
    box.textContent = "";
    markPlotted();
    saveAddress();
    if (!selected.length) {
      $("plot-note").textContent = "Click a wire to plot its signal.";
      return;
    }
    const columns = [time], series = [{label: "t (s)", value: (u, v) => v == null ? "-" : v.toPrecision(6)}];
    const units = [];
    let color = 0;
    for (const entry of selected) {
      const unit = entry.units.join(", ") || "-";
      if (!units.includes(unit)) units.push(unit);
      entry.columns.forEach(([label, k], j) => {
        columns.push(column(label, k));
        series.push({label: elementName(entry, j) + " (" + unit + ")", scale: unit,
                     stroke: COLORS[color++ % COLORS.length], width: 1.25,
                     value: (u, v) => v == null ? "-" : v.toPrecision(6)});
      });
    }
    const axes = [{label: "t (s)"}];
    units.slice(0, 2).forEach((unit, i) => axes.push({scale: unit, label: unit,
      side: i === 0 ? 3 : 1, grid: {show: i === 0}}));
    const scales = {x: {time: false}};
    units.forEach((unit) => { scales[unit] = {auto: true}; });
    plot = new uPlot({width: Math.max(box.clientWidth, 320), height: 280, scales: scales,
                      series: series, axes: axes, cursor: {drag: {x: true, y: false}},
                      legend: {live: true}}, columns, box);
    enablePanZoom(plot);
    const last = selected[selected.length - 1];
    const lastValue = columns[columns.length - 1][time.length - 1];
    $("plot-note").textContent = selected.map((e) => e.name).join(", ") + ": " +
      time.length + " points; last " + elementName(last, last.columns.length - 1) + " = " +
      (lastValue == null ? "not finite" : lastValue.toPrecision(8)) + " at t = " +
      time[time.length - 1].toPrecision(6) + " s";
  }

  function enablePanZoom(u) {
    const full = [time[0], time[time.length - 1]];
    function setX(min, max) {
      if (max - min <= 0) return;
      u.setScale("x", {min: Math.max(min, full[0]), max: Math.min(max, full[1])});
    }
    function zoom(factor, at) {
      const {min, max} = u.scales.x;
      setX(at - (at - min) * factor, at + (max - at) * factor);
    }
    function pan(fraction) {
      const {min, max} = u.scales.x, d = (max - min) * fraction;
      if (min + d < full[0] || max + d > full[1]) return;
      u.setScale("x", {min: min + d, max: max + d});
    }
    u.over.addEventListener("wheel", (e) => {
      e.preventDefault();
      zoom(e.deltaY > 0 ? 1.25 : 0.8, u.posToVal(e.offsetX, "x"));
    }, {passive: false});
    u.root.addEventListener("mousedown", (e) => {        // Shift+drag pans
      if (!e.shiftKey) return;
      e.stopPropagation();
      e.preventDefault();
      const start = e.clientX, {min, max} = u.scales.x;
      const perPixel = (max - min) / u.over.clientWidth;
      function move(m) {
        let d = (start - m.clientX) * perPixel;
        d = Math.min(Math.max(d, full[0] - min), full[1] - max);
        u.setScale("x", {min: min + d, max: max + d});
      }
      function up() {
        window.removeEventListener("mousemove", move);
        window.removeEventListener("mouseup", up);
      }
      window.addEventListener("mousemove", move);
      window.addEventListener("mouseup", up);
    }, true);
    u.plotKeys = (key) => {
      const {min, max} = u.scales.x;
      if (key === "ArrowLeft") pan(-0.1);
      else if (key === "ArrowRight") pan(0.1);
      else if (key === "+" || key === "=") zoom(0.8, (min + max) / 2);
      else if (key === "-") zoom(1.25, (min + max) / 2);
      else if (key === "0") setX(full[0], full[1]);
      else return false;
      return true;
    };
  }

  function markPlotted() {
    const keys = new Set(selected.map((e) => e.key));
    document.querySelectorAll("g.wire").forEach((g) => {
      g.classList.toggle("plotted", keys.has(g.dataset.signal));
    });
  }

  // -- the address: #state=controller&plot=a,b -----------------------------------------
  function saveAddress() {
    const parts = [];
    if (current) parts.push("state=" + encodeURIComponent(current));
    if (selected.length) parts.push("plot=" + selected.map((e) => encodeURIComponent(e.key)).join(","));
    try {
      history.replaceState(null, "", parts.length ? "#" + parts.join("&") : location.pathname + location.search);
    } catch (e) {
      // a sandboxed frame (the page in a notebook) has no address of its own to keep
    }
  }
  function readAddress() {
    const query = new URLSearchParams(location.search);
    const hash = new URLSearchParams(location.hash.slice(1));
    const state = hash.get("state") || query.get("state") || "";
    const names = [hash.get("plot"), query.get("signal"), query.get("plot")]
      .filter((v) => v).join(",").split(",").filter((v) => v);
    const wanted = names.map((n) => { try { return decodeURIComponent(n); } catch (e) { return n; } });
    const problems = [];
    if (state && !(state in stateElements)) problems.push("no composite " + JSON.stringify(state));
    show(state in stateElements ? state : "");
    for (const name of wanted) {
      const entry = resolve(name);
      if (!entry) problems.push("unknown signal " + JSON.stringify(name));
      else if (!entry.logged) problems.push(name + " is not logged");
      else if (!selected.some((e) => e.key === entry.key)) selected.push(entry);
    }
    if (problems.length) {
      banner("In the address: " + problems.join("; ") + ". Logged signals: " +
             Object.keys(data.series).join(", ") + ".");
    }
    drawPlot();
  }

  // -- pointer and keys ------------------------------------------------------------------
  // a click at the height of an open composite's title (or Enter on its frame) closes it
  function onTitle(frame, pointer) {
    if (!pointer) return true;
    const title = frame.querySelector("text");
    return title && pointer.clientY <= title.getBoundingClientRect().bottom + 3;
  }

  function activate(target, pointer) {
    const wire = target.closest("g.wire");
    if (wire) {
      toggle(entryOfSignal(wire.dataset.signal, wire.dataset.name));
      return true;
    }
    const frame = target.closest("g.frame[data-composite]");
    if (frame) {
      if (!onTitle(frame, pointer)) return false;
      show(parentOf(frame.dataset.key));
      return true;
    }
    const block = target.closest("g.block");
    if (block) {
      showBlock(block.dataset.key);
      if (block.dataset.composite) {
        show(block.dataset.key);
        const opened = document.querySelector('.state:not([hidden]) g.frame[data-key="' +
                                              CSS.escape(block.dataset.key) + '"]');
        if (opened) opened.focus({preventScroll: true});
      }
      return true;
    }
    return false;
  }

  const diagram = $("diagram");
  diagram.addEventListener("click", (e) => { activate(e.target, e); });
  diagram.addEventListener("mouseover", (e) => {
    const g = e.target.closest("g.wire");
    if (g) showTip(g, e.clientX, e.clientY); else hideTip();
  });
  diagram.addEventListener("mouseleave", hideTip);
  diagram.addEventListener("focusin", (e) => {
    const g = e.target.closest("g.wire");
    if (!g) { hideTip(); return; }
    const r = g.getBoundingClientRect();
    showTip(g, r.left, r.top);
  });
  diagram.addEventListener("keydown", (e) => {
    if ((e.key === "Enter" || e.key === " ") && activate(e.target)) e.preventDefault();
  });
  document.addEventListener("keydown", (e) => {
    if (e.altKey || e.ctrlKey || e.metaKey) return;
    if (e.target.closest && e.target.closest("#plot") && plot && plot.plotKeys(e.key)) {
      e.preventDefault();
      return;
    }
    if (e.key === "Escape") { hideTip(); show(current === "*" ? "" : parentOf(current)); }
    else if (e.key === "a") show(data.states.some((s) => s.key === "*") ? "*" : "");
    else if (e.key === "c") show("");
    else if (e.key === "x") { selected = []; drawPlot(); }
    else if (e.key === "p") window.print();
  });
  $("side").addEventListener("click", (e) => {        // the logged signals' list
    const b = e.target.closest("button.plot-log");
    if (b) toggle(entryOfLog(b.dataset.log));
  });
  $("expand-all").addEventListener("click", () => show("*"));
  $("collapse-all").addEventListener("click", () => show(""));
  $("clear").addEventListener("click", () => { selected = []; drawPlot(); });
  $("print").addEventListener("click", () => window.print());
  window.addEventListener("resize", () => { if (plot) plot.setSize({width: Math.max($("plot").clientWidth, 320), height: 280}); });
  if (!data.states.some((s) => s.key === "*")) {
    $("expand-all").hidden = $("collapse-all").hidden = true;
  }
  if (data.trouble) banner("The run ended in trouble: " + data.message);
  if (data.truncated) banner("This diagram has more composites than the view draws one by one; Open all shows every one.");

  // -- served: ask for a newer run -----------------------------------------------------
  if (data.live) {
    let failures = 0;
    setInterval(() => {
      fetch("/status", {cache: "no-store"}).then((r) => r.json()).then((s) => {
        failures = 0;
        if (s.version !== data.version) location.reload();
      }).catch(() => {
        if (++failures === 3) banner("The server does not answer; this is the last run it showed.");
      });
    }, 1000);
  }

  readAddress();
  window.beltsyncView = {
    data: data, show: show, state: () => current, selected: () => selected.map((e) => e.key),
    plot: () => plot, plotSignal: (name) => { const e = resolve(name); if (e) toggle(e); return !!e; },
  };
})();
