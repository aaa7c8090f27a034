"use strict";
let floors = [], floor = null, state = {robots: [], tours: [], commands: []};
const colours = ["#c33", "#36c", "#393", "#c80", "#939", "#077"];

// A session that ended (logged out, expired, the server restarted) goes back to the login.
async function api(path, options) {
  const res = await fetch(path, options);
  if (res.status === 401) { location.assign("/login"); throw new Error("logged out"); }
  return res;
}

function esc(s) { return String(s).replace(/[&<>"']/g, c => ({"&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;", "'": "&#39;"}[c])); }

async function send(body) {
  const res = await api("/api/command", {method: "POST", headers: {"Content-Type": "application/json"}, body: JSON.stringify(body)});
  const out = await res.json();
  typedAt = 0;                      // sent: the cards show what the guide has now
  document.getElementById("status").textContent = res.ok ? "sent " + out.sent : "error: " + out.error;
  return res.ok;
}

function drawFloors() {
  const div = document.getElementById("floors");
  div.innerHTML = "Floor: " + floors.map(f => `<button data-floor="${f.floor}" class="${f.floor === floor ? "on" : ""}">${f.floor}</button>`).join("");
  div.querySelectorAll("button").forEach(b => b.onclick = () => { floor = +b.dataset.floor; render(); });
}

function drawPlan() {
  const svg = document.getElementById("plan");
  const f = floors.find(f => f.floor === floor);
  let out = "";
  if (f) for (const p of f.places) {
    const fill = p.kind === "elevator" ? "#fc6" : p.kind === "office" ? "#cde" : "#eee";
    out += `<rect x="${p.x - 1.2}" y="${-p.y - 1.2}" width="2.4" height="2.4" fill="${fill}" stroke="#999" stroke-width=".1"><title>${esc(p.id)}</title></rect>`;
    if (p.kind !== "corridor") out += `<text x="${p.x}" y="${-p.y + 2.4}" font-size="1" text-anchor="middle">${esc(p.id.replace("Office-", ""))}</text>`;
  }
  state.robots.forEach((r, i) => {
    if (r.floor !== floor) return;
    out += `<g class="robot-marker" data-robot="${esc(r.robot)}"><circle cx="${r.x}" cy="${-r.y}" r="1.3" fill="${colours[i % colours.length]}"/><text x="${r.x}" y="${-r.y - 1.8}" font-size="1.4" text-anchor="middle">${esc(r.robot)}</text></g>`;
  });
  svg.innerHTML = out;
}

function card(r) {
  const g = r.guide;
  let html = `<div class="card" id="robot-${esc(r.robot)}"><h2>${esc(r.robot)} <span class="muted">${esc(r.kind)}, ${r.available === false ? "allocated" : "available"}</span></h2>`;
  const where = r.place ? `at ${esc(r.place)} (floor ${esc(r.floor)})` : "no position (not a mobile robot)";
  html += `<div class="muted">${where}; provides ${esc(r.provides.join(", ") || "nothing")}</div>`;
  if (g) {
    html += `<div>topic: <b class="topic">${esc(g.topic || "-")}</b>, next ${esc(g.next || "-")}; items told: <b class="told">${esc(g.told)}</b>; visitors taken over from other guides: ${esc(g.transfers_in)}</div>`;
    html += `<form class="topics-form"><input name="topics" size="30" value="${esc(g.topics.join(", "))}"> <button>Set topics</button></form>`;
    html += `<table><tr><th></th><th>id</th><th>name</th><th>age</th><th>origin</th><th>city</th><th>language</th><th>interests</th><th>coverage</th><th>heard</th><th></th></tr>`;
    for (const m of g.group) {
      const pct = Math.round(m.coverage * 100);
      const picture = m.picture ? `<img class="picture" src="${esc(m.picture)}" alt="${esc(m.name || m.id)}">` : `<span class="picture none" title="no picture"></span>`;
      const heard = m.heard.length ? `<details><summary class="heard">${m.heard.length}</summary>${esc(m.heard.join(", "))}</details>` : `<span class="heard">0</span>`;
      html += `<tr class="member" data-id="${esc(m.id)}"><td>${picture}</td><td>${esc(m.id)}</td><td>${esc(m.name)}</td><td>${esc(m.age)}</td><td>${esc(m.origin)}</td><td>${esc(m.city)}</td><td>${esc(m.language)}</td><td>${esc(m.interests.join(", "))}</td><td><span class="bar"><span data-pct="${pct}"></span></span> <span class="coverage">${pct}%</span></td><td>${heard}</td><td><button class="remove" data-id="${esc(m.id)}">remove</button></td></tr>`;
    }
    html += `</table>`;
    if (g.joining && g.joining.length)
      html += `<div class="muted joining">joining (not yet known to every guide): ${esc(g.joining.join(", "))}</div>`;
    html += g.tour ? `<form class="admit-form">add to tour <span class="muted">${esc(g.tour)}</span>: <input name="name" placeholder="name" size="8"> <input name="age" placeholder="age" size="3"> <input name="origin" placeholder="from" size="8"> <input name="interests" placeholder="interests, comma separated" size="20"> <label><input type="checkbox" name="consent"> may keep name, age, picture, origin</label> <button>Add participant</button></form>` : `<div class="muted">no tour booked: a visitor joins a booked tour</div>`;
  }
  return html + "</div>";
}

function bind() {
  // the page's policy runs no inline styles: bar widths are set here
  document.querySelectorAll(".bar span[data-pct]").forEach(s => s.style.width = s.dataset.pct + "%");
  for (const r of state.robots) {
    const el = document.getElementById("robot-" + r.robot);
    if (!el || !r.guide) continue;
    el.querySelector(".topics-form").onsubmit = e => { e.preventDefault(); send({robot: r.robot, command: "set_topics", topics: e.target.topics.value}); };
    const admit = el.querySelector(".admit-form");
    if (admit) admit.onsubmit = e => { e.preventDefault(); const f = e.target; send({robot: r.robot, command: "admit", participant: {name: f.name.value, age: f.age.value, origin: f.origin.value, interests: f.interests.value, consent: f.consent.checked}}); };
    el.querySelectorAll(".remove").forEach(b => b.onclick = () => send({robot: r.robot, command: "remove", participant: {id: b.dataset.id}}));
  }
}

// The cards are not redrawn under a person filling in a form: while a field has the focus,
// and for a while after the last keystroke (moving from one field to the next, or to its
// button, leaves a moment with no field focused), until what was typed is sent.
const TYPING_MS = 10000;
let typedAt = 0;
document.addEventListener("input", () => { typedAt = Date.now(); });
function editing() {
  const a = document.activeElement;
  return (a && a.tagName === "INPUT") || Date.now() - typedAt < TYPING_MS;
}

function render() {
  drawFloors();
  drawPlan();
  if (!editing()) {
    document.getElementById("cards").innerHTML = state.robots.map(card).join("");
    bind();
  }
  document.getElementById("tours").innerHTML = `<tr><th>time</th><th>guide</th><th>place</th><th>topic</th><th>item</th><th>heard by</th></tr>` + state.tours.map(t => `<tr class="tour" data-robot="${esc(t.robot)}" data-seq="${t.seq}"><td>${esc(t.time.slice(11, 19))}</td><td>${esc(t.robot)}</td><td>${esc(t.place)}</td><td class="topic">${esc(t.topic)}</td><td class="item">${esc(t.content)}</td><td class="heard-by">${esc(t.heard_by.map(p => p.name || p.id).join(", "))}</td></tr>`).join("");
  document.getElementById("bookings").innerHTML = (state.bookings || []).map(b => `<tr class="booking"><td>${esc(b.method)}</td><td>${esc(b.place)}</td><td class="booked-robot">${esc(b.robot)}</td><td>${esc(b.state)}</td><td class="muted">${esc(b.reason)}</td></tr>`).join("");
  document.getElementById("commands").innerHTML = state.commands.map(c => `<li>${esc(c.id)}: ${esc(c.command)} ${esc(c.participant || c.topics.join(", "))} to ${esc(c.robot)}</li>`).join("");
}

async function poll() {
  try {
    const res = await api("/api/state");
    state = await res.json();
    if (floor === null && state.robots.length) floor = state.robots.find(r => r.guide)?.floor ?? state.robots[0].floor;
    document.getElementById("status").textContent = `${state.robots.length} robots, live`;
    render();
  } catch (e) {
    document.getElementById("status").textContent = "disconnected: " + e;
  }
  setTimeout(poll, 500);
}

// A content change, published as this interface's operator (an item, ids to retire, or both).
document.getElementById("content-form").onsubmit = async e => {
  e.preventDefault();
  const f = e.target, body = {retire: f.retire.value};
  if (f.id.value.trim())
    body.item = {id: f.id.value.trim(), place: f.place.value.trim(), topic: f.topic.value.trim(), level: f.level.value, texts: {en: f.text_en.value, es: f.text_es.value, fr: f.text_fr.value}};
  const res = await api("/api/content", {method: "POST", headers: {"Content-Type": "application/json"}, body: JSON.stringify(body)});
  const out = await res.json();
  typedAt = 0;
  document.getElementById("content-status").textContent = res.ok ? out.text : "error: " + out.error;
};

api("/api/floors").then(r => r.json()).then(f => { floors = f; poll(); });
