/*
 * The first picture of the ice: the cells of a preview file (arctic_core/viz/preview.py, "ARP1": cell centres,
 * colours and the land rings) drawn on a 2D canvas in deck.gl's projection of the map's initial view.
 *
 * Shared by the map frame (main.js draws it while deck.js loads) and the planner page's shell (ui/shell.py
 * inlines this file into the page, so the ice is on screen before Streamlit's own page has loaded).
 * No dependencies; sets window.ArcticPreview = {projector, draw, fitView, OCEAN, LAND}.
 */
(function () {
  "use strict";
  var OCEAN = "rgb(233,241,247)", LAND = "rgb(214,205,186)";

  // deck.gl's projection of the initial view, in CSS pixels: GlobeViewport (deck.gl 9, pitch and bearing 0)
  // or a Web Mercator MapView. Returns null for a point on the far side of the globe.
  function projector(view, w, h) {
    var vs = view.initialViewState || {};
    var type = ((view.views || [])[0] || {})["@@type"] || "MapView";
    var lng0 = vs.longitude || 0, lat0 = vs.latitude || 0, zoom = vs.zoom || 0, R = Math.PI / 180;
    if (type.indexOf("Globe") >= 0) {
      var latS = Math.max(Math.min(lat0, 85.051129), -85.051129);
      var scale = Math.pow(2, zoom) / (Math.PI * Math.cos(latS * R));
      var k = 256 * scale / h, alt = 1.5, horizon = 1 / (alt / k + 1);
      var ct = Math.cos(lat0 * R), stt = Math.sin(lat0 * R);
      return function (lng, lat) {
        var phi = lat * R, dl = (lng - lng0) * R, cp = Math.cos(phi);
        var x1 = cp * Math.sin(dl), y1 = -cp * Math.cos(dl), z1 = Math.sin(phi);
        var y2 = y1 * ct - z1 * stt, z2 = y1 * stt + z1 * ct;
        if (-y2 < horizon) return null;
        var depth = alt + k * (y2 + 1);
        return [w / 2 + k * x1 / depth * alt * h, h / 2 - k * z2 / depth * alt * h];
      };
    }
    var s = 512 * Math.pow(2, zoom) / (2 * Math.PI);
    var merc = function (lat) { return Math.log(Math.tan(Math.PI / 4 + Math.max(Math.min(lat, 85), -85) * R / 2)); };
    var m0 = merc(lat0);
    return function (lng, lat) {
      var dl = ((lng - lng0 + 540) % 360) - 180;
      return [w / 2 + dl * R * s, h / 2 + (m0 - merc(lat)) * s];
    };
  }

  // the preview file's cells and land on `canvas`, sized w x h CSS pixels
  function draw(canvas, buf, view, w, h) {
    var dv = new DataView(buf);
    var magic = String.fromCharCode(dv.getUint8(0), dv.getUint8(1), dv.getUint8(2), dv.getUint8(3));
    if (magic !== "ARP1") throw new Error("not a map preview");
    var n = dv.getUint32(4, true), nRings = dv.getUint32(8, true), nPts = dv.getUint32(12, true);
    var radiusKm = dv.getFloat32(16, true);
    var off = 20;
    var xy = new Float32Array(buf, off, 2 * n); off += 8 * n;
    var rgb = new Uint8Array(buf, off, 3 * n); off += 3 * n + ((4 - (3 * n) % 4) % 4);
    var lens = new Uint32Array(buf, off, nRings); off += 4 * nRings;
    var pts = new Float32Array(buf, off, 2 * nPts);
    var dpr = window.devicePixelRatio || 1;
    canvas.width = Math.round(w * dpr);
    canvas.height = Math.round(h * dpr);
    var ctx = canvas.getContext("2d");
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    ctx.fillStyle = OCEAN;
    ctx.fillRect(0, 0, w, h);
    var proj = projector(view, w, h);
    var dLat = radiusKm / 111.195;
    var ang = [];
    for (var j = 0; j < 6; j++) ang.push([Math.cos(j * Math.PI / 3), Math.sin(j * Math.PI / 3)]);
    for (var i = 0; i < n; i++) {
      var lng = xy[2 * i], lat = xy[2 * i + 1];
      var p = proj(lng, lat);
      if (!p || p[0] < -20 || p[1] < -20 || p[0] > w + 20 || p[1] > h + 20) continue;
      var q = proj(lng, lat + dLat);
      var r = q ? Math.max(0.6, Math.hypot(q[0] - p[0], q[1] - p[1]) * 1.08) : 1;
      ctx.fillStyle = "rgb(" + rgb[3 * i] + "," + rgb[3 * i + 1] + "," + rgb[3 * i + 2] + ")";
      ctx.beginPath();
      ctx.moveTo(p[0] + r * ang[0][0], p[1] + r * ang[0][1]);
      for (j = 1; j < 6; j++) ctx.lineTo(p[0] + r * ang[j][0], p[1] + r * ang[j][1]);
      ctx.fill();
    }
    ctx.fillStyle = LAND;
    var at = 0;
    for (var g = 0; g < nRings; g++) {
      var started = false, prevLng = null, shift = 0;
      ctx.beginPath();
      for (var t = 0; t < lens[g]; t++) {
        var lo = pts[2 * (at + t)], la = pts[2 * (at + t) + 1];
        if (prevLng !== null && Math.abs(lo + shift - prevLng) > 180) shift += prevLng > lo + shift ? 360 : -360;
        prevLng = lo + shift;
        var pp = proj(lo + shift, la);
        if (!pp) continue;
        if (started) ctx.lineTo(pp[0], pp[1]); else { ctx.moveTo(pp[0], pp[1]); started = true; }
      }
      if (started) ctx.fill();
      at += lens[g];
    }
  }

  // the server framed the view for a 900 px wide map; refit the zoom to a w x h map (as viz.frame_for)
  function fitView(view, w, h) {
    var f = view.fit, vs = view.initialViewState;
    if (!f || !vs || view.fitted) return;
    var span = Math.max(f.span_lng, f.span_lat * w / Math.max(h, 1), 1) * 1.1;
    vs.zoom = Math.min(Math.max(Math.log2(360 / span * w / 512), 0.5), 8);
    view.fitted = true;
  }

  window.ArcticPreview = { projector: projector, draw: draw, fitView: fitView, OCEAN: OCEAN, LAND: LAND };
})();
