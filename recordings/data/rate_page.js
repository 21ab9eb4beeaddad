// The Playroom rating page: scrub an episode on a timeline, mark "success here" or "unsuccessful", submit.
// Data: the batch JSON inline in the page (recordings/rating_export.py). No network except the optional
// POST to the `playroom rate serve` that served the page.
"use strict";

const BATCH = JSON.parse(document.getElementById("batch").textContent);
const STORE_KEY = "playroom-rating:" + BATCH.batch_id;
const $ = (id) => document.getElementById(id);
const view = $("view");
const ctx = view.getContext("2d");
const timeline = $("timeline");

// marks: "session/episode/role" -> {success, success_step, time_unix_s}
let state = { rater: "", current: 0, marks: {} };
try {
  const saved = JSON.parse(window.localStorage.getItem(STORE_KEY) || "null");
  if (saved && typeof saved === "object" && saved.marks) state = Object.assign(state, saved);
} catch (e) { /* no storage (private window or file://): marks live until the page closes */ }
state.current = Math.min(Math.max(0, state.current | 0), BATCH.episodes.length - 1);

let frameIndex = 0;
const sheets = new Map();

function save() {
  try { window.localStorage.setItem(STORE_KEY, JSON.stringify(state)); } catch (e) { /* see above */ }
}

function episode() { return BATCH.episodes[state.current]; }
function keyOf(ep) { return ep.session_id + "/" + ep.episode_id + "/" + ep.role; }
function stepOf(ep, i) { return ep.steps[0] + i * ep.steps[2]; }

function sheet(ep) {
  if (!sheets.has(ep.sheet)) {
    const img = new Image();
    img.src = ep.sheet;
    sheets.set(ep.sheet, img);
  }
  return sheets.get(ep.sheet);
}

function setStatus(text, isError) {
  const s = $("status");
  s.textContent = text;
  s.className = isError ? "error" : "";
}

function draw() {
  const ep = episode();
  const img = sheet(ep);
  const step = stepOf(ep, frameIndex);
  view.dataset.frame = String(frameIndex);
  view.dataset.step = String(step);
  $("frame-info").textContent = "frame " + (frameIndex + 1) + " / " + ep.num_frames + "  ·  step " + step +
    "  ·  " + ((step - ep.steps[0]) / BATCH.fps).toFixed(2) + " s";
  if (img.complete && img.naturalWidth) {
    const c = frameIndex % ep.sheet_columns, r = Math.floor(frameIndex / ep.sheet_columns);
    ctx.imageSmoothingEnabled = false;
    ctx.drawImage(img, c * ep.frame_width, r * ep.frame_height, ep.frame_width, ep.frame_height,
                  0, 0, view.width, view.height);
    view.dataset.drawn = String(frameIndex);
  } else {
    img.addEventListener("load", draw, { once: true });
  }
  // What each player said last, at or before this frame (the paper's elements 5 and 6).
  for (const who of ["setter", "solver"]) {
    let text = "";
    for (const u of ep.utterances) if (u.speaker === who && u.step <= step) text = u.text;
    $(who + "-said").textContent = text;
  }
  $("cursor").style.left = fraction(frameIndex) * 100 + "%";
}

function fraction(i) {
  const n = episode().num_frames;
  return n > 1 ? i / (n - 1) : 0;
}

function indexAt(clientX) {
  const rect = timeline.getBoundingClientRect();
  const x = Math.min(Math.max(clientX - rect.left, 0), rect.width);
  const n = episode().num_frames;
  return Math.round((rect.width > 0 ? x / rect.width : 0) * (n - 1));
}

function showEpisode() {
  const ep = episode();
  frameIndex = 0;
  $("position").textContent = "episode " + (state.current + 1) + " of " + BATCH.episodes.length;
  const setter = ep.role === "setter";
  $("prompt-box").hidden = !setter;
  if (setter) {
    $("prompt").textContent = ep.prompt || "";
    $("modifier").textContent = ep.modifier ? "(" + ep.modifier + ")" : "";
  }
  for (const m of timeline.querySelectorAll(".marker")) m.remove();
  for (const u of ep.utterances) {
    const i = Math.round((u.step - ep.steps[0]) / ep.steps[2]);
    const m = document.createElement("div");
    m.className = "marker " + u.speaker;
    m.style.left = fraction(Math.min(Math.max(i, 0), ep.num_frames - 1)) * 100 + "%";
    m.dataset.text = u.speaker + ": " + u.text;
    timeline.appendChild(m);
  }
  const next = BATCH.episodes[state.current + 1];
  if (next) sheet(next);  // preload
  showMark();
  draw();
}

function showMark() {
  const mark = state.marks[keyOf(episode())];
  const spike = $("spike"), verdict = $("verdict");
  spike.style.display = "none";
  verdict.className = "";
  verdict.dataset.verdict = "";
  if (!mark) {
    verdict.textContent = "not rated yet";
  } else if (mark.success) {
    const ep = episode();
    const i = Math.round((mark.success_step - ep.steps[0]) / ep.steps[2]);
    spike.style.left = fraction(i) * 100 + "%";
    spike.style.display = "block";
    verdict.textContent = "success at step " + mark.success_step;
    verdict.className = "success";
    verdict.dataset.verdict = "success";
  } else {
    verdict.textContent = "unsuccessful";
    verdict.className = "failure";
    verdict.dataset.verdict = "unsuccessful";
  }
  const rated = BATCH.episodes.filter((e) => state.marks[keyOf(e)]).length;
  $("progress").textContent = rated + " / " + BATCH.episodes.length + " rated";
}

function mark(success) {
  const ep = episode();
  state.marks[keyOf(ep)] = {
    success: success,
    success_step: success ? stepOf(ep, frameIndex) : null,
    time_unix_s: Date.now() / 1000,
  };
  save();
  showMark();
}

function clearMark() {
  delete state.marks[keyOf(episode())];
  save();
  showMark();
}

function go(delta) {
  const to = state.current + delta;
  if (to < 0 || to >= BATCH.episodes.length) return;
  state.current = to;
  save();
  showEpisode();
}

function ratingsDocument() {
  const rater = $("rater").value.trim();
  const ratings = [];
  for (const ep of BATCH.episodes) {
    const m = state.marks[keyOf(ep)];
    if (!m) continue;
    ratings.push({
      episode_id: ep.episode_id, rater: rater, success: m.success, success_step: m.success_step,
      time_unix_s: m.time_unix_s, role: ep.role, session_id: ep.session_id,
    });
  }
  return { format: "playroom-ratings", format_version: 1, batch_id: BATCH.batch_id,
           source_dir: BATCH.source_dir, ratings: ratings };
}

function ready() {
  if (!$("rater").value.trim()) {
    setStatus("enter your rater id first", true);
    $("rater").focus();
    return null;
  }
  const doc = ratingsDocument();
  if (!doc.ratings.length) {
    setStatus("nothing rated yet", true);
    return null;
  }
  return doc;
}

function download(doc) {
  const blob = new Blob([JSON.stringify(doc, null, 1)], { type: "application/json" });
  const a = document.createElement("a");
  a.href = URL.createObjectURL(blob);
  a.download = "ratings-" + BATCH.batch_id + "-" + doc.ratings[0].rater.replace(/[^A-Za-z0-9_-]/g, "_") +
    ".json";
  document.body.appendChild(a);
  a.click();
  a.remove();
  setStatus("downloaded " + doc.ratings.length + " ratings; run `playroom import ratings FILE`");
}

async function submit() {
  const doc = ready();
  if (!doc) return;
  if (!location.protocol.startsWith("http")) {
    download(doc);
    return;
  }
  setStatus("submitting...");
  try {
    const response = await fetch("ratings", {
      method: "POST", headers: { "Content-Type": "application/json" }, body: JSON.stringify(doc),
    });
    const reply = await response.json();
    if (!response.ok) throw new Error(reply.error || response.statusText);
    setStatus("stored " + reply.stored + " ratings (" + reply.duplicates + " were already stored)");
  } catch (e) {
    setStatus("submit failed: " + e.message + " (nothing is lost: use Download JSON)", true);
  }
}

timeline.addEventListener("mousemove", (event) => {
  frameIndex = indexAt(event.clientX);
  draw();
  const tip = $("tooltip");
  const over = event.target.classList && event.target.classList.contains("marker") ? event.target : null;
  if (over) {
    tip.textContent = over.dataset.text;
    tip.style.left = over.style.left;
    tip.style.top = "-28px";
    tip.style.display = "block";
  } else {
    tip.style.display = "none";
  }
});
// Scrubbing is by hovering, so the rater-id box keeps its focus while the pointer is on the timeline.
let onTimeline = false;
timeline.addEventListener("mouseenter", () => { onTimeline = true; });
timeline.addEventListener("mouseleave", () => { onTimeline = false; $("tooltip").style.display = "none"; });
timeline.addEventListener("click", (event) => {
  frameIndex = indexAt(event.clientX);
  draw();
  mark(true);
});
function shortcut(event) {
  const n = episode().num_frames;
  const key = event.key.toLowerCase();
  if (key === "s") return () => mark(true);
  if (key === "u") return () => mark(false);
  if (key === "c") return clearMark;
  if (key === "n") return () => go(1);
  if (key === "p") return () => go(-1);
  if (event.key === "ArrowRight") return () => { frameIndex = Math.min(frameIndex + 1, n - 1); draw(); };
  if (event.key === "ArrowLeft") return () => { frameIndex = Math.max(frameIndex - 1, 0); draw(); };
  return null;
}
document.addEventListener("keydown", (event) => {
  if (event.ctrlKey || event.metaKey || event.altKey) return;
  const rater = $("rater");
  if (event.target === rater) {
    // Enter or Escape finishes the id. Keys type into the box, except while the pointer is on the timeline:
    // a rater who scrubs there and presses S means the shortcut, not an "s" at the end of their id.
    if (event.key === "Enter" || event.key === "Escape") { rater.blur(); event.preventDefault(); return; }
    if (!onTimeline || !shortcut(event)) return;
    rater.blur();
  }
  const run = shortcut(event);
  if (!run) return;
  run();
  event.preventDefault();
});
$("rater").value = state.rater || "";
$("rater").addEventListener("input", () => { state.rater = $("rater").value; save(); });
$("prev").addEventListener("click", () => go(-1));
$("next").addEventListener("click", () => go(1));
$("unsuccessful").addEventListener("click", () => mark(false));
$("clear").addEventListener("click", clearMark);
$("submit").addEventListener("click", submit);
$("download").addEventListener("click", () => { const doc = ready(); if (doc) download(doc); });
showEpisode();
