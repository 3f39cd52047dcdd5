(function () {
  "use strict";
  var N = 12, LAT = [-90, -60, -30, 0, 0, 30, 60, 90];
  function sub(a, b) { return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]; }
  function cross(a, b) {
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
  }
  function unit(a) {
    var n = Math.hypot(a[0], a[1], a[2]);
    return n > 1e-12 ? [a[0] / n, a[1] / n, a[2] / n] : null;
  }
  // Vertices of capsules [x0,y0,z0,x1,y1,z1,r] (null or NaN: collapsed, invisible).
  function capsuleVertices(caps) {
    var x = [], y = [], z = [];
    caps.forEach(function (c) {
      var ok = c && c.every(function (v) { return v !== null && isFinite(v); });
      var p0 = ok ? c.slice(0, 3) : [0, 0, 0], p1 = ok ? c.slice(3, 6) : [0, 0, 0];
      var r = ok ? c[6] : 0, a = unit(sub(p1, p0)) || [0, 0, 1];
      var u = unit(cross(a, Math.abs(a[0]) < 0.9 ? [1, 0, 0] : [0, 1, 0]));
      var v = cross(a, u);
      LAT.forEach(function (lat, ring) {
        var c0 = ring < 4 ? p0 : p1, th = lat * Math.PI / 180;
        var s = r * Math.sin(th), q = r * Math.cos(th);
        for (var k = 0; k < N; k++) {
          var ph = 2 * Math.PI * k / N, cu = q * Math.cos(ph), cv = q * Math.sin(ph);
          x.push(c0[0] + a[0] * s + u[0] * cu + v[0] * cv);
          y.push(c0[1] + a[1] * s + u[1] * cu + v[1] * cv);
          z.push(c0[2] + a[2] * s + u[2] * cu + v[2] * cv);
        }
      });
    });
    return { x: x, y: y, z: z };
  }
  function capsuleFaces(count) {
    var i = [], j = [], k = [], per = LAT.length * N;
    for (var c = 0; c < count; c++) {
      for (var ring = 0; ring < LAT.length - 1; ring++) {
        for (var m = 0; m < N; m++) {
          var a = c * per + ring * N + m, b = c * per + ring * N + (m + 1) % N;
          i.push(a, b); j.push(b, b + N); k.push(a + N, a + N);
        }
      }
    }
    return { i: i, j: j, k: k };
  }
  function column(points, axis) {
    return points.map(function (p) { return p === null || p[axis] === null ? null : p[axis]; });
  }
  function setup(root) {
    var data = JSON.parse(root.querySelector(".replay-data").textContent);
    var plot = root.querySelector(".replay-plot");
    var slider = root.querySelector(".replay-slider");
    var caption = root.querySelector(".replay-caption");
    var play = root.querySelector(".replay-play");
    var nR = data.robot_labels.length, nH = data.human_labels.length;
    var fr = capsuleFaces(nR), fh = capsuleFaces(nH);
    function meshes(f) {
      return [capsuleVertices(data.robot[f]), capsuleVertices(data.human[f])];
    }
    function pairXYZ(f) {
      var p = data.closest[f];
      return p && p[0] && p[0][0] !== null ? [p[0], p[1]] : [[null, null, null], [null, null, null]];
    }
    var m = meshes(0), pr = pairXYZ(0), ee = data.ee.length ? [data.ee[0]] : [[null, null, null]];
    var traces = [
      { type: "mesh3d", name: "robot", x: m[0].x, y: m[0].y, z: m[0].z, i: fr.i, j: fr.j,
        k: fr.k, color: "#1f77b4", opacity: 0.85, flatshading: true, hoverinfo: "name",
        showlegend: true },
      { type: "mesh3d", name: "human", x: m[1].x, y: m[1].y, z: m[1].z, i: fh.i, j: fh.j,
        k: fh.k, color: "#ff7f0e", opacity: 0.85, flatshading: true, hoverinfo: "name",
        showlegend: true },
      { type: "scatter3d", mode: "lines+markers", name: "closest pair", x: column(pr, 0),
        y: column(pr, 1), z: column(pr, 2), line: { color: "#d62728", width: 6 },
        marker: { size: 3, color: "#d62728" } },
      { type: "scatter3d", mode: "lines", name: "end-effector path",
        x: column(data.ee_path, 0), y: column(data.ee_path, 1), z: column(data.ee_path, 2),
        line: { color: "#222", width: 3 } },
      { type: "scatter3d", mode: "lines", name: "desired path",
        x: column(data.desired_path, 0), y: column(data.desired_path, 1),
        z: column(data.desired_path, 2), line: { color: "#999", width: 3, dash: "dash" } },
      { type: "scatter3d", mode: "markers", name: "end effector", x: column(ee, 0),
        y: column(ee, 1), z: column(ee, 2), marker: { size: 4, color: "#222" } }
    ];
    var lo = data.range[0], hi = data.range[1], span = sub(hi, lo);
    var big = Math.max(span[0], span[1], span[2]) || 1;
    var layout = {
      margin: { l: 0, r: 0, t: 10, b: 0 }, showlegend: true, uirevision: "keep",
      legend: { x: 0, y: 1 },
      scene: {
        xaxis: { range: [lo[0], hi[0]], title: { text: "x [m]" } },
        yaxis: { range: [lo[1], hi[1]], title: { text: "y [m]" } },
        zaxis: { range: [lo[2], hi[2]], title: { text: "z [m]" } },
        aspectmode: "manual",
        aspectratio: { x: span[0] / big, y: span[1] / big, z: span[2] / big }
      }
    };
    function show(f) {
      var m = meshes(f), pr = pairXYZ(f);
      var e = data.ee.length ? [data.ee[f]] : [[null, null, null]];
      Plotly.restyle(plot, {
        x: [m[0].x, m[1].x, column(pr, 0), column(e, 0)],
        y: [m[0].y, m[1].y, column(pr, 1), column(e, 1)],
        z: [m[0].z, m[1].z, column(pr, 2), column(e, 2)]
      }, [0, 1, 2, 5]);
      var d = data.distance[f];
      caption.textContent = "t = " + data.t[f].toFixed(2) + " s · " + (d === null
        ? (nH ? "human unknown or untracked" : "nobody in the cell")
        : "closest " + data.pair[f] + ": " + d.toFixed(3) + " m");
      root.dataset.frame = String(f);
    }
    var timer = null;
    function stop() { clearInterval(timer); timer = null; play.textContent = "Play"; }
    play.addEventListener("click", function () {
      if (timer) { stop(); return; }
      play.textContent = "Pause";
      var last = data.t.length - 1;
      if (+slider.value >= last) { slider.value = 0; show(0); }
      var step = last > 0 ? 1000 * (data.t[last] - data.t[0]) / last : 100;
      timer = setInterval(function () {
        var f = +slider.value + 1;
        if (f > last) { stop(); return; }
        slider.value = f; show(f);
      }, Math.max(20, step));
    });
    slider.addEventListener("input", function () { show(+slider.value); });
    Plotly.newPlot(plot, traces, layout, { displaylogo: false, responsive: true })
      .then(function () { show(0); root.dataset.ready = "1"; });
  }
  function start() { document.querySelectorAll(".replay").forEach(setup); }
  if (document.readyState === "loading") {
    document.addEventListener("DOMContentLoaded", start);
  } else { start(); }
})();

