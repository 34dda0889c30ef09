/* Arctic route planner map: a Streamlit (components v1) frame around deck.gl that keeps the heavy layers.
 *
 * Two decks share one camera: the base deck (ocean, land, H3 ice cells, graticule) under the overlay
 * deck (routes, legs, waypoints, markers; transparent, on top, it takes the mouse). A weight change
 * only redraws the overlay canvas: the tens of thousands of hexagon triangles are not drawn again,
 * which is most of the cost of a frame in a software-rendered browser.
 *
 * Map first: this script runs before deck.js (5 MB, loaded async, parsed off the main thread where the
 * browser can) and draws a first picture of the ice on a 2D canvas from the preview file (cell centres
 * and colours, ~150 kB; arctic_core/viz/preview.py) as soon as the first render message names it. The
 * interactive decks replace it once deck.js has loaded and the base deck has drawn.
 *
 * The server (ui/deckmap.py) writes the base layers and the preview as content-named files into the
 * component folder; this frame fetches them over HTTP (the browser caches them) and keeps up to
 * MAX_BASES converted bases. Base layers are converted to deck.gl layers once and reused by reference,
 * so deck.gl never recomputes the hexagons. The overlay comes with every render message.
 *
 * Args: base_url, base_key, preview_url, overlay (JSON text), overlay_key, view ({views,
 *       initialViewState}), view_key, tooltip (hexagon template), height, selectable, revision (what the
 *       page shows, e.g. a hash of the request: window.__deckmap.lastDrawn and .history tell tests and
 *       benchmarks when the frame showed a given state), ship ({lat, lng, course, t, tip} or null: the ship
 *       at the voyage's time, a DOM marker over the decks; window.__deckmap.shipPlaced says where and when),
 *       drag ({wps: [[lng, lat], ...], done} or null: the route whose interior waypoints can be dragged, and the id
 *       of the last drag the page has handled).
 * Value sent back (on a click or a waypoint drag only): {click: {id, layer, h}} or {drag: {id, wp, lat, lng}}.
 *
 * Frames on demand: the animation loop inside each deck (luma.gl's AnimationLoop) asks the browser
 * for a frame after every frame and draws only when something changed, so two idle decks cost 2 x 60
 * requestAnimationFrame calls a second (about a tenth of a core in a software-rendered browser).
 * Each deck gets a frame provider (frameGate) that passes the loop's request on only while the
 * deck has work or was just woken, and otherwise parks it; setProps, input on the map and a resize
 * wake it. An idle map requests no frames (window.__deckmap.frames counts them).
 */
(function () {
  "use strict";
  var MAX_BASES = 4;
  var HEX = "ice-cells";
  var PICKABLE_BASE = ["ice-cells", "removed-cells", "land"];
  var instance = Math.random().toString(36).slice(2, 10);
  var mapEl = document.getElementById("map");
  var baseEl = document.getElementById("base");
  var overEl = document.getElementById("over");
  var msgEl = document.getElementById("msg");
  var tipEl = document.getElementById("tip");
  var previewEl = document.getElementById("preview");
  var st = {
    base: null, over: null, viewState: null, bases: new Map(), baseKey: null, viewKey: null,
    overlayKey: null, overlay: [], tooltip: "", selectable: false, click: null,
    deckReady: false, latest: null, previewKey: null, previewShown: false, fetches: new Map(),
    clicks: 0, height: 0, highlight: -1, hoverQueued: null, pending: null,
    lastDrawn: null, history: [], baseLoads: 0, baseDraws: 0, overlayLoads: 0, renders: 0, errors: [],
    frames: {}, gates: [], ship: null, shipKey: null, shipMoves: 0, shipPlaced: null,
    dragArgs: null, dragging: null, dragShown: null, drags: 0, dragSent: null, dragAnswered: null,
    marks: { frame: Math.round(performance.timeOrigin), script: Date.now() } // epoch ms of the first-map steps
  };
  (performance.getEntriesByType("resource") || []).forEach(function (e) { // benchmarks/bench_dashboard.py --contexts
    var name = e.name.split("/").pop();
    if (name === "deck.js") st.marks.deckLoaded = Math.round(performance.timeOrigin + e.responseEnd);
  });
  window.__deckmap = st; // read by tests/test_browser.py and benchmarks/bench_dashboard.py

  function post(type, data) {
    var msg = { isStreamlitMessage: true, type: type };
    for (var k in data) msg[k] = data[k];
    window.parent.postMessage(msg, "*");
  }

  function sendValue() {
    post("streamlit:setComponentValue", { value: { click: st.click }, dataType: "json" });
  }

  function setHeight(h) {
    if (h === st.height) return;
    st.height = h;
    mapEl.style.height = h + "px";
    post("streamlit:setFrameHeight", { height: h });
  }

  function message(text) {
    msgEl.textContent = text || "";
    msgEl.hidden = !text;
  }

  function drawn(d) {
    d.t = Date.now();
    st.lastDrawn = d;
    st.history.push(d);
    if (st.history.length > 50) st.history.shift();
  }

  // a state drawn before both decks had drawn (the first map, a new base) is stamped once they have
  function stampPending() {
    if (st.pending && st.baseDraws > st.pending.baseDraws && st.over.isInitialized) {
      var d = st.pending;
      st.pending = null;
      delete d.baseDraws;
      drawn(d);
      mark("firstMap");
      hidePreview();
      drawFurniture();
    }
  }

  // ------------------------------------------------------------------ picking, tooltip, clicks
  function fill(template, obj) {
    var src = obj.properties || obj;
    return template.replace(/\{(\w+)\}/g, function (m, k) {
      var v = src[k];
      return v === undefined || v === null ? "–" : String(v);
    });
  }

  function pickBase(x, y) {
    if (!st.base || !st.base.isInitialized) return null;
    return st.base.pickObject({ x: x, y: y, radius: 1, layerIds: PICKABLE_BASE });
  }

  function showTip(x, y, html) {
    if (!html) {
      tipEl.hidden = true;
      return;
    }
    tipEl.innerHTML = html;
    tipEl.hidden = false;
    var w = mapEl.clientWidth;
    tipEl.style.left = Math.min(x + 12, Math.max(0, w - tipEl.offsetWidth - 4)) + "px";
    tipEl.style.top = (y + 12) + "px";
  }

  function setHighlight(index) {
    if (index === st.highlight) return;
    st.highlight = index;
    drawBase(); // the hovered hexagon is drawn highlighted (a base redraw, as any hover highlight)
  }

  function hover(info) {
    if (!info || info.x < 0) {
      showTip(0, 0, "");
      setHighlight(-1);
      return;
    }
    if (info.object && info.object.tip) {
      showTip(info.x, info.y, info.object.tip);
      setHighlight(-1);
      return;
    }
    var p = pickBase(info.x, info.y);
    if (p && p.object) {
      showTip(info.x, info.y, fill(st.tooltip, p.object));
      setHighlight(p.layer && p.layer.id === HEX ? p.index : -1);
    } else {
      showTip(0, 0, "");
      setHighlight(-1);
    }
  }

  function handleEvent(type, info) {
    if (type === "deck-hover-event") {
      showCursor(info && info.coordinate);
      st.hoverQueued = info; // one base pick per animation frame at most
      requestAnimationFrame(function () {
        var q = st.hoverQueued;
        st.hoverQueued = null;
        if (q) hover(q);
      });
      return;
    }
    if (type !== "deck-click-event" || !st.selectable || !info) return;
    var layer = info.layer ? info.layer.id : null;
    var o = info.object;
    if (!o) {
      var p = pickBase(info.x, info.y);
      if (p && p.object) {
        o = p.object;
        layer = p.layer.id;
      }
    }
    if (!layer) return;
    var src = (o && (o.properties || o)) || {};
    st.clicks += 1;
    st.click = { id: instance + ":" + st.clicks, layer: layer, h: src.h === undefined ? null : String(src.h) };
    sendValue();
  }

  // ------------------------------------------------------------------ frames on demand
  var WAKE_MS = 250; // after a wake, frames flow this long even when the deck reports nothing to do
  var WAKE_EVENTS = ["pointerdown", "pointermove", "pointerup", "pointercancel", "pointerleave", "mousedown",
                     "mousemove", "mouseup", "mouseleave", "wheel", "dblclick", "click", "contextmenu",
                     "touchstart", "touchmove", "touchend", "touchcancel", "keydown", "keyup", "focus", "blur"];

  // what the deck still has to do ("" when nothing: its next frame would draw nothing)
  function deckWork(deck) {
    if (!deck.isInitialized || !deck.layerManager) return "initializing";
    if (bufferStale(deck)) return "resize";
    if (deck.needsRedraw({ clearRedrawFlags: false })) return "redraw";
    if (deck.layerManager.needsUpdate()) return "layers";
    var layers = deck.layerManager.getLayers();
    for (var i = 0; i < layers.length; i++) if (!layers[i].isLoaded) return "loading";
    var controllers = (deck.viewManager && deck.viewManager.controllers) || {};
    for (var k in controllers) {
      var tm = controllers[k] && controllers[k].transitionManager;
      if (tm && tm.transition && tm.transition.inProgress) return "transition";
    }
    if (deck._pickRequest && deck._pickRequest.event) return "picking";
    return "";
  }

  // luma.gl gives the canvas its drawing-buffer size on a frame after the canvas got its CSS size; until then
  // the deck draws into the 300 x 150 default buffer, stretched. Counted as work (a few frames at most).
  function bufferStale(deck) {
    var c = deck.canvas;
    if (!c || !c.clientWidth || (deck.__resizeFrames || 0) > 30) return false;
    var dpr = window.devicePixelRatio || 1;
    var stale = Math.abs(c.width - c.clientWidth * dpr) > 2 || Math.abs(c.height - c.clientHeight * dpr) > 2;
    deck.__resizeFrames = stale ? (deck.__resizeFrames || 0) + 1 : 0;
    if (stale) deck.redraw("resize");
    return stale;
  }

  // The deck's animation frame provider: a frame request goes to the browser while the deck has work
  // or was woken in the last WAKE_MS, else it waits (parked) until wake().
  function frameGate(deck, name) {
    var count = st.frames[name] = { requested: 0, parked: 0, wakes: 0 };
    var parked = null; // {id, cb, real}: the loop's request that is waiting, or was woken
    var parkedIds = 0;
    var lastWake = performance.now();
    var broken = false;

    function busy() {
      if (broken || performance.now() - lastWake < WAKE_MS) return true;
      try {
        return !!deckWork(deck);
      } catch (err) { // deck.gl internals changed: draw every frame as deck.gl does by itself
        broken = true;
        st.errors.push("frame gate: " + String(err));
        return true;
      }
    }

    var provider = {
      requestAnimationFrame: function (cb) {
        count.requested += 1;
        if (busy()) return window.requestAnimationFrame(cb);
        count.parked += 1;
        parkedIds -= 1; // negative: never a browser frame id
        parked = { id: parkedIds, cb: cb, real: null };
        return parked.id;
      },
      cancelAnimationFrame: function (id) {
        if (parked && id === parked.id) {
          if (parked.real !== null) window.cancelAnimationFrame(parked.real);
          parked = null;
        } else if (!(typeof id === "number" && id < 0)) {
          window.cancelAnimationFrame(id);
        }
      }
    };

    function wake() {
      lastWake = performance.now();
      if (!parked || parked.real !== null) return;
      var p = parked;
      count.wakes += 1;
      p.real = window.requestAnimationFrame(function (t) {
        if (parked === p) parked = null;
        p.cb(t);
      });
    }

    if (!deck.animationLoop || !deck.animationLoop.setProps) return function () {};
    var setProps = deck.setProps;
    deck.setProps = function (props) { // every change the page or the other deck makes wakes the loop
      var out = setProps.call(deck, props);
      wake();
      return out;
    };
    deck.animationLoop.setProps({ animationFrameProvider: provider });
    st.gates.push(wake);
    return wake;
  }

  function wakeAll() {
    for (var i = 0; i < st.gates.length; i++) st.gates[i]();
  }

  WAKE_EVENTS.forEach(function (type) {
    window.addEventListener(type, wakeAll, { capture: true, passive: true });
  });
  window.addEventListener("resize", wakeAll);
  document.addEventListener("visibilitychange", wakeAll);
  if (window.ResizeObserver) new ResizeObserver(wakeAll).observe(mapEl);


  // ------------------------------------------------------------------ map furniture (DOM over the canvases)
  // Labelled graticule, place names and port markers, scale bar (nm and km), cursor position in degrees and
  // minutes, zoom in/out, reset view and fullscreen. Drawn on change only (a render, a view change, a resize):
  // nothing here asks for animation frames.
  var labelsEl = document.getElementById("labels");
  var scaleEl = document.getElementById("scale");
  var cursorEl = document.getElementById("cursor");
  var GRAT_LATS = [50, 60, 70, 80];
  var GRAT_LNGS = [];
  for (var gl = -180; gl < 180; gl += 30) GRAT_LNGS.push(gl);
  var NM_M = 1852, EARTH_M = 6371008.8;
  var furn = { placesKey: null, places: [], nodes: [], grat: [] };

  function wrapLng(x) { return ((x + 540) % 360) - 180; }

  function degMin(v, pos, neg, width) { // 71°16.2′N, 072°04.2′E
    var hemi = v >= 0 ? pos : neg;
    var a = Math.abs(v), d = Math.floor(a), m = Math.round((a - d) * 600) / 10;
    if (m >= 60) { d += 1; m = 0; }
    var ds = String(d);
    while (ds.length < width) ds = "0" + ds;
    return ds + "°" + (m < 10 ? "0" : "") + m.toFixed(1) + "′" + hemi;
  }

  function formatPosition(lng, lat) {
    return degMin(lat, "N", "S", 2) + " " + degMin(wrapLng(lng), "E", "W", 3);
  }

  function currentView() {
    var vs = st.viewState || (st.latest && st.latest.view.initialViewState) || {};
    var views = (st.latest && st.latest.view.views) || [];
    return { views: views, initialViewState: vs };
  }

  // [lng, lat] -> CSS pixels of the map as it is now (deck's own viewport once drawn; before, the preview's
  // projection of the initial view); null when off screen or on the far side of the globe
  function placer() {
    var w = mapEl.clientWidth || 900, h = st.height || 560;
    var mine = projector(currentView(), w, h); // horizon test for the globe (and the position before deck.gl)
    var vp = drawnViewport();
    var lng0 = currentView().initialViewState.longitude || 0;
    return function (lng, lat) {
      var p = mine(lng, lat);
      if (!p) return null;
      // the flat map repeats: a place is drawn on the copy nearest the centre (deck.gl itself does not wrap)
      if (vp) p = vp.project([lng0 + wrapLng(lng - lng0), lat]);
      if (!p || !isFinite(p[0]) || p[0] < -40 || p[1] < -20 || p[0] > w + 40 || p[1] > h + 20) return null;
      return p;
    };
  }

  // deck.gl's viewport of the overlay, only once the decks have drawn (asking a deck for its viewports before
  // its first draw keeps it from ever drawing its layers)
  function drawnViewport() {
    if (!st.marks.firstMap || !st.over || !st.over.isInitialized) return null;
    try {
      return st.over.getViewports()[0] || null;
    } catch (err) {
      return null;
    }
  }

  function label(cls, text, title) {
    var el = document.createElement("div");
    el.className = "lbl " + cls;
    el.textContent = text;
    if (title) el.title = title;
    labelsEl.appendChild(el);
    return el;
  }

  function setPlaces(places, key) {
    if (furn.placesKey === key) return;
    furn.placesKey = key;
    labelsEl.textContent = "";
    furn.nodes = [];
    furn.grat = [];
    GRAT_LATS.forEach(function (la) { furn.grat.push({ el: label("grat", la + "°N"), lat: la, lng: null }); });
    GRAT_LNGS.forEach(function (lo) {
      var t = lo === -180 ? "180°" : lo === 0 ? "0°" : Math.abs(lo) + "°" + (lo < 0 ? "W" : "E");
      furn.grat.push({ el: label("grat", t), lat: null, lng: lo });
    });
    (places || []).forEach(function (p) {
      var cls = p.k === "port" ? "port" + (p.ok ? "" : " off") : p.k;
      var el = label(cls, p.n, p.k === "port" ? (p.ok ? "Click: set the " + (p.role || "next endpoint") + " to " + p.n
        : p.n + " is outside this corridor" + (p.alt ? "; the " + p.alt + " corridor holds it (switch in the sidebar)"
        : "")) : "");
      el.dataset.place = p.n;
      el.dataset.kind = p.k;
      if (p.k === "port" && p.ok) {
        el.addEventListener("click", function (ev) {
          ev.stopPropagation();
          if (!st.selectable) return;
          st.clicks += 1;
          st.click = { id: instance + ":" + st.clicks, layer: "port", h: p.n };
          sendValue();
        });
      }
      furn.nodes.push({ el: el, p: p });
    });
  }

  function place(el, pt) {
    if (!pt) {
      el.style.display = "none";
      return;
    }
    el.style.display = "";
    el.style.left = pt[0].toFixed(1) + "px";
    el.style.top = pt[1].toFixed(1) + "px";
  }

  function niceLength(maxUnits) {
    var steps = [1, 2, 5];
    var best = 1;
    for (var e = 0; e < 6; e++) {
      for (var i = 0; i < steps.length; i++) {
        var v = steps[i] * Math.pow(10, e);
        if (v <= maxUnits) best = v;
      }
    }
    return best;
  }

  function drawScale() {
    var vs = currentView().initialViewState;
    if (vs.zoom === undefined) return;
    var lat = Math.max(Math.min(vs.latitude || 0, 85.051129), -85.051129);
    var mPerPx = 2 * Math.PI * EARTH_M * Math.cos(lat * Math.PI / 180) / (512 * Math.pow(2, vs.zoom));
    var maxPx = 120;
    var nm = niceLength(maxPx * mPerPx / NM_M), km = niceLength(maxPx * mPerPx / 1000);
    var nmPx = nm * NM_M / mPerPx, kmPx = km * 1000 / mPerPx;
    scaleEl.innerHTML = '<div class="bar" style="width:' + nmPx.toFixed(0) + 'px"></div>' + nm + " nm" +
      '<div class="bar" style="width:' + kmPx.toFixed(0) + 'px;margin-top:3px"></div>' + km + " km";
    scaleEl.dataset.nm = String(nm);
    scaleEl.dataset.km = String(km);
    scaleEl.dataset.metresPerPx = mPerPx.toFixed(1);
  }

  function drawFurniture() {
    if (!st.latest) return;
    var at = placer();
    var vs = currentView().initialViewState;
    var h = st.height || 560, w = mapEl.clientWidth || 900;
    var bottomLat = null;
    var vp = drawnViewport();
    if (vp) {
      var c = vp.unproject([w / 2, h - 24]);
      if (c && isFinite(c[1])) bottomLat = c[1];
    }
    if (bottomLat === null) bottomLat = (vs.latitude || 70) - 8;
    furn.grat.forEach(function (g) {
      if (g.lat !== null) place(g.el, at(vs.longitude || 0, g.lat));
      else place(g.el, bottomLat > 88 ? null : at(g.lng, Math.max(bottomLat + 1, 50)));
    });
    furn.nodes.forEach(function (n) { place(n.el, at(n.p.lng, n.p.lat)); });
    placeShip(at);
    drawDragPreview();
    drawScale();
    st.furnitureDraws = (st.furnitureDraws || 0) + 1;
  }

  // ------------------------------------------------------------------ the ship at the voyage's time
  // A DOM marker over the decks (no deck redraws on a time step), pointing along its course as drawn: the
  // screen direction towards a point a little ahead on the course.
  var shipEl = document.getElementById("ship");

  function setShip(ship) {
    var key = ship ? JSON.stringify(ship) : null;
    if (key === st.shipKey) return;
    st.shipKey = key;
    st.ship = ship || null;
    st.shipMoves += 1;
    if (shipEl) shipEl.title = ship ? ship.tip || "" : "";
    placeShip();
  }

  function placeShip(at) {
    if (!shipEl) return;
    var s = st.ship;
    var p = s ? (at || placer())(s.lng, s.lat) : null;
    if (!p) {
      shipEl.hidden = true;
      st.shipPlaced = { key: st.shipKey, shown: false, t: Date.now() };
      return;
    }
    var c = (s.course || 0) * Math.PI / 180, d = 0.05;
    var q = (at || placer())(s.lng + d * Math.sin(c) / Math.max(Math.cos(s.lat * Math.PI / 180), 0.05),
                             s.lat + d * Math.cos(c));
    var rot = q ? Math.atan2(q[0] - p[0], p[1] - q[1]) * 180 / Math.PI : 0;
    shipEl.style.left = p[0].toFixed(1) + "px";
    shipEl.style.top = p[1].toFixed(1) + "px";
    shipEl.style.transform = "rotate(" + rot.toFixed(1) + "deg)";
    shipEl.hidden = false;
    st.shipPlaced = { key: st.shipKey, shown: true, lat: s.lat, lng: s.lng, x: p[0], y: p[1], rot: rot,
                      t: Date.now() };
  }

  // ------------------------------------------------------------------ dragging a waypoint
  // drag.wps is the route the waypoint table follows, as edited (ui/waypoints.py); its interior waypoints can be
  // dragged (the first and last are the start and goal). A pointer down within HANDLE_PX of one is taken from
  // deck.gl (capture phase on #map: the decks never see the gesture, so they neither pan nor click); the moved point
  // and its two legs (great circles) are drawn as SVG over the decks while the pointer moves, with no server round
  // trip, and the release sends one value {drag: {id, wp, lat, lng}}. The preview stays until a render says the
  // page has handled that drag (drag.done). A pointer down anywhere else pans the map as before.
  var dragEl = document.getElementById("drag");
  var dragLegEl = document.getElementById("drag-leg");
  var dragWpEl = document.getElementById("drag-wp");
  var ctlEl = document.getElementById("ctl");
  var HANDLE_PX = 10, MOVE_PX = 3, ARC_STEPS = 24, PENDING_MS = 20000;

  function setDrag(d) {
    st.dragArgs = d && d.wps && d.wps.length >= 3 ? d : null;
    var shown = st.dragShown;
    if (shown && !st.dragging && (!st.dragArgs || st.dragArgs.done === shown.id)) {
      st.dragShown = null;
      st.dragAnswered = { id: shown.id, t: Date.now(), sent: shown.t };
      hideDragPreview();
    }
    if (!st.dragArgs) mapEl.classList.remove("wp-hover");
  }

  function localXY(ev) {
    var r = mapEl.getBoundingClientRect();
    return [ev.clientX - r.left, ev.clientY - r.top];
  }

  // screen positions of the draggable (interior) waypoints: [{wp, x, y}] (also read by tests)
  function handles() {
    var d = st.dragArgs, out = [];
    if (!d || !st.selectable || !drawnViewport()) return out;
    var at = placer();
    for (var i = 1; i < d.wps.length - 1; i++) {
      var p = at(d.wps[i][0], d.wps[i][1]);
      if (p) out.push({ wp: i, x: p[0], y: p[1] });
    }
    return out;
  }
  st.handles = handles;

  function handleAt(x, y) {
    var best = -1, bestD = HANDLE_PX;
    handles().forEach(function (h) {
      var dd = Math.hypot(h.x - x, h.y - y);
      if (dd <= bestD) { bestD = dd; best = h.wp; }
    });
    return best;
  }

  function lngLatAt(x, y) {
    var vp = drawnViewport();
    var p = vp ? vp.unproject([x, y]) : null;
    if (!p || !isFinite(p[0]) || !isFinite(p[1])) return null;
    return [wrapLng(p[0]), Math.max(Math.min(p[1], 89.9), -89.9)];
  }

  // [lng, lat] points along the great circle from a to b
  function arc(a, b, n) {
    var r = Math.PI / 180;
    function xyz(p) {
      var la = p[1] * r, lo = p[0] * r;
      return [Math.cos(la) * Math.cos(lo), Math.cos(la) * Math.sin(lo), Math.sin(la)];
    }
    var u = xyz(a), v = xyz(b);
    var ang = Math.acos(Math.max(-1, Math.min(1, u[0] * v[0] + u[1] * v[1] + u[2] * v[2])));
    var out = [];
    for (var k = 0; k <= n; k++) {
      var t = k / n, s1 = 1 - t, s2 = t;
      if (ang > 1e-9) {
        s1 = Math.sin((1 - t) * ang) / Math.sin(ang);
        s2 = Math.sin(t * ang) / Math.sin(ang);
      }
      var x = s1 * u[0] + s2 * v[0], y = s1 * u[1] + s2 * v[1], z = s1 * u[2] + s2 * v[2];
      out.push([Math.atan2(y, x) / r, Math.atan2(z, Math.hypot(x, y)) / r]);
    }
    return out;
  }

  // the points on screen, longitudes unwrapped along the line (the first on the copy nearest the view's centre)
  function onScreen(pts) {
    var vp = drawnViewport();
    if (!vp) return [];
    var lng0 = currentView().initialViewState.longitude || 0, prev = null, out = [];
    pts.forEach(function (p) {
      var lng = prev === null ? lng0 + wrapLng(p[0] - lng0) : prev + wrapLng(p[0] - prev);
      prev = lng;
      var q = vp.project([lng, p[1]]);
      out.push(q && isFinite(q[0]) && isFinite(q[1]) ? q : null);
    });
    return out;
  }

  function hideDragPreview() {
    if (dragEl) dragEl.style.display = "none";
  }

  function drawDragPreview() {
    var g = st.dragging || st.dragShown, d = st.dragArgs;
    if (!dragEl || !g || !d || !d.wps[g.wp + 1] || (st.dragging && !g.moved)) return;
    var m = [g.lng, g.lat];
    var pts = arc(d.wps[g.wp - 1], m, ARC_STEPS).concat(arc(m, d.wps[g.wp + 1], ARC_STEPS).slice(1));
    var px = onScreen(pts), mid = px[ARC_STEPS];
    dragLegEl.setAttribute("points", px.filter(Boolean).map(function (q) {
      return q[0].toFixed(1) + "," + q[1].toFixed(1);
    }).join(" "));
    if (mid) {
      dragWpEl.setAttribute("cx", mid[0].toFixed(1));
      dragWpEl.setAttribute("cy", mid[1].toFixed(1));
    }
    dragEl.style.display = "";
    st.dragPreviews = (st.dragPreviews || 0) + 1;
  }

  function endDrag() {
    var g = st.dragging;
    st.dragging = null;
    st.lastDragEnd = Date.now();
    mapEl.classList.remove("wp-dragging");
    try {
      if (g && mapEl.hasPointerCapture(g.pointerId)) mapEl.releasePointerCapture(g.pointerId);
    } catch (err) { /* the pointer is gone */ }
    wakeAll();
  }

  function onPointerDown(ev) {
    if (st.dragging || ev.button !== 0 || !ev.isPrimary || ctlEl.contains(ev.target)) return;
    var xy = localXY(ev), i = handleAt(xy[0], xy[1]);
    if (i < 0) return; // not on a waypoint: deck.gl pans (or clicks) as before
    ev.preventDefault(); // no mouse events follow: deck.gl sees no press
    ev.stopPropagation();
    // one drag at a time: the page keeps only a component's last value, so a second drag sent before the page has
    // handled the first could replace it unseen (the answer takes about a second; PENDING_MS if it never comes)
    if (st.dragShown && Date.now() - st.dragShown.t < PENDING_MS) return;
    var p = st.dragArgs.wps[i];
    st.dragging = { wp: i, x0: xy[0], y0: xy[1], lng: p[0], lat: p[1], moved: false, pointerId: ev.pointerId };
    try { mapEl.setPointerCapture(ev.pointerId); } catch (err) { /* moves still come while over the map */ }
    mapEl.classList.add("wp-dragging");
    showTip(0, 0, "");
  }

  function onPointerMove(ev) {
    var g = st.dragging, xy = localXY(ev);
    if (!g) { // the move cursor over a waypoint one can drag
      if (st.dragArgs) mapEl.classList.toggle("wp-hover", handleAt(xy[0], xy[1]) >= 0);
      return;
    }
    ev.preventDefault();
    ev.stopPropagation();
    if (ev.pointerId !== g.pointerId) return;
    if (!g.moved && Math.hypot(xy[0] - g.x0, xy[1] - g.y0) < MOVE_PX) return;
    var ll = lngLatAt(xy[0], xy[1]);
    if (!ll) return; // off the globe: the point stays where it was last on the map
    g.moved = true;
    g.lng = ll[0];
    g.lat = ll[1];
    drawDragPreview();
    showCursor(ll);
  }

  function onPointerUp(ev) {
    var g = st.dragging;
    if (!g) return;
    ev.preventDefault();
    ev.stopPropagation();
    if (ev.pointerId !== g.pointerId) return;
    endDrag();
    if (ev.type === "pointercancel" || !g.moved) {
      if (!st.dragShown) hideDragPreview();
      return;
    }
    st.drags += 1;
    var r6 = function (v) { return Math.round(v * 1e6) / 1e6; };
    var drag = { id: instance + ":d" + st.drags, wp: g.wp, lat: r6(g.lat), lng: r6(g.lng) };
    st.dragShown = { id: drag.id, wp: g.wp, lat: g.lat, lng: g.lng, t: Date.now() };
    st.dragSent = { id: drag.id, wp: g.wp, lat: drag.lat, lng: drag.lng, t: st.dragShown.t };
    drawDragPreview();
    post("streamlit:setComponentValue", { value: { drag: drag }, dataType: "json" });
  }

  // while a waypoint is dragged (and just after), the pointer's mouse and click events are not deck.gl's either
  function swallow(ev) {
    if (st.dragging || (ev.type === "click" && st.lastDragEnd && Date.now() - st.lastDragEnd < 400)) {
      ev.preventDefault();
      ev.stopPropagation();
    }
  }

  mapEl.addEventListener("pointerdown", onPointerDown, true);
  mapEl.addEventListener("pointermove", onPointerMove, true);
  mapEl.addEventListener("pointerup", onPointerUp, true);
  mapEl.addEventListener("pointercancel", onPointerUp, true);
  ["mousedown", "mousemove", "mouseup", "click", "dblclick", "touchstart", "touchmove", "touchend"].forEach(
    function (type) { mapEl.addEventListener(type, swallow, { capture: true, passive: false }); });

  function showCursor(coord) {
    cursorEl.textContent = coord ? formatPosition(coord[0], coord[1]) : "off the map";
  }

  function setView(vs) {
    if (!st.over) return;
    onViewStateChange({ viewState: vs });
  }

  document.getElementById("zin").addEventListener("click", function () {
    var vs = st.viewState;
    if (vs) setView(Object.assign({}, vs, { zoom: Math.min((vs.zoom || 0) + 1, 12) }));
  });
  document.getElementById("zout").addEventListener("click", function () {
    var vs = st.viewState;
    if (vs) setView(Object.assign({}, vs, { zoom: Math.max((vs.zoom || 0) - 1, 0) }));
  });
  document.getElementById("reset").addEventListener("click", function () {
    if (st.latest && st.over) {
      var v = convert({ initialViewState: st.latest.view.initialViewState });
      setView(v.initialViewState);
    }
  });
  document.getElementById("full").addEventListener("click", function () {
    if (document.fullscreenElement) document.exitFullscreen();
    else if (mapEl.requestFullscreen) mapEl.requestFullscreen().catch(function (e) { st.errors.push("fullscreen: " + e); });
  });
  document.addEventListener("fullscreenchange", function () {
    wakeAll();
    setTimeout(drawFurniture, 50);
  });
  window.addEventListener("resize", function () { setTimeout(drawFurniture, 50); });

  // ------------------------------------------------------------------ decks
  // deck.gl's JSON converter (inside the bundle's updateDeck): convert pydeck JSON, set nothing on the deck
  function convert(json) {
    var out = {};
    updateDeck(json, st.over, function (props) { out = props; return {}; });
    return out;
  }

  function onViewStateChange(e) {
    st.viewState = e.viewState;
    st.over.setProps({ viewState: st.viewState });
    st.base.setProps({ viewState: st.viewState });
    drawFurniture();
    return st.viewState;
  }

  function ensureDecks(view) {
    if (st.over) return;
    var json = { views: view.views, initialViewState: view.initialViewState, layers: [] };
    st.base = createDeck({ container: baseEl, jsonInput: json, tooltip: null });
    st.over = createDeck({ container: overEl, jsonInput: json, tooltip: null, handleEvent: handleEvent });
    frameGate(st.base, "base");
    frameGate(st.over, "over");
    if (window.ResizeObserver) { // a canvas given its CSS size: the decks resize their buffers (bufferStale)
      var ro = new ResizeObserver(wakeAll);
      [st.base.canvas, st.over.canvas].forEach(function (c) { if (c) ro.observe(c); });
    }
    // _animate false (deck.gl's default, said here): a deck redraws when something changed, never every frame
    st.base.setProps({ _animate: false, onAfterRender: function () { st.baseDraws += 1; stampPending(); } });
    st.over.setProps({ _animate: false, getTooltip: null, onViewStateChange: onViewStateChange,
                       onAfterRender: stampPending });
  }

  function baseLayers() {
    var layers = st.bases.get(st.baseKey) || [];
    return layers.map(function (l) {
      if (l.id !== HEX) return l.clone({});
      return l.clone({ autoHighlight: false, highlightedObjectIndex: st.highlight });
    });
  }

  function drawBase() {
    st.base.setProps({ layers: baseLayers() });
  }

  function storeBase(key, text) {
    var layers = convert({ layers: JSON.parse(text) }).layers || [];
    st.bases.delete(key);
    st.bases.set(key, layers);
    while (st.bases.size > MAX_BASES) st.bases.delete(st.bases.keys().next().value);
    st.baseLoads += 1;
  }

  function mark(name) {
    if (!(name in st.marks)) st.marks[name] = Date.now();
  }

  function render(a) {
    st.renders += 1;
    ensureDecks(a.view);
    st.tooltip = a.tooltip || "";
    st.selectable = !!a.selectable;
    if (a.view_key !== st.viewKey) {
      st.viewKey = a.view_key;
      var v = convert({ views: a.view.views, initialViewState: a.view.initialViewState });
      st.viewState = v.initialViewState;
      st.base.setProps({ views: v.views, viewState: st.viewState });
      st.over.setProps({ views: v.views, viewState: st.viewState });
    }
    if (a.overlay_key !== st.overlayKey) {
      st.overlay = convert({ layers: JSON.parse(a.overlay) }).layers || [];
      st.overlayKey = a.overlay_key;
      st.overlayLoads += 1;
    }
    if (!st.bases.has(a.base_key)) {
      if (!st.previewShown) message("Loading the map…");
      fetchOnce(a.base_url, "text").then(function (text) {
        if (!st.bases.has(a.base_key)) {
          mark("baseArrived");
          storeBase(a.base_key, text);
          mark("baseConverted");
        }
        st.fetches.delete(a.base_url);
        if (st.latest && st.latest.base_key === a.base_key) safeRender(st.latest);
      }, function (err) {
        st.fetches.delete(a.base_url);
        fail("The ice layer could not be loaded from the app's server (" + err + "); reload the page.");
      });
      return;
    }
    if (!st.previewShown) message("");
    var d = { overlay: a.overlay_key, base: a.base_key, revision: a.revision };
    var newBase = a.base_key !== st.baseKey;
    if (newBase) {
      st.baseKey = a.base_key;
      st.highlight = -1;
      drawBase();
    }
    var same = st.lastDrawn && st.lastDrawn.overlay === a.overlay_key && !newBase;
    if (!same) {
      st.over.setProps({ layers: st.overlay.map(function (l) { return l.clone({}); }) });
      // Draw now rather than on deck.gl's next animation frame: while the page around the frame
      // re-renders, that frame can be hundreds of ms away on a busy machine.
      if (st.over.isInitialized) st.over.redraw("overlay");
    }
    if (newBase || !st.over.isInitialized) {
      d.baseDraws = st.baseDraws; // stamped once the base deck has drawn it
      st.pending = d;
    } else {
      drawn(d);
    }
    drawFurniture();
  }

  function fail(text) {
    st.errors.push(text);
    message(text);
  }

  function safeRender(a) {
    try {
      render(a);
    } catch (err) {
      st.errors.push(String(err && err.stack ? err.stack : err));
      message("The map could not be drawn: " + err);
      console.error(err);
    }
  }

  // one request per file and frame (the browser's HTTP cache keeps them across page loads)
  function fetchOnce(url, kind) {
    if (!st.fetches.has(url)) {
      st.fetches.set(url, fetch(url).then(function (r) {
        if (!r.ok) throw new Error(url + ": HTTP " + r.status);
        return kind === "bin" ? r.arrayBuffer() : r.text();
      }));
    }
    return st.fetches.get(url);
  }

  // ------------------------------------------------------------------ the first picture (2D canvas)
  // projector, the picture and the zoom fit are preview.js's (window.ArcticPreview), shared with the page's shell
  var projector = window.ArcticPreview.projector;

  function drawPreview(buf, view) {
    window.ArcticPreview.draw(previewEl, buf, view, mapEl.clientWidth || 900, st.height || 560);
  }

  // the planner page's shell (ui/shell.py) already shows this picture over the frame: no need to draw it again
  function shellShowing() {
    try {
      var sh = window.parent && window.parent !== window ? window.parent.__arcticShell : null;
      return !!(sh && sh.state === "loading" && sh.marks && sh.marks.painted);
    } catch (err) {
      return false; // another origin's page
    }
  }

  function showPreview(a) {
    if (!a.preview_url || st.previewKey === a.base_key || st.marks.firstMap) return;
    st.previewKey = a.base_key;
    if (shellShowing()) { // deck.js at once; the shell stays until the interactive map is drawn
      mark("previewByShell");
      loadDeck();
      return;
    }
    fetchOnce(a.preview_url, "bin").then(function (buf) {
      st.fetches.delete(a.preview_url);
      if (st.marks.firstMap) return;
      drawPreview(buf, a.view);
      drawFurniture();
      previewEl.hidden = false;
      st.previewShown = true;
      mark("preview");
      message(st.deckReady ? "" : "Loading the interactive map…");
      afterPaint(function () {
        mark("previewPainted");
        loadDeck();
      });
    }).catch(function (err) {
      st.errors.push("preview: " + err); // the interactive map still comes
      loadDeck();
    });
  }

  function hidePreview() {
    previewEl.hidden = true;
    if (st.previewShown) message("");
    st.previewShown = false;
  }

  var fitView = window.ArcticPreview.fitView; // the server framed the view for a 900 px wide map

  function onRender(a) {
    mark("firstRender");
    st.latest = a;
    setHeight(a.height || 560);
    fitView(a.view, mapEl.clientWidth || 900, a.height || 560);
    st.selectable = !!a.selectable;
    setPlaces(a.places, a.places_key);
    setShip(a.ship);
    setDrag(a.drag);
    if (!st.over) drawFurniture();
    if (!st.bases.has(a.base_key)) fetchOnce(a.base_url, "text"); // download it beside deck.js
    showPreview(a);
    if (st.deckReady) safeRender(a);
  }

  // fn after the browser has painted the current frame (a task queued from the frame's rAF callback)
  function afterPaint(fn) {
    requestAnimationFrame(function () { setTimeout(fn, 0); });
  }

  // deck.js runs on this frame's main thread for about a second: it starts only once the first picture is
  // painted (or could not be drawn); its bytes are fetched at once (the script then comes from the cache)
  function loadDeck() {
    if (st.deckRequested) return;
    st.deckRequested = true;
    var s = document.createElement("script");
    s.src = "deck.js";
    s.async = true;
    s.onload = function () {
      st.deckReady = true;
      mark("deckParsed");
      if (st.previewShown) message("");
      if (st.latest) safeRender(st.latest);
    };
    s.onerror = function () {
      fail("The map library (deck.js) could not be loaded from the app's server; reload the page.");
    };
    document.head.appendChild(s);
  }

  window.addEventListener("message", function (ev) {
    var d = ev.data;
    if (!d || d.type !== "streamlit:render") return;
    try {
      onRender(d.args);
    } catch (err) {
      st.errors.push(String(err && err.stack ? err.stack : err));
      message("The map could not be drawn: " + err);
      console.error(err);
    }
  });
  mapEl.addEventListener("mouseleave", function () { hover(null); });
  post("streamlit:componentReady", { apiVersion: 1 });
  fetch("deck.js").catch(function () {}); // into the HTTP cache while the first picture is drawn
  setTimeout(loadDeck, 4000); // no preview named in time (a render message late): load the map anyway
})();
