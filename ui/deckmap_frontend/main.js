/* Arctic route planner map: a Streamlit (components v1) frame around deck.gl that keeps the heavy layers.
 *
 * Two decks share one camera: the base deck (ocean, land, H3 ice cells, graticule) under the overlay
 * deck (routes, legs, waypoints, markers; transparent, on top, it takes the mouse). A weight change
 * only redraws the overlay canvas: the tens of thousands of hexagon triangles are not drawn again,
 * which is most of the cost of a frame in a software-rendered browser.
 *
 * The server (ui/deckmap.py) sends the base layers only when this frame does not hold them yet
 * (base_key not in the value's `have`), and the overlay on every run. Base layers are converted to
 * deck.gl layers once and reused by reference, so deck.gl never recomputes the hexagons.
 *
 * Args: base (bytes, JSON array of pydeck layers, or null), base_key, overlay (JSON text), overlay_key,
 *       view ({views, initialViewState}), view_key, tooltip (hexagon template), height, selectable,
 *       revision (what the page shows, e.g. a hash of the request: window.__deckmap.lastDrawn and
 *       .history tell tests and benchmarks when the frame showed a given state).
 * Value sent back: {have: [base keys held], need: base key missing or null, click: {id, layer, h} or null}.
 */
(function () {
  "use strict";
  var MAX_BASES = 4;
  var HEX = "ice-cells";
  var PICKABLE_BASE = ["ice-cells", "land"];
  var instance = Math.random().toString(36).slice(2, 10);
  var mapEl = document.getElementById("map");
  var baseEl = document.getElementById("base");
  var overEl = document.getElementById("over");
  var msgEl = document.getElementById("msg");
  var tipEl = document.getElementById("tip");
  var st = {
    base: null, over: null, viewState: null, bases: new Map(), baseKey: null, viewKey: null,
    overlayKey: null, overlay: [], tooltip: "", selectable: false, click: null, need: null, sentHave: null,
    clicks: 0, height: 0, highlight: -1, hoverQueued: null, pending: null,
    lastDrawn: null, history: [], baseLoads: 0, baseDraws: 0, overlayLoads: 0, renders: 0, errors: []
  };
  window.__deckmap = st; // read by tests/test_browser.py and benchmarks/bench_dashboard.py

  function post(type, data) {
    var msg = { isStreamlitMessage: true, type: type };
    for (var k in data) msg[k] = data[k];
    window.parent.postMessage(msg, "*");
  }

  function sendValue() {
    var have = Array.from(st.bases.keys());
    st.sentHave = have.join(",");
    post("streamlit:setComponentValue", { value: { have: have, need: st.need, click: st.click }, dataType: "json" });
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
    return st.viewState;
  }

  function ensureDecks(view) {
    if (st.over) return;
    var json = { views: view.views, initialViewState: view.initialViewState, layers: [] };
    st.base = createDeck({ container: baseEl, jsonInput: json, tooltip: null });
    st.over = createDeck({ container: overEl, jsonInput: json, tooltip: null, handleEvent: handleEvent });
    st.base.setProps({ onAfterRender: function () { st.baseDraws += 1; stampPending(); } });
    st.over.setProps({ getTooltip: null, onViewStateChange: onViewStateChange, onAfterRender: stampPending });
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

  function storeBase(key, bytes) {
    var layers = convert({ layers: JSON.parse(new TextDecoder().decode(bytes)) }).layers || [];
    st.bases.delete(key);
    st.bases.set(key, layers);
    while (st.bases.size > MAX_BASES) st.bases.delete(st.bases.keys().next().value);
    st.baseLoads += 1;
  }

  function render(a) {
    st.renders += 1;
    setHeight(a.height || 560);
    ensureDecks(a.view);
    st.tooltip = a.tooltip || "";
    st.selectable = !!a.selectable;
    if (a.base && a.base.length) storeBase(a.base_key, a.base);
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
      message("Loading the map…");
      if (st.need !== a.base_key) {
        st.need = a.base_key;
        sendValue();
      }
      return;
    }
    message("");
    st.need = null;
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
    if (Array.from(st.bases.keys()).join(",") !== st.sentHave) sendValue(); // acknowledge a new base
  }

  window.addEventListener("message", function (ev) {
    var d = ev.data;
    if (!d || d.type !== "streamlit:render") return;
    try {
      render(d.args);
    } catch (err) {
      st.errors.push(String(err && err.stack ? err.stack : err));
      message("The map could not be drawn: " + err);
      console.error(err);
    }
  });
  mapEl.addEventListener("mouseleave", function () { hover(null); });
  post("streamlit:componentReady", { apiVersion: 1 });
})();
