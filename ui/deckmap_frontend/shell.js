/*
 * The planner page's shell (ui/shell.py inlines this after preview.js into Streamlit's page): the first
 * picture of the ice where the map will be, while Streamlit's page loads, handed over to the map frame.
 *
 * Until the map frame exists, the picture sits where the planner's layout puts the map (the sidebar, the
 * page's padding, the map column: 3 of 4.25 parts of the content row, under the heading, solve bar and map
 * controls); once the frame exists it follows the frame's rectangle (redrawn at its width, as the frame
 * draws its own). It is removed when the frame has painted its first picture or its interactive map (a frame that
 * finds the shell showing skips its own first picture and loads deck.js at once), when
 * the page changes, when the picture cannot be fetched, and after 60 s at the latest.
 * window.__arcticShell: marks "drawn" and "painted" (the picture on screen), "handedOver" (epoch ms); state
 * ("loading", "handed over", "failed", "left", "expired"); rect (where the picture was last placed).
 */
(function () {
  "use strict";
  var el = document.getElementById("arctic-shell");
  var cfgEl = document.getElementById("arctic-shell-config");
  if (!el || !cfgEl || !window.ArcticPreview) return;
  var cfg = JSON.parse(cfgEl.textContent);
  var canvas = el.querySelector("canvas");
  var shell = { marks: {}, state: "loading", errors: [], canvas: canvas }; // the canvas stays readable once removed
  window.__arcticShell = shell;
  var started = Date.now(), path = location.pathname, buf = null, drawnW = 0, drawnH = 0, timer = null;
  var FRAME = "iframe[title='ui.deckmap.deckmap']";

  function mark(name) {
    if (!(name in shell.marks)) shell.marks[name] = Date.now();
  }

  // [left, top, width, height, the frame or null] in CSS pixels of the viewport
  function where() {
    var f = document.querySelector(FRAME);
    if (f) {
      var r = f.getBoundingClientRect();
      if (r.width > 50 && r.height > 50) return [r.left, r.top, r.width, r.height, f];
    }
    var vw = document.documentElement.clientWidth || window.innerWidth;
    var side = vw >= 768 ? 300 : 0, pad = vw >= 768 ? 80 : 16;
    var w = Math.max(280, (vw - side - 2 * pad - 16) * 3 / 4.25);
    return [side + pad, vw >= 1100 ? 453 : 478, w, cfg.height || 560, f];
  }

  function draw(w, h) {
    var view = JSON.parse(JSON.stringify(cfg.view)); // fitView refits the zoom to this width, as the frame does
    window.ArcticPreview.fitView(view, w, h);
    window.ArcticPreview.draw(canvas, buf, view, w, h);
    drawnW = w;
    drawnH = h;
  }

  function place() {
    var r = where();
    el.style.left = r[0] + "px";
    el.style.top = r[1] + "px";
    el.style.width = r[2] + "px";
    el.style.height = r[3] + "px";
    shell.rect = [r[0], r[1], r[2], r[3]];
    if (buf && (Math.abs(r[2] - drawnW) > 1 || Math.abs(r[3] - drawnH) > 1)) draw(r[2], r[3]);
    return r[4];
  }

  function done(state) {
    if (timer !== null) clearInterval(timer);
    timer = null;
    shell.state = state;
    el.style.opacity = "0";
    setTimeout(function () { if (el.parentNode) el.parentNode.removeChild(el); }, 300);
  }

  // the map frame has its own picture (or its interactive map) on screen
  function frameShows(f) {
    try {
      var d = f.contentWindow && f.contentWindow.__deckmap;
      return !!(d && d.marks && (d.marks.previewPainted || d.marks.firstMap));
    } catch (err) {
      return false;
    }
  }

  function tick() {
    if (location.pathname !== path) return done("left");
    if (Date.now() - started > 60000) return done("expired");
    var f = place();
    if (f && frameShows(f)) {
      mark("handedOver");
      done("handed over");
    }
  }

  function show(b) {
    if (shell.state !== "loading") return;
    buf = b;
    place(); // draws the picture at the place's size
    el.hidden = false;
    mark("drawn");
    requestAnimationFrame(function () { setTimeout(function () { mark("painted"); }, 0); });
  }

  function failed(err) {
    shell.errors.push(String(err));
    done("failed");
  }

  if (cfg.data) { // the preview file is in the page (base64): drawn now, while the page is parsed
    try {
      var bin = atob(cfg.data), bytes = new Uint8Array(bin.length);
      for (var i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
      show(bytes.buffer);
    } catch (err) {
      failed(err);
    }
  } else {
    fetch(cfg.preview, { credentials: "same-origin" }).then(function (r) {
      if (!r.ok) throw new Error(cfg.preview + ": HTTP " + r.status);
      return r.arrayBuffer();
    }).then(show).catch(failed);
  }
  if (shell.state === "loading") timer = setInterval(tick, 100);
})();
