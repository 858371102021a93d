// semmap web view: draws the world JSON of /api/world in one SVG, in metres.
// Vanilla JS, no build step, no network but this server.  Every text from the
// world goes in through textContent, never innerHTML (names are user input).
"use strict";

(function () {
  const SVG = "http://www.w3.org/2000/svg";
  const TOKEN = document.querySelector('meta[name="csrf-token"]').content;
  const POLL_MS = 1000;
  let world = null;        // the last /api/world
  let version = 0;
  let previous = {};       // object name -> "x,y,theta" of the last drawing (to mark changes)
  let polling = false;
  let busy = 0;            // POSTs in flight: the poll waits for them

  const $ = (id) => document.getElementById(id);

  function el(name, attrs, parent, ns) {
    const e = ns === "html" ? document.createElement(name) : document.createElementNS(SVG, name);
    for (const [k, v] of Object.entries(attrs || {})) {
      if (v !== undefined && v !== null) e.setAttribute(k, String(v));
    }
    if (parent) parent.appendChild(e);
    return e;
  }
  function html(name, attrs, parent, text) {
    const e = el(name, attrs, parent, "html");
    if (text !== undefined) e.textContent = text;
    return e;
  }

  function status(text, kind) {
    const s = $("status");
    s.textContent = text;
    s.className = kind || "";
  }

  // -- the API
  async function getJSON(url) {
    const r = await fetch(url, { cache: "no-store", credentials: "same-origin" });
    const body = await r.json();
    if (!r.ok) throw new Error(body.error || r.statusText);
    return body;
  }
  async function post(url, payload) {
    busy += 1;
    try { return await postNow(url, payload); } finally { busy -= 1; }
  }
  async function postNow(url, payload) {
    const r = await fetch(url, {
      method: "POST", credentials: "same-origin", cache: "no-store",
      headers: { "Content-Type": "application/json", "X-CSRF-Token": TOKEN },
      body: JSON.stringify(payload),
    });
    let body;
    try { body = await r.json(); } catch (e) { body = { error: r.statusText }; }
    if (!r.ok) throw new Error(body.error || r.statusText);
    return body;
  }

  // -- coordinates: world metres -> SVG user units (metres, y down)
  let T = { ox: 0, oy: 0, H: 1 };
  const sx = (x) => +(x - T.ox).toFixed(3);
  const sy = (y) => +(T.H - (y - T.oy)).toFixed(3);
  const pts = (list) => list.map((p) => `${sx(p[0])},${sy(p[1])}`).join(" ");

  function footprint(o) {
    const [x, y, th] = o.pose;
    const [w, d] = o.size || [0.3, 0.3];
    const fx = Math.cos(th), fy = Math.sin(th), lx = -fy, ly = fx;
    const c = [];
    for (const [a, b] of [[1, -1], [1, 1], [-1, 1], [-1, -1]]) {
      c.push([x + a * d / 2 * fx + b * w / 2 * lx, y + a * d / 2 * fy + b * w / 2 * ly]);
    }
    return c;
  }

  function title(node, text) { el("title", {}, node).textContent = text; }

  function label(g, x, y, text, cls, size) {
    const t = el("text", { x: sx(x), y: sy(y), class: cls, "font-size": size }, g);
    t.textContent = text;
    return t;
  }

  // -- drawing
  function draw() {
    const w = world, m = w.map, svg = $("map");
    const W = m.width * m.resolution, H = m.height * m.resolution;
    T = { ox: m.origin[0], oy: m.origin[1], H: H };
    svg.replaceChildren();
    svg.setAttribute("viewBox", `0 0 ${W} ${H}`);
    svg.dataset.version = String(w.version);
    const fs = Math.max(0.25, Math.min(W, H) / 40);

    el("image", { id: "map-image", href: `/api/map.png?v=${w.version}`, x: 0, y: 0, width: W, height: H,
                  preserveAspectRatio: "none", class: "pixelated" }, svg);
    el("image", { id: "rooms-image", href: `/api/rooms.png?v=${w.version}`, x: 0, y: 0, width: W, height: H,
                  preserveAspectRatio: "none", class: "pixelated" }, svg);

    const cells = el("g", { id: "cells", class: "layer" }, svg);
    for (const c of w.cells) {
      const [x0, y0, x1, y1] = c.box;
      const r = el("rect", { class: "cell" + (c.objects.length ? " occupied-cell" : ""), "data-id": c.id,
                             x: sx(x0), y: sy(y1), width: +(x1 - x0).toFixed(3), height: +(y1 - y0).toFixed(3) }, cells);
      title(r, `${c.id}: ${c.area || "no area"}${c.objects.length ? " · " + c.objects.join(", ") : ""}`);
    }

    const topo = el("g", { id: "topology", class: "layer" }, svg);
    const nodes = {};
    for (const n of w.topology.nodes) nodes[n.id] = n;
    const seen = new Set();
    for (const e of w.topology.edges) {
      const key = [e.a, e.b].sort().join("|");
      if (seen.has(key) || !nodes[e.a] || !nodes[e.b]) continue;
      seen.add(key);
      const a = nodes[e.a].pose, b = nodes[e.b].pose;
      const cross = e.behaviour.startsWith("cross_door");
      const l = el("line", { class: "edge" + (cross ? " cross" : ""), "data-a": e.a, "data-b": e.b,
                             x1: sx(a[0]), y1: sy(a[1]), x2: sx(b[0]), y2: sy(b[1]) }, topo);
      title(l, `${e.a} — ${e.b}: ${e.behaviour}`);
    }
    for (const n of w.topology.nodes) {
      const c = el("circle", { class: "node " + n.kind, "data-id": n.id, "data-kind": n.kind,
                               cx: sx(n.pose[0]), cy: sy(n.pose[1]), r: n.kind === "dynamic" ? fs * 0.45 : fs * 0.28 }, topo);
      title(c, `${n.id} (${n.kind}, ${n.area})`);
    }

    const places = el("g", { id: "places", class: "layer" }, svg);
    const ppose = {};
    for (const p of w.places.places) if (p.pose) ppose[p.name] = p.pose;
    for (const t of w.places.transitions) {
      if (!ppose[t.a] || !ppose[t.b] || t.a > t.b) continue;
      el("line", { class: "place-edge", "data-a": t.a, "data-b": t.b, x1: sx(ppose[t.a][0]), y1: sy(ppose[t.a][1]),
                   x2: sx(ppose[t.b][0]), y2: sy(ppose[t.b][1]) }, places);
    }
    for (const p of w.places.places) {
      for (const v of p.vertices) {
        el("circle", { class: "place-vertex", cx: sx(v.pose[0]), cy: sy(v.pose[1]), r: fs * 0.12 }, places);
      }
      if (!p.pose) continue;
      const c = el("circle", { class: "place", "data-name": p.name, cx: sx(p.pose[0]), cy: sy(p.pose[1]), r: fs * 0.4 }, places);
      title(c, `place ${p.name} (${p.category})`);
      label(places, p.pose[0], p.pose[1] - fs * 0.9, p.name, "place-label label", fs * 0.8);
    }

    const doors = new Set(w.doors.map((d) => d.name));
    const objs = el("g", { id: "objects", class: "layer" }, svg);
    const now = {};
    for (const o of w.objects) {
      if (!o.pose) continue;
      const key = o.pose.join(",");
      now[o.name] = key;
      const changed = world.version > 1 && Object.keys(previous).length && previous[o.name] !== key;
      const g = el("g", { class: "object" + (doors.has(o.name) ? " door" : "") + (changed ? " changed" : ""),
                          "data-name": o.name, "data-class": o.class, "data-x": o.pose[0], "data-y": o.pose[1] }, objs);
      el("polygon", { points: pts(footprint(o)) }, g);
      title(g, `${o.name} (${o.class || "?"}) in ${o.area || "no area"}` +
            Object.entries(o.props).map(([k, v]) => `, ${k}: ${JSON.stringify(v)}`).join(""));
      if (!doors.has(o.name)) label(g, o.pose[0], o.pose[1] + fs * 0.35, o.name, "object-label label", fs * 0.75);
    }
    previous = now;

    // objects in the building that the map does not hold yet (the simulator's scene)
    const scene = el("g", { id: "scene", class: "layer" }, svg);
    for (const o of w.scene) {
      if (o.known) continue;
      const g = el("g", { class: "scene-object", "data-name": o.name, "data-class": o.class }, scene);
      el("polygon", { points: pts(footprint(o)) }, g);
      title(g, `${o.name} (${o.class}): in the building, not yet in the map`);
      label(g, o.pose[0], o.pose[1] + fs * 0.35, o.name, "scene-label label", fs * 0.7);
    }

    const areas = el("g", { id: "areas", class: "layer" }, svg);
    for (const a of w.areas) {
      const at = a.tag || a.node;
      if (!at) continue;
      label(areas, at[0], at[1], a.labels[0] || a.name, "area-label label", fs * 1.1).setAttribute("data-name", a.name);
    }

    const route = el("g", { id: "route" }, svg);
    if (w.route && w.route.path.length) drawRoute(route, w.route);

    if (w.person) {
      const [px, py, ph] = w.person.pose;
      const pg = el("g", { id: "person", "data-x": px, "data-y": py }, svg);
      el("circle", { cx: sx(px), cy: sy(py), r: fs * 0.5, class: "person-body" }, pg);
      el("line", { x1: sx(px), y1: sy(py), x2: sx(px + fs * 0.9 * Math.cos(ph)), y2: sy(py + fs * 0.9 * Math.sin(ph)),
                   class: "person-heading" }, pg);
      title(pg, "you (the person with the robot)");
    }

    const r = w.robot;
    const rg = el("g", { id: "robot", "data-x": r.pose[0], "data-y": r.pose[1], "data-theta": r.pose[2] }, svg);
    el("circle", { cx: sx(r.pose[0]), cy: sy(r.pose[1]), r: fs * 0.7, class: "robot-body" }, rg);
    el("line", { x1: sx(r.pose[0]), y1: sy(r.pose[1]), class: "robot-heading",
                 x2: sx(r.pose[0] + fs * 1.2 * Math.cos(r.pose[2])), y2: sy(r.pose[1] + fs * 1.2 * Math.sin(r.pose[2])) }, rg);
    title(rg, "the robot");

    layers();
    drawSide();
  }

  function drawRoute(g, route) {
    g.replaceChildren();
    const p = el("polyline", { id: "route-path", class: route.kind, points: pts(route.path),
                               "data-target": route.target, "data-kind": route.kind,
                               "data-points": route.path.length, "data-length": route.length }, g);
    title(p, (route.kind === "follow" ? `followed you to ${route.target}` : `drove to ${route.target}`) +
          `: ${route.length.toFixed(1)} m`);
    for (const wp of route.waypoints) {
      const c = el("circle", { class: "waypoint", "data-name": wp.name, cx: sx(wp.pose[0]), cy: sy(wp.pose[1]), r: 0.12 }, g);
      title(c, `${wp.name} (${wp.behaviour})`);
    }
  }

  function layers() {
    for (const [box, id] of [["show-cells", "cells"], ["show-topology", "topology"], ["show-places", "places"]]) {
      const g = $(id);
      if (g) g.classList.toggle("hidden", !$(box).checked);
    }
    $("map").classList.toggle("no-labels", !$("show-labels").checked);
  }

  function robotText(r) {
    const [x, y, th] = r.pose;
    let t = `robot at (${x.toFixed(2)}, ${y.toFixed(2)}, ${(th * 180 / Math.PI).toFixed(0)}°)`;
    if (r.area) t += ` in ${r.area}`;
    if (r.place) t += `, place ${r.place}`;
    if (r.assumed) t += " (assumed start: no robot_pose yet)";
    if (r.following) t += " · following you";
    else if (r.state && r.state.length) t += ` · ${r.state.join(", ")}`;
    return t;
  }

  function buttons(box, items, kind, act, cls, tip) {
    box.replaceChildren();
    for (const it of items) {
      const b = html("button", { type: "button", class: (cls || "goto") + " " + kind, "data-target": it.name,
                                 "data-kind": kind }, box, it.text || it.name);
      if (it.colour) { b.dataset.colour = it.colour; b.style.borderLeftColor = it.colour; }
      b.title = (tip || "send the robot to ") + it.name;
      b.addEventListener("click", () => (act || goTo)(it.name));
    }
  }

  function drawSide() {
    const w = world;
    $("world-name").textContent = w.world;
    $("version").textContent = `v${w.version}`;
    $("robot-status").textContent = robotText(w.robot);
    buttons($("goto-areas"), w.areas.map((a) => ({ name: a.name, text: a.labels[0] || a.name, colour: a.colour })), "area");
    const doors = new Set(w.doors.map((d) => d.name));
    buttons($("goto-objects"), w.objects.filter((o) => !doors.has(o.name) && o.approach).map((o) => ({ name: o.name })), "object");
    buttons($("goto-places"), w.places.places.map((p) => ({ name: p.name })), "place");
    // the simulated user: where they walk, what they point the laser at
    const walkTo = w.areas.map((a) => ({ name: a.name, text: a.labels[0] || a.name, colour: a.colour }))
      .concat(w.scene.map((o) => ({ name: o.name })));
    buttons($("walk-targets"), walkTo, "walk", walk, "walk", "walk to ");
    buttons($("point-targets"), w.scene.map((o) => ({ name: o.name })), "point", point, "point",
            "point the laser at ");
    $("answer").hidden = !w.robot.asking;
    conversation(w.conversation);
    $("places-block").hidden = !w.places.places.length;
    $("prolog-box").hidden = !w.prolog;
    $("prolog-off").hidden = !!w.prolog;
    const legend = $("legend");
    legend.replaceChildren();
    for (const a of w.areas) {
      const s = html("span", { class: "swatch" }, legend);
      s.style.backgroundColor = a.colour;
      html("span", { class: "legend-name" }, legend, a.name);
    }
  }

  // what the user did: a line they said, or "(you walk to printer1)" from the user's controls
  const said = (u) => (u.startsWith("(") ? u : `you: ${u}`);

  function conversation(turns) {
    const ol = $("conversation");
    ol.replaceChildren();
    for (const t of turns) {
      const li = html("li", { "data-action": t.action }, ol);
      if (t.user) html("div", { class: "said-user" }, li, said(t.user));
      html("div", { class: "said-robot" }, li, `robot: ${t.robot}`);
    }
    ol.scrollTop = ol.scrollHeight;
  }

  // -- actions: each goes through the robot session and answers with a turn
  async function act(url, payload, what) {
    status(`${what}…`, "busy");
    try {
      const t = await post(url, payload);
      showTurn(t);
      await reload(t.version);
      const moved = t.route ? ` (${t.route.kind === "follow" ? "followed" : "drove"} ${t.route.length.toFixed(1)} m)` : "";
      status(t.question ? "the robot asks a question: answer it" : `robot: ${t.reply}${moved}`, t.question ? "busy" : "ok");
      return t;
    } catch (e) {
      status(`${what}: ${e.message}`, "error");
      return null;
    }
  }
  const goTo = (name) => act("/api/goto", { target: name }, `going to ${name}`);
  const walk = (target) => act("/api/walk", { target: target },
                               `you walk to ${Array.isArray(target) ? target.map((v) => v.toFixed(1)).join(", ") : target}`);
  const point = (name) => act("/api/point", { target: name }, `you point the laser at ${name}`);

  function showTurn(t) {
    const box = $("turn");
    box.replaceChildren();
    html("p", { class: "utterance muted" }, box, said(t.utterance));
    html("p", { class: "reply", id: "reply" }, box, `robot: ${t.reply}`);
    html("p", { class: "action muted" }, box, `action: ${t.action}`);
    for (const f of t.frames) {
      const d = html("div", { class: "frame", "data-frame": f.frame }, box);
      html("div", { class: "frame-name" }, d, f.frame + (f.lexical_unit ? ` (“${f.lexical_unit}”)` : ""));
      const table = html("table", {}, d);
      for (const [k, v] of Object.entries(f.elements)) {
        const tr = html("tr", { "data-element": k }, table);
        html("th", {}, tr, k);
        html("td", {}, tr, v);
      }
    }
    for (const g of t.grounding) {
      const d = html("div", { class: "grounding" }, box);
      const refs = g.referents.map((r) => `${r.element} → ${r.symbol || "?"}` + (r.pose ? ` @ (${r.pose[0].toFixed(2)}, ${r.pose[1].toFixed(2)})` : ""));
      html("div", {}, d, `${g.action}${g.goal ? ": " + g.goal : ""}`);
      if (refs.length) html("div", { class: "muted" }, d, refs.join("; "));
      if (g.question) html("div", { class: "question" }, d, g.question);
    }
  }

  async function command(ev) {
    ev.preventDefault();
    const t = await act("/api/command", { text: $("command").value }, "thinking");
    if (t) $("command").value = "";
  }
  const answer = (word) => act("/api/command", { text: word }, `answering ${word}`);

  // a click on the map while the robot follows: you walk there
  function mapClick(ev) {
    if (!world || !world.robot.following) return;
    const svg = $("map"), ctm = svg.getScreenCTM();
    if (!ctm) return;
    const p = new DOMPoint(ev.clientX, ev.clientY).matrixTransform(ctm.inverse());
    walk([+(p.x + T.ox).toFixed(3), +(T.H - p.y + T.oy).toFixed(3)]);
  }

  async function query(ev) {
    ev.preventDefault();
    const box = $("answers");
    box.replaceChildren();
    try {
      const r = await post("/api/query", { goal: $("query").value });
      if (!r.texts.length) html("p", { class: "muted" }, box, "false.");
      const ol = html("ol", {}, box);
      for (const a of r.texts) {
        const s = Object.entries(a).map(([k, v]) => `${k} = ${v}`).join(", ");
        html("li", { class: "answer" }, ol, s || "true");
      }
      if (r.more) html("p", { class: "muted" }, box, "(more answers not shown)");
    } catch (e) {
      html("p", { class: "error" }, box, e.message);
    }
  }

  // -- live updates: poll the version counter, redraw when it moves
  async function reload(v) {
    if (v) version = v;    // before the fetch, so the poll does not reload it again
    world = await getJSON("/api/world");
    version = Math.max(version, world.version);
    draw();
  }

  async function poll() {
    if (polling || busy) return;
    polling = true;
    try {
      const r = await getJSON("/api/version");
      if (r.version !== version) {
        await reload(r.version);
        status(`the world changed (version ${r.version})`, "ok");
      }
    } catch (e) {
      status(`lost the server: ${e.message}`, "error");
    } finally {
      polling = false;
    }
  }

  async function start() {
    for (const id of ["show-cells", "show-topology", "show-places", "show-labels"]) $(id).addEventListener("change", layers);
    $("command-form").addEventListener("submit", command);
    $("query-form").addEventListener("submit", query);
    $("answer-yes").addEventListener("click", () => answer("yes"));
    $("answer-no").addEventListener("click", () => answer("no"));
    $("map").addEventListener("click", mapClick);
    try {
      await reload();
      status("ready: pick a place or type a command", "ok");
      document.body.dataset.ready = "true";
    } catch (e) {
      status(`cannot load the world: ${e.message}`, "error");
    }
    setInterval(poll, POLL_MS);
  }

  start();
})();
