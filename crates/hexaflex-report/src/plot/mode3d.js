// hexaflex: the interactive 3D view of the natural modes (plot/mode3d.rs).
//
// Plain canvas 2D, no library, no network: the hexapod (base and platform attachment points,
// the six legs, the platform frame at the reference point) is projected orthographically
// after a rotation the reader controls by dragging (azimuth about z, elevation about the
// horizontal screen axis). The chosen mode is animated: the platform point p moves to
// o + s q t + R(s q θ)(p − o), the shape φ = [t; θ] at the reference point o scaled by the
// modal coordinate q (the static figures' exaggeration) and s = sin(2π τ / 2 s), R the exact
// rotation (Rodrigues), so the platform keeps its shape. Frame: the platform frame {P}, z up.
(function () {
  "use strict";

  function rodrigues(w, v) {
    var a = Math.hypot(w[0], w[1], w[2]);
    if (a < 1e-15) return [v[0], v[1], v[2]];
    var k = [w[0] / a, w[1] / a, w[2] / a];
    var c = Math.cos(a), s = Math.sin(a);
    var kv = k[0] * v[0] + k[1] * v[1] + k[2] * v[2];
    var x = [k[1] * v[2] - k[2] * v[1], k[2] * v[0] - k[0] * v[2], k[0] * v[1] - k[1] * v[0]];
    return [0, 1, 2].map(function (i) {
      return v[i] * c + x[i] * s + k[i] * kv * (1 - c);
    });
  }

  function init(root) {
    var data = JSON.parse(root.querySelector("script[type='application/json']").textContent);
    var canvas = root.querySelector("canvas");
    var ctx = canvas.getContext("2d");
    var caption = root.querySelector(".mv-caption");
    var buttons = root.querySelectorAll("button[data-mode]");
    var mode = 0;
    var yaw = -0.65, pitch = 0.42;
    var drag = null;
    var start = performance.now();
    var o = data.reference;

    function select(j) {
      mode = j;
      buttons.forEach(function (b) {
        b.setAttribute("aria-pressed", String(Number(b.dataset.mode) === j));
      });
      var m = data.modes[j];
      caption.textContent = "Mode " + (j + 1) + " at " + m.frequency_hz.toFixed(2) +
        " Hz. Effective mass: " + m.effective.join(", ") + ".";
    }
    buttons.forEach(function (b) {
      b.addEventListener("click", function () { select(Number(b.dataset.mode)); });
    });
    canvas.addEventListener("pointerdown", function (e) {
      drag = { x: e.clientX, y: e.clientY, yaw: yaw, pitch: pitch };
      canvas.setPointerCapture(e.pointerId);
    });
    canvas.addEventListener("pointermove", function (e) {
      if (!drag) return;
      yaw = drag.yaw + (e.clientX - drag.x) * 0.01;
      pitch = Math.max(-1.5, Math.min(1.5, drag.pitch + (e.clientY - drag.y) * 0.01));
    });
    canvas.addEventListener("pointerup", function () { drag = null; });

    // World (platform frame, m) to canvas pixels: rotate about z by yaw, tilt by pitch,
    // then x right and z up on the screen; depth is the rotated y.
    function project(p) {
      var x = p[0] - data.centre[0], y = p[1] - data.centre[1], z = p[2] - data.centre[2];
      var cy = Math.cos(yaw), sy = Math.sin(yaw), cp = Math.cos(pitch), sp = Math.sin(pitch);
      var x1 = cy * x - sy * y, y1 = sy * x + cy * y;
      var y2 = cp * y1 - sp * z, z2 = sp * y1 + cp * z;
      var scale = 0.42 * Math.min(canvas.width, canvas.height) / data.size;
      return [canvas.width / 2 + scale * x1, canvas.height / 2 - scale * z2, y2];
    }

    function displaced(s) {
      var m = data.modes[mode], q = s * m.q;
      var t = [m.shape[0] * q, m.shape[1] * q, m.shape[2] * q];
      var w = [m.shape[3] * q, m.shape[4] * q, m.shape[5] * q];
      return data.platform.map(function (p) {
        var r = rodrigues(w, [p[0] - o[0], p[1] - o[1], p[2] - o[2]]);
        return [o[0] + t[0] + r[0], o[1] + t[1] + r[1], o[2] + t[2] + r[2]];
      });
    }

    function polygon(points, fill, stroke, dash) {
      ctx.beginPath();
      points.forEach(function (p, i) {
        var q = project(p);
        if (i === 0) ctx.moveTo(q[0], q[1]); else ctx.lineTo(q[0], q[1]);
      });
      ctx.closePath();
      ctx.setLineDash(dash || []);
      if (fill) { ctx.fillStyle = fill; ctx.fill(); }
      if (stroke) { ctx.strokeStyle = stroke; ctx.lineWidth = 1.5; ctx.stroke(); }
      ctx.setLineDash([]);
    }

    function line(a, b, color, width) {
      var p = project(a), q = project(b);
      ctx.beginPath();
      ctx.moveTo(p[0], p[1]);
      ctx.lineTo(q[0], q[1]);
      ctx.strokeStyle = color;
      ctx.lineWidth = width;
      ctx.stroke();
    }

    function label(p, text, color, dx, dy) {
      var q = project(p);
      ctx.fillStyle = color;
      ctx.fillText(text, q[0] + dx, q[1] + dy);
    }

    function frame(now) {
      var s = Math.sin(2 * Math.PI * (now - start) / 2000);
      var moved = displaced(s);
      ctx.setTransform(1, 0, 0, 1, 0, 0);
      ctx.fillStyle = "#ffffff";
      ctx.fillRect(0, 0, canvas.width, canvas.height);
      ctx.font = "13px 'DejaVu Sans', sans-serif";
      ctx.textAlign = "center";
      ctx.textBaseline = "middle";
      polygon(data.base_outline.map(function (i) { return data.base[i]; }), "#eef3f8", "#0072B2");
      polygon(data.platform_outline.map(function (i) { return data.platform[i]; }), null, "#888888", [5, 4]);
      polygon(data.platform_outline.map(function (i) { return moved[i]; }), "rgba(213,94,0,0.18)", "#D55E00");
      for (var i = 0; i < 6; i++) {
        line(data.base[i], moved[i], "#555555", 2.5);
      }
      for (i = 0; i < 6; i++) {
        var b = project(data.base[i]), p = project(moved[i]);
        ctx.fillStyle = "#0072B2";
        ctx.fillRect(b[0] - 4, b[1] - 4, 8, 8);
        ctx.beginPath();
        ctx.arc(p[0], p[1], 4.5, 0, 2 * Math.PI);
        ctx.fillStyle = "#D55E00";
        ctx.fill();
        var mid = [0, 1, 2].map(function (k) { return data.base[i][k] + 0.4 * (moved[i][k] - data.base[i][k]); });
        label(mid, String(i + 1), "#222222", 10, 0);
      }
      var axes = [[1, 0, 0, "x"], [0, 1, 0, "y"], [0, 0, 1, "z"]];
      axes.forEach(function (a) {
        var tip = [o[0] + a[0] * data.axis_length, o[1] + a[1] * data.axis_length, o[2] + a[2] * data.axis_length];
        line(o, tip, "#222222", 1.5);
        label(tip, a[3], "#222222", 0, -9);
      });
      ctx.textAlign = "left";
      ctx.fillStyle = "#555555";
      ctx.fillText("drag to rotate", 10, canvas.height - 12);
      window.requestAnimationFrame(frame);
    }

    select(0);
    window.requestAnimationFrame(frame);
  }

  document.querySelectorAll(".hexaflex-mode-view").forEach(init);
})();
