/*
 * page.js - the Robutt workbench: reads the run JSON embedded in the page
 * (the application/json script element robutt-run, docs/workbench.md) and
 * draws, for the shown step, the world from above, the behaviours, the
 * fired rules with their XML, the clipped output sets with the centroid,
 * the input sets with every object's value, the wheels and the CANopen
 * state, plus charts over the run. Plain JavaScript, no library, no
 * network except in live mode (robutt-sim serve), where it talks to the
 * page's own origin (127.0.0.1).
 */
"use strict";
(function () {
  var RUN = JSON.parse(document.getElementById("robutt-run").textContent);
  var KB = RUN.kb;
  var LIVE = RUN.mode === "live";

  var DS402 = ["unknown", "not ready to switch on", "switch on disabled", "ready to switch on", "switched on",
    "operation enabled", "quick stop active", "fault reaction active", "fault"];
  var NMT = { 0: "boot-up", 4: "stopped", 5: "operational", 127: "pre-operational", 255: "none yet" };
  var PHASE = ["BOOT", "ENABLE", "RUN", "STOP"];
  var FAULT = ["none", "boot timeout", "SDO abort", "SDO timeout", "enable timeout", "heartbeat lost",
    "NMT state", "EMCY", "drive", "reboot", "PDO timeout", "bus off", "transmit", "snapshot stale", "application"];
  var CLASS_COLORS = ["#1b9e3a", "#5a5a5a", "#7b3fb5", "#c2571a", "#1f77b4", "#b5179e"];
  // 12 colours: the default MARMOT has 11 behaviours in one chart
  var SERIES_COLORS = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf",
                       "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#393b79", "#637939"];

  function $(id) { return document.getElementById(id); }
  function el(tag, attrs, text) {
    var e = document.createElement(tag);
    if (attrs) for (var k in attrs) if (Object.prototype.hasOwnProperty.call(attrs, k)) e.setAttribute(k, attrs[k]);
    if (text !== undefined && text !== null) e.textContent = text;
    return e;
  }
  function fmt(v, d) { return v === null || v === undefined ? "-" : Number(v).toFixed(d); }
  function classColor(c) { return CLASS_COLORS[c % CLASS_COLORS.length]; }
  function targetClass() {
    // the goal's class (a survive task has no goal: target null, nothing excluded)
    if (RUN.scenario) return RUN.scenario.target === null ? -1 : RUN.scenario.objects[RUN.scenario.target].class;
    return KB.classes.indexOf("target");
  }

  // ---- membership, as the generator's model computes it --------------------
  function trap(x, p) {
    var a = p[0], b = p[1], c = p[2], d = p[3];
    if (x < a || x > d) return 0;
    if (x >= b && x <= c) return 1;
    if (x < b) return (x - a) / (b - a);
    return (d - x) / (d - c);
  }
  function mu(set, x) {
    if (set.type === "singleton") return x === set.points[0] ? 1 : 0;
    var t = trap(x, set.points);
    return set.type === "untrapeze" ? 1 - t : t;
  }
  // what an input variable reads from an engine object [cls, distance, heading, radius] (Q4)
  function inputValue(v, o) {
    var d = o[1] / 16, h = o[2] / 16, r = o[3] / 16;
    if (v.source === "clearance") return Math.max(0, d - r);
    if (v.source === "distance") return d;
    if (v.source === "heading") return ((h % 360) + 360) % 360;
    if (v.source === "radius") return r;
    return NaN;
  }

  // ---- derived per-step figures -------------------------------------------
  var steps = [];
  function derive() {
    var tc = targetClass();
    var rr = RUN.robot.radius_mm || 0;
    steps.forEach(function (s) {
      var best = null;
      (s.objects || []).forEach(function (o) {
        if (o[0] === tc) return;
        var c = o[1] / 16 - o[3] / 16 - rr;
        if (best === null || c < best) best = c;
      });
      s._clearance = best;
    });
  }

  var state = { i: 0, playing: false, speed: 1, acc: 0, last: 0, live: null };
  function cur() { return state.live || steps[state.i]; }

  // ---- world view ----------------------------------------------------------
  var world = $("world"), wctx = world.getContext("2d");
  var view = { s: 1, ox: 0, oy: 0 };
  function objPos(s, k) {
    var o = RUN.scenario.objects[k];
    var x = o.x, y = o.y;
    (s.moving || []).forEach(function (m) { if (m[0] === k) { x = m[1]; y = m[2]; } });
    return [x, y];
  }
  var FOLLOW_MM = 3000;
  function fitView() {
    var xs = [], ys = [];
    var s0 = cur();
    if ($("follow").checked && s0) {
      var c = s0.pose || [0, 0];
      xs.push(c[0] - FOLLOW_MM / 2, c[0] + FOLLOW_MM / 2); ys.push(c[1] - FOLLOW_MM / 2, c[1] + FOLLOW_MM / 2);
      return fitBounds(xs, ys);
    }
    if (RUN.scenario) {
      RUN.scenario.objects.forEach(function (o) { xs.push(o.x - o.radius, o.x + o.radius); ys.push(o.y - o.radius, o.y + o.radius); });
      steps.forEach(function (s) {
        if (s.pose) { xs.push(s.pose[0]); ys.push(s.pose[1]); }
        (s.moving || []).forEach(function (m) { xs.push(m[1]); ys.push(m[2]); });
      });
      var rr = RUN.robot.radius_mm || 0;
      var st = RUN.scenario.start;
      xs.push(st[0] - rr, st[0] + rr); ys.push(st[1] - rr, st[1] + rr);
    } else {
      var far = 500;
      steps.forEach(function (s) { (s.objects || []).forEach(function (o) { far = Math.max(far, Math.min(o[1] / 16 + o[3] / 16, 6000)); }); });
      xs.push(-far, far); ys.push(-far, far);
    }
    fitBounds(xs, ys);
  }
  function fitBounds(xs, ys) {
    var x0 = Math.min.apply(null, xs), x1 = Math.max.apply(null, xs);
    var y0 = Math.min.apply(null, ys), y1 = Math.max.apply(null, ys);
    var m = 0.04 * Math.max(x1 - x0, y1 - y0, 1);
    x0 -= m; x1 += m; y0 -= m; y1 += m;
    view.s = Math.min(world.width / (x1 - x0), world.height / (y1 - y0));
    view.ox = (world.width - view.s * (x1 - x0)) / 2 - view.s * x0;
    view.oy = (world.height - view.s * (y1 - y0)) / 2 + view.s * y1;
  }
  function wx(x) { return view.ox + view.s * x; }
  function wy(y) { return view.oy - view.s * y; }
  function circle(ctx, x, y, r) { ctx.beginPath(); ctx.arc(x, y, Math.max(r, 2.5), 0, 2 * Math.PI); }

  // world positions of the engine's objects of step s (robot-relative -> world)
  function snapshotWorld(s) {
    var p = s.pose || [0, 0, 0];
    return (s.objects || []).map(function (o) {
      var a = (p[2] + o[2] / 16) * Math.PI / 180, d = o[1] / 16;
      return [p[0] + d * Math.sin(a), p[1] + d * Math.cos(a), o[3] / 16, o[0]];
    });
  }

  function drawRobot(ctx, p, R) {
    var x = wx(p[0]), y = wy(p[1]), r = R * view.s, h = p[2] * Math.PI / 180;
    ctx.save();
    ctx.translate(x, y);
    ctx.rotate(h); // canvas y points down: clockwise from north is a positive rotation
    circle(ctx, 0, 0, r);
    ctx.fillStyle = "rgba(74,144,217,0.18)"; ctx.fill();
    ctx.strokeStyle = "#1f4e89"; ctx.lineWidth = 1.5; ctx.stroke();
    ctx.beginPath(); ctx.moveTo(0, 0); ctx.lineTo(0, -r * 1.25);
    ctx.strokeStyle = "#1f4e89"; ctx.lineWidth = 2; ctx.stroke();
    ctx.beginPath(); ctx.moveTo(-r * 0.18, -r * 1.05); ctx.lineTo(0, -r * 1.3); ctx.lineTo(r * 0.18, -r * 1.05);
    ctx.stroke();
    RUN.robot.wheels.forEach(function (w) {
      ctx.save();
      ctx.rotate(w.angle_deg * Math.PI / 180);
      ctx.translate(0, -r * 0.86);
      ctx.fillStyle = "#333";
      ctx.fillRect(-r * 0.2, -r * 0.07, r * 0.4, r * 0.14); // drive direction: tangent to the rim
      ctx.restore();
    });
    ctx.restore();
  }

  function drawWorld() {
    var s = cur(), ctx = wctx;
    ctx.clearRect(0, 0, world.width, world.height);
    ctx.fillStyle = "#fbfbf8"; ctx.fillRect(0, 0, world.width, world.height);
    // 1 m grid
    ctx.strokeStyle = "#ececec"; ctx.lineWidth = 1;
    var gx0 = Math.floor((0 - view.ox) / view.s / 1000), gx1 = Math.ceil((world.width - view.ox) / view.s / 1000);
    for (var g = gx0; g <= gx1; g++) { ctx.beginPath(); ctx.moveTo(wx(g * 1000), 0); ctx.lineTo(wx(g * 1000), world.height); ctx.stroke(); }
    var gy0 = Math.floor((view.oy - world.height) / view.s / 1000), gy1 = Math.ceil(view.oy / view.s / 1000);
    for (g = gy0; g <= gy1; g++) { ctx.beginPath(); ctx.moveTo(0, wy(g * 1000)); ctx.lineTo(world.width, wy(g * 1000)); ctx.stroke(); }
    if (!s) return;
    var limit = typeof s.limit === "number" ? s.limit : -1;
    if (RUN.scenario) {
      var sc = RUN.scenario;
      sc.objects.forEach(function (o, k) {
        var p = (LIVE && state.liveObjs) ? state.liveObjs[k] : objPos(s, k);
        circle(ctx, wx(p[0]), wy(p[1]), o.radius * view.s);
        ctx.fillStyle = k === sc.target ? "rgba(27,158,58,0.8)" : (o.moving ? "rgba(194,87,26,0.55)" : "rgba(90,90,90,0.55)");
        ctx.fill();
        if (k === sc.target) {
          circle(ctx, wx(p[0]), wy(p[1]), (o.radius + sc.reach_distance_mm) * view.s);
          ctx.setLineDash([4, 3]); ctx.strokeStyle = "#1b9e3a"; ctx.lineWidth = 1; ctx.stroke(); ctx.setLineDash([]);
        }
        if (k === sc.target) { // a cross: a 5 mm target is a dot at this scale
          ctx.strokeStyle = "#1b9e3a"; ctx.lineWidth = 2; ctx.beginPath();
          ctx.moveTo(wx(p[0]) - 7, wy(p[1])); ctx.lineTo(wx(p[0]) + 7, wy(p[1]));
          ctx.moveTo(wx(p[0]), wy(p[1]) - 7); ctx.lineTo(wx(p[0]), wy(p[1]) + 7); ctx.stroke();
        }
        if (LIVE && state.moved && state.moved[k]) { // moved by hand in live mode
          circle(ctx, wx(p[0]), wy(p[1]), o.radius * view.s + 5);
          ctx.strokeStyle = "#e08a00"; ctx.lineWidth = 2; ctx.stroke();
        }
        if (k === limit) {
          circle(ctx, wx(p[0]), wy(p[1]), o.radius * view.s + 6);
          ctx.strokeStyle = "#e00"; ctx.lineWidth = 2.5; ctx.stroke();
        }
      });
      drawRobot(ctx, s.pose || sc.start, RUN.robot.radius_mm || 250);
      // the whole path faintly, the trail up to the shown step on top (over the robot)
      function path(from, to) {
        ctx.beginPath();
        var n = 0;
        for (var i = from; i <= to && i < steps.length; i++) {
          var q = steps[i].pose;
          if (!q) continue;
          if (n++ === 0) ctx.moveTo(wx(q[0]), wy(q[1])); else ctx.lineTo(wx(q[0]), wy(q[1]));
        }
        if (to >= steps.length && RUN.result && RUN.result.final_pose) {
          ctx.lineTo(wx(RUN.result.final_pose[0]), wy(RUN.result.final_pose[1]));
        }
      }
      if (!state.liveObjs) {
        path(state.i, steps.length);
        ctx.setLineDash([3, 3]); ctx.strokeStyle = "rgba(74,144,217,0.6)"; ctx.lineWidth = 1; ctx.stroke(); ctx.setLineDash([]);
      }
      path(0, state.i);
      ctx.strokeStyle = "#0b4ea2"; ctx.lineWidth = 2; ctx.stroke();
    } else {
      snapshotWorld(s).forEach(function (o) {
        circle(ctx, wx(o[0]), wy(o[1]), o[2] * view.s);
        ctx.fillStyle = classColor(o[3]); ctx.globalAlpha = 0.7; ctx.fill(); ctx.globalAlpha = 1;
      });
      drawRobot(ctx, [0, 0, 0], RUN.robot.radius_mm || 250);
    }
    // scale bar
    ctx.fillStyle = "#333"; ctx.fillRect(10, world.height - 14, 1000 * view.s, 3);
    ctx.font = "11px sans-serif"; ctx.fillText("1 m", 12, world.height - 18);
  }

  // ---- small canvas plots ----------------------------------------------------
  function makeCanvas(parent, w, h, label) {
    var c = el("canvas", { width: w, height: h, "aria-label": label });
    c.style.width = w + "px"; c.style.height = h + "px";
    parent.appendChild(c);
    return c;
  }
  // More sets than this on one variable (MARMOT's heading: 6 target sectors
  // and 4 rows of 12 cones) and the curves and names are a tangle: the sets
  // no marker is in are drawn faint and not named, and a name that fits
  // none of the three label rows is left out (the canvas's tooltip names
  // every set at the pointer).
  var CROWDED = 12;
  var SET_PAD = 4; // px left and right of a set panel's domain (plotSets, and the tooltip's inverse)
  function labelRows(ctx, names, order, px0, L, R) {
    // first-fit into 3 rows: [[set index, x, row, width], ...] of the names drawn
    var out = [];
    order.forEach(function (k) {
      var w = ctx.measureText(names[k]).width;
      var lx = Math.min(Math.max(px0[k] - w / 2, L), R - w);
      for (var row = 0; row < 3; row++) {
        var clear = out.every(function (o) { return o[2] !== row || lx + w + 2 < o[1] || lx > o[1] + o[3] + 2; });
        if (clear) { out.push([k, lx, row, w]); return; }
      }
    });
    return out;
  }
  function plotSets(c, v, heights, markers, value, note) {
    var ctx = c.getContext("2d"), W = c.width, H = c.height, L = SET_PAD, R = W - SET_PAD, T = 14, B = H - 14;
    ctx.clearRect(0, 0, W, H);
    function px(x) { return L + (x - v.min) / (v.max - v.min) * (R - L); }
    function py(m) { return B - m * (B - T); }
    ctx.font = "10px sans-serif";
    var crowded = v.sets.length > CROWDED;
    var lit = v.sets.map(function (set) {
      return !crowded || (heights ? true : (markers || []).some(function (m) { return mu(set, m[0]) > 0; }));
    });
    if (!lit.some(Boolean)) lit = lit.map(function () { return true; }); // no marker in any set: none is fainter
    v.sets.forEach(function (set, k) {
      var col = SERIES_COLORS[k % SERIES_COLORS.length];
      var N = 240, i, x;
      if (heights) {
        var h = heights[k];
        if (h > 0) {
          ctx.beginPath(); ctx.moveTo(px(v.min), py(0));
          for (i = 0; i <= N; i++) { x = v.min + (v.max - v.min) * i / N; ctx.lineTo(px(x), py(Math.min(h, mu(set, x)))); }
          ctx.lineTo(px(v.max), py(0)); ctx.closePath();
          ctx.fillStyle = col; ctx.globalAlpha = 0.45; ctx.fill(); ctx.globalAlpha = 1;
        }
      }
      ctx.beginPath();
      for (i = 0; i <= N; i++) { x = v.min + (v.max - v.min) * i / N; var yy = py(mu(set, x)); if (i === 0) ctx.moveTo(px(x), yy); else ctx.lineTo(px(x), yy); }
      ctx.strokeStyle = col; ctx.lineWidth = 1; ctx.globalAlpha = !lit[k] ? 0.12 : heights ? 0.5 : 0.9; ctx.stroke(); ctx.globalAlpha = 1;
    });
    var names = v.sets.map(function (set) { return set.name; });
    var centres = v.sets.map(function (set) {
      var p = set.points;
      return px(set.type === "untrapeze" ? (p[0] + p[1]) / 2 : (p[1] + p[2]) / 2);
    });
    var order = v.sets.map(function (set, k) { return k; }).filter(function (k) { return lit[k]; });
    var placed = labelRows(ctx, names, order, centres, L, R);
    placed.forEach(function (o) {
      // a white halo: the names stand over the curves
      ctx.strokeStyle = "#fff"; ctx.lineWidth = 3; ctx.lineJoin = "round";
      ctx.strokeText(names[o[0]], o[1], T - 3 + o[2] * 10);
      ctx.lineWidth = 1;
      ctx.fillStyle = SERIES_COLORS[o[0] % SERIES_COLORS.length];
      ctx.fillText(names[o[0]], o[1], T - 3 + o[2] * 10);
    });
    // name@x,row of each name drawn (the tests check that none overlap)
    c.setAttribute("data-labels", placed.map(function (o) { return names[o[0]] + "@" + o[1].toFixed(1) + "," + o[2]; }).join(" "));
    c.setAttribute("data-lit", names.filter(function (n, k) { return lit[k]; }).join(" "));
    ctx.strokeStyle = "#999"; ctx.beginPath(); ctx.moveTo(L, B); ctx.lineTo(R, B); ctx.stroke();
    ctx.fillStyle = "#555"; ctx.fillText(String(v.min), L, H - 2);
    var mx = String(v.max); ctx.fillText(mx, R - ctx.measureText(mx).width, H - 2);
    (markers || []).forEach(function (m) {
      var x = px(Math.min(Math.max(m[0], v.min), v.max));
      ctx.beginPath(); ctx.moveTo(x, B); ctx.lineTo(x - 3, B + 6); ctx.lineTo(x + 3, B + 6); ctx.closePath();
      ctx.fillStyle = m[1]; ctx.fill();
      if (m[2]) { ctx.strokeStyle = m[1]; ctx.globalAlpha = 0.5; ctx.beginPath(); ctx.moveTo(x, B); ctx.lineTo(x, T); ctx.stroke(); ctx.globalAlpha = 1; }
    });
    if (value !== undefined && value !== null) {
      var xv = px(value);
      ctx.strokeStyle = "#c00"; ctx.lineWidth = 2; ctx.beginPath(); ctx.moveTo(xv, T); ctx.lineTo(xv, B); ctx.stroke();
      ctx.lineWidth = 1;
    }
    if (note) { ctx.fillStyle = "#000"; ctx.font = "bold 11px sans-serif"; ctx.fillText(note, W / 2 - ctx.measureText(note).width / 2, B - 4); }
  }

  // ---- panels ------------------------------------------------------------------
  var outCanvases = [], inCanvases = [];
  // the canvas's tooltip: the sets above 0 at the pointer, strongest first
  function setsAt(v, x) {
    var on = v.sets.map(function (set) { return [set.name, mu(set, x)]; })
      .filter(function (e) { return e[1] > 0; })
      .sort(function (a, b) { return b[1] - a[1] || (a[0] < b[0] ? -1 : 1); });
    return v.name + " " + x.toFixed(1) + (v.unit ? " " + v.unit : "") + ": " +
      (on.length ? on.slice(0, 12).map(function (e) { return e[0] + " " + e[1].toFixed(2); }).join(", ") +
        (on.length > 12 ? ", +" + (on.length - 12) + " more" : "") : "no set");
  }
  function hoverSets(c, v) {
    c.addEventListener("mousemove", function (ev) {
      var L = SET_PAD, R = c.width - SET_PAD, f = Math.min(Math.max((ev.offsetX - L) / (R - L), 0), 1);
      c.title = setsAt(v, v.min + f * (v.max - v.min));
    });
  }
  function buildPanels() {
    var oc = $("outputs");
    KB.outputs.forEach(function (v, k) {
      var d = el("div", { "data-output": v.name });
      d.appendChild(el("div", { "class": "olabel", id: "out-label-" + k }));
      outCanvases.push(makeCanvas(d, 440, 78, v.name));
      hoverSets(outCanvases[k], v);
      oc.appendChild(d);
    });
    var ic = $("inputs");
    KB.inputs.forEach(function (v) {
      ic.appendChild(el("div", null, v.name + " (" + v.source + ", " + v.unit + ")"));
      inCanvases.push(makeCanvas(ic, 440, 78, v.name));
      hoverSets(inCanvases[inCanvases.length - 1], v);
    });
    var leg = el("div", { "class": "legend" });
    KB.classes.forEach(function (c, k) {
      var sp = el("span", null, "\u25B2 " + c + "  ");
      sp.style.color = classColor(k);
      leg.appendChild(sp);
    });
    ic.appendChild(leg);
  }

  function renderBehaviours(s) {
    var t = $("behaviours");
    t.textContent = "";
    var hr = el("tr");
    ["behaviour", "trigger degree", "", "active", "desirability", "weight", "threshold"].forEach(function (h) { hr.appendChild(el("th", null, h)); });
    t.appendChild(hr);
    KB.behaviours.forEach(function (b, k) {
      var tr = el("tr", { "data-behaviour": b.name });
      tr.appendChild(el("td", null, b.name));
      tr.appendChild(el("td", { "class": "num" }, fmt(s.activation[k], 4)));
      var bar = el("td"), span = el("span", { "class": "bar" });
      span.style.width = Math.round(80 * s.activation[k]) + "px";
      bar.appendChild(span); tr.appendChild(bar);
      tr.appendChild(el("td", { "class": s.active[k] ? "on" : "off" }, s.active[k] ? "active" : "off"));
      tr.appendChild(el("td", { "class": "num" }, fmt(s.desirability[k], 4)));
      tr.appendChild(el("td", { "class": "num" }, fmt(b.weight, 2)));
      // "0.10 -0.05": on at 0.10, off again below 0.10 - 0.05; without hysteresis the threshold alone
      tr.appendChild(el("td", { "class": "num" }, fmt(b.threshold, 2) +
                        (b.hysteresis > 0 ? " \u2212" + fmt(b.hysteresis, 2) : "")));
      t.appendChild(tr);
    });
  }

  function consText(r) { return r.consequents.map(function (c) { return c[0] + " " + c[1]; }).join(", "); }

  function renderFired(s) {
    var ol = $("fired");
    ol.textContent = "";
    var strongest = -1, top = -1;
    s.fired.forEach(function (f) { if (f[1] > top) { top = f[1]; strongest = f[0]; } });
    s.fired.forEach(function (f) {
      var r = KB.rules[f[0]];
      // shown 1-based, as <fired rule="N">: the N-th <rule> of the rules file
      var li = el("li", { "data-rule": f[0] + 1, "data-strength": f[1], "data-at": KB.rules_file + ":" + r.line, value: f[0] + 1 });
      var det = el("details");
      if (f[0] === strongest) det.open = true;
      var sum = el("summary");
      var bar = el("span", { "class": "bar" });
      bar.style.width = Math.max(1, Math.round(50 * f[1])) + "px";
      sum.appendChild(bar);
      sum.appendChild(document.createTextNode(" " + fmt(f[1], 4) + " "));
      sum.appendChild(el("span", { "class": "loc" }, KB.rules_file + ":" + r.line));
      sum.appendChild(el("span", { "class": "beh" }, " " + KB.behaviours[r.behaviour].name + ": "));
      sum.appendChild(document.createTextNode("\u2192 " + consText(r)));
      det.appendChild(sum);
      det.appendChild(el("pre", null, r.xml));
      li.appendChild(det);
      ol.appendChild(li);
    });
    $("fired-count").textContent = s.fired.length + " of " + KB.rules.length + " rules, " + s.rules_evaluated + " evaluated";
  }

  function renderOutputs(s) {
    var first = 0;
    KB.outputs.forEach(function (v, k) {
      var h = s.alpha ? s.alpha.slice(first, first + v.sets.length) : null;
      first += v.sets.length;
      var val = s.outputs[k];
      var lab = $("out-label-" + k);
      lab.textContent = v.name + " = " + fmt(val, 4) + " " + v.unit + (s.status === "stop" ? "  (safe stop: the default)" : s.defaulted[k] ? "  (no rule fired: the default)" : "");
      lab.setAttribute("data-value", val);
      plotSets(outCanvases[k], v, h || v.sets.map(function () { return 0; }), null, val, null);
    });
  }

  function renderInputs(s) {
    KB.inputs.forEach(function (v, k) {
      var marks = (s.objects || []).map(function (o) { return [inputValue(v, o), classColor(o[0]), o[0] === targetClass()]; });
      plotSets(inCanvases[k], v, null, marks, null, s.objects ? null : "no snapshot (safe stop)");
    });
  }

  function renderDrives(s) {
    var t = $("drives");
    t.textContent = "";
    var hr = el("tr");
    ["wheel", "node", "setpoint", "NMT", "CiA 402", "statusword", "velocity actual"].forEach(function (h) { hr.appendChild(el("th", null, h)); });
    t.appendChild(hr);
    for (var i = 0; i < s.wheels.length; i++) {
      var d = s.canopen ? s.canopen.drives[i] : null;
      var tr = el("tr", { "data-wheel": i });
      tr.appendChild(el("td", null, String(i) + " (" + RUN.robot.wheels[i].angle_deg + "\u00B0)"));
      tr.appendChild(el("td", null, String(RUN.robot.wheels[i].node)));
      tr.appendChild(el("td", { "class": "num" }, String(s.wheels[i])));
      tr.appendChild(el("td", null, d ? (NMT[d.nmt] || ("0x" + d.nmt.toString(16))) : "-"));
      tr.appendChild(el("td", null, d ? (DS402[d.ds402] || String(d.ds402)) : "-"));
      tr.appendChild(el("td", null, d ? "0x" + ("000" + d.statusword.toString(16)).slice(-4) : "-"));
      tr.appendChild(el("td", { "class": "num" }, d ? String(d.vel_actual) : "-"));
      t.appendChild(tr);
    }
    var mr = el("tr");
    var c = s.canopen;
    mr.appendChild(el("td", { colspan: 7 }, c ? "master " + (PHASE[c.phase] || c.phase) +
      (c.fault ? ", fault " + (FAULT[c.fault] || c.fault) + " (node " + c.fault_node + ")" : ", no fault") :
      "no CANopen in this mode (live evaluation of one snapshot)"));
    t.appendChild(mr);
  }

  // ---- charts over the run ---------------------------------------------------
  var charts = [];
  function buildCharts() {
    var box = $("charts");
    var specs = [];
    KB.outputs.forEach(function (v, k) {
      specs.push({ name: v.name + " [" + v.unit + "]", lo: v.min, hi: v.max, series: [function (s) { return s.outputs[k]; }], names: [v.name] });
    });
    specs.push({ name: "behaviour activation", lo: 0, hi: 1,
      series: KB.behaviours.map(function (b, k) { return function (s) { return s.activation[k]; }; }),
      names: KB.behaviours.map(function (b) { return b.name; }) });
    specs.push({ name: RUN.robot.radius_mm ? "clearance, robot rim to the nearest obstacle [mm]" : "nearest obstacle clearance [mm]",
      lo: 0, hi: null, series: [function (s) { return s._clearance; }], names: ["clearance"] });
    specs.forEach(function (sp) {
      var c = makeCanvas(box, 620, 64, sp.name);
      // the series' names after the title, in as many rows as they need
      // (at a fixed pitch from the right, 11 names ran off the canvas)
      sp.legend = legendLayout(c.getContext("2d"), sp.name, sp.names.length > 1 ? sp.names : [], 42, 616);
      if (sp.legend.rows > 1) {
        c.height = 64 + CHART_ROW * (sp.legend.rows - 1);
        c.style.height = c.height + "px";
      }
      c.className = "chart";
      c.addEventListener("click", function (ev) {
        var r = c.getBoundingClientRect();
        var f = (ev.clientX - r.left - 40) / (r.width - 44);
        go(Math.round(f * (steps.length - 1)));
      });
      sp.canvas = c;
      charts.push(sp);
    });
  }
  var CHART_ROW = 12; // px a line of a chart's title and legend takes
  // where each name goes: x and its row (0 is the title's), and the rows taken
  function legendLayout(ctx, title, names, left, right) {
    ctx.font = "10px sans-serif";
    var x = left + ctx.measureText(title).width + 14, row = 0, at = [];
    names.forEach(function (n) {
      var w = ctx.measureText(n).width + 10;
      if (x + w > right) { row += 1; x = left; }
      at.push({ x: x, row: row });
      x += w;
    });
    return { at: at, rows: row + 1 };
  }
  function drawCharts() {
    charts.forEach(function (sp) {
      var c = sp.canvas, ctx = c.getContext("2d"), W = c.width, H = c.height, L = 40, R = W - 4,
          T = CHART_ROW * sp.legend.rows, B = H - 4;
      ctx.clearRect(0, 0, W, H);
      var lo = sp.lo, hi = sp.hi;
      if (hi === null) {
        hi = 1;
        steps.forEach(function (s) { sp.series.forEach(function (f) { var v = f(s); if (v !== null && v > hi) hi = v; }); });
        lo = 0;
        steps.forEach(function (s) { sp.series.forEach(function (f) { var v = f(s); if (v !== null && v < lo) lo = v; }); });
      }
      var n = Math.max(steps.length - 1, 1);
      function px(i) { return L + i / n * (R - L); }
      function py(v) { return B - (v - lo) / (hi - lo || 1) * (B - T); }
      ctx.strokeStyle = "#ddd"; ctx.strokeRect(L, T, R - L, B - T);
      if (lo < 0 && hi > 0) { ctx.beginPath(); ctx.moveTo(L, py(0)); ctx.lineTo(R, py(0)); ctx.stroke(); }
      ctx.font = "10px sans-serif"; ctx.fillStyle = "#555";
      ctx.fillText(sp.name, L + 2, CHART_ROW - 2);
      ctx.fillText(String(Math.round(hi * 100) / 100), 2, T + 8);
      ctx.fillText(String(Math.round(lo * 100) / 100), 2, B);
      sp.series.forEach(function (f, k) {
        ctx.beginPath();
        var started = false;
        steps.forEach(function (s, i) {
          var v = f(s);
          if (v === null || v === undefined) { started = false; return; }
          if (!started) { ctx.moveTo(px(i), py(v)); ctx.lineTo(px(i) + 0.5, py(v)); started = true; } else ctx.lineTo(px(i), py(v));
        });
        ctx.strokeStyle = SERIES_COLORS[k % SERIES_COLORS.length]; ctx.lineWidth = 1.2; ctx.stroke();
        if (sp.names.length > 1) {
          var at = sp.legend.at[k];
          ctx.fillStyle = SERIES_COLORS[k % SERIES_COLORS.length];
          ctx.fillText(sp.names[k], at.x, CHART_ROW * (at.row + 1) - 2);
        }
      });
      ctx.strokeStyle = "#c00"; ctx.lineWidth = 1;
      ctx.beginPath(); ctx.moveTo(px(state.i), T); ctx.lineTo(px(state.i), B); ctx.stroke();
    });
  }

  // ---- the shown step ----------------------------------------------------------
  function render() {
    var s = cur();
    if (!s) return;
    $("step").textContent = String(s.step);
    $("step-t").textContent = fmt(s.t, 3);
    $("tl-scrub").value = String(state.i);
    var st = $("step-status");
    st.textContent = s.status + (s.reason ? ": " + s.reason : "") + (state.live ? " (live snapshot)" : "");
    st.className = "status-" + s.status;
    var pose = $("pose");
    if (s.pose) {
      pose.textContent = "pose x " + fmt(s.pose[0], 1) + " mm, y " + fmt(s.pose[1], 1) + " mm, heading " + fmt(s.pose[2], 1) +
        "\u00B0" + (s._clearance !== null && s._clearance !== undefined ? "; clearance " + fmt(s._clearance, 1) + " mm" : "");
      pose.setAttribute("data-x", s.pose[0]); pose.setAttribute("data-y", s.pose[1]); pose.setAttribute("data-heading", s.pose[2]);
    } else {
      pose.textContent = "robot-centred snapshot (replay): the robot is at the centre, facing up";
    }
    renderBehaviours(s);
    renderOutputs(s);
    renderFired(s);
    renderInputs(s);
    renderDrives(s);
    if ($("follow").checked) fitView();
    drawWorld();
    drawCharts();
  }

  function go(i) {
    if (!steps.length) return;
    state.i = Math.max(0, Math.min(steps.length - 1, i));
    state.live = null; // back to the recorded run: moved objects are forgotten
    state.liveObjs = null;
    state.moved = null;
    render();
  }
  function setPlaying(p) {
    state.playing = p && steps.length > 1;
    $("tl-play").textContent = state.playing ? "pause" : "play";
    if (state.playing) {
      if (state.i >= steps.length - 1) go(0);
      state.last = performance.now(); state.acc = 0;
      requestAnimationFrame(tick);
    }
  }
  function stepDt(i) {
    if (i + 1 < steps.length) return Math.max(steps[i + 1].t - steps[i].t, 0.001);
    return 0.1;
  }
  function tick(now) {
    if (!state.playing) return;
    state.acc += (now - state.last) / 1000 * state.speed;
    state.last = now;
    var moved = false;
    while (state.acc >= stepDt(state.i) && state.i < steps.length - 1) { state.acc -= stepDt(state.i); state.i++; moved = true; }
    if (moved) { state.live = null; render(); }
    if (state.i >= steps.length - 1) { setPlaying(false); return; }
    requestAnimationFrame(tick);
  }

  function wireTimeline() {
    $("tl-home").addEventListener("click", function () { go(0); });
    $("tl-end").addEventListener("click", function () { go(steps.length - 1); });
    $("tl-prev").addEventListener("click", function () { setPlaying(false); go(state.i - 1); });
    $("tl-next").addEventListener("click", function () { setPlaying(false); go(state.i + 1); });
    $("tl-play").addEventListener("click", function () { setPlaying(!state.playing); });
    $("tl-speed").addEventListener("change", function (e) { state.speed = Number(e.target.value); });
    $("tl-scrub").addEventListener("input", function (e) { go(Number(e.target.value)); });
    $("follow").addEventListener("change", function () { fitView(); render(); });
    var keys = { " ": 1, "ArrowLeft": 1, "ArrowRight": 1, "Home": 1, "End": 1 };
    document.addEventListener("keydown", function (e) {
      if (!keys[e.key] || e.altKey || e.ctrlKey || e.metaKey) return;
      e.preventDefault();
      if (e.key === " ") { if (!e.repeat) setPlaying(!state.playing); }
      else if (e.key === "ArrowLeft") { setPlaying(false); go(state.i - 1); }
      else if (e.key === "ArrowRight") { setPlaying(false); go(state.i + 1); }
      else if (e.key === "Home") go(0);
      else if (e.key === "End") go(steps.length - 1);
    }, true);
    document.addEventListener("keyup", function (e) { if (e.key === " ") e.preventDefault(); }, true);
  }

  function setRun(run) {
    RUN = run;
    KB = run.kb;
    steps = run.steps;
    derive();
    $("tl-scrub").max = String(Math.max(steps.length - 1, 0));
    $("n-steps").textContent = String(Math.max(steps.length - 1, 0));
    var info = run.mode + " \u00B7 kb " + KB.name + " " + KB.fingerprint.slice(0, 16);
    if (run.scenario) info += " \u00B7 scenario " + run.scenario.name;
    if (run.result) info += " \u00B7 " + run.result.steps + " steps" + (run.result.outcome ? ", " + run.result.outcome : "") +
      (run.result.hit ? " with " + run.result.hit : "");
    $("run-info").textContent = info;
    $("world-note").textContent = run.scenario ? "(x east, y north; 1 m grid)" : "(robot frame)";
    fitView();
  }

  // ---- live mode (robutt-sim serve) -------------------------------------------
  var live = { busy: false, pending: null, seq: 0 };
  function post(path, body) {
    return fetch(path, { method: "POST", headers: { "Content-Type": "application/json" }, body: JSON.stringify(body) })
      .then(function (r) { return r.json().then(function (j) { if (!r.ok) throw new Error(j.error || r.statusText); return j; }); });
  }
  function livePositions() {
    var s = steps[state.i];
    var objs = RUN.scenario.objects.map(function (o, k) { return objPos(s, k); });
    if (state.liveObjs) objs = state.liveObjs.map(function (p) { return p.slice(); });
    return objs;
  }
  function livePositionsOrScenario(k) {
    if (!RUN.scenario) return null;
    if (state.liveObjs) return state.liveObjs[k].slice();
    return objPos(steps[state.i], k);
  }
  function liveBody(objs) {
    var s = steps[state.i];
    return { pose: s.pose || RUN.scenario.start, t: s.t, objects: objs.map(function (p, k) { return [k, p[0], p[1]]; }) };
  }
  function liveEval(objs) {
    live.pending = objs;
    if (live.busy) return;
    var body = liveBody(objs);
    live.pending = null;
    live.busy = true;
    var t0 = performance.now();
    post("/api/eval", body).then(function (step) {
      live.busy = false;
      step._clearance = null;
      var tc = targetClass(), rr = RUN.robot.radius_mm || 0;
      (step.objects || []).forEach(function (o) {
        if (o[0] === tc) return;
        var c = o[1] / 16 - o[3] / 16 - rr;
        if (step._clearance === null || c < step._clearance) step._clearance = c;
      });
      state.live = step;
      state.liveObjs = objs;
      live.seq++;
      $("live-status").textContent = "engine answered in " + Math.round(performance.now() - t0) + " ms";
      document.body.setAttribute("data-live-seq", String(live.seq));
      render();
      if (live.pending) liveEval(live.pending);
    }).catch(function (err) {
      live.busy = false;
      $("live-status").textContent = "error: " + err.message;
    });
  }
  function wireLive() {
    $("live-bar").hidden = false;
    function hit(ev) {
      var r = world.getBoundingClientRect();
      var x = (ev.clientX - r.left) * world.width / r.width, y = (ev.clientY - r.top) * world.height / r.height;
      var pos = livePositions(), best = -1, bd = 1e9;
      RUN.scenario.objects.forEach(function (o, k) {
        var d = Math.hypot(wx(pos[k][0]) - x, wy(pos[k][1]) - y);
        if (d <= Math.max(o.radius * view.s, 8) + 4 && d < bd) { bd = d; best = k; }
      });
      return { k: best, x: (x - view.ox) / view.s, y: (view.oy - y) / view.s, pos: pos };
    }
    world.addEventListener("pointerdown", function (ev) {
      var h = hit(ev);
      if (h.k < 0) return;
      setPlaying(false);
      state.drag = { k: h.k, pos: h.pos };
      world.setPointerCapture(ev.pointerId);
      world.style.cursor = "grabbing";
    });
    world.addEventListener("pointermove", function (ev) {
      if (!state.drag) {
        world.style.cursor = hit(ev).k >= 0 ? "grab" : "default";
        return;
      }
      var h = hit(ev);
      var pos = state.drag.pos.map(function (p) { return p.slice(); });
      pos[state.drag.k] = [h.x, h.y];
      state.moved = state.moved || {};
      state.moved[state.drag.k] = true;
      state.liveObjs = pos;
      liveEval(pos);
      drawWorld();
    });
    function end() { state.drag = null; world.style.cursor = "default"; }
    world.addEventListener("pointerup", end);
    world.addEventListener("pointercancel", end);
    $("live-run").addEventListener("click", function () {
      var body = liveBody(livePositions());
      $("live-status").textContent = "running...";
      post("/api/run", body).then(function (run) {
        state.live = null; state.liveObjs = null; state.moved = null;
        setRun(run); go(0);
        $("live-status").textContent = "ran " + run.result.steps + " steps: " + (run.result.outcome || "");
      }).catch(function (err) { $("live-status").textContent = "error: " + err.message; });
    });
    $("live-reset").addEventListener("click", function () {
      fetch("/api/scenario").then(function (r) { return r.json(); }).then(function (run) {
        state.live = null; state.liveObjs = null; state.moved = null; setRun(run); go(0);
        $("live-status").textContent = "scenario as loaded";
      }).catch(function (err) { $("live-status").textContent = "error: " + err.message; });
    });
    $("kb-rebuild").addEventListener("click", function () {
      $("kb-banner-text").textContent = "rebuilding...";
      post("/api/rebuild", {}).then(function (j) {
        $("kb-banner-text").textContent = j.message || "rebuilt";
        if (j.ok) setTimeout(function () { location.reload(); }, 1500);
      }).catch(function (err) { $("kb-banner-text").textContent = "rebuild failed: " + err.message; });
    });
    function poll() {
      fetch("/api/kb").then(function (r) { return r.json(); }).then(function (k) {
        var b = $("kb-banner");
        if (k.changed || k.errors) {
          b.hidden = false;
          $("kb-banner-text").textContent = k.errors ? "The knowledge base on disk has errors; the last good one keeps running." :
            "The knowledge base changed on disk.";
          $("kb-errors").textContent = k.errors || "";
          $("kb-rebuild").hidden = !!k.errors;
        } else {
          b.hidden = true;
        }
      }).catch(function () { /* the server is gone or restarting: try again */ })
        .then(function () { setTimeout(poll, 1000); });
    }
    poll();
  }

  // ---- start -------------------------------------------------------------------
  setRun(RUN);
  buildPanels();
  buildCharts();
  wireTimeline();
  if (LIVE) wireLive();
  go(0);
  // for tools and tests: world -> canvas pixels, and the step on show
  window.robutt = {
    toCanvas: function (x, y) { return [wx(x), wy(y)]; },
    shown: function () { return cur(); },
    objectAt: function (k) { return livePositionsOrScenario(k); },
    get busy() { return live.busy || !!live.pending; }
  };
  window.robuttReadyMs = performance.now();
  document.body.setAttribute("data-ready", "1");
})();
