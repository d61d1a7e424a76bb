// seatopt report explorer: the one script a report embeds (no network, no libraries).
// It reads the JSON blocks <script type="application/json" class="seatopt-view"> that the Rust
// side (src/output/explore.rs) writes and draws their views into the <div class="explore">
// before each block. It also makes every data table sortable by a click on its header.
(function () {
  "use strict";
  var SVGNS = "http://www.w3.org/2000/svg";
  // The static figures' palette (src/output/plot/style.rs), so a case or design has one colour in
  // the interactive and the static charts of a report.
  var COLOURS = ["#0072b2", "#d55e00", "#009e73", "#cc79a7", "#e69f00", "#56b4e9", "#333333", "#8c564b"];

  function svg(tag, attrs, parent) {
    var e = document.createElementNS(SVGNS, tag);
    for (var k in attrs) e.setAttribute(k, attrs[k]);
    if (parent) parent.appendChild(e);
    return e;
  }
  function html(tag, attrs, parent, text) {
    var e = document.createElement(tag);
    for (var k in attrs) e.setAttribute(k, attrs[k]);
    if (text !== undefined) e.textContent = text;
    if (parent) parent.appendChild(e);
    return e;
  }
  function finite(v) { return typeof v === "number" && isFinite(v); }
  function fmt(v) {
    if (!finite(v)) return "–";
    var a = Math.abs(v);
    if (a !== 0 && (a >= 1e5 || a < 1e-3)) return v.toExponential(3);
    return String(Number(v.toPrecision(4)));
  }
  function colour(i) { return COLOURS[i % COLOURS.length]; }

  // ---- scales and axes -------------------------------------------------------------------------
  function extent(values, log) {
    var lo = Infinity, hi = -Infinity;
    values.forEach(function (v) {
      if (finite(v) && (!log || v > 0)) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
    });
    if (lo === Infinity) return [0, 1];
    if (lo === hi) { var d = lo === 0 ? 1 : Math.abs(lo) * 0.05; return [lo - d, hi + d]; }
    if (log) return [lo, hi];
    var pad = (hi - lo) * 0.04;
    return [lo - pad, hi + pad];
  }
  function scale(dom, range, log) {
    var f = log ? Math.log10 : function (v) { return v; };
    var d0 = f(dom[0]), d1 = f(dom[1]), s = (range[1] - range[0]) / (d1 - d0);
    var map = function (v) { return range[0] + (f(v) - d0) * s; };
    map.invert = function (p) { var u = d0 + (p - range[0]) / s; return log ? Math.pow(10, u) : u; };
    map.ticks = function () {
      if (log) {
        var out = [];
        for (var e = Math.floor(d0); e <= Math.ceil(d1); e++) {
          [1, 2, 5].forEach(function (m) { var t = m * Math.pow(10, e); if (t >= dom[0] && t <= dom[1]) out.push(t); });
        }
        return out;
      }
      var span = dom[1] - dom[0], step = Math.pow(10, Math.floor(Math.log10(span / 5)));
      if (span / step > 10) step *= 2;
      if (span / step > 10) step *= 2.5;
      var ts = [];
      for (var t = Math.ceil(dom[0] / step) * step; t <= dom[1] + 1e-12 * span; t += step) ts.push(Math.abs(t) < 1e-12 * span ? 0 : t);
      return ts;
    };
    return map;
  }
  // A plot area inside an SVG of width w and height h; returns the inner box.
  function frame(root, w, h, xs, ys, xLabel, yLabel) {
    var box = { left: 64, right: w - 16, top: 14, bottom: h - 44 };
    svg("rect", { x: box.left, y: box.top, width: box.right - box.left, height: box.bottom - box.top, fill: "#fff",
      stroke: "#9aa5b1", class: "plot-area" }, root);
    xs.ticks().forEach(function (t) {
      var x = xs(t);
      svg("line", { x1: x, x2: x, y1: box.top, y2: box.bottom, stroke: "#eef1f4" }, root);
      svg("text", { x: x, y: box.bottom + 15, "text-anchor": "middle", class: "tick" }, root).textContent = fmt(t);
    });
    ys.ticks().forEach(function (t) {
      var y = ys(t);
      svg("line", { x1: box.left, x2: box.right, y1: y, y2: y, stroke: "#eef1f4" }, root);
      svg("text", { x: box.left - 6, y: y + 4, "text-anchor": "end", class: "tick" }, root).textContent = fmt(t);
    });
    svg("text", { x: (box.left + box.right) / 2, y: h - 8, "text-anchor": "middle", class: "axis-title" }, root)
      .textContent = xLabel;
    svg("text", { x: 14, y: (box.top + box.bottom) / 2, "text-anchor": "middle", class: "axis-title",
      transform: "rotate(-90 14 " + (box.top + box.bottom) / 2 + ")" }, root).textContent = yLabel;
    return box;
  }

  // ---- tooltip ---------------------------------------------------------------------------------
  var tip = null;
  function showTip(lines, ev) {
    if (!tip) { tip = html("div", { class: "seatopt-tooltip", role: "tooltip" }, document.body); }
    tip.textContent = "";
    lines.forEach(function (l, i) { html(i === 0 ? "strong" : "div", {}, tip, l); });
    tip.hidden = false;
    var x = ev.clientX + 14, y = ev.clientY + 14;
    tip.style.left = Math.min(x, window.innerWidth - tip.offsetWidth - 8) + "px";
    tip.style.top = Math.min(y, window.innerHeight - tip.offsetHeight - 8) + "px";
  }
  function hideTip() { if (tip) tip.hidden = true; }

  // ---- sortable tables -------------------------------------------------------------------------
  function cellValue(td) {
    var t = td.textContent.trim().replace(/\u2212/g, "-").replace(/,/g, "");
    var v = parseFloat(t);
    return isNaN(v) ? null : v;
  }
  function sortable(table) {
    var heads = table.querySelectorAll("thead th");
    heads.forEach(function (th, c) {
      th.classList.add("sortable");
      th.tabIndex = 0;
      th.title = "sort by this column";
      var sort = function () {
        var dir = th.getAttribute("aria-sort") === "ascending" ? "descending" : "ascending";
        heads.forEach(function (o) { o.removeAttribute("aria-sort"); });
        th.setAttribute("aria-sort", dir);
        var body = table.tBodies[0], rows = Array.prototype.slice.call(body.rows);
        var numeric = th.classList.contains("num");
        rows.sort(function (a, b) {
          var x = a.cells[c], y = b.cells[c];
          var r;
          if (numeric) {
            var u = cellValue(x), v = cellValue(y);
            // Blank or "–" cells go last in either direction.
            if (u === null || v === null) return (u === null) - (v === null);
            r = u - v;
          } else {
            r = x.textContent.localeCompare(y.textContent, undefined, { numeric: true });
          }
          return dir === "ascending" ? r : -r;
        });
        rows.forEach(function (r) { body.appendChild(r); });
      };
      th.addEventListener("click", sort);
      th.addEventListener("keydown", function (e) { if (e.key === "Enter" || e.key === " ") { e.preventDefault(); sort(); } });
    });
  }

  // ---- curves with case toggles (evaluate, simulate) -------------------------------------------
  var hiddenCases = {};
  // One colour per case name across all charts.
  var caseColours = {}, caseCount = 0;
  function caseColour(name) {
    if (!(name in caseColours)) caseColours[name] = colour(caseCount++);
    return caseColours[name];
  }
  var curveViews = [];
  function applyToggles() {
    curveViews.forEach(function (v) {
      v.paths.forEach(function (p) { p.style.display = hiddenCases[p.getAttribute("data-case")] ? "none" : ""; });
      v.boxes.forEach(function (b) { b.checked = !hiddenCases[b.getAttribute("data-case")]; });
    });
  }
  function curves(host, d) {
    var bar = html("div", { class: "toggles" }, host);
    html("span", { class: "hint" }, bar, "cases:");
    var w = 900, h = 380;
    var root = svg("svg", { viewBox: "0 0 " + w + " " + h, class: "explore-chart", role: "img",
      "aria-label": d.title }, host);
    var xsAll = [], ysAll = [];
    d.series.forEach(function (s) { xsAll = xsAll.concat(s.x); ysAll = ysAll.concat(s.y); });
    var xs = scale(extent(xsAll, d.log_x), [64, w - 16], d.log_x);
    var ys = scale(extent(ysAll, d.log_y), [h - 44, 14], d.log_y);
    frame(root, w, h, xs, ys, d.x_label, d.y_label);
    var view = { paths: [], boxes: [] };
    d.series.forEach(function (s, i) {
      var pts = [];
      for (var k = 0; k < s.x.length; k++) {
        if (finite(s.x[k]) && finite(s.y[k]) && (!d.log_x || s.x[k] > 0) && (!d.log_y || s.y[k] > 0)) {
          pts.push(xs(s.x[k]).toFixed(1) + "," + ys(s.y[k]).toFixed(1));
        }
      }
      var p = svg("polyline", { points: pts.join(" "), fill: "none", stroke: caseColour(s.name), "stroke-width": 1.6,
        class: "series", "data-case": s.name }, root);
      p.addEventListener("mousemove", function (ev) {
        var r = root.getBoundingClientRect(), px = (ev.clientX - r.left) * w / r.width, x = xs.invert(px);
        var best = 0;
        for (var k = 1; k < s.x.length; k++) if (Math.abs(s.x[k] - x) < Math.abs(s.x[best] - x)) best = k;
        showTip([s.name, d.x_label + ": " + fmt(s.x[best]), d.y_label + ": " + fmt(s.y[best])], ev);
      });
      p.addEventListener("mouseleave", hideTip);
      view.paths.push(p);
      var label = html("label", { class: "toggle" }, bar);
      var box = html("input", { type: "checkbox", class: "case-toggle", "data-case": s.name }, label);
      box.checked = true;
      var sw = html("span", { class: "swatch" }, label);
      sw.style.background = caseColour(s.name);
      label.appendChild(document.createTextNode(s.name));
      box.addEventListener("change", function () {
        if (box.checked) delete hiddenCases[s.name]; else hiddenCases[s.name] = true;
        applyToggles();
      });
      view.boxes.push(box);
    });
    curveViews.push(view);
  }

  // ---- Pareto front: scatter with hover, brush and pins; parallel coordinates -------------------
  function pareto(host, d) {
    var n = d.points.length, nf = d.fields.length;
    var state = { x: d.x, y: d.y, selected: null, pinned: [] };
    var controls = html("div", { class: "controls" }, host);
    var pick = function (label, key) {
      var l = html("label", {}, controls, label + " ");
      var s = html("select", { class: "axis-" + key }, l);
      d.fields.forEach(function (f, i) { html("option", { value: i }, s, f.label); });
      s.value = state[key];
      s.addEventListener("change", function () { state[key] = +s.value; draw(); });
    };
    pick("x", "x");
    pick("y", "y");
    var count = html("span", { class: "selection-count" }, controls);
    var clear = html("button", { type: "button", class: "clear-selection" }, controls, "clear selection");
    clear.addEventListener("click", function () { state.selected = null; draw(); });
    html("p", { class: "hint" }, host, "Hover a point for its design; drag a rectangle to select; click a point to pin it " +
      "into the table below (click again to unpin).");
    var w = 640, h = 420, pw = 960, ph = 320;
    var scatter = svg("svg", { viewBox: "0 0 " + w + " " + h, class: "explore-chart scatter", role: "img",
      "aria-label": "front, one point per design" }, host);
    var parallel = svg("svg", { viewBox: "0 0 " + pw + " " + ph, class: "explore-chart parallel", role: "img",
      "aria-label": "parallel coordinates of the front" }, host);
    html("h3", {}, host, "Pinned designs");
    var pinned = html("table", { class: "data pinned" }, host);
    var head = html("tr", {}, html("thead", {}, pinned));
    html("th", {}, head, "design");
    d.fields.forEach(function (f) { html("th", { class: "num" }, head, f.label); });
    html("th", {}, head, "");
    var pinnedBody = html("tbody", {}, pinned);

    var isSel = function (i) { return state.selected === null || state.selected.indexOf(i) >= 0; };
    var isPinned = function (i) { return state.pinned.indexOf(i) >= 0; };
    var drawn = [];
    var lines = function (i) {
      var out = [d.points[i].id];
      d.fields.forEach(function (f, k) { out.push(f.label + ": " + fmt(d.points[i].values[k])); });
      // Points drawn on top of each other: name the hidden ones.
      var here = [];
      if (drawn[i]) {
        drawn.forEach(function (p, j) {
          if (p && j !== i && Math.abs(p[0] - drawn[i][0]) < 5 && Math.abs(p[1] - drawn[i][1]) < 5) here.push(d.points[j].id);
        });
      }
      if (here.length) out.push("at the same place: " + here.join(", "));
      return out;
    };
    var togglePin = function (i) {
      var at = state.pinned.indexOf(i);
      if (at >= 0) state.pinned.splice(at, 1); else state.pinned.push(i);
      draw();
    };
    var brush = null;

    function draw() {
      scatter.textContent = "";
      parallel.textContent = "";
      var fx = d.fields[state.x], fy = d.fields[state.y];
      var xv = d.points.map(function (p) { return p.values[state.x]; });
      var yv = d.points.map(function (p) { return p.values[state.y]; });
      var xs = scale(extent(xv), [64, w - 16]), ys = scale(extent(yv), [h - 44, 14]);
      var box = frame(scatter, w, h, xs, ys, fx.label, fy.label);
      var area = scatter.querySelector(".plot-area");
      area.style.cursor = "crosshair";
      drawn = d.points.map(function (p, i) { return finite(xv[i]) && finite(yv[i]) ? [xs(xv[i]), ys(yv[i])] : null; });
      d.points.forEach(function (p, i) {
        if (!finite(xv[i]) || !finite(yv[i])) return;
        var c = svg("circle", { cx: xs(xv[i]).toFixed(1), cy: ys(yv[i]).toFixed(1), r: isPinned(i) ? 7 : 5,
          class: "pt" + (isSel(i) ? "" : " dimmed") + (isPinned(i) ? " pinned" : ""), "data-i": i,
          "data-design": p.id }, scatter);
        c.addEventListener("mouseenter", function (ev) { showTip(lines(i), ev); highlight(i, true); });
        c.addEventListener("mousemove", function (ev) { showTip(lines(i), ev); });
        c.addEventListener("mouseleave", function () { hideTip(); highlight(i, false); });
        c.addEventListener("click", function () { togglePin(i); });
      });
      // Brush: drag on the plot area.
      var toData = function (ev) {
        var r = scatter.getBoundingClientRect();
        return [(ev.clientX - r.left) * w / r.width, (ev.clientY - r.top) * h / r.height];
      };
      area.addEventListener("mousedown", function (ev) {
        ev.preventDefault();
        var p = toData(ev);
        brush = { x0: p[0], y0: p[1], rect: svg("rect", { class: "brush", x: p[0], y: p[1], width: 0, height: 0 }, scatter) };
      });
      scatter.onmousemove = function (ev) {
        if (!brush) return;
        var p = toData(ev);
        brush.x1 = Math.max(box.left, Math.min(box.right, p[0]));
        brush.y1 = Math.max(box.top, Math.min(box.bottom, p[1]));
        brush.rect.setAttribute("x", Math.min(brush.x0, brush.x1));
        brush.rect.setAttribute("y", Math.min(brush.y0, brush.y1));
        brush.rect.setAttribute("width", Math.abs(brush.x1 - brush.x0));
        brush.rect.setAttribute("height", Math.abs(brush.y1 - brush.y0));
      };
      drawParallel();
      drawPinned();
      count.textContent = state.selected === null ? "all " + n + " designs" :
        state.selected.length + " of " + n + " designs selected";
    }
    window.addEventListener("mouseup", function () {
      if (!brush) return;
      var b = brush;
      brush = null;
      if (b.x1 === undefined || Math.abs(b.x1 - b.x0) < 3 || Math.abs(b.y1 - b.y0) < 3) { draw(); return; }
      var xlo = Math.min(b.x0, b.x1), xhi = Math.max(b.x0, b.x1), ylo = Math.min(b.y0, b.y1), yhi = Math.max(b.y0, b.y1);
      state.selected = [];
      scatter.querySelectorAll("circle.pt").forEach(function (c) {
        var cx = +c.getAttribute("cx"), cy = +c.getAttribute("cy");
        if (cx >= xlo && cx <= xhi && cy >= ylo && cy <= yhi) state.selected.push(+c.getAttribute("data-i"));
      });
      draw();
    });

    function highlight(i, on) {
      var l = parallel.querySelector('polyline[data-i="' + i + '"]');
      if (l) l.classList.toggle("hover", on);
    }

    function drawParallel() {
      var left = 60, right = pw - 60, top = 24, bottom = ph - 46;
      var step = nf > 1 ? (right - left) / (nf - 1) : 0;
      var axes = d.fields.map(function (f, k) {
        var vals = d.points.map(function (p) { return p.values[k]; });
        return scale(extent(vals), [bottom, top]);
      });
      d.fields.forEach(function (f, k) {
        var x = left + k * step;
        svg("line", { x1: x, x2: x, y1: top, y2: bottom, stroke: "#6b7785" }, parallel);
        // Labels alternate between two rows so that long ones do not run into each other.
        svg("text", { x: x, y: ph - (k % 2 ? 8 : 22), "text-anchor": "middle", class: "axis-title small" }, parallel)
          .textContent = f.label;
        var t = axes[k].ticks();
        [t[0], t[t.length - 1]].forEach(function (v) {
          if (v === undefined) return;
          svg("text", { x: x + 4, y: axes[k](v) + 3, class: "tick" }, parallel).textContent = fmt(v);
        });
      });
      var order = [];
      for (var i = 0; i < n; i++) order.push(i);
      // Selected and pinned lines on top.
      order.sort(function (a, b) { return (isSel(a) + 2 * isPinned(a)) - (isSel(b) + 2 * isPinned(b)); });
      order.forEach(function (i) {
        var pts = d.fields.map(function (f, k) {
          var v = d.points[i].values[k];
          return (left + k * step).toFixed(1) + "," + (finite(v) ? axes[k](v) : bottom).toFixed(1);
        });
        var l = svg("polyline", { points: pts.join(" "), class: "pc-line" + (isSel(i) ? "" : " dimmed") +
          (isPinned(i) ? " pinned" : ""), "data-i": i, fill: "none" }, parallel);
        l.addEventListener("mouseenter", function (ev) { showTip(lines(i), ev); l.classList.add("hover"); });
        l.addEventListener("mouseleave", function () { hideTip(); l.classList.remove("hover"); });
        l.addEventListener("click", function () { togglePin(i); });
      });
    }

    function drawPinned() {
      pinnedBody.textContent = "";
      if (state.pinned.length === 0) {
        var r = html("tr", { class: "empty" }, pinnedBody);
        html("td", { colspan: nf + 2, class: "hint" }, r, "no design pinned yet");
        return;
      }
      state.pinned.forEach(function (i) {
        var r = html("tr", { "data-i": i }, pinnedBody);
        html("td", {}, r, d.points[i].id);
        d.points[i].values.forEach(function (v) { html("td", { class: "num" }, r, fmt(v)); });
        var b = html("button", { type: "button", class: "unpin", title: "unpin" }, html("td", {}, r), "×");
        b.addEventListener("click", function () { togglePin(i); });
      });
    }
    draw();
  }

  // ---- designs of a monte-carlo study: selector and histograms on demand ------------------------
  function designs(host, d) {
    var nd = d.designs.length;
    var state = { objective: 0, shown: [] };
    var controls = html("div", { class: "controls" }, host);
    var l = html("label", {}, controls, "objective ");
    var sel = html("select", { class: "objective" }, l);
    d.objectives.forEach(function (o, k) { html("option", { value: k }, sel, o.label); });
    var bw = html("button", { type: "button", class: "best-worst" }, controls, "best and worst");
    var all = html("button", { type: "button", class: "all" }, controls, "all");
    var none = html("button", { type: "button", class: "none" }, controls, "none");
    var note = html("p", { class: "note" }, host);
    var list = html("div", { class: "design-list" }, host);
    var boxes = d.designs.map(function (des, i) {
      var lab = html("label", { class: "toggle", title: des.label }, list);
      var b = html("input", { type: "checkbox", class: "design-toggle", "data-design": des.name }, lab);
      lab.appendChild(document.createTextNode(des.name));
      b.addEventListener("change", function () {
        var at = state.shown.indexOf(i);
        if (b.checked && at < 0) state.shown.push(i);
        if (!b.checked && at >= 0) state.shown.splice(at, 1);
        state.why = "chosen";
        draw();
      });
      return b;
    });
    var w = 900, h = 360;
    var chart = svg("svg", { viewBox: "0 0 " + w + " " + h, class: "explore-chart histogram", role: "img",
      "aria-label": "histograms of the chosen objective" }, host);
    var legend = html("div", { class: "legend" }, host);

    function p95(i) { return d.designs[i].p95[state.objective]; }
    function bestWorst() {
      var order = [];
      for (var i = 0; i < nd; i++) if (finite(p95(i))) order.push(i);
      order.sort(function (a, b) { return p95(a) - p95(b); });
      if (order.length <= 4) return order;
      return order.slice(0, 2).concat(order.slice(order.length - 2));
    }
    function draw() {
      boxes.forEach(function (b, i) { b.checked = state.shown.indexOf(i) >= 0; });
      var o = d.objectives[state.objective];
      var names = state.shown.map(function (i) { return d.designs[i].name; });
      if (state.why === "best-worst" && nd > 4) {
        note.textContent = "Showing " + names.length + " of " + nd + " designs: the two with the lowest and the two with " +
          "the highest p95 " + o.label + " (" + names.join(", ") + "). Tick any design to add its histogram.";
      } else {
        note.textContent = "Showing " + names.length + " of " + nd + " designs" + (names.length ? " (" + names.join(", ") + ")" : "") +
          " for " + o.label + ".";
      }
      chart.textContent = "";
      legend.textContent = "";
      var edges = o.edges;
      var maxShare = 0;
      state.shown.forEach(function (i) {
        var c = o.counts[i], total = c.reduce(function (a, b) { return a + b; }, 0);
        c.forEach(function (v) { if (total > 0) maxShare = Math.max(maxShare, v / total); });
      });
      var xs = scale([edges[0], edges[edges.length - 1]], [64, w - 16]);
      var ys = scale([0, Math.max(maxShare, 0.01) * 1.05], [h - 44, 14]);
      frame(chart, w, h, xs, ys, o.label, "share of the design's samples");
      state.shown.forEach(function (i, k) {
        var c = o.counts[i], total = c.reduce(function (a, b) { return a + b; }, 0);
        if (total === 0) return;
        var pts = [xs(edges[0]).toFixed(1) + "," + ys(0).toFixed(1)];
        c.forEach(function (v, b) {
          var y = ys(v / total).toFixed(1);
          pts.push(xs(edges[b]).toFixed(1) + "," + y, xs(edges[b + 1]).toFixed(1) + "," + y);
        });
        pts.push(xs(edges[edges.length - 1]).toFixed(1) + "," + ys(0).toFixed(1));
        var p = svg("polyline", { points: pts.join(" "), fill: colour(k), "fill-opacity": 0.12, stroke: colour(k),
          "stroke-width": 1.6, class: "hist", "data-design": d.designs[i].name }, chart);
        p.addEventListener("mousemove", function (ev) {
          var des = d.designs[i];
          showTip([des.label, "samples: " + total, "p50: " + fmt(des.p50[state.objective]), "p95: " + fmt(p95(i))], ev);
        });
        p.addEventListener("mouseleave", hideTip);
        var item = html("span", { class: "toggle" }, legend);
        html("span", { class: "swatch" }, item).style.background = colour(k);
        item.appendChild(document.createTextNode(d.designs[i].label));
      });
    }
    sel.addEventListener("change", function () {
      state.objective = +sel.value;
      if (state.why === "best-worst") state.shown = bestWorst();
      draw();
    });
    bw.addEventListener("click", function () { state.shown = bestWorst(); state.why = "best-worst"; draw(); });
    all.addEventListener("click", function () {
      state.shown = d.designs.map(function (x, i) { return i; });
      state.why = "chosen";
      draw();
    });
    none.addEventListener("click", function () { state.shown = []; state.why = "chosen"; draw(); });
    state.shown = bestWorst();
    state.why = "best-worst";
    draw();
  }

  var VIEWS = { curves: curves, pareto: pareto, designs: designs };
  function start() {
    document.querySelectorAll("table.data").forEach(sortable);
    document.querySelectorAll("script.seatopt-view").forEach(function (s) {
      var host = document.getElementById(s.getAttribute("data-for"));
      if (!host) return;
      host.textContent = "";
      try {
        var d = JSON.parse(s.textContent);
        VIEWS[d.view](host, d);
        host.setAttribute("data-ready", "true");
      } catch (e) {
        host.textContent = "This view could not be drawn: " + e;
        host.setAttribute("data-error", String(e));
      }
    });
    document.body.setAttribute("data-explorer", "ready");
  }
  if (document.readyState === "loading") document.addEventListener("DOMContentLoaded", start); else start();
})();
